// The one message form of the library's option range checks: "WHAT: NAME must be RULE, got V",
// refused just outside each bound and accepted at it.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/core/option_range.hpp>
#include <cmath>
#include <limits>
#include <string>

using namespace baresa;

namespace {

template <class F>
std::string refusal(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("option ranges: integers refused just outside the bounds, accepted at them, named by WHAT and NAME") {
  CHECK_NOTHROW(check_integer_range("sequence", "window", 1, 1, 64));
  CHECK_NOTHROW(check_integer_range("sequence", "window", 64, 1, 64));
  CHECK(refusal([] { check_integer_range("sequence", "window", 65, 1, 64); }) ==
        "sequence: window must be between 1 and 64, got 65");
  CHECK(refusal([] { check_integer_range("sequence", "window", 0, 1, 64); }) ==
        "sequence: window must be between 1 and 64, got 0");
  CHECK_NOTHROW(check_integer_at_least("shoot", "max_substeps", 1, 1));
  CHECK(refusal([] { check_integer_at_least("shoot", "max_substeps", 0, 1); }) ==
        "shoot: max_substeps must be at least 1, got 0");
}

TEST_CASE("option ranges: numbers, with NaN and infinity refused") {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  CHECK_NOTHROW(check_positive("shoot", "tolerance", 1e-300));
  CHECK(refusal([] { check_positive("shoot", "tolerance", 0.0); }) == "shoot: tolerance must be a positive number, got 0");
  CHECK_FALSE(refusal([&] { check_positive("shoot", "tolerance", nan); }).empty());
  CHECK_FALSE(refusal([&] { check_positive("shoot", "tolerance", inf); }).empty());
  CHECK_NOTHROW(check_non_negative("sequence", "temporal_weight", 0.0));
  CHECK(refusal([] { check_non_negative("sequence", "temporal_weight", -0.5); }) ==
        "sequence: temporal_weight must be a number >= 0, got -0.5");
  CHECK_FALSE(refusal([&] { check_non_negative("sequence", "temporal_weight", inf); }).empty());
  CHECK_NOTHROW(check_positive_at_most("sequence", "fps", 1000.0, 1000.0));
  CHECK(refusal([] { check_positive_at_most("sequence", "fps", 1000.5, 1000.0); }) ==
        "sequence: fps must be above 0 and at most 1000, got 1000.5");
  CHECK(refusal([] { check_positive_at_most("sequence", "fps", 0.0, 1000.0); }) ==
        "sequence: fps must be above 0 and at most 1000, got 0");
  CHECK_FALSE(refusal([&] { check_positive_at_most("sequence", "fps", nan, 1000.0); }).empty());
}
