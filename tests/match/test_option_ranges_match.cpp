// The ranges of the shooting and matching options: refused just outside each bound with the
// library's message (the option struct's field name), accepted at it, and refused by match
// before any work.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/match/shooting.hpp>
#include <functional>
#include <string>

#include "option_refusal.hpp"

using namespace baresa;
using baresa::test::refusal;

TEST_CASE("check_shooting_options: K 1..10000, tolerance > 0, max_iterations 1..100000, substeps 0..4096") {
  ShootingOptions o;
  for (int K : {1, 10000}) CHECK_NOTHROW(check_shooting_options(o, K));
  CHECK(refusal([&] { check_shooting_options(o, 10001); }) == "shoot: K must be between 1 and 10000, got 10001");
  CHECK(refusal([&] { check_shooting_options(o, 0); }) == "shoot: K must be between 1 and 10000, got 0");
  o.tolerance = 0;
  CHECK(refusal([&] { check_shooting_options(o, 4); }) == "shoot: tolerance must be a positive number, got 0");
  o = {};
  for (int i : {1, 100000}) {
    o.max_iterations = i;
    CHECK_NOTHROW(check_shooting_options(o, 4));
  }
  o.max_iterations = 100001;
  CHECK(refusal([&] { check_shooting_options(o, 4); }) == "shoot: max_iterations must be between 1 and 100000, got 100001");
  o.max_iterations = 0;
  CHECK(refusal([&] { check_shooting_options(o, 4); }) == "shoot: max_iterations must be between 1 and 100000, got 0");
  o = {};
  for (int s : {0, 4096}) {
    o.substeps = s;
    CHECK_NOTHROW(check_shooting_options(o, 4));
  }
  o.substeps = 4097;
  CHECK(refusal([&] { check_shooting_options(o, 4); }) == "shoot: substeps must be between 0 and 4096, got 4097");
  o.substeps = -1;
  CHECK(refusal([&] { check_shooting_options(o, 4); }) == "shoot: substeps must be between 0 and 4096, got -1");
  o = {};
  o.max_substeps = 0;
  CHECK(refusal([&] { check_shooting_options(o, 4); }) == "shoot: max_substeps must be at least 1, got 0");
}

TEST_CASE("check_match_options: points 0 (the schedule's) or 2..1000; match refuses them first") {
  MatchOptions o;
  for (int p : {0, 2, 1000}) {
    o.points = p;
    CHECK_NOTHROW(check_match_options(o));
  }
  o.points = 1;
  CHECK(refusal([&] { check_match_options(o); }) == "match: points must be between 2 and 1000, got 1");
  o.points = 1001;
  CHECK(refusal([&] { check_match_options(o); }) == "match: points must be between 2 and 1000, got 1001");
  // Before the meshes are looked at (empty meshes would be refused too).
  CHECK(refusal([&] { match(Mesh{}, Mesh{}, o); }) == "match: points must be between 2 and 1000, got 1001");
}
