// Registration with a TRAINED model on the shared MakeHuman data (low-resolution template,
// seconds): a held-out identity in a held-out motion frame with a large pose, re-meshed,
// noised and holed, registered with the defaults the model carries. The check that would have
// caught a data weight two orders of magnitude too weak for a trained model: the same scan
// registered with the old fixed weight's ratio to the model's energy scale (λ = 10³ on the
// 130 + 40 MakeHuman model, whose energy scale is 4.7·10³: λ = 0.2 ε) stays far from the pose.
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>

#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/training.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/body_source.hpp>

#include "test_support.hpp"

using namespace baresa;

namespace {

struct LowResCase {
  LatentModel model;
  Mesh truth;  // template connectivity
  Mesh scan;
  double floor = 0.0;     // mean vertex error of the truth's least-squares code
  double template_error = 0.0;
};

const LowResCase& low_res_case() {
  static const LowResCase c = [] {
    LowResCase out;
    const synth::BodySource body = synth::open_body(test::makehuman_dir(), true);
    BodyTrainingData data;
    data.identities = 4;
    data.seed = 11;
    data.motions = "train";
    data.fps = 6.0;
    data.shape_identities = 10;
    TrainingOptions to;
    to.pose_dims = 40;
    to.shape_dims = 8;
    to.progress = false;
    out.model = train_latent_model(body, data, to);
    // A fresh identity (seed never used in training) in a frame of a test-split motion with the
    // arms far from the template's A-pose.
    DeterministicRandom rng(4242);
    const Eigen::VectorXd shape = synth::sample_shape(rng, body.model.num_shapes());
    const synth::Motion m = body.motion("shake_arms", 60.0);
    out.truth = synth::pose_body(body.model, shape, m.frames[40]).mesh;
    ScanOptions so;
    so.voxel = 0.02;
    so.noise = 0.001;
    so.holes = 2;
    so.seed = 9;
    out.scan = simulate_scan(out.truth, so);
    out.floor = (out.model.decode(out.model.encode(out.truth.V)) - out.truth.V).rowwise().norm().mean();
    out.template_error = (out.model.template_mesh().V - out.truth.V).rowwise().norm().mean();
    return out;
  }();
  return c;
}

double registered_error(const LowResCase& c, const RegistrationOptions& ro) {
  const RegistrationResult r = register_scan(c.model, c.scan, ro);
  return (r.registered_in_scan_frame().V - c.truth.V).rowwise().norm().mean();
}

}  // namespace

TEST_CASE("register with a trained low-res MakeHuman model: the model's defaults reach the pose; the old data weight does not") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(false);
  const LowResCase& c = low_res_case();
  REQUIRE(c.model.energy_scale > 0);
  REQUIRE(c.model.start_codes.rows() > 0);
  REQUIRE(!c.model.registration_schedule_json.empty());
  REQUIRE(c.scan.V.rows() != c.truth.V.rows());

  RegistrationOptions ro = default_registration_options(c.model);
  ro.progress = std::getenv("TEST_PROGRESS") != nullptr;
  set_progress_enabled(ro.progress);
  const double err = registered_error(c, ro);
  RegistrationOptions weak = ro;
  for (auto& st : weak.schedule.stages) st.lambda = 0.2 * c.model.energy_scale;
  const double weak_err = registered_error(c, weak);
  MESSAGE("template " << 1e3 * c.template_error << " mm, projection floor " << 1e3 * c.floor << " mm, defaults "
                      << 1e3 * err << " mm, lambda = 0.2 x energy scale " << 1e3 * weak_err << " mm");
  // The pose is reached: well below the template's error and within 20 mm of what the model can
  // represent at all (the iso-surface re-meshing of a 1558-vertex body at 2 cm costs several mm).
  CHECK(err < 0.4 * c.template_error);
  CHECK(err < c.floor + 0.020);
  // The weak data weight (what the fixed default amounted to on the full model) fails here.
  CHECK(weak_err > 1.5 * err);
}

TEST_CASE("register a pose no training motion contains (one arm overhead, turned away): the global search finds it") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(false);
  const LowResCase& c = low_res_case();
  const synth::BodySource body = synth::open_body(test::makehuman_dir(), true);
  // The left arm straight up (raised 130° from the A-pose's 48° below horizontal, about the
  // forward axis), the right arm down at the side: no train motion (jumping jacks raise both)
  // holds it. The body is turned 150° about the vertical and moved 1 m from the origin.
  DeterministicRandom rng(777);
  const Eigen::VectorXd shape = synth::sample_shape(rng, body.model.num_shapes());
  synth::Pose pose = synth::rest_pose(body.model.num_joints());
  pose.rotations.row(body.model.skeleton.index("LeftArm")) << 0.0, 0.0, 130.0 * M_PI / 180.0;
  pose.rotations.row(body.model.skeleton.index("RightArm")) << 0.0, 0.0, 35.0 * M_PI / 180.0;
  Mesh truth = synth::pose_body(body.model, shape, pose).mesh;
  const Eigen::Matrix3d H = Eigen::AngleAxisd(150.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  truth.V = (truth.V * H.transpose()).rowwise() + Eigen::RowVector3d(0.8, 0.0, -0.6);
  ScanOptions so;
  so.voxel = 0.02;
  so.noise = 0.001;
  so.holes = 2;
  so.seed = 21;
  const Mesh scan = simulate_scan(truth, so);

  RegistrationOptions ro = default_registration_options(c.model);
  ro.progress = std::getenv("TEST_PROGRESS") != nullptr;
  set_progress_enabled(ro.progress);
  const RegistrationResult r = register_scan(c.model, scan, ro);
  const Mesh reg = r.registered_in_scan_frame();
  const Eigen::VectorXd err = (reg.V - truth.V).rowwise().norm();
  // The raised hand: the template vertices highest above the floor in the truth.
  Eigen::Index top = 0;
  truth.V.col(1).maxCoeff(&top);
  MESSAGE("arm overhead, heading 150 deg: start " << r.start_label << " (" << r.start_reason << "), mean error "
                                                  << 1e3 * err.mean() << " mm, at the raised hand " << 1e3 * err[top]
                                                  << " mm");
  // Turned the right way round (the registration's scan-to-model rotation undoes the turn) ...
  const Eigen::Matrix3d M = r.scan_to_model.rotation * H;
  CHECK(std::abs(std::atan2(M(0, 2), M(2, 2))) < 20.0 * M_PI / 180.0);
  // ... and the arm up: the hand within 10 cm, the body within 2.5 cm on average.
  CHECK(err[top] < 0.10);
  CHECK(err.mean() < 0.025);
  CHECK(!r.starts.empty());
}
