// Registration with a TRAINED model on the shared MakeHuman data (low-resolution template,
// seconds): a held-out identity in a held-out motion frame with a large pose, re-meshed,
// noised and holed, registered with the defaults the model carries. The check that would have
// caught a data weight two orders of magnitude too weak for a trained model: the same scan
// registered with the old fixed weight's ratio to the model's energy scale (λ = 10³ on the
// 130 + 40 MakeHuman model, whose energy scale is 4.7·10³: λ = 0.2 ε) stays far from the pose.
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/code_prior.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_reports.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/training.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/pose_sampler.hpp>
#include <nlohmann/json.hpp>

#include "model/makehuman_low_model.hpp"
#include "test_support.hpp"

using namespace baresa;

namespace {

// The suite's scan of a whole body: re-meshed at 2 cm, 1 mm noise, 2 holes.
ScanOptions holed_scan_options(std::uint64_t seed) {
  ScanOptions so;
  so.voxel = 0.02;
  so.noise = 0.001;
  so.holes = 2;
  so.seed = seed;
  return so;
}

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
    out.model = test::trained_low_res_model();
    // A fresh identity (seed never used in training) in a frame of a test-split motion with the
    // arms far from the template's A-pose.
    DeterministicRandom rng(4242);
    const Eigen::VectorXd shape = synth::sample_shape(rng, body.model.num_shapes());
    const synth::Motion m = body.motion("shake_arms", 60.0);
    out.truth = synth::pose_body(body.model, shape, m.frames[40]).mesh;
    const ScanOptions so = holed_scan_options(9);
    out.scan = simulate_scan(out.truth, so);
    out.floor = (out.model.decode(out.model.encode(out.truth.V)) - out.truth.V).rowwise().norm().mean();
    out.template_error = (out.model.template_mesh().V - out.truth.V).rowwise().norm().mean();
    return out;
  }();
  return c;
}

// The model's defaults without progress or refinement, runner-ups warned within `margin`.
RegistrationOptions quiet_latent_options(const LatentModel& model, double margin) {
  RegistrationOptions ro = default_registration_options(model);
  ro.progress = false;
  ro.refine = false;
  ro.decision_margin = margin;
  return ro;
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

TEST_CASE("register a pose no training motion contains (arms overhead, bent forwards, turned away): the global search finds its heading and arms") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(false);
  const LowResCase& c = low_res_case();
  const synth::BodySource body = synth::open_body(test::makehuman_dir(), true);
  // Both arms straight up (raised about 130° from the A-pose's 48° below horizontal, about the
  // forward axis) with the trunk bent forwards 50° at the hips and spine, legs upright: no train
  // motion holds it (jumping jacks raise the arms upright with the legs apart). The body is
  // turned 150° about the vertical and moved 1 m from the origin.
  DeterministicRandom rng(777);
  const Eigen::VectorXd shape = synth::sample_shape(rng, body.model.num_shapes());
  const synth::Skeleton& sk = body.model.skeleton;
  synth::Pose pose = synth::rest_pose(body.model.num_joints());
  const double deg = M_PI / 180.0, bend = 50.0 * deg;
  pose.rotations.row(sk.index("LeftArm")) << 0.0, 0.0, 130.0 * deg;
  pose.rotations.row(sk.index("RightArm")) << 0.0, 0.0, -125.0 * deg;
  pose.rotations.row(sk.index("Hips")) << 0.6 * bend, 0.0, 0.0;  // +X: forwards
  pose.rotations.row(sk.index("LeftUpLeg")) << -0.6 * bend, 0.0, 0.0;
  pose.rotations.row(sk.index("RightUpLeg")) << -0.6 * bend, 0.0, 0.0;
  for (const char* j : {"LowerBack", "Spine", "Spine1"}) pose.rotations.row(sk.index(j)) << 0.4 * bend / 3, 0.0, 0.0;
  Mesh truth = synth::pose_body(body.model, shape, pose).mesh;
  const double template_error = (c.model.template_mesh().V - truth.V).rowwise().norm().mean();
  const Eigen::Matrix3d H = Eigen::AngleAxisd(150.0 * deg, Eigen::Vector3d::UnitY()).toRotationMatrix();
  truth.V = (truth.V * H.transpose()).rowwise() + Eigen::RowVector3d(0.8, 0.0, -0.6);
  const ScanOptions so = holed_scan_options(21);
  const Mesh scan = simulate_scan(truth, so);

  RegistrationOptions ro = default_registration_options(c.model);
  ro.progress = std::getenv("TEST_PROGRESS") != nullptr;
  set_progress_enabled(ro.progress);
  const RegistrationResult r = register_scan(c.model, scan, ro);
  const Eigen::VectorXd err = (r.registered_in_scan_frame().V - truth.V).rowwise().norm();
  Eigen::Index top = 0;  // the highest vertex of the truth: a raised hand
  truth.V.col(1).maxCoeff(&top);
  MESSAGE("arms overhead, bent 50 deg, heading 150 deg: start " << r.start_label << " (" << r.start_reason
                                                                 << "), mean error " << 1e3 * err.mean()
                                                                 << " mm (template " << 1e3 * template_error
                                                                 << "), at the raised hand " << 1e3 * err[top] << " mm");
  // Turned the right way round: the scan-to-model rotation undoes the turn (measured: within a
  // degree; the pre-alignment's four headings alone take the back for the front, 530 mm) ...
  const Eigen::Matrix3d M = r.scan_to_model.rotation * H;
  CHECK(std::abs(std::atan2(M(0, 2), M(2, 2))) < 20.0 * deg);
  // ... the arms up (measured 45 mm at the hand) and the body far closer than the template's
  // 449 mm (measured 132 mm: this small model's floor here is 29 mm, and it does not span the
  // bent trunk with raised arms).
  CHECK(err[top] < 0.10);
  CHECK(err.mean() < 0.4 * template_error);
  CHECK(r.starts.size() >= 2);
}

TEST_CASE("register with refine: the vertex-space refinement from the latent body lands closer to the truth and the scan") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(false);
  const LowResCase& c = low_res_case();
  RegistrationOptions ro = default_registration_options(c.model);
  ro.progress = std::getenv("TEST_PROGRESS") != nullptr;
  set_progress_enabled(ro.progress);
  ro.refine = true;
  const RegistrationResult r = register_scan(c.model, c.scan, ro);
  REQUIRE(r.refinement);
  const Mesh latent = r.registered_in_scan_frame(), refined = r.refined_in_scan_frame();
  const double latent_err = (latent.V - c.truth.V).rowwise().norm().mean();
  const double refined_err = (refined.V - c.truth.V).rowwise().norm().mean();
  const double latent_chamfer = fit_metrics(latent, c.scan).chamfer, refined_chamfer = fit_metrics(refined, c.scan).chamfer;
  MESSAGE("floor " << 1e3 * c.floor << " mm; latent " << 1e3 * latent_err << " mm (Chamfer " << 1e3 * latent_chamfer
                   << "), refined " << 1e3 * refined_err << " mm (Chamfer " << 1e3 * refined_chamfer << "), "
                   << r.refinement->seconds << " s");
  // The code stays the latent fit; the refinement is a separate body on the template's faces.
  CHECK(r.vertices.back().isApprox(c.model.decode(r.code)));
  CHECK(refined.F.rows() == c.model.faces().rows());
  CHECK(refined_err <= latent_err + 1e-4);
  if (r.refinement->accepted) {
    CHECK(refined_chamfer < latent_chamfer);
    CHECK(r.refinement->refined_data < r.refinement->latent_data);
    CHECK(r.refinement->strain <= ro.refine_max_strain);
  } else {
    CHECK(refined.V.isApprox(latent.V));
  }
  CHECK(r.refinement->energy > 0);
  CHECK(r.refinement->stages.size() == refinement_schedule(ro.schedule).stages.size());
}

namespace {

// Turn about the vertical (+Y) of a rotation, radians in (−π, π].
double yaw(const Eigen::Matrix3d& M) { return std::atan2(M(0, 2), M(2, 2)); }

struct HardCase {
  Mesh truth;  // scan frame
  Mesh scan;
  Eigen::Matrix3d heading;  // the turn applied to the body
  double floor = 0.0;       // mean vertex error of the truth's least-squares code (truth turned back)
};

// A held-out identity in `pose`, turned by `heading_deg` about the vertical and moved, scanned
// with `so`.
HardCase hard_case(const synth::Pose& pose, double heading_deg, const ScanOptions& so, std::uint64_t shape_seed) {
  const synth::BodySource body = synth::open_body(test::makehuman_dir(), true);
  const LatentModel& model = test::trained_low_res_model();
  DeterministicRandom rng(shape_seed);
  const Eigen::VectorXd shape = synth::sample_shape(rng, body.model.num_shapes());
  HardCase c;
  const Mesh posed = synth::pose_body(body.model, shape, pose).mesh;
  c.floor = (model.decode(model.encode(posed.V)) - posed.V).rowwise().norm().mean();
  c.heading = Eigen::AngleAxisd(heading_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  c.truth = posed;
  c.truth.V = (posed.V * c.heading.transpose()).rowwise() + Eigen::RowVector3d(-0.7, 0.0, 0.9);
  c.scan = simulate_scan(c.truth, so);
  return c;
}

struct HardOutcome {
  double latent = 0.0, refined = 0.0, heading_error_deg = 0.0;
  RegistrationResult result;
};

HardOutcome register_hard(const HardCase& c, const RegistrationOptions& ro) {
  HardOutcome o;
  o.result = register_scan(test::trained_low_res_model(), c.scan, ro);
  o.latent = (o.result.registered_in_scan_frame().V - c.truth.V).rowwise().norm().mean();
  o.refined = o.result.refinement ? (o.result.refined_in_scan_frame().V - c.truth.V).rowwise().norm().mean() : o.latent;
  o.heading_error_deg = std::abs(yaw(o.result.scan_to_model.rotation * c.heading)) * 180.0 / M_PI;
  return o;
}

synth::Pose side_bend_arm_overhead() {
  const synth::BodySource body = synth::open_body(test::makehuman_dir(), true);
  const synth::Skeleton& sk = body.model.skeleton;
  synth::Pose pose = synth::rest_pose(body.model.num_joints());
  const double deg = M_PI / 180.0;
  // The trunk bent 36° to the body's right (about +Z, spread over three spine joints), the left
  // arm straight overhead (raised 125° from the A-pose in the frontal plane), the right arm
  // hanging: no train motion holds it, and from behind it looks like the mirrored bend.
  for (const char* j : {"LowerBack", "Spine", "Spine1"}) pose.rotations.row(sk.index(j)) << 0.0, 0.0, 12.0 * deg;
  pose.rotations.row(sk.index("LeftArm")) << 0.0, 0.0, 125.0 * deg;
  pose.rotations.row(sk.index("RightArm")) << 0.0, 0.0, 10.0 * deg;
  return pose;
}

}  // namespace

TEST_CASE("register a side bend with an arm overhead turned 180 deg: front and back stay alive until sigma 0.05 m; the runner-up is the other half-plane") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(false);
  const ScanOptions so = holed_scan_options(31);
  const HardCase c = hard_case(side_bend_arm_overhead(), 180.0, so, 9191);
  RegistrationOptions ro = default_registration_options(test::trained_low_res_model());
  ro.progress = std::getenv("TEST_PROGRESS") != nullptr;
  set_progress_enabled(ro.progress);
  ro.refine = true;
  const HardOutcome o = register_hard(c, ro);
  REQUIRE(o.result.runner_up);
  const RegistrationRunnerUp& u = *o.result.runner_up;
  MESSAGE("side bend, arm overhead, turned 180 deg: floor " << 1e3 * c.floor << " mm, latent " << 1e3 * o.latent
                                                            << " mm, refined " << 1e3 * o.refined << " mm, heading error "
                                                            << o.heading_error_deg << " deg; " << o.result.start_reason
                                                            << "; refinement " << o.result.refinement->reason);
  // Facing the right way (decided at σ 0.2 m, it faces backwards). This small model does not
  // span the pose (floor 70 mm, latent 314 mm measured): the check is the heading.
  CHECK(o.heading_error_deg < 20.0);
  // The decision was taken at the first stage at or below 0.05 m against the other half-plane.
  CHECK(u.sigma <= 0.05 + 1e-9);
  CHECK(std::abs(u.heading_difference) > 90.0);
  CHECK(u.objective >= u.winner_objective);
  CHECK(u.margin == doctest::Approx((u.objective - u.winner_objective) / u.winner_objective));
  // Among the starts, the search leader's own body facing the other way (front and back are
  // weighed on one body turned around, not only between different bodies).
  REQUIRE(!o.result.search.candidates.empty());
  const BasinCandidate& lead = o.result.search.candidates.front();
  const bool leaders_twin = std::any_of(o.result.starts.begin(), o.result.starts.end(), [&](const RegistrationStart& s) {
    return (s.label == lead.label || s.label == lead.label + " turned 180 deg") &&
           std::abs(std::remainder(s.heading_degrees - lead.heading_degrees, 360.0)) > 90.0;
  });
  CHECK(leaders_twin);
  // The refinement never makes the vertex error worse.
  CHECK(o.refined <= o.latent + 1e-4);
}

TEST_CASE("register a single-view partial scan turned 120 deg: read as one camera's view, compared with the faces that camera sees") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(false);
  const synth::BodySource body = synth::open_body(test::makehuman_dir(), true);
  const synth::Motion m = body.motion("chicken_wings", 60.0);
  ScanOptions so;
  so.voxel = 0.02;
  so.noise = 0.001;
  so.partial = true;
  so.cameras = 1;
  so.seed = 41;
  const HardCase c = hard_case(m.frames[30], 120.0, so, 5151);
  RegistrationOptions ro = default_registration_options(test::trained_low_res_model());
  ro.progress = std::getenv("TEST_PROGRESS") != nullptr;
  set_progress_enabled(ro.progress);
  ro.refine = true;
  // Without the code prior: on this small model (4 identities at 6 fps, 40 pose directions,
  // a test motion's pose) the prior from its training frames turns this scan backwards
  // (measured 174°, 391 mm); what is checked here is the heading decision itself.
  ro.code_prior_weight = 0.0;
  const HardOutcome o = register_hard(c, ro);
  RegistrationOptions whole_body = ro;
  whole_body.view = ScanViewMode::Whole;
  const HardOutcome w = register_hard(c, whole_body);
  // The scan is read as one camera's: open, and the camera in front (+Z) looking down 20°.
  CHECK(o.result.single_view);
  CHECK(o.result.view.openness > 0.4);
  const double el = so.camera_elevation_deg * M_PI / 180.0;
  const double view_error = std::acos(std::clamp(o.result.view.toward.dot(Eigen::Vector3d(0, std::sin(el), std::cos(el))), -1.0, 1.0));
  CHECK(view_error * 180.0 / M_PI < 10.0);
  CHECK(!w.result.single_view);
  REQUIRE(o.result.refinement);
  MESSAGE("single view, turned 120 deg (" << c.scan.F.rows() << " faces, openness " << o.result.view.openness
                                          << ", camera read " << view_error * 180.0 / M_PI << " deg off): floor "
                                          << 1e3 * c.floor << " mm, latent " << 1e3 * o.latent << " mm (as a whole body "
                                          << 1e3 * w.latent << " mm), heading error " << o.heading_error_deg << " deg ("
                                          << w.heading_error_deg << "); " << o.result.start_reason << "; refinement "
                                          << o.result.refinement->reason);
  CHECK(o.heading_error_deg < 20.0);
  // Compared with the faces its camera sees, the fit is far closer than compared with the whole
  // body (measured: see the message; the whole body's data term charges the unseen side).
  CHECK(o.latent < 0.5 * w.latent);
  // The vertex refinement is skipped for a single view (it would charge the unseen side), and
  // says so; refined.obj is the latent body.
  CHECK(!o.result.refinement->accepted);
  CHECK(o.result.refinement->reason.find("single-view") != std::string::npos);
  CHECK(o.refined == doctest::Approx(o.latent));
  // result.json's view_fit measures the fit against the faces the camera sees; the whole-body
  // Chamfer also charges the side the scan does not show, so it is the larger.
  const LatentModel& model = test::trained_low_res_model();
  const nlohmann::json doc = registration_report_json(model, o.result, ro, make_latent_context(model), c.scan);
  REQUIRE(!doc["view_fit"].is_null());
  const double one_view = doc["view_fit"]["chamfer"].get<double>(), whole = doc["chamfer"].get<double>();
  const double seen = doc["view_fit"]["faces"].get<double>() / static_cast<double>(model.faces().rows());
  MESSAGE("Chamfer against the seen faces " << 1e3 * one_view << " mm, against the whole body " << 1e3 * whole
                                            << " mm; " << 100 * seen << " % of the faces seen");
  CHECK(seen > 0.2);
  CHECK(seen < 0.8);
  CHECK(one_view < 0.7 * whole);
  // A whole scan has none.
  CHECK(registration_report_json(model, w.result, whole_body, make_latent_context(model), c.scan)["view_fit"].is_null());
}

TEST_CASE("register warns when the runner-up is within the decision margin, and not otherwise") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(false);
  const LowResCase& c = low_res_case();
  RegistrationOptions ro = quiet_latent_options(c.model, 1e9);  // every runner-up is "within"
  const RegistrationResult r = register_scan(c.model, c.scan, ro);
  REQUIRE(r.runner_up);
  REQUIRE(r.warnings.size() == 1);
  CHECK(r.warnings.front().find("runner-up") != std::string::npos);
  RegistrationOptions strict = ro;
  strict.decision_margin = 0.0;  // none is
  CHECK(register_scan(c.model, c.scan, strict).warnings.empty());
}

TEST_CASE("register warns when part of the scan lies far from the registered body, and not when the body explains it") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(false);
  const LowResCase& c = low_res_case();
  // No runner-up warning (margin 0): only the unexplained-scan check speaks.
  RegistrationOptions ro = quiet_latent_options(c.model, 0.0);
  const RegistrationResult r = register_scan(c.model, c.scan, ro);
  const double err = (r.registered_in_scan_frame().V - c.truth.V).rowwise().norm().mean();
  // The result is in the model frame: the fraction is measured there, the scan as fitted.
  const UnexplainedScan again = unexplained_scan(r.scan, r.registered(), ro.unexplained_distance);
  CHECK(r.unexplained.fraction == again.fraction);
  CHECK(r.unexplained.distance == ro.unexplained_distance);
  // The same scan moved 0.4 m sideways and registered without any alignment: the body cannot
  // follow it (codes carry no rigid motion), so most of the scan lies far from any of its faces.
  Mesh moved = c.scan;
  moved.V.col(0).array() += 0.4;
  RegistrationOptions fixed = ro;
  fixed.alignment = PreAlignment::None;
  fixed.starts = 0;
  const RegistrationResult w = register_scan(c.model, moved, fixed);
  MESSAGE("unexplained beyond " << 1e3 * ro.unexplained_distance << " mm: " << 100 * r.unexplained.fraction
                                << " % of the scan at " << 1e3 * err << " mm vertex error (floor " << 1e3 * c.floor
                                << "); moved and not aligned: " << 100 * w.unexplained.fraction << " %");
  CHECK(err < 0.03);
  CHECK(r.unexplained.fraction <= ro.unexplained_warning);
  CHECK(r.warnings.empty());
  CHECK(w.unexplained.fraction > 0.1);
  REQUIRE(w.warnings.size() == 1);
  CHECK(w.warnings.front().find("farther than 100 mm from the registered body") != std::string::npos);
  // result.json carries the figures.
  const nlohmann::json doc = registration_report_json(c.model, w, fixed, make_latent_context(c.model), moved);
  CHECK(doc["unexplained"]["fraction"].get<double>() == w.unexplained.fraction);
  CHECK(doc["unexplained"]["warning_above"].get<double>() == ro.unexplained_warning);
}

TEST_CASE("register searches again with a larger bank when its body leaves the scan unexplained, and keeps the second body only when it explains the scan") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(false);
  const LowResCase& c = low_res_case();
  // A check at 4 mm (twice the noise) that warns at any fraction: the first body leaves some of
  // the scan unexplained whatever it is, so the second search runs; with the warning below the
  // second body's fraction it is not taken.
  RegistrationOptions ro = quiet_latent_options(c.model, 0.0);
  ro.unexplained_distance = 0.004;
  ro.unexplained_warning = 1e-9;
  ro.search_bank = 8;   // a small first bank, the calibrated retry bank (64 on this template) after it
  RegistrationOptions once = ro;
  once.retry_unexplained = false;
  const RegistrationResult first = register_scan(c.model, c.scan, once);
  CHECK(!first.retry);
  const RegistrationResult kept = register_scan(c.model, c.scan, ro);
  REQUIRE(kept.retry);
  const RegistrationRetry& t = *kept.retry;
  CHECK(t.bank == calibrated_retry_bank(mean_edge_length(c.model.template_mesh())));
  CHECK(t.bank == 64);
  // The first registration is the one without the retry (the same search and stages).
  CHECK(t.winner_unexplained.fraction == doctest::Approx(first.unexplained.fraction));
  CHECK(t.winner_objective == doctest::Approx(first.stages.back().objective));
  CHECK(t.unexplained.fraction > ro.unexplained_warning);
  CHECK(!t.taken);
  CHECK((kept.code - first.code).norm() == doctest::Approx(0.0));
  CHECK(kept.search.bank_size == first.search.bank_size);
  MESSAGE("first (8 bodies) " << 100 * t.winner_unexplained.fraction << " %, F " << t.winner_objective
                              << "; second (64) " << 100 * t.unexplained.fraction << " %, F " << t.objective);
  // The warning between the two fractions: the body with the lower one is the result, all of it.
  const double lo = std::min(t.unexplained.fraction, t.winner_unexplained.fraction);
  const double hi = std::max(t.unexplained.fraction, t.winner_unexplained.fraction);
  REQUIRE(lo < hi);
  RegistrationOptions between = ro;
  between.unexplained_warning = 0.5 * (lo + hi);
  const RegistrationResult r = register_scan(c.model, c.scan, between);
  const bool second_explains = t.unexplained.fraction < t.winner_unexplained.fraction;
  CHECK(r.retry.has_value() == second_explains);
  if (second_explains) {
    REQUIRE(r.retry);
    CHECK(r.retry->taken);
    CHECK(r.unexplained.fraction == doctest::Approx(t.unexplained.fraction));
    CHECK(r.stages.back().objective == doctest::Approx(t.objective));
    CHECK(r.start_label == t.label);
    CHECK(r.search.bank_size == 64);
    CHECK(r.warnings.empty());
    CHECK(r.start_reason.find("it explains the scan and is the result") != std::string::npos);
  } else {
    CHECK(r.unexplained.fraction == doctest::Approx(first.unexplained.fraction));
    CHECK(r.warnings.empty());
  }
  // The result is one registration throughout: its body explains its own scan placement.
  CHECK(unexplained_scan(r.scan, r.registered(), ro.unexplained_distance).fraction ==
        doctest::Approx(r.unexplained.fraction));
  // result.json
  const nlohmann::json doc = registration_report_json(c.model, kept, ro, make_latent_context(c.model), c.scan);
  CHECK(doc["retry"]["bank"].get<int>() == 64);
  CHECK(doc["retry"]["taken"].get<bool>() == false);
  CHECK(doc["retry"]["unexplained_fraction"].get<double>() == t.unexplained.fraction);
  CHECK(doc["retry"]["winner_unexplained_fraction"].get<double>() == t.winner_unexplained.fraction);
}

TEST_CASE("the code prior's weight in a stage follows the stage's data weight: mu lambda_s / lambda_last") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(false);
  const LatentModel& model = test::trained_low_res_model();
  const std::optional<CodePrior> prior = code_prior(model);
  REQUIRE(prior.has_value());
  // The body of a training code as the scan, registered from the template in the model's frame
  // by a two-stage schedule whose second stage runs no iteration: the code after the first
  // stage is the result's, so every term of both stages' objectives is known.
  const Mesh scan = model.decode_mesh(model.start_codes.row(3).transpose());
  RegistrationOptions ro = default_registration_options(model);
  ro.progress = false;
  ro.alignment = PreAlignment::None;
  ro.refine_alignment = false;
  ro.refine = false;
  ro.starts = 0;
  ro.points = 2;
  BasinCandidate c;
  c.label = "template";
  c.code = Eigen::VectorXd::Zero(model.code_size());
  ro.offered_starts = {c};
  const ScheduleStage last = ro.schedule.stages.back();
  ScheduleStage coarse = ro.schedule.stages.front();
  coarse.iterations = 8;
  ScheduleStage end = last;
  end.iterations = 0;
  ro.schedule.stages = {coarse, end};
  REQUIRE(coarse.lambda < 0.5 * end.lambda);
  const double mu = code_prior_mu(model, default_code_prior_weight(model));
  REQUIRE(mu > 0);
  // This template is coarse (mean edge above 2 cm): by default the prior follows the data.
  CHECK(register_scan(model, scan, ro).code_prior_stages == CodePriorStages::FollowData);
  for (const bool follows : {true, false}) {
    ro.code_prior_stages = follows ? CodePriorStages::FollowData : CodePriorStages::Full;
    const RegistrationResult r = register_scan(model, scan, ro);
    REQUIRE(r.stages.size() == 2);
    CHECK(r.code_prior_stages == ro.code_prior_stages);
    const double C = prior->value(r.code);
    REQUIRE(C > 0);
    // F_s = E + λ_s D_s + μ_s C at the stage's end: μ_s read back from the reports.
    auto weight = [&](const StageReport& s) { return (s.objective - s.energy - s.stage.lambda * s.end_data) / C; };
    const double expected_coarse = follows ? mu * coarse.lambda / end.lambda : mu;
    MESSAGE(std::string(follows ? "following the data: " : "fixed: ") << "mu_0 " << weight(r.stages[0]) << " (expected "
                                                            << expected_coarse << "), mu_1 " << weight(r.stages[1])
                                                            << " (mu " << mu << ")");
    CHECK(weight(r.stages[0]) == doctest::Approx(expected_coarse).epsilon(1e-6));
    CHECK(weight(r.stages[1]) == doctest::Approx(mu).epsilon(1e-6));
  }
}

namespace {

// The fixture's recipe with random motions of the pose sampler besides the train split, so that
// poses outside every train motion (a sitting body) lie within a few centimetres of its span.
const LatentModel& sampled_pose_model() {
  static const LatentModel model = [] {
    const synth::BodySource body = synth::open_body(test::makehuman_dir(), true);
    const TrainSplitRecipe recipe = test::low_res_recipe(60);
    BodyTrainingData data = recipe.data();
    data.random_motions = 16;
    data.motion_seed = 11;
    return train_latent_model(body, data, recipe.options());
  }();
  return model;
}

}  // namespace

TEST_CASE("register a body bent forwards, wider than tall: the search looks upright as well as in the cube's frame, and fits its pairs' poses") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(false);
  struct {
    const LatentModel& model;
  } c{sampled_pose_model()};
  const synth::BodySource body = synth::open_body(test::makehuman_dir(), true);
  // A pose of the sampler (within joint limits, stream 18 of seed 9001): the spine flexed 66°,
  // the neck 37° forwards and 37° sideways, 1.0 m tall and 1.3 m long. Turned 130° about the
  // vertical.
  const synth::PoseSampler sampler = synth::PoseSampler::open(test::makehuman_dir());
  const synth::SampledPose sp = sampler.sample(synth::pose_stream(9001, 18));
  DeterministicRandom rng(31);
  const Eigen::VectorXd shape = synth::sample_shape(rng, body.model.num_shapes());
  Mesh truth = synth::pose_body(body.model, shape, sp.pose).mesh;
  const double floor = (c.model.decode(c.model.encode(truth.V)) - truth.V).rowwise().norm().mean();
  const double deg = M_PI / 180.0;
  const Eigen::Matrix3d H = Eigen::AngleAxisd(130.0 * deg, Eigen::Vector3d::UnitY()).toRotationMatrix();
  truth.V = (truth.V * H.transpose()).rowwise() + Eigen::RowVector3d(0.5, 0.0, 0.4);
  const Eigen::Vector3d extent = truth.V.colwise().maxCoeff() - truth.V.colwise().minCoeff();
  const ScanOptions so = holed_scan_options(23);
  const Mesh scan = simulate_scan(truth, so);
  const Eigen::Vector3d scan_extent = scan.V.colwise().maxCoeff() - scan.V.colwise().minCoeff();
  MESSAGE("truth extent " << extent.transpose() << ", scan extent " << scan_extent.transpose() << ": " << sp.description);

  RegistrationOptions ro = quiet_latent_options(c.model, 0.1);
  ro.progress = std::getenv("TEST_PROGRESS") != nullptr;
  set_progress_enabled(ro.progress);
  auto run = [&](const RegistrationOptions& o, const std::string& what) {
    const RegistrationResult r = register_scan(c.model, scan, o);
    const Eigen::Matrix3d M = r.scan_to_model.rotation * H;
    const double turn = std::abs(std::atan2(M(0, 2), M(2, 2))) / deg;
    const double err = (r.registered_in_scan_frame().V - truth.V).rowwise().norm().mean();
    MESSAGE(what << ": " << r.search.frames << " frame(s), " << r.search.headings << " headings, best pair "
                 << r.search.candidates.front().label << " D/<T,T> " << r.search.candidates.front().rigid_fitted << " -> "
                 << r.search.candidates.front().fitted << "; start " << r.start_label << ", turned " << turn
                 << " deg from the truth, " << 1e3 * err << " mm (floor " << 1e3 * floor << ")");
    return std::make_tuple(r, turn, err);
  };
  // Not upright by the longest-extent test: deeper or wider than tall.
  REQUIRE(extent[1] < std::max(extent[0], extent[2]));
  const auto [r, turn, err] = run(ro, "defaults");
  RegistrationOptions one_frame = ro;
  one_frame.search_both_frames = false;
  const auto [r1, turn1, err1] = run(one_frame, "the cube's frame only");

  CHECK(r.search.frames == 2);
  CHECK(r.search.pose_fit_iterations == ro.search_pose_iterations);
  CHECK(r1.search.frames == 1);
  // The pose fit lowers every pair's distance (measured: the best 0.77 -> 0.022; the truth's
  // body scores about 0.02 at this σ on such scans).
  for (const BasinCandidate& k : r.search.candidates) CHECK(k.fitted < k.rigid_fitted);
  // Both frames: the heading found and the body near the truth (measured 20°, 59.9 mm; floor
  // 21 mm; 27°, 57.5 mm with the coarse stages at κ 10 and 30); the cube's frame alone turns it
  // around (145°, 511 mm). Without the pose fit (κ 10 and 30) 36°, 59.4 mm.
  CHECK(turn < 60.0);
  CHECK(turn1 > 90.0);
  CHECK(err < 0.25 * err1);
  CHECK(err < floor + 0.060);
}

TEST_CASE("the first stage keeps a true start's pose: at sigma 0.4 m the data term outweighs the path energy's pull towards the template") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(false);
  const LatentModel& model = sampled_pose_model();
  const synth::BodySource body = synth::open_body(test::makehuman_dir(), true);
  // Poses of the sampler outside every training motion (streams of seed 9001), turned 70° about
  // the vertical and moved; scanned at 2 cm with noise and holes.
  const synth::PoseSampler sampler = synth::PoseSampler::open(test::makehuman_dir());
  const double deg = M_PI / 180.0;
  const Eigen::Matrix3d H = Eigen::AngleAxisd(70.0 * deg, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d t(0.3, 0.0, -0.2);
  for (const int stream : {0, 3}) {
    const synth::SampledPose sp = sampler.sample(synth::pose_stream(9001, stream));
    DeterministicRandom rng(41 + stream);
    const Eigen::VectorXd shape = synth::sample_shape(rng, body.model.num_shapes());
    Mesh truth = synth::pose_body(body.model, shape, sp.pose).mesh;
    const Eigen::VectorXd code = model.encode(truth.V);
    const double floor = (model.decode(code) - truth.V).rowwise().norm().mean();
    truth.V = (truth.V * H.transpose()).rowwise() + t.transpose();
    const ScanOptions so = holed_scan_options(29 + stream);
    const Mesh scan = simulate_scan(truth, so);
    // The only start: the truth's projection at the truth's placement (x_model = Hᵀ (x − t)),
    // and the model's first stage (σ 0.4 m) alone, without the alignment refinement.
    BasinCandidate start;
    start.label = "truth's projection";
    start.code = code;
    start.scan_to_model.rotation = H.transpose();
    start.scan_to_model.translation = -(H.transpose() * t);
    RegistrationOptions ro = quiet_latent_options(model, 0.1);
    ro.starts = 0;
    ro.offered_starts = {start};
    ro.refine_alignment = false;
    ro.schedule.stages.resize(1);
    REQUIRE(ro.schedule.stages[0].sigma == doctest::Approx(0.4));
    // The schedule before: κ 10 there, where the path energy outweighed the data term and the
    // stage shrank the code towards the template.
    RegistrationOptions before = ro;
    before.schedule.stages[0].lambda = 10.0 * model.energy_scale;
    auto error_of = [&](const RegistrationOptions& o) {
      const RegistrationResult r = register_scan(model, scan, o);
      return (r.registered_in_scan_frame().V - truth.V).rowwise().norm().mean();
    };
    const double now = error_of(ro), old = error_of(before);
    MESSAGE(sp.description << ": floor " << 1e3 * floor << " mm; after the first stage from the truth's projection "
                           << 1e3 * now << " mm (kappa " << ro.schedule.stages[0].lambda / model.energy_scale << "), "
                           << 1e3 * old << " mm with kappa 10");
    // Measured: elbow 145° and knee 129° (floor 22.7 mm) 71.3 mm against 173.1 with κ 10; neck
    // turned 59° (floor 16.5) 78.7 against 179.9. The later stages start from here.
    CHECK(now < 0.6 * old);
    CHECK(now < floor + 0.075);
  }
}
