// `baresa match` end to end on small meshes: outputs, JSON, exit codes.
#include <doctest/doctest.h>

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
      {"sigma": 0.2, "lambda": 1e3, "iterations": 10, "steps": 2},
      {"sigma": 0.1, "lambda": 1e3, "kernel": "varifold", "iterations": 10, "steps": 3}]})";
  const std::string base = baresa::test::cli() + " match " + dir + "/s.obj " + dir + "/t.ply";

  REQUIRE(run(base + " --out " + dir + "/out --schedule " + dir + "/sched.json --json --steps 4",
              dir + "/stdout.json") == 0);
  const auto doc = nlohmann::json::parse(slurp(dir + "/out/match.json"));
  CHECK(doc == nlohmann::json::parse(slurp(dir + "/stdout.json")));
  CHECK(doc["N"] == 4);
  REQUIRE(doc["stages"].size() == 2);
  CHECK(doc["stages"][1]["N"] == 4);
  CHECK(doc["stages"][1]["kernel"] == "varifold");
  for (const auto& s : doc["stages"]) {
    CHECK(s["data"].get<double>() >= 0.0);
    CHECK(s["seconds"].get<double>() >= 0.0);
    CHECK(s["iterations"].get<int>() <= 10);
  }
  // The data term decreased from the start (the ellipsoid is far from the sphere).
  CHECK(doc["stages"][0]["data"].get<double>() < 0.1);
  for (int i = 0; i < 4; ++i) {
    const Mesh m = read_mesh(dir + "/out/path_0" + std::to_string(i) + ".obj");
    CHECK(m.F.rows() == S.F.rows());
  }
  CHECK(slurp(dir + "/out/path.png").substr(1, 3) == "PNG");
  CHECK(!std::filesystem::exists(dir + "/out/path_04.obj"));

  // Alignment and symmetric flags are accepted and reported.
  REQUIRE(run(base + " --out " + dir + "/out2 --schedule " + dir +
              "/sched.json --align --symmetric --no-png --format ply --quiet") == 0);
  const auto doc2 = nlohmann::json::parse(slurp(dir + "/out2/match.json"));
  CHECK(doc2.contains("alignment"));
  CHECK(doc2["symmetric"] == true);
  CHECK(std::filesystem::exists(dir + "/out2/target_aligned.ply"));
  CHECK(std::filesystem::exists(dir + "/out2/path_02.ply"));
  CHECK(!std::filesystem::exists(dir + "/out2/path.png"));

  // Usage and input errors exit with 2.
  CHECK(run(base) == 2);                                        // no --out
  CHECK(run(base + " --out " + dir + "/o3 --schedule nope") == 2);  // unknown schedule
  CHECK(run(base + " --out " + dir + "/o3 --steps 1") == 2);
  CHECK(run(base + " --out " + dir + "/o3 --params 1,2") == 2);
  CHECK(run(baresa::test::cli() + " match " + dir + "/missing.obj " + dir + "/t.ply --out " + dir +
            "/o3") == 2);
  CHECK(run(baresa::test::cli() + " match --print-schedule body") == 0);
  CHECK(run(baresa::test::cli() + " match --help") == 0);
  std::filesystem::remove_all(dir);
}
