#pragma once
// Shared helpers for the doctest suites: where fixtures live and how checks that need the
// shared MakeHuman data skip (with a printed reason) when it is absent.
#include <cstdlib>
#include <filesystem>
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

// Prints why a check is skipped; use as `if (!have_makehuman()) return;`.
inline bool have_makehuman() {
  if (!makehuman_dir().empty()) return true;
  std::cerr << "SKIP: ../shared/data/makehuman not found; MakeHuman checks skipped\n";
  return false;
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

}  // namespace baresa::test
