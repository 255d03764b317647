#pragma once
// Shared helpers for the doctest suites: where fixtures live and how checks that need the
// shared MakeHuman data skip (with a printed reason) when it is absent.
#include <baresa/core/error.hpp>
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <iostream>
#include <string>
#include <unistd.h>

namespace baresa::test {

// tests/assets (BARESA_TEST_ASSETS, set by ctest).
inline std::string asset(const std::string& name) {
  const char* dir = std::getenv("BARESA_TEST_ASSETS");
  return std::string(dir ? dir : "tests/assets") + "/" + name;
}

// ../shared/data/makehuman (BARESA_SHARED_DIR points at ../shared). Empty when absent.
inline std::string makehuman_dir() {
  const char* dir = std::getenv("BARESA_SHARED_DIR");
  const std::string d = std::string(dir ? dir : "../shared") + "/data/makehuman";
  if (std::filesystem::exists(d + "/template_low.obj")) return d;
  return {};
}

// BARESA_REQUIRE_SHARED=1 (set by .ci/run): missing shared data is a failure, not a skip.
inline bool shared_data_required() {
  const char* v = std::getenv("BARESA_REQUIRE_SHARED");
  return v && std::string(v) == "1";
}

// The one gate of every check that needs the shared data; use as
// `if (!have_makehuman()) return;`. Absent data: prints why the check is skipped and returns
// false, or fails the test case when BARESA_REQUIRE_SHARED=1.
inline bool have_makehuman() {
  if (!makehuman_dir().empty()) return true;
  if (shared_data_required())
    FAIL("BARESA_REQUIRE_SHARED=1 but ../shared/data/makehuman is missing (BARESA_SHARED_DIR)");
  std::cerr << "SKIP: ../shared/data/makehuman not found; MakeHuman checks skipped\n";
  MESSAGE("SKIP: ../shared/data/makehuman not found");
  return false;
}

// The message of the InputError that f() throws ("" when it throws none).
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

// The CLI binary (BARESA_CLI, set by ctest).
inline std::string cli() {
  const char* p = std::getenv("BARESA_CLI");
  return p ? p : "baresa";
}

// A fresh scratch directory under the system temp dir.
inline std::string scratch_dir(const std::string& tag) {
  auto d = std::filesystem::temp_directory_path() /
           ("baresa-test-" + tag + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

// The whole content of a file ("" if it cannot be read).
inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CliResult {
  int code = -1;  // exit status (-1: killed by a signal)
  std::string out, err;
};

// Runs `baresa ARGS` through the shell with optional leading environment assignments
// (e.g. "BARESA_SHOW_KERNELS=1"), capturing stdout and stderr.
inline CliResult run_cli(const std::string& args, const std::string& env = {}) {
  static const std::string dir = scratch_dir("cli-run");
  const std::string out = dir + "/out.txt", err = dir + "/err.txt";
  const std::string cmd = env + " '" + cli() + "' " + args + " >" + out + " 2>" + err;
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

}  // namespace baresa::test
