// Interpolation (model/interpolation.hpp) and motion transfer (model/transfer.hpp) on the
// fixture model.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/match/path_resample.hpp>
#include <baresa/match/path_problem.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/transfer.hpp>
#include <cmath>

#include "model/latent_fixtures.hpp"

using namespace baresa;

namespace {
Eigen::VectorXd code(const LatentModel& m, unsigned seed, double scale) {
  Eigen::VectorXd a(m.code_size());
  std::srand(seed);
  for (int i = 0; i < a.size(); ++i) a[i] = scale * (std::rand() / double(RAND_MAX) - 0.5);
  return a;
}
}  // namespace

TEST_CASE("interpolate: fixed ends are kept and the H2 path is below the linear model's path") {
  set_progress_enabled(false);
  const LatentModel& model = test::fixture_model();
  const Eigen::VectorXd a = code(model, 3, 1.5), b = code(model, 4, 1.5);
  InterpolationOptions o;
  o.points = 5;
  o.iterations = 40;
  o.progress = false;
  const InterpolationResult h2 = interpolate(model, {a, {}}, {b, {}}, o);
  o.linear = true;
  const InterpolationResult lin = interpolate(model, {a, {}}, {b, {}}, o);
  REQUIRE(h2.codes.size() == 5);
  CHECK((h2.codes.front() - a).norm() == 0.0);
  CHECK((h2.codes.back() - b).norm() == 0.0);
  CHECK((h2.frames.front() - model.decode(a)).norm() <= 1e-12);
  CHECK((h2.frames.back() - model.decode(b)).norm() <= 1e-12);
  // The linear model is the straight line: its midpoint is the mean of the end codes.
  CHECK((lin.codes[2] - 0.5 * (a + b)).norm() <= 1e-12 * a.norm());
  CHECK(lin.stop_reason == "linear");
  MESSAGE("E H2 " << h2.energy << ", linear " << lin.energy << " (" << h2.iterations << " it)");
  CHECK(lin.energy == doctest::Approx(h2.straight_energy).epsilon(1e-9));
  CHECK(h2.energy < 0.999 * lin.energy);
}

TEST_CASE("interpolate: a scan end is free and moves towards the scan") {
  set_progress_enabled(false);
  const LatentModel& model = test::fixture_model();
  const Eigen::VectorXd a = code(model, 5, 1.0), b = code(model, 6, 1.0);
  const Mesh target = model.decode_mesh(b);
  // Start the free end off the target: the BVP must pull it back.
  const Eigen::VectorXd b_off = b + 0.3 * code(model, 9, 1.0);
  InterpolationOptions o;
  o.points = 4;
  o.iterations = 40;
  o.sigma = 0.05;
  o.lambda = 1e4;
  o.progress = false;
  const InterpolationResult r = interpolate(model, {a, {}}, {b_off, target}, o);
  const double before = (model.decode(b_off) - target.V).rowwise().norm().mean();
  const double after = (r.frames.back() - target.V).rowwise().norm().mean();
  MESSAGE("end error " << before * 1e3 << " mm -> " << after * 1e3 << " mm");
  CHECK((r.codes.front() - a).norm() == 0.0);
  CHECK(after < 0.5 * before);
}

TEST_CASE("interpolate: scan ends are held by the model's calibrated data term") {
  set_progress_enabled(false);
  LatentModel model = test::fixture_model();
  const Eigen::VectorXd a = code(model, 5, 1.0), b = code(model, 6, 1.0);
  // A model whose registration pays κ ε per unit of normalised data term (registration.hpp).
  model.energy_scale = 10.0 * (a - b).squaredNorm();
  const Schedule schedule = registration_schedule(model);
  const ScheduleStage& last = schedule.stages.back();
  const Mesh sa = model.decode_mesh(a), sb = model.decode_mesh(b);
  InterpolationOptions o;
  o.points = 4;
  o.iterations = 60;
  o.progress = false;
  const InterpolationResult r = interpolate(model, {a, sa}, {b, sb}, o);
  CHECK(r.data_term.calibrated);
  CHECK(r.data_term.lambda == last.lambda);
  CHECK(r.data_term.sigma == last.sigma);
  CHECK(r.data_term.kernel == last.kernel);
  // Both ends start on their scans: the calibrated weight keeps them there, while the weight
  // of an uncalibrated λ = 1e3 lets the path shorten by pulling the ends together.
  o.sigma = last.sigma, o.lambda = 1e3, o.kernel = last.kernel;
  const InterpolationResult weak = interpolate(model, {a, sa}, {b, sb}, o);
  CHECK(!weak.data_term.calibrated);
  const auto end_error = [&](const InterpolationResult& x) {
    return (x.frames.front() - sa.V).rowwise().norm().mean() + (x.frames.back() - sb.V).rowwise().norm().mean();
  };
  MESSAGE("ends off their scans: calibrated " << 1e3 * end_error(r) << " mm, lambda 1e3 " << 1e3 * end_error(weak)
                                              << " mm; straight " << r.straight_energy << ", energy " << r.energy);
  CHECK(end_error(r) < 0.4 * end_error(weak));
  CHECK(end_error(r) < 5e-3);
  // straight_energy is the energy of the line between the solved end codes.
  const auto metric = latent_metric(model);
  const PathCodes line = resample_path(PathCodes{r.codes.front(), r.codes.back()}, o.points);
  CHECK(r.straight_energy == doctest::Approx(metric->path_energy(decode_path(*model.parametrization(), line))).epsilon(1e-6));
}

TEST_CASE("transfer moves the target by the motion's code displacements") {
  const LatentModel& model = test::fixture_model();
  const Eigen::VectorXd target = code(model, 11, 2.0);
  PathCodes motion;
  for (unsigned k = 0; k < 4; ++k) motion.push_back(code(model, 20 + k, 2.0));
  const PathCodes out = transfer_motion(model, motion, target);
  REQUIRE(out.size() == motion.size());
  // Frame 0 is the target itself; every later frame differs from it as the motion's frame
  // differs from the motion's first, in code and (the decoding is affine) in vertex space.
  CHECK((out[0] - target).norm() == 0.0);
  for (std::size_t k = 1; k < out.size(); ++k) {
    CHECK((out[k] - out[0] - (motion[k] - motion[0])).norm() < 1e-12 * (1.0 + motion[k].norm()));
    const Vertices dv = model.decode(out[k]) - model.decode(out[0]);
    const Vertices dm = model.decode(motion[k]) - model.decode(motion[0]);
    CHECK((dv - dm).norm() < 1e-9 * (1.0 + dm.norm()));
  }
  Eigen::VectorXd bad = target;
  bad[0] = std::nan("");
  CHECK_THROWS_AS(transfer_motion(model, motion, bad), InputError);
  CHECK_THROWS_AS(transfer_motion(model, {}, target), InputError);
  CHECK_THROWS_AS(transfer_motion(model, motion, Eigen::VectorXd::Zero(3)), InputError);
}
