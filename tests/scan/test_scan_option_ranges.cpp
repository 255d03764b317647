// The scan options' ranges: refused just outside each bound with the library's message (the
// option struct's field name), accepted at it, and refused by simulate_scan before any work.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/scan/scan.hpp>
#include <functional>
#include <string>

#include "option_refusal.hpp"

using namespace baresa;
using baresa::test::refusal;

TEST_CASE("check_scan_options: voxel > 0, noise >= 0, holes 0..1000, cameras 1..64, close_radius 0..16") {
  ScanOptions o;
  CHECK_NOTHROW(check_scan_options(o));
  o.voxel = 0;
  CHECK(refusal([&] { check_scan_options(o); }) == "scan: voxel must be a positive number, got 0");
  // simulate_scan refuses it before it looks at the mesh (an empty one here).
  CHECK(refusal([&] { simulate_scan(Mesh{}, o); }) == "scan: voxel must be a positive number, got 0");
  o = {};
  o.noise = -0.001;
  CHECK(refusal([&] { check_scan_options(o); }) == "scan: noise must be a number >= 0, got -0.001");
  o = {};
  for (int h : {0, max_scan_holes}) {
    o.holes = h;
    CHECK_NOTHROW(check_scan_options(o));
  }
  o.holes = max_scan_holes + 1;
  CHECK(refusal([&] { check_scan_options(o); }) == "scan: holes must be between 0 and 1000, got 1001");
  o.holes = -1;
  CHECK(refusal([&] { check_scan_options(o); }) == "scan: holes must be between 0 and 1000, got -1");
  o = {};
  o.holes = 3;
  o.hole_radius = 0;
  CHECK(refusal([&] { check_scan_options(o); }) == "scan: hole_radius must be a positive number, got 0");
  o = {};
  for (int c : {1, 64}) {
    o.cameras = c;
    CHECK_NOTHROW(check_scan_options(o));
  }
  o.cameras = 65;
  CHECK(refusal([&] { check_scan_options(o); }) == "scan: cameras must be between 1 and 64, got 65");
  o.cameras = 0;
  CHECK(refusal([&] { check_scan_options(o); }) == "scan: cameras must be between 1 and 64, got 0");
  o = {};
  for (int r : {0, 16}) {
    o.close_radius = r;
    CHECK_NOTHROW(check_scan_options(o));
  }
  o.close_radius = 17;
  CHECK(refusal([&] { check_scan_options(o); }) == "scan: close_radius must be between 0 and 16, got 17");
}
