#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/model/latent_model.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "model/model_fixtures.hpp"
#include "test_support.hpp"

using namespace baresa;
namespace fs = std::filesystem;

namespace {

const char* kFiles[] = {"template.obj", "pose_basis.npy", "shape_basis.npy", "model.json"};

void copy_folder(const std::string& from, const std::string& to) {
  fs::remove_all(to);
  fs::create_directories(to);
  for (const char* f : kFiles) fs::copy_file(fs::path(from) / f, fs::path(to) / f);
}

// The error message of LatentModel::load, or "" when it loads.
std::string load_error(const std::string& dir) {
  try {
    LatentModel::load(dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

}  // namespace

TEST_CASE("a model folder round-trips bit for bit") {
  const LatentModel& m = model_test::small_model().model;
  const std::string root = test::scratch_dir("model-roundtrip");
  m.save(root + "/a");
  const LatentModel back = LatentModel::load(root + "/a");
  CHECK(model_test::identical(back.template_mesh().V, m.template_mesh().V));
  CHECK((back.faces().rows() == m.faces().rows() && back.faces() == m.faces()));
  CHECK(model_test::identical(back.pose_basis(), m.pose_basis()));
  CHECK(model_test::identical(back.shape_basis(), m.shape_basis()));
  CHECK(back.pose_explained_variance == m.pose_explained_variance);
  CHECK(back.shape_explained_variance == m.shape_explained_variance);
  CHECK(back.notes == m.notes);
  CHECK(nlohmann::json::parse(back.provenance_json) == nlohmann::json::parse(m.provenance_json));
  CHECK(back.metric().a1 == m.metric().a1);
  back.save(root + "/b");
  for (const char* f : kFiles) {
    const std::string a = test::read_file(root + "/a/" + f), b = test::read_file(root + "/b/" + f);
    CHECK_MESSAGE(!a.empty(), f);
    CHECK_MESSAGE(a == b, f);
  }
  const auto j = nlohmann::json::parse(test::read_file(root + "/a/model.json"));
  CHECK(j["format"] == "baresa-model");
  CHECK(j["pose_dims"] == m.pose_dims());
  CHECK(j["shape_dims"] == m.shape_dims());
  CHECK(j["vertices"] == m.num_vertices());
  for (const char* key : {"date", "data", "seeds", "training"}) CHECK_MESSAGE(j["provenance"].contains(key), key);
  // decode/encode: a code decodes to q̄ + Bα and encodes back.
  Eigen::VectorXd alpha = Eigen::VectorXd::LinSpaced(m.code_size(), -0.5, 0.7);
  const Vertices q = m.decode(alpha);
  CHECK((m.encode(q) - alpha).cwiseAbs().maxCoeff() < 1e-8);
  CHECK_THROWS_AS(m.decode(Eigen::VectorXd::Zero(3)), InputError);
}

TEST_CASE("loading rejects mismatched and truncated basis files with one line naming the file") {
  const LatentModel& m = model_test::small_model().model;
  const std::string root = test::scratch_dir("model-bad");
  const std::string good = root + "/good";
  m.save(good);
  REQUIRE(load_error(good).empty());
  const std::string bad = root + "/bad";

  SUBCASE("truncated pose basis") {
    copy_folder(good, bad);
    const std::string p = bad + "/pose_basis.npy";
    const auto size = fs::file_size(p);
    fs::resize_file(p, size - 1000);
    const std::string e = load_error(bad);
    CHECK(e.find(p) != std::string::npos);
    CHECK(e.find('\n') == std::string::npos);
  }
  SUBCASE("shape basis for another vertex count") {
    copy_folder(good, bad);
    NpyArray a;
    a.shape = {m.shape_dims(), m.num_vertices() + 1, 3};
    a.data.assign(static_cast<std::size_t>(a.shape[0] * a.shape[1] * 3), 0.0);
    write_npy(bad + "/shape_basis.npy", a);
    const std::string e = load_error(bad);
    CHECK(e.find(bad + "/shape_basis.npy") != std::string::npos);
    CHECK(e.find("expected") != std::string::npos);
  }
  SUBCASE("basis count differs from model.json") {
    copy_folder(good, bad);
    auto j = nlohmann::json::parse(test::read_file(bad + "/model.json"));
    j["pose_dims"] = m.pose_dims() + 1;
    write_text(bad + "/model.json", j.dump());
    CHECK(load_error(bad).find(bad + "/pose_basis.npy") != std::string::npos);
  }
  SUBCASE("template of another vertex count") {
    copy_folder(good, bad);
    Mesh t = m.template_mesh();
    t.V.conservativeResize(t.V.rows() + 1, 3);
    t.V.row(t.V.rows() - 1) << 0, 0, 0;
    write_obj(bad + "/template.obj", t);
    CHECK(load_error(bad).find(bad + "/template.obj") != std::string::npos);
  }
  SUBCASE("non-finite basis entry") {
    copy_folder(good, bad);
    NpyArray a = read_npy(bad + "/pose_basis.npy");
    a.data[17] = std::nan("");
    write_npy(bad + "/pose_basis.npy", a);
    CHECK(load_error(bad).find(bad + "/pose_basis.npy") != std::string::npos);
  }
  SUBCASE("missing or foreign model.json") {
    copy_folder(good, bad);
    write_text(bad + "/model.json", "{\"format\": \"something\"}");
    CHECK(load_error(bad).find(bad + "/model.json") != std::string::npos);
    fs::remove(bad + "/model.json");
    CHECK(load_error(bad).find(bad + "/model.json") != std::string::npos);
  }
  SUBCASE("the CLI exits 2 with the file in its one-line message") {
    copy_folder(good, bad);
    fs::resize_file(bad + "/shape_basis.npy", 100);
    const auto r = test::run_cli("model info " + bad);
    CHECK(r.code == 2);
    CHECK(r.err.find(bad + "/shape_basis.npy") != std::string::npos);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
}

TEST_CASE("baresa model info and import") {
  const LatentModel& m = model_test::small_model().model;
  const std::string root = test::scratch_dir("model-cli");
  m.save(root + "/m");
  auto r = test::run_cli("model info --json " + root + "/m");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["pose_dims"] == m.pose_dims());
  CHECK(j["shape_dims"] == m.shape_dims());
  CHECK(j["code_size"] == m.code_size());
  CHECK(j["vertices"] == m.num_vertices());
  CHECK(j["pose_explained_variance"].size() == static_cast<std::size_t>(m.pose_dims()));
  CHECK(j["metric"]["a1"] == m.metric().a1);
  r = test::run_cli("model info " + root + "/m");
  CHECK(r.code == 0);
  CHECK(r.out.find("20 pose + 3 shape") != std::string::npos);

  // import: bases written as (k, V, 3) float64 arrays by the test.
  write_npy(root + "/P.npy", basis_to_npy(m.pose_basis()));
  write_npy(root + "/S.npy", basis_to_npy(m.shape_basis()));
  r = test::run_cli("model import --template " + root + "/m/template.obj --pose " + root + "/P.npy --shape " + root +
                    "/S.npy --params 1,500,50,1,1,2 --out " + root + "/imp --quiet");
  REQUIRE(r.code == 0);
  const LatentModel imp = LatentModel::load(root + "/imp");
  CHECK(model_test::identical(imp.pose_basis(), m.pose_basis()));
  CHECK(model_test::identical(imp.shape_basis(), m.shape_basis()));
  CHECK(imp.metric().a1 == 500);
  CHECK(imp.metric().a2 == 2);
  // Pose only.
  r = test::run_cli("model import --template " + root + "/m/template.obj --pose " + root + "/P.npy --out " + root +
                    "/imp2 --quiet");
  REQUIRE(r.code == 0);
  CHECK(LatentModel::load(root + "/imp2").shape_dims() == 0);
  // A basis of the wrong vertex count: exit 2 naming the file.
  NpyArray wrong;
  wrong.shape = {2, m.num_vertices() - 1, 3};
  wrong.data.assign(static_cast<std::size_t>(2 * (m.num_vertices() - 1) * 3), 0.0);
  write_npy(root + "/W.npy", wrong);
  r = test::run_cli("model import --template " + root + "/m/template.obj --pose " + root + "/W.npy --out " + root +
                    "/imp3 --quiet");
  CHECK(r.code == 2);
  CHECK(r.err.find(root + "/W.npy") != std::string::npos);
  CHECK(!fs::exists(root + "/imp3/model.json"));
  r = test::run_cli("model import --template " + root + "/m/template.obj --out " + root + "/imp4");
  CHECK(r.code == 2);
}
