// CLI: baresa extrapolate (codes, linear) and baresa generate (reproducible, fits) on a tiny
// mannequin latent model saved to a scratch folder.
#include <doctest/doctest.h>

#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
#include <baresa/model/generation.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/synth/mannequin.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "match/shooting_fixtures.hpp"
#include "test_support.hpp"

using namespace baresa;
namespace fs = std::filesystem;

namespace {

struct CliModel {
  std::string dir;
  Eigen::VectorXd a, b;
  Eigen::VectorXd far;  // frame 34: 14 frames at 60 fps after a, too far for one shooting step
};

const CliModel& cli_model() {
  static const CliModel m = [] {
    const synth::BodyModel body = synth::make_mannequin({1000});
    const std::vector<synth::Motion> motions = {synth::mannequin_motion(body, "jumping_jacks", 15.0)};
    const LatentModel model = shoot_test::body_latent_model(body, motions, 4, 3, 1);
    CliModel out;
    out.dir = test::scratch_dir("shoot-cli") + "/model";
    model.save(out.dir);
    const Eigen::VectorXd c = Eigen::VectorXd::Zero(body.num_shapes());
    const synth::Motion fast = synth::mannequin_motion(body, "jumping_jacks", 60.0);
    out.a = model.encode(pose_body(body, c, fast.frames[20]).mesh.V);
    out.b = model.encode(pose_body(body, c, fast.frames[21]).mesh.V);
    out.far = model.encode(pose_body(body, c, fast.frames[34]).mesh.V);
    write_mesh(out.dir + "/../a.obj", model.decode_mesh(out.a));
    write_mesh(out.dir + "/../far.obj", model.decode_mesh(out.far));
    for (auto [name, code] : {std::pair{"a.npy", out.a}, std::pair{"b.npy", out.b}, std::pair{"far.npy", out.far}}) {
      NpyArray arr;
      arr.shape = {code.size()};
      arr.data.assign(code.data(), code.data() + code.size());
      write_npy(out.dir + "/../" + name, arr);
    }
    return out;
  }();
  return m;
}

}  // namespace

TEST_CASE("cli extrapolate: K+1 frames, codes, per-step residuals; --linear is linear") {
  const CliModel& m = cli_model();
  const std::string base = fs::path(m.dir).parent_path().string();
  const std::string out = base + "/ext";
  auto r = test::run_cli("extrapolate " + m.dir + " " + base + "/a.npy " + base + "/b.npy --steps 3 --out " + out + " --json --quiet");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["frames"] == 4);
  CHECK(j["method"] == "bare-esa");
  REQUIRE(j["shooting"].size() == 2);
  for (const auto& s : j["shooting"]) CHECK(s["relative_residual"].get<double>() <= 1e-10);
  for (int k = 0; k <= 3; ++k) CHECK(fs::exists(out + "/frame_00" + std::to_string(k) + ".obj"));
  CHECK(fs::exists(out + "/strip.png"));
  const auto codes = read_npy(out + "/codes.npy");
  REQUIRE(codes.shape == std::vector<std::int64_t>{4, 7});
  const auto C = codes.matrix();
  CHECK((C.row(0).transpose() - m.a).norm() == 0.0);
  CHECK((C.row(1).transpose() - m.b).norm() == 0.0);

  const std::string lout = base + "/lin";
  r = test::run_cli("extrapolate " + m.dir + " " + base + "/a.npy " + base + "/b.npy --steps 3 --linear --no-png --out " + lout + " --quiet");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const auto L = read_npy(lout + "/codes.npy").matrix();
  CHECK((L.row(3).transpose() - (3 * m.b - 2 * m.a)).norm() < 1e-12);
  // Shooting is not the linear model.
  CHECK((L.row(3) - C.row(3)).norm() > 1e-6 * (m.b - m.a).norm());

  r = test::run_cli("extrapolate " + m.dir + " " + base + "/a.npy --steps 3 --out " + lout);
  CHECK(r.code == 2);
}

TEST_CASE("cli extrapolate: sub-steps per step; a step that does not converge ends the path with exit 3") {
  const CliModel& m = cli_model();
  const std::string base = fs::path(m.dir).parent_path().string();
  // Forced single steps on frames far apart: the path stops at step 2 with its own exit status
  // (not 2, bad input), the frames before it written and result.json saying why.
  auto r = test::run_cli("extrapolate " + m.dir + " " + base + "/a.npy " + base + "/far.npy --steps 3 --substeps 1 --no-png --out " +
                         base + "/far1 --quiet");
  CHECK(r.code == 3);
  CHECK(r.err.find("too far apart") != std::string::npos);
  CHECK(r.err.find("--substeps 2") != std::string::npos);
  CHECK(r.err.find("internal error") == std::string::npos);
  REQUIRE(fs::exists(base + "/far1/result.json"));
  {
    const auto j = nlohmann::json::parse(test::read_file(base + "/far1/result.json"));
    CHECK(j["converged"] == false);
    CHECK(j["failure"]["step"] == 2);
    CHECK(j["failure"]["kind"] == "too far apart");
    CHECK(j["frames"] == 2);
    CHECK(fs::exists(base + "/far1/frame_001.obj"));
    CHECK(!fs::exists(base + "/far1/frame_002.obj"));
    CHECK(read_npy(base + "/far1/codes.npy").shape == std::vector<std::int64_t>{2, 7});
  }
  // Automatic sub-steps: converges and reports the sub-steps of every step.
  r = test::run_cli("extrapolate " + m.dir + " " + base + "/a.npy " + base + "/far.npy --steps 3 --no-png --out " + base +
                    "/far_auto --json --quiet");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["substeps"] == "automatic");
  REQUIRE(j["shooting"].size() == 2);
  for (const auto& s : j["shooting"]) {
    CHECK(s["substeps"].get<int>() >= 2);
    CHECK(s["relative_residual"].get<double>() <= 1e-10);
  }
  r = test::run_cli("extrapolate " + m.dir + " " + base + "/a.npy " + base + "/b.npy --steps 3 --substeps -1 --out " + base + "/bad");
  CHECK(r.code == 2);
}

TEST_CASE("cli interpolate: meshes in template connectivity are encoded exactly (fixed ends), and say so") {
  const CliModel& m = cli_model();
  const std::string base = fs::path(m.dir).parent_path().string();
  auto r = test::run_cli("interpolate " + m.dir + " " + base + "/a.obj " + base + "/far.obj --points 4 --max-iterations 20 --no-png --out " +
                         base + "/interp --json --quiet");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& e : j["ends"]) CHECK(e["kind"] == "registered mesh (encoded, fixed)");
  const auto C = read_npy(base + "/interp/codes.npy").matrix();
  REQUIRE(C.rows() == 4);
  // The OBJ rounds coordinates: the ends are the least-squares codes of the written meshes.
  CHECK((C.row(0).transpose() - m.a).norm() < 1e-5 * m.a.norm());
  CHECK((C.row(3).transpose() - m.far).norm() < 1e-5 * m.far.norm());
  r = test::run_cli("interpolate " + m.dir + " " + base + "/a.obj " + base + "/far.obj --points 4 --no-png --out " + base + "/interp2");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(r.out.find("[registered mesh (encoded, fixed)]") != std::string::npos);
}

TEST_CASE("cli generate: fits mixtures to retrieval folders, bit-for-bit reproducible per seed") {
  const CliModel& m = cli_model();
  const std::string base = fs::path(m.dir).parent_path().string();
  const std::string results = base + "/results";
  // Six retrieval folders: codes around a and b; one result.json with path_codes.
  for (int i = 0; i < 6; ++i) {
    const std::string d = results + "/scan" + std::to_string(i);
    fs::create_directories(d);
    Eigen::VectorXd c = (i % 2 ? m.a : m.b) * (0.1 + 0.01 * i);  // small: 4 steps converge
    NpyArray arr;
    arr.shape = {c.size()};
    arr.data.assign(c.data(), c.data() + c.size());
    write_npy(d + "/code.npy", arr);
    nlohmann::json j = {{"points", 3}};
    if (i == 0) j["path_codes"] = {std::vector<double>(c.size(), 0.0), std::vector<double>(c.data(), c.data() + c.size()),
                                   std::vector<double>(c.data(), c.data() + c.size())};
    std::ofstream(d + "/result.json") << j.dump();
  }
  const std::string o1 = base + "/gen1", o2 = base + "/gen2", o3 = base + "/gen3";
  auto r = test::run_cli("generate " + m.dir + " --fit " + results + " --count 3 --seed 7 --components 2,2 --out " + o1 + " --json --quiet");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["fit"]["samples"] == 6);
  CHECK(j["fit"]["codes_from_path_codes"] == 1);
  CHECK(j["fit"]["pose"]["components"] == 2);
  for (const auto& s : j["samples"]) CHECK(s["max_relative_residual"].get<double>() <= 1e-10);
  CHECK(fs::exists(o1 + "/body_002.obj"));
  CHECK(fs::exists(o1 + "/contact_sheet.png"));
  r = test::run_cli("generate " + m.dir + " --fit " + results + " --count 3 --seed 7 --components 2,2 --no-png --out " + o2 + " --quiet");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(test::read_file(o1 + "/codes.npy") == test::read_file(o2 + "/codes.npy"));
  CHECK(test::read_file(o1 + "/body_001.obj") == test::read_file(o2 + "/body_001.obj"));
  r = test::run_cli("generate " + m.dir + " --fit " + results + " --count 3 --seed 8 --components 2,2 --no-png --out " + o3 + " --quiet");
  REQUIRE_MESSAGE(r.code == 0, r.err);
  CHECK(test::read_file(o1 + "/codes.npy") != test::read_file(o3 + "/codes.npy"));
}

TEST_CASE("generate: a velocity of the data is shot back onto its own code") {
  // The velocity of a code is that of the discrete geodesic template -> code, and bodies are
  // shot in the same discretisation: a mixture fitted to one code (one component, no spread)
  // draws exactly its velocity, and the body is the code. The straight-line velocity (the code
  // itself) shot as a geodesic ends elsewhere.
  set_progress_enabled(false);
  const CliModel& m = cli_model();
  const LatentModel model = LatentModel::load(m.dir);
  GenerationOptions o;
  o.count = 2;
  o.pose_components = o.shape_components = 1;
  o.progress = false;
  o.compute = ComputeOptions{Backend::OpenCL, Precision::Float64, ""};
  for (const Eigen::VectorXd& code : {m.far, Eigen::VectorXd(0.5 * m.far)}) {
    const GenerationResult r = generate_bodies(model, {code}, o);
    REQUIRE(r.bodies.size() == 2);
    for (const auto& b : r.bodies) {
      MESSAGE("|code| " << code.norm() << ", |v| " << b.velocity.norm() << ", body - code " << (b.code - code).norm());
      CHECK((b.code - code).norm() <= 1e-4 * code.norm());  // the geodesic solved to 1e-5 of its gradient
    }
    // The straight line is not the geodesic: its velocity differs from the geodesic's.
    CHECK((r.data[0].velocity - code).norm() > 1e-3 * code.norm());
  }
}
