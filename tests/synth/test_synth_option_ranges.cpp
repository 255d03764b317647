// The synthetic data sets' option ranges: refused just outside each bound with the library's
// message (the option struct's field name), accepted at it, and refused by the writers before
// anything is written.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/dataset_folders.hpp>
#include <filesystem>
#include <functional>
#include <string>

#include "option_refusal.hpp"
#include "test_support.hpp"

using namespace baresa;
using baresa::test::refusal;
using namespace baresa::synth;

TEST_CASE("synth option ranges: counts, frames, fps, the scans' noise, holes, cameras and voxel") {
  DatasetOptions body;
  for (int r : {500, 100000}) {
    body.resolution = r;
    CHECK_NOTHROW(check_dataset_options(body));
  }
  body.resolution = 499;
  CHECK(refusal([&] { check_dataset_options(body); }) == "synth: resolution must be between 500 and 100000, got 499");
  body.body = "some/makehuman/folder";  // its own mesh: no resolution
  CHECK_NOTHROW(check_dataset_options(body));

  SequenceSetOptions s;
  for (int c : {1, 100000}) {
    s.count = c;
    CHECK_NOTHROW(check_sequence_set_options(s));
  }
  s.count = 100001;
  CHECK(refusal([&] { check_sequence_set_options(s); }) == "synth: count must be between 1 and 100000, got 100001");
  s = {};
  s.frames = 0;  // the motion's own length
  CHECK_NOTHROW(check_sequence_set_options(s));
  s.frames = -1;
  CHECK(refusal([&] { check_sequence_set_options(s); }) == "synth: frames must be between 0 and 1000000, got -1");
  s = {};
  s.fps = 0;
  CHECK(refusal([&] { check_sequence_set_options(s); }) == "synth: fps must be a positive number, got 0");
  s = {};
  s.random_motions = -1;
  CHECK(refusal([&] { check_sequence_set_options(s); }) == "synth: random_motions must be between 0 and 100000, got -1");

  IdentitySetOptions i;
  i.count = 0;
  CHECK(refusal([&] { check_identity_set_options(i); }) == "synth: count must be between 1 and 100000, got 0");

  ScanSetOptions o;
  CHECK_NOTHROW(check_scan_set_options(o));
  o.holes = max_scan_holes;
  CHECK_NOTHROW(check_scan_set_options(o));
  o.holes = max_scan_holes + 1;
  CHECK(refusal([&] { check_scan_set_options(o); }) == "synth: holes must be between 0 and 1000, got 1001");
  o = {};
  o.cameras = 65;
  CHECK(refusal([&] { check_scan_set_options(o); }) == "synth: cameras must be between 1 and 64, got 65");
  o = {};
  o.noise_mm = -1;
  CHECK(refusal([&] { check_scan_set_options(o); }) == "synth: noise_mm must be a number >= 0, got -1");
  o = {};
  o.voxel = 0;
  CHECK(refusal([&] { check_scan_set_options(o); }) == "synth: voxel must be a positive number, got 0");

  ExportOptions e;
  e.frames = -1;
  CHECK(refusal([&] { check_export_options(e); }) == "synth: frames must be between 0 and 1000000, got -1");
}

TEST_CASE("synth writers refuse options out of range before anything is written") {
  const std::string dir = test::scratch_dir("synth-ranges") + "/set";
  ScanSetOptions o;
  o.cameras = 0;
  CHECK(refusal([&] { write_scan_set(dir, DatasetOptions{}, o); }) == "synth: cameras must be between 1 and 64, got 0");
  SequenceSetOptions s;
  s.count = 0;
  CHECK(refusal([&] { write_sequence_set(dir, DatasetOptions{}, s); }) == "synth: count must be between 1 and 100000, got 0");
  DatasetOptions small;
  small.resolution = 100;
  CHECK(refusal([&] { write_identity_set(dir, small, IdentitySetOptions{}); }) ==
        "synth: resolution must be between 500 and 100000, got 100");
  CHECK_FALSE(std::filesystem::exists(dir));
}
