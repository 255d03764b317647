// `baresa match` end to end on small meshes: outputs, JSON, exit codes.
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <baresa/core/mesh_io.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/wait.h>

#include "match/match_fixtures.hpp"
#include "test_support.hpp"

using namespace baresa;

namespace {

int run(const std::string& cmd, const std::string& stdout_file = "/dev/null") {
  const int status = std::system((cmd + " > " + stdout_file + " 2>/dev/null").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const std::string& path) { return baresa::test::read_file(path); }

}  // namespace

TEST_CASE("baresa match writes the path, match.json and path.png") {
  const std::string dir = baresa::test::scratch_dir("cli-match");
  Mesh S = match_test::icosphere(2, 0.5);
  Mesh T = match_test::icosphere(3, 0.5);  // other connectivity
  T.V.col(1) *= 1.4;                       // an ellipsoid
  T.V.rowwise() += Eigen::RowVector3d(0.05, 0.0, 0.0);
  write_mesh(dir + "/s.obj", S);
  write_mesh(dir + "/t.ply", T);
  std::ofstream(dir + "/sched.json") << R"({"name": "tiny", "sigma_unit": "diagonal", "stages": [
      {"sigma": 0.2, "lambda": 1e3, "iterations": 10, "points": 2},
      {"sigma": 0.1, "lambda": 1e3, "kernel": "varifold", "iterations": 10, "points": 3}]})";
  const std::string base = baresa::test::cli() + " match " + dir + "/s.obj " + dir + "/t.ply";

  REQUIRE(run(base + " --out " + dir + "/out --schedule " + dir + "/sched.json --json --points 4",
              dir + "/stdout.json") == 0);
  const auto doc = nlohmann::json::parse(slurp(dir + "/out/match.json"));
  CHECK(doc == nlohmann::json::parse(slurp(dir + "/stdout.json")));
  CHECK(doc["points"] == 4);
  REQUIRE(doc["stages"].size() == 2);
  CHECK(doc["stages"][1]["points"] == 4);
  CHECK(doc["stages"][1]["kernel"] == "varifold");
  for (const auto& s : doc["stages"]) {
    CHECK(s["data"].get<double>() >= 0.0);
    CHECK(s["seconds"].get<double>() >= 0.0);
    CHECK(s["iterations"].get<int>() <= 10);
    // The stage's sum method and the bound on its D (0 for dense sums: these meshes are small).
    CHECK(s["sum_method"] == "dense");
    CHECK(s["bound"].get<double>() == 0.0);
  }
  // The data term decreased from the start (the ellipsoid is far from the sphere).
  CHECK(doc["stages"][0]["data"].get<double>() < 0.1);
  for (int i = 0; i < 4; ++i) {
    const Mesh m = read_mesh(dir + "/out/path_0" + std::to_string(i) + ".obj");
    CHECK(m.F.rows() == S.F.rows());
  }
  // Stage σ in metres: the schedule's σ times the target's bounding-box diagonal.
  const double diag = (T.V.colwise().maxCoeff() - T.V.colwise().minCoeff()).norm();
  CHECK(doc["stages"][0]["sigma"].get<double>() == doctest::Approx(0.2 * diag).epsilon(1e-12));
  CHECK(doc["stages"][1]["sigma"].get<double>() == doctest::Approx(0.1 * diag).epsilon(1e-12));
  CHECK(doc["stages"][0]["kernel"] == "current");
  // The picture: a PNG strip of the 4 path meshes and the target, 240 x 480 pixels each.
  const std::string png = slurp(dir + "/out/path.png");
  REQUIRE(png.size() > 24);
  CHECK(png.substr(1, 3) == "PNG");
  auto be32 = [&](size_t at) {
    return (unsigned(static_cast<unsigned char>(png[at])) << 24) |
           (unsigned(static_cast<unsigned char>(png[at + 1])) << 16) |
           (unsigned(static_cast<unsigned char>(png[at + 2])) << 8) |
           unsigned(static_cast<unsigned char>(png[at + 3]));
  };
  CHECK(be32(16) == 240u * 5);  // IHDR width
  CHECK(be32(20) == 480u);      // IHDR height
  // Without --symmetric q_0 is the source itself.
  CHECK((read_mesh(dir + "/out/path_00.obj").V - S.V).cwiseAbs().maxCoeff() < 1e-6);
  CHECK(!std::filesystem::exists(dir + "/out/path_04.obj"));

  // --align rigid moves the target onto the source; --symmetric frees q_0. Source: an ellipsoid
  // (semi-axes 0.65, 0.5, 0.4); target: a finer ellipsoid of the same shape, rotated and
  // moved. After alignment every target vertex lies on the source ellipsoid, whichever of
  // its symmetric poses the alignment picked.
  const Eigen::Vector3d axes(0.65, 0.5, 0.4);
  Mesh E = match_test::icosphere(2, 1.0), E2 = match_test::icosphere(3, 1.0);
  for (int c = 0; c < 3; ++c) {
    E.V.col(c) *= axes[c];
    E2.V.col(c) *= axes[c];
  }
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  Mesh E2m = E2;
  E2m.V = (E2.V * R.transpose()).rowwise() + Eigen::RowVector3d(0.1, -0.05, 0.08);
  write_mesh(dir + "/e.obj", E);
  write_mesh(dir + "/e2.ply", E2m);
  auto off_ellipsoid = [&](const Vertices& V) {  // largest |(x/a)² + (y/b)² + (z/c)² - 1|
    double worst = 0;
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      worst = std::max(worst, std::abs(V.row(i).cwiseQuotient(axes.transpose()).squaredNorm() - 1));
    return worst;
  };
  REQUIRE(off_ellipsoid(E2m.V) > 0.3);
  REQUIRE(run(baresa::test::cli() + " match " + dir + "/e.obj " + dir + "/e2.ply --out " + dir +
              "/out2 --schedule " + dir + "/sched.json --align rigid --symmetric --no-png --format ply --quiet") == 0);
  const auto doc2 = nlohmann::json::parse(slurp(dir + "/out2/match.json"));
  CHECK(doc2["symmetric"] == true);
  REQUIRE(doc2.contains("alignment"));
  const auto& al = doc2["alignment"];
  CHECK(al["data_after"].get<double>() < 0.05 * al["data_before"].get<double>());
  CHECK(al["scale"].get<double>() == 1.0);
  const Mesh aligned = read_mesh(dir + "/out2/target_aligned.ply");
  REQUIRE(aligned.V.rows() == E2.V.rows());
  MESSAGE("aligned target off the source ellipsoid by " << off_ellipsoid(aligned.V));
  CHECK(off_ellipsoid(aligned.V) < 0.03);
  // The file is the input target under the reported transform x -> s R x + t.
  Eigen::Matrix3d Ra;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Ra(i, j) = al["rotation"][i][j].get<double>();
  const Eigen::RowVector3d ta(al["translation"][0].get<double>(), al["translation"][1].get<double>(),
                              al["translation"][2].get<double>());
  CHECK((((E2m.V * Ra.transpose()).rowwise() + ta) - aligned.V).cwiseAbs().maxCoeff() < 1e-5);
  // Symmetric: q_0 is free (pulled towards the source by its own data term), so it moves a
  // little; the start data term is reported.
  const Mesh q0 = read_mesh(dir + "/out2/path_00.ply");
  const double q0_move = (q0.V - E.V).rowwise().norm().maxCoeff();
  MESSAGE("symmetric: q_0 moved by up to " << q0_move);
  CHECK(q0_move > 1e-6);
  CHECK(q0_move < 0.05);
  CHECK(doc2["stages"][0]["data_start"].get<double>() > 0.0);
  CHECK(std::filesystem::exists(dir + "/out2/path_02.ply"));
  CHECK(!std::filesystem::exists(dir + "/out2/path.png"));

  // Usage and input errors exit with 2.
  CHECK(run(base) == 2);                                        // no --out
  CHECK(run(base + " --out " + dir + "/o3 --schedule nope") == 2);  // unknown schedule
  CHECK(run(base + " --out " + dir + "/o3 --points 1") == 2);
  CHECK(run(base + " --out " + dir + "/o3 --params 1,2") == 2);
  CHECK(run(baresa::test::cli() + " match " + dir + "/missing.obj " + dir + "/t.ply --out " + dir +
            "/o3") == 2);
  CHECK(run(baresa::test::cli() + " match --print-schedule body") == 0);
  CHECK(run(baresa::test::cli() + " match --help") == 0);
  std::filesystem::remove_all(dir);
}
