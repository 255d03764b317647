// Frames of latent paths placed in the scans' frame (model/path_placement.hpp): the screw
// motion against an independent construction, and interpolation and extrapolation against a
// moving truth (a known rigid motion applied to a known latent path).
#include <doctest/doctest.h>

#include <baresa/core/progress.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <baresa/model/path_placement.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/scan/scan.hpp>
#include <Eigen/Geometry>
#include <cmath>

#include "model/latent_fixtures.hpp"

using namespace baresa;

namespace {

// The screw motion of angle τφ about the axis k through the point c with τ h along it, built
// from its definition x -> R_τφ (x − c) + c + τ h k (independent of screw_power's closed form).
SimilarityTransform screw_about(const Eigen::Vector3d& k, const Eigen::Vector3d& c, double phi, double h, double tau) {
  SimilarityTransform g;
  g.rotation = Eigen::AngleAxisd(tau * phi, k.normalized()).toRotationMatrix();
  g.translation = c - g.rotation * c + tau * h * k.normalized();
  return g;
}

double max_difference(const SimilarityTransform& a, const SimilarityTransform& b) {
  return std::max({(a.rotation - b.rotation).cwiseAbs().maxCoeff(), (a.translation - b.translation).cwiseAbs().maxCoeff(),
                   std::abs(a.scale - b.scale)});
}

double mean_error(const Vertices& a, const Vertices& b) { return (a - b).rowwise().norm().mean(); }

Eigen::VectorXd small_code(const LatentModel& m, unsigned seed, double scale) {
  Eigen::VectorXd a(m.code_size());
  std::srand(seed);
  for (int i = 0; i < a.size(); ++i) a[i] = scale * (std::rand() / double(RAND_MAX) - 0.5);
  return a;
}

// The truth's motion: a turn of 50° about a vertical axis 0.4 m beside the body, rising 0.1 m
// (a walk around a corner), and where the model frame sits in the scans' frame at τ = 0.
const Eigen::Vector3d kAxis(0.0, 1.0, 0.0), kCentre(0.4, 0.0, -0.3);
constexpr double kTurn = 50.0 * M_PI / 180.0, kRise = 0.1;
SimilarityTransform truth_start() {
  SimilarityTransform g;
  g.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.0, 1.0, 0.0)).toRotationMatrix();
  g.translation = Eigen::Vector3d(1.2, 0.05, -0.7);
  return g;
}
SimilarityTransform truth_placement(double tau) {
  return screw_about(kAxis, kCentre, kTurn, kRise, tau).after(truth_start());
}

}  // namespace

TEST_CASE("screw_power: the screw motion about its axis, a one-parameter group through the identity and M") {
  for (double phi : {0.0, 1e-9, 0.4, 2.0, 3.1}) {
    const Eigen::Vector3d k = Eigen::Vector3d(0.3, 1.0, -0.2).normalized(), c(0.5, -0.2, 0.8);
    const SimilarityTransform M = screw_about(k, c, phi, 0.25, 1.0);
    for (double tau : {0.0, 0.3, 1.0, 2.0, 3.5, -1.0})
      CHECK(max_difference(screw_power(M, tau), screw_about(k, c, phi, 0.25, tau)) <= 1e-9);
    CHECK(max_difference(screw_power(M, 1.0), M) <= 1e-12);
    CHECK(max_difference(screw_power(M, 0.7).after(screw_power(M, 0.6)), screw_power(M, 1.3)) <= 1e-12);
  }
}

TEST_CASE("placement_at: ends exact, scale geometric, a constant screw when continued") {
  SimilarityTransform a = truth_start(), b = truth_placement(1.0);
  a.scale = 0.9, b.scale = 1.1;
  CHECK(max_difference(placement_at(a, b, 0.0), a) <= 1e-12);
  CHECK(max_difference(placement_at(a, b, 1.0), b) <= 1e-12);
  CHECK(placement_at(a, b, 0.5).scale == doctest::Approx(std::sqrt(0.99)).epsilon(1e-12));
  a.scale = b.scale = 1.0;
  for (double tau : {0.25, 0.5, 2.0, 4.0}) CHECK(max_difference(placement_at(a, b, tau), truth_placement(tau)) <= 1e-9);
  const auto steps = extrapolated_placements(a, b, 4);
  REQUIRE(steps.size() == 5);
  // Each step repeats the motion from frame 0 to frame 1.
  const SimilarityTransform step = b.after(a.inverse());
  for (int k = 1; k < 5; ++k) CHECK(max_difference(steps[k], step.after(steps[k - 1])) <= 1e-9);
}

TEST_CASE("interpolate and extrapolate place every frame on a moving truth") {
  set_progress_enabled(false);
  const LatentModel& model = test::fixture_model();
  const Eigen::VectorXd a = small_code(model, 21, 0.8), b = small_code(model, 22, 0.8);
  const int K = 6;
  // A known latent path (the linear model's straight line) moved by a known rigid motion.
  InterpolationOptions o;
  o.points = K;
  o.linear = true;
  o.progress = false;
  InterpolationEnd ea{a, std::nullopt, truth_placement(0.0).inverse()};
  InterpolationEnd eb{b, std::nullopt, truth_placement(1.0).inverse()};
  const InterpolationResult r = interpolate(model, ea, eb, o);
  REQUIRE(r.frames.size() == K);
  double worst = 0.0, unplaced = 0.0;
  for (int k = 0; k < K; ++k) {
    const double tau = static_cast<double>(k) / (K - 1);
    const Vertices truth = truth_placement(tau).apply(model.decode(a + tau * (b - a)));
    worst = std::max(worst, mean_error(r.frames[k], truth));
    // What frames moved by one end's placement would be (the rigid motion left out).
    unplaced = std::max(unplaced, mean_error(truth_placement(0.0).apply(r.model_frames[k]), truth));
  }
  MESSAGE("interpolation: worst frame " << worst << " m from the truth; with one end's placement " << unplaced << " m");
  CHECK(worst <= 1e-9);
  CHECK(unplaced > 0.2);

  // Extrapolation continues the same screw: frame k at truth_placement(k).
  const PathCodes codes = linear_extrapolation(a, b, 4);
  const PlacedFrames placed = placed_shot_frames(model, codes, ea.scan_to_model, eb.scan_to_model);
  REQUIRE(placed.frames.size() == 5);
  double worst_ext = 0.0;
  for (int k = 0; k <= 4; ++k)
    worst_ext = std::max(worst_ext, mean_error(placed.frames[k], truth_placement(k).apply(model.decode(codes[k]))));
  MESSAGE("extrapolation: worst frame " << worst_ext << " m from the truth");
  CHECK(worst_ext <= 1e-9);
}

TEST_CASE("interpolate between two registered scans of a moving body: every frame on the truth") {
  set_progress_enabled(false);
  const LatentModel& model = test::fixture_model();
  const Eigen::VectorXd a = small_code(model, 31, 0.6), b = small_code(model, 32, 0.6);
  const int K = 5;
  // The truth: the H2 path between the codes (fixed ends), moved by the known motion.
  InterpolationOptions o;
  o.points = K;
  o.iterations = 30;
  o.progress = false;
  const InterpolationResult truth_path = interpolate(model, {a, {}}, {b, {}}, o);
  std::vector<Vertices> truth;
  for (int k = 0; k < K; ++k)
    truth.push_back(truth_placement(static_cast<double>(k) / (K - 1)).apply(truth_path.model_frames[k]));
  // Two scans of the moving body (re-meshed: other connectivity), registered with the rigid
  // pre-alignment as `interpolate` registers them.
  ScanOptions so;
  so.voxel = 0.02;
  RegistrationOptions ro;
  ro.progress = false;
  ro.alignment_options.progress = false;
  so.seed = 1;
  const RegistrationResult ra = register_scan(model, simulate_scan(Mesh{truth.front(), model.faces()}, so), ro);
  so.seed = 2;
  const RegistrationResult rb = register_scan(model, simulate_scan(Mesh{truth.back(), model.faces()}, so), ro);
  const InterpolationResult r = interpolate(model, interpolation_end(ra), interpolation_end(rb), o);
  double worst = 0.0, unplaced = 0.0;
  for (int k = 0; k < K; ++k) {
    const double e = mean_error(r.frames[k], truth[k]);
    MESSAGE("frame " << k << ": " << e * 1e3 << " mm from the truth");
    worst = std::max(worst, e);
    unplaced = std::max(unplaced, mean_error(ra.scan_to_model.inverse().apply(r.model_frames[k]), truth[k]));
  }
  MESSAGE("worst " << worst * 1e3 << " mm; frames moved by scan A's alignment alone " << unplaced * 1e3 << " mm");
  CHECK(worst <= 0.01);
  CHECK(unplaced > 0.1);
}
