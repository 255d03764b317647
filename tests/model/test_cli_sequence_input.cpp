// register-sequence's input checks: what is not a sequence (a mesh file, a binary file) and
// options it does not have are refused with one line and exit 2 before any work.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "test_support.hpp"

namespace fs = std::filesystem;

TEST_CASE("CLI register-sequence: a mesh file, a binary list or --points is refused before any work") {
  const std::string dir = baresa::test::scratch_dir("sequence-input");
  const std::string model = baresa::test::asset("model_tetra");  // a valid model: the sequence is what is refused
  const std::string mesh = baresa::test::asset("cube_binary_le.ply");
  const std::string out = dir + "/out";
  // A mesh where a folder or a list is expected: named as such, nothing read as a list.
  auto r = baresa::test::run_cli("register-sequence '" + model + "' '" + mesh + "' --out '" + out + "' -q");
  CHECK(r.code == 2);
  CHECK(r.err.find("a mesh file, but a SEQUENCE is a folder of scans or a list file") != std::string::npos);
  CHECK(r.err.find('\n') == r.err.size() - 1);
  CHECK_FALSE(fs::exists(out));
  // The same bytes under a list's name: binary, refused with its line.
  fs::copy_file(mesh, dir + "/frames.txt");
  r = baresa::test::run_cli("register-sequence '" + model + "' '" + dir + "/frames.txt' --out '" + out + "' -q");
  CHECK(r.code == 2);
  CHECK(r.err.find("not a frame list (binary bytes)") != std::string::npos);
  CHECK(r.err.find('\n') == r.err.size() - 1);
  CHECK_FALSE(fs::exists(out));
  // --points is not an option of register-sequence (its frames are tied by the sequence's path).
  std::ofstream(dir + "/list.txt") << "a.ply\n";
  r = baresa::test::run_cli("register-sequence '" + model + "' '" + dir + "/list.txt' --points 7 --out '" + out + "' -q");
  CHECK(r.code == 2);
  CHECK(r.err.find("--points") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  fs::remove_all(dir);
}
