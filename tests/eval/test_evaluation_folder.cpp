// claim_evaluation_folder: an evaluation's folder is resumed, any other non-empty folder is
// refused unless overwrite, which empties it.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/eval/evaluation_run.hpp>
#include <filesystem>
#include <fstream>

#include "test_support.hpp"

TEST_CASE("claim_evaluation_folder: resumes OUT/cells, refuses other content unless overwrite") {
  namespace fs = std::filesystem;
  const fs::path root = baresa::test::scratch_dir("eval-folder");
  const fs::path fresh = root / "a" / "new";
  baresa::eval::claim_evaluation_folder(fresh.string(), false);
  CHECK(fs::is_directory(fresh));  // created
  fs::create_directories(fresh / "cells");
  std::ofstream(fresh / "cells" / "x.json") << "{}";
  baresa::eval::claim_evaluation_folder(fresh.string(), false);  // an evaluation's: resumed, kept
  CHECK(fs::exists(fresh / "cells" / "x.json"));
  const fs::path other = root / "other";
  fs::create_directories(other);
  std::ofstream(other / "notes.txt") << "mine";
  CHECK_THROWS_AS(baresa::eval::claim_evaluation_folder(other.string(), false), baresa::InputError);
  CHECK(fs::exists(other / "notes.txt"));  // refused: left as it was
  baresa::eval::claim_evaluation_folder(other.string(), true);
  CHECK(fs::is_empty(other));  // overwrite: emptied
  baresa::eval::claim_evaluation_folder(fresh.string(), true);
  CHECK(!fs::exists(fresh / "cells"));  // overwrite discards the stored cells too
  fs::remove_all(root);
}
