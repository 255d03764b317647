// OutputFolder: a folder written all or nothing (core/output_folder.hpp).
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/core/output_folder.hpp>
#include <filesystem>
#include <fstream>

#include "test_support.hpp"

namespace {
namespace fs = std::filesystem;

void put(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Entries of `dir` (0 if it does not exist).
int entries(const fs::path& dir) {
  if (!fs::exists(dir)) return 0;
  return static_cast<int>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}
}  // namespace

TEST_CASE("OutputFolder: staged beside DIR, in place on commit; refused non-empty; nothing left on failure") {
  const fs::path root = baresa::test::scratch_dir("output-folder");
  const fs::path dir = root / "new" / "deeper" / "out";
  {
    baresa::OutputFolder f(dir.string(), false);
    CHECK(fs::path(f.staging()).parent_path() == dir.parent_path());
    CHECK(!fs::exists(dir));  // nothing at DIR until commit
    put(f.file("a.txt"), "one");
    f.commit();
  }
  CHECK(baresa::test::read_file((dir / "a.txt").string()) == "one");
  CHECK(entries(dir.parent_path()) == 1);  // the staging folder is gone
  // A non-empty DIR is refused before any work, and left as it was.
  CHECK_THROWS_AS(baresa::OutputFolder(dir.string(), false), baresa::InputError);
  CHECK(baresa::test::read_file((dir / "a.txt").string()) == "one");
  {
    baresa::OutputFolder f(dir.string(), true);  // overwrite: replaced only on commit
    put(f.file("b.txt"), "two");
    CHECK(fs::exists(dir / "a.txt"));
    f.commit();
  }
  CHECK(!fs::exists(dir / "a.txt"));
  CHECK(baresa::test::read_file((dir / "b.txt").string()) == "two");
  {
    // Destroyed without commit: the staging folder and every parent it created are removed.
    baresa::OutputFolder f((root / "made" / "for" / "it").string(), false);
    put(f.file("c.txt"), "three");
    CHECK(fs::exists(root / "made"));
  }
  CHECK(!fs::exists(root / "made"));
  CHECK(entries(dir.parent_path()) == 1);
  fs::remove_all(root);
}

TEST_CASE("OutputFolder: a non-empty folder is refused naming the caller's overwrite setting") {
  const fs::path dir = fs::path(baresa::test::scratch_dir("output-folder-name")) / "out";
  fs::create_directories(dir);
  std::ofstream(dir / "old.txt") << "x";
  const auto message = [&](const std::string* option) {
    try {
      if (option) baresa::OutputFolder f(dir.string(), false, *option);
      else baresa::OutputFolder f(dir.string(), false);
    } catch (const baresa::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(message(nullptr) == dir.string() + ": folder exists and is not empty (overwrite replaces its contents)");
  const std::string flag = "--overwrite";
  CHECK(message(&flag) == dir.string() + ": folder exists and is not empty (--overwrite replaces its contents)");
  fs::remove_all(dir.parent_path());
}
