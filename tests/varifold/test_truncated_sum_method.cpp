// truncated_sum_method: what a truncation request makes of a sum method.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/varifold/varifold.hpp>

TEST_CASE("truncated_sum_method: auto becomes truncated, the truncated methods stay, the others contradict it") {
  using baresa::SumMethod;
  CHECK(baresa::truncated_sum_method(SumMethod::Auto) == SumMethod::Truncated);
  CHECK(baresa::truncated_sum_method(SumMethod::Truncated) == SumMethod::Truncated);
  CHECK(baresa::truncated_sum_method(SumMethod::ClusteredTruncated) == SumMethod::ClusteredTruncated);
  for (const SumMethod m : {SumMethod::Dense, SumMethod::Clustered, SumMethod::Grid})
    CHECK_THROWS_AS(baresa::truncated_sum_method(m), baresa::InputError);
}
