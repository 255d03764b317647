// The varifold options' ranges: refused just outside each bound with the library's message
// (the option struct's field name), accepted at it (0: the default), and refused by
// VarifoldKernel when it is made.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/varifold/varifold.hpp>
#include <functional>
#include <string>

#include "option_refusal.hpp"

using namespace baresa;
using baresa::test::refusal;

namespace {


VarifoldOptions with_sigma() {
  VarifoldOptions o;
  o.sigma = 0.05;
  return o;
}

}  // namespace

TEST_CASE("check_varifold_options: sigma > 0, ratios and tolerance >= 0, grid_order 0 or even in 2..16") {
  VarifoldOptions o = with_sigma();
  CHECK_NOTHROW(check_varifold_options(o));  // every 0: the defaults
  o.sigma = 0;
  CHECK(refusal([&] { check_varifold_options(o); }) == "varifold: sigma must be a positive number, got 0");
  CHECK(refusal([&] { VarifoldKernel k(o); }) == "varifold: sigma must be a positive number, got 0");
  o = with_sigma();
  o.truncation_radius = -1;
  CHECK(refusal([&] { check_varifold_options(o); }) == "varifold: truncation_radius must be a number >= 0, got -1");
  o = with_sigma();
  o.cluster_ratio = -0.5;
  CHECK(refusal([&] { check_varifold_options(o); }) == "varifold: cluster_ratio must be a number >= 0, got -0.5");
  o = with_sigma();
  o.grid_ratio = -2;
  CHECK(refusal([&] { check_varifold_options(o); }) == "varifold: grid_ratio must be a number >= 0, got -2");
  o = with_sigma();
  o.tolerance = -1e-3;
  CHECK(refusal([&] { check_varifold_options(o); }) == "varifold: tolerance must be a number >= 0, got -0.001");
  o = with_sigma();
  for (int p : {2, 16}) {
    o.grid_order = p;
    CHECK_NOTHROW(check_varifold_options(o));
  }
  o.grid_order = 18;
  CHECK(refusal([&] { check_varifold_options(o); }) == "varifold: grid_order must be between 0 and 16, got 18");
  o.grid_order = 3;
  CHECK(refusal([&] { check_varifold_options(o); }) == "varifold: grid_order must be 0 (the default) or even, got 3");
}
