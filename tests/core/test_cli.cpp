// The CLI end to end: exit codes (0 ok, 2 bad input/usage, 1 device), one-line errors, --json.
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <baresa/core/mesh_io.hpp>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_support.hpp"

namespace {

using Result = baresa::test::CliResult;

Result run(const std::string& args, const std::string& env = {}) {
  return baresa::test::run_cli(args, env);
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

using baresa::test::asset;

TEST_CASE("baresa --help lists the commands and every subcommand has --help") {
  const Result r = run("--help");
  CHECK(r.code == 0);
  for (const char* c : {"devices", "info", "convert"}) CHECK(r.out.find(c) != std::string::npos);
  // Every command listed in the overview ("  name   summary") answers --help with its usage.
  std::istringstream lines_in(r.out.substr(r.out.find("commands:")));
  std::string line;
  int listed = 0;
  while (std::getline(lines_in, line)) {
    if (line.rfind("  ", 0) != 0) continue;
    const std::string name = line.substr(2, line.find(' ', 2) - 2);
    const Result h = run(name + " --help");
    CHECK_MESSAGE(h.code == 0, name);
    CHECK_MESSAGE(h.out.find("usage: baresa " + name) != std::string::npos, name);
    ++listed;
  }
  CHECK(listed >= 3);
  CHECK(run("").code == 2);
  CHECK(run("frobnicate").code == 2);
}

TEST_CASE("devices --json names the selected device") {
  const Result r = run("devices --json");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["devices"].size() >= 1);
  CHECK(j["devices"][j["selected"].get<int>()]["selected"] == true);
  // A device spec that matches nothing is a usage error (2) in one line.
  const Result bad = run("devices --device no-such-device-xyz");
  CHECK(bad.code == 2);
  CHECK(run("devices --device 7").code == 2);
  CHECK(lines(bad.err) == 1);
  // No OpenCL platform at all: an empty ICD directory.
  const Result none = run("devices", "OCL_ICD_VENDORS=/nonexistent-icd-dir");
  CHECK(none.code == 1);
  CHECK(none.err.find("no OpenCL platform") != std::string::npos);
  CHECK(lines(none.err) == 1);
}

TEST_CASE("BARESA_SHOW_KERNELS=1 prints program sources and build logs") {
  const std::string cube = "'" + asset("cube_quads.obj") + "'";
  const Result r = run("distance " + cube + " " + cube + " --sigma 0.5 --quiet", "BARESA_SHOW_KERNELS=1");
  CHECK(r.code == 0);
  CHECK(r.err.find("=== baresa kernel") != std::string::npos);
  CHECK(r.err.find("__kernel") != std::string::npos);
  CHECK(r.err.find("=== build log") != std::string::npos);
  const Result quiet = run("distance " + cube + " " + cube + " --sigma 0.5 --quiet");
  CHECK(quiet.err.find("=== baresa kernel") == std::string::npos);
}

TEST_CASE("info prints topology; --json is machine-readable") {
  const Result r = run("info --json '" + asset("cube_quads.obj") + "'");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["vertices"] == 8);
  CHECK(j["faces"] == 12);
  CHECK(j["boundary_edges"] == 0);
  CHECK(j["components"] == 1);
  CHECK(j["area"].get<double>() == doctest::Approx(6.0));
  const Result fan = run("info --json '" + asset("open_fan.obj") + "'");
  CHECK(nlohmann::json::parse(fan.out)["boundary_edges"] == 5);
}

TEST_CASE("bad input exits 2 with one line naming the file") {
  for (const char* f : {"bad_nan.obj", "bad_index.obj", "empty.obj", "bad_truncated.ply", "missing.obj"}) {
    const Result r = run("info '" + asset(f) + "'");
    CHECK(r.code == 2);
    CHECK(lines(r.err) == 1);
    CHECK(r.err.find(f) != std::string::npos);
  }
  CHECK(run("info").code == 2);
  CHECK(run("info --bogus '" + asset("cube_quads.obj") + "'").code == 2);
}

TEST_CASE("convert between OBJ, PLY and NPY") {
  const std::string dir = baresa::test::scratch_dir("convert");
  CHECK(run("convert '" + asset("cube_binary_be.ply") + "' '" + dir + "/c.obj'").code == 0);
  CHECK(run("convert '" + dir + "/c.obj' '" + dir + "/c.ply'").code == 0);
  CHECK(run("convert '" + dir + "/c.ply' '" + dir + "/c.npy'").code == 0);
  const baresa::Mesh a = baresa::read_mesh(asset("cube_quads.obj"));
  const baresa::Mesh b = baresa::read_mesh(dir + "/c.ply");
  CHECK(a.V == b.V);
  CHECK(a.F == b.F);
  CHECK(run("convert '" + dir + "/c.npy' '" + dir + "/c2.npy'").code == 0);
  CHECK(run("convert '" + dir + "/c.npy' '" + dir + "/c3.obj'").code == 2);
  CHECK(run("convert '" + asset("bad_nan.obj") + "' '" + dir + "/x.ply'").code == 2);
  CHECK(!std::filesystem::exists(dir + "/x.ply"));
  std::filesystem::remove_all(dir);
}
