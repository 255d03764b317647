// The latent functions' option ranges: each check_* refuses a value just outside a bound with
// the library's message (the option struct's field name) and accepts it at the bound, and each
// function that takes the options refuses them before any work (no scan read, no folder made).
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/model/extrapolation.hpp>
#include <baresa/model/generation.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/sequence_folder.hpp>
#include <baresa/model/sequence_registration.hpp>
#include <baresa/model/training.hpp>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "option_refusal.hpp"
#include "test_support.hpp"

using namespace baresa;
using baresa::test::refusal;
namespace fs = std::filesystem;

namespace {


const LatentModel& tetra_model() {
  static const LatentModel model = LatentModel::load(test::asset("model_tetra"));
  return model;
}

}  // namespace

TEST_CASE("check_registration_options: points 2..100") {
  RegistrationOptions o;
  for (int p : {2, 100}) {
    o.points = p;
    CHECK_NOTHROW(check_registration_options(o));
  }
  o.points = 1;
  CHECK(refusal([&] { check_registration_options(o); }) == "registration: points must be between 2 and 100, got 1");
  o.points = 101;
  CHECK(refusal([&] { check_registration_options(o); }) == "registration: points must be between 2 and 100, got 101");
  // register_scan refuses them before it looks at the scan (an empty mesh would be refused too).
  CHECK(refusal([&] { register_scan(tetra_model(), Mesh{}, o); }) ==
        "registration: points must be between 2 and 100, got 101");
}

TEST_CASE("check_registration_options: the search's pose fit, 0..1000 iterations and a prior weight >= 0") {
  RegistrationOptions o;
  for (int k : {0, 1000}) {
    o.search_pose_iterations = k;
    CHECK_NOTHROW(check_registration_options(o));
  }
  o.search_pose_iterations = 1001;
  CHECK(refusal([&] { check_registration_options(o); }) ==
        "registration: search_pose_iterations must be between 0 and 1000, got 1001");
  o = {};
  o.search_pose_prior = 0.0;
  CHECK_NOTHROW(check_registration_options(o));
  o.search_pose_prior = -0.5;
  CHECK(refusal([&] { check_registration_options(o); }) == "registration: search_pose_prior must be a number >= 0, got -0.5");
  o.search_pose_prior = std::nan("");
  CHECK(refusal([&] { check_registration_options(o); }).rfind("registration: search_pose_prior must be a number >= 0, got", 0) == 0);
}

TEST_CASE("check_sequence_options: window 1..64, fps in (0, 1000], weights >= 0, the registration's own") {
  SequenceOptions o;
  for (int w : {1, 64}) {
    o.window = w;
    CHECK_NOTHROW(check_sequence_options(o));
  }
  o.window = 65;
  CHECK(refusal([&] { check_sequence_options(o); }) == "sequence: window must be between 1 and 64, got 65");
  o.window = 0;
  CHECK(refusal([&] { check_sequence_options(o); }) == "sequence: window must be between 1 and 64, got 0");
  o = {};
  o.fps = 1000;
  CHECK_NOTHROW(check_sequence_options(o));
  o.fps = 1000.5;
  CHECK(refusal([&] { check_sequence_options(o); }) == "sequence: fps must be above 0 and at most 1000, got 1000.5");
  o.fps = 0;
  CHECK(refusal([&] { check_sequence_options(o); }) == "sequence: fps must be above 0 and at most 1000, got 0");
  o = {};
  o.temporal_weight = 0;
  o.search_ratio = 0;
  CHECK_NOTHROW(check_sequence_options(o));
  o.temporal_weight = -0.25;
  CHECK(refusal([&] { check_sequence_options(o); }) == "sequence: temporal_weight must be a number >= 0, got -0.25");
  o = {};
  o.search_ratio = -1;
  CHECK(refusal([&] { check_sequence_options(o); }) == "sequence: search_ratio must be a number >= 0, got -1");
  o = {};
  o.registration.points = 101;
  CHECK(refusal([&] { check_sequence_options(o); }) == "registration: points must be between 2 and 100, got 101");
}

TEST_CASE("register_sequence and the sequence folders refuse a window of 65 before any frame or folder") {
  SequenceOptions o;
  o.window = 65;
  int reads = 0;
  const SequenceReader read = [&](int) {
    ++reads;
    return SequenceFrame{};
  };
  const std::string message = "sequence: window must be between 1 and 64, got 65";
  CHECK(refusal([&] { register_sequence(tetra_model(), 3, read, o); }) == message);
  CHECK(reads == 0);
  const std::string dir = test::scratch_dir("option-ranges");
  const LatentContext context;  // never used: the options are refused first
  CHECK(refusal([&] {
          register_sequence_folders(tetra_model(), context, {dir + "/a", dir + "/b"}, dir + "/out", batch::Shard{}, o);
        }) == message);
  CHECK(refusal([&] { register_sequence_folder(tetra_model(), context, dir + "/a", dir + "/out1", o); }) == message);
  CHECK_FALSE(fs::exists(dir + "/out"));
  CHECK_FALSE(fs::exists(dir + "/out1"));
  SequenceFolderOptions fo;
  fo.sheet_every = 0;
  CHECK(refusal([&] { check_sequence_folder_options(fo); }) == "sequence folder: sheet_every must be at least 1, got 0");
  fo.sheet_every = 1;
  CHECK_NOTHROW(check_sequence_folder_options(fo));
  fs::remove_all(dir);
}

TEST_CASE("check_interpolation_options: points 2..1000, sigma and lambda >= 0, iterations 1..100000") {
  InterpolationOptions o;
  for (int p : {2, 1000}) {
    o.points = p;
    CHECK_NOTHROW(check_interpolation_options(o));
  }
  o.points = 1001;
  CHECK(refusal([&] { check_interpolation_options(o); }) == "interpolation: points must be between 2 and 1000, got 1001");
  o.points = 1;
  CHECK(refusal([&] { check_interpolation_options(o); }) == "interpolation: points must be between 2 and 1000, got 1");
  o = {};
  o.sigma = 0, o.lambda = 0;  // 0: the model's calibrated data term
  CHECK_NOTHROW(check_interpolation_options(o));
  o.sigma = -0.1;
  CHECK(refusal([&] { check_interpolation_options(o); }) == "interpolation: sigma must be a number >= 0, got -0.1");
  o = {};
  o.lambda = -1;
  CHECK(refusal([&] { check_interpolation_options(o); }) == "interpolation: lambda must be a number >= 0, got -1");
  o = {};
  for (int i : {1, 100000}) {
    o.iterations = i;
    CHECK_NOTHROW(check_interpolation_options(o));
  }
  o.iterations = 100001;
  CHECK(refusal([&] { check_interpolation_options(o); }) ==
        "interpolation: iterations must be between 1 and 100000, got 100001");
  o.iterations = 0;
  CHECK(refusal([&] { check_interpolation_options(o); }) == "interpolation: iterations must be between 1 and 100000, got 0");
  // interpolate refuses them before it looks at the ends (codes of the wrong size here).
  o = {};
  o.points = 1001;
  CHECK(refusal([&] { interpolate(tetra_model(), InterpolationEnd{}, InterpolationEnd{}, o); }) ==
        "interpolation: points must be between 2 and 1000, got 1001");
}

TEST_CASE("check_generation_options: count 1..100000, steps 1..999, components >= 1") {
  GenerationOptions o;
  for (int c : {1, 100000}) {
    o.count = c;
    CHECK_NOTHROW(check_generation_options(o));
  }
  o.count = 100001;
  CHECK(refusal([&] { check_generation_options(o); }) == "generate: count must be between 1 and 100000, got 100001");
  o.count = 0;
  CHECK(refusal([&] { check_generation_options(o); }) == "generate: count must be between 1 and 100000, got 0");
  o = {};
  for (int s : {1, 999}) {
    o.steps = s;
    CHECK_NOTHROW(check_generation_options(o));
  }
  o.steps = 1000;  // 1001 interpolation points: more than interpolate takes
  CHECK(refusal([&] { check_generation_options(o); }) == "generate: steps must be between 1 and 999, got 1000");
  o = {};
  o.pose_components = 0;
  CHECK(refusal([&] { check_generation_options(o); }) == "generate: pose_components must be at least 1, got 0");
  o = {};
  o.shape_components = 0;
  CHECK(refusal([&] { check_generation_options(o); }) == "generate: shape_components must be at least 1, got 0");
  // generate_bodies refuses them before it looks at the codes (none here).
  o = {};
  o.count = 100001;
  CHECK(refusal([&] { generate_bodies(tetra_model(), {}, o); }) == "generate: count must be between 1 and 100000, got 100001");
}

TEST_CASE("check_extrapolation_options: the shot's ranges (K = steps 1..10000) and the retrieval's") {
  ShootingOptions so;
  RegistrationOptions ro;
  for (int K : {1, 10000}) CHECK_NOTHROW(check_extrapolation_options(K, so, ro));
  CHECK(refusal([&] { check_extrapolation_options(10001, so, ro); }) == "shoot: K must be between 1 and 10000, got 10001");
  CHECK(refusal([&] { check_extrapolation_options(0, so, ro); }) == "shoot: K must be between 1 and 10000, got 0");
  ro.points = 101;
  CHECK(refusal([&] { check_extrapolation_options(10, so, ro); }) ==
        "registration: points must be between 2 and 100, got 101");
  // extrapolate refuses them before it registers or shoots anything.
  LatentInput a, b;
  CHECK(refusal([&] { extrapolate(tetra_model(), a, b, 10001, true, so, {}, ""); }) ==
        "shoot: K must be between 1 and 10000, got 10001");
}

TEST_CASE("check_training_options and check_body_training_data: basis sizes, samples, geodesics, body data") {
  TrainingOptions o;
  CHECK_NOTHROW(check_training_options(o));
  o.pose_dims = 0;  // a shape basis alone
  CHECK_NOTHROW(check_training_options(o));
  o.shape_dims = 0;
  CHECK(refusal([&] { check_training_options(o); }) == "train: asked for neither pose nor shape dimensions");
  o = {};
  o.pose_dims = -1;
  CHECK(refusal([&] { check_training_options(o); }) == "train: pose_dims must be between 0 and 100000, got -1");
  o = {};
  o.max_samples = -1;
  CHECK(refusal([&] { check_training_options(o); }) == "train: max_samples must be between 0 and 100000000, got -1");
  o = {};
  o.geodesic.lbfgs.max_iterations = 0;
  CHECK(refusal([&] { check_training_options(o); }) ==
        "train: geodesic.lbfgs.max_iterations must be between 1 and 100000, got 0");
  o = {};
  o.geodesic.points = {2};
  CHECK_NOTHROW(check_training_options(o));
  o.geodesic.points = {1};
  CHECK(refusal([&] { check_training_options(o); }) == "train: geodesic.points must be between 2 and 1000, got 1");

  BodyTrainingData d;
  d.identities = 1;
  d.frames = 0;  // whole motions
  CHECK_NOTHROW(check_body_training_data("mannequin", d));
  d.identities = 0;
  CHECK(refusal([&] { check_body_training_data("mannequin", d); }) == "train: identities must be between 1 and 100000, got 0");
  d = {};
  d.frames = -1;
  CHECK(refusal([&] { check_body_training_data("mannequin", d); }) == "train: frames must be between 0 and 1000000, got -1");
  d = {};
  d.fps = 0;
  CHECK(refusal([&] { check_body_training_data("mannequin", d); }) == "train: fps must be a positive number, got 0");
}
