// The evaluation run's option ranges: refused just outside each bound with the library's
// message (the option struct's field name), accepted at it, and refused by run_evaluation
// before any work (no report folder).
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/eval/evaluation_run.hpp>
#include <filesystem>
#include <functional>
#include <string>

#include "option_refusal.hpp"
#include "test_support.hpp"

using namespace baresa;
using baresa::test::refusal;

TEST_CASE("check_evaluation_run_options: identities 0..10000, samples 0..1e8, unseen -1..1000") {
  eval::EvaluationRunOptions o;
  CHECK_NOTHROW(eval::check_evaluation_run_options(o));  // the protocol's own
  o.identities = 10000, o.samples = 100000000, o.unseen = 1000;
  CHECK_NOTHROW(eval::check_evaluation_run_options(o));
  o = {};
  o.identities = 10001;
  CHECK(refusal([&] { eval::check_evaluation_run_options(o); }) == "eval: identities must be between 0 and 10000, got 10001");
  o = {};
  o.samples = -1;
  CHECK(refusal([&] { eval::check_evaluation_run_options(o); }) == "eval: samples must be between 0 and 100000000, got -1");
  o = {};
  o.unseen = -2;
  CHECK(refusal([&] { eval::check_evaluation_run_options(o); }) == "eval: unseen must be between -1 and 1000, got -2");
  // run_evaluation refuses them first: no report folder.
  o.quick = true;
  o.out = test::scratch_dir("eval-ranges") + "/report";
  CHECK(refusal([&] { eval::run_evaluation(o); }) == "eval: unseen must be between -1 and 1000, got -2");
  CHECK_FALSE(std::filesystem::exists(o.out));
}
