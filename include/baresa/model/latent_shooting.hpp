#pragma once
// Discrete geodesic shooting in a LatentModel's code space (docs/theory.md §5.5): the
// same solver as match/shooting.hpp, through the model's affine parametrization q = q̄ + B α
// and an H2Metric with the model's parameters on its template connectivity.
#include <baresa/core/backend.hpp>
#include <baresa/match/shooting.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/path_placement.hpp>
#include <memory>

namespace baresa {

// The H2 metric of a model (its parameters, template faces); Float64 on the given backend
// (shooting needs double-precision gradients).
std::shared_ptr<const H2Metric> latent_metric(const LatentModel& model, ComputeOptions compute = {});

// The model with the three rigid translations added to its pose basis: pose part [α_pose (n);
// t (3)], F(α) = q̄ + Σ α_i k_i + 1 tᵀ + Σ α_{n+3+i} h_i (n + 3 + m entries). Why: a trained
// basis spans translations only approximately, and the H2 metric charges the missing part
// heavily: on the 130 + 40 MakeHuman model a unit z translation costs G = 1.2e-4, its best
// approximation in the span (99.4 % of it) 0.88, as much as a pose change. Shooting in the
// plain span therefore brakes or bends every travelling motion (a forward jump drifts back by
// 0.23 m in ten 60 fps frames on the test basis); with exact translations it cannot.
// Throws InputError if the model has fewer than one vertex.
LatentModel with_translations(const LatentModel& model);

// α_0 .. α_K from α_0 and α_1 (codes of n + m entries).
ShootingResult shoot(const LatentModel& model, const Eigen::VectorXd& alpha0,
                     const Eigen::VectorXd& alpha1, int K, const ShootingOptions& options = {},
                     std::shared_ptr<const H2Metric> metric = nullptr);

// From α_0 and an initial latent velocity v on the unit time interval (α_1 = α_0 + v / K).
ShootingResult shoot_velocity(const LatentModel& model, const Eigen::VectorXd& alpha0,
                              const Eigen::VectorXd& velocity, int K,
                              const ShootingOptions& options = {},
                              std::shared_ptr<const H2Metric> metric = nullptr);

// The frames of a shot path in its inputs' frame. Two scans are registered in the model's frame
// (each moved onto the template by its alignment g_a, g_b), so the shot codes carry no rigid
// motion; frame k is F(α_k) placed by P(k), the constant screw motion through P(0) = g_a⁻¹ and
// P(1) = g_b⁻¹ (path_placement.hpp): the rigid motion between the two inputs continued by the
// same motion every step. Inputs already in the model's frame (codes, template meshes) have
// identity alignments and their frames stay as decoded. Works for a partial path (fewer codes).
struct PlacedFrames {
  std::vector<Vertices> frames;                 // template connectivity, the inputs' frame
  std::vector<SimilarityTransform> placements;  // model frame -> inputs' frame, one per frame
};
PlacedFrames placed_shot_frames(const LatentModel& model, const PathCodes& codes,
                                const SimilarityTransform& a_scan_to_model,
                                const SimilarityTransform& b_scan_to_model);

}  // namespace baresa
