#pragma once
// Discrete geodesic shooting in a LatentModel's code space (docs/theory.md §5.5): the
// same solver as match/shooting.hpp, through the model's affine parametrization q = q̄ + B α
// and an H2Metric with the model's parameters on its template connectivity.
#include <baresa/core/backend.hpp>
#include <baresa/match/shooting.hpp>
#include <baresa/model/latent_model.hpp>
#include <memory>

namespace baresa {

// The H2 metric of a model (its parameters, template faces); Float64 on the given backend
// (shooting needs double-precision gradients).
std::shared_ptr<const H2Metric> latent_metric(const LatentModel& model, ComputeOptions compute = {});

// α_0 .. α_K from α_0 and α_1 (codes of n + m entries).
ShootingResult shoot(const LatentModel& model, const Eigen::VectorXd& alpha0,
                     const Eigen::VectorXd& alpha1, int K, const ShootingOptions& options = {},
                     std::shared_ptr<const H2Metric> metric = nullptr);

// From α_0 and an initial latent velocity v on the unit time interval (α_1 = α_0 + v / K).
ShootingResult shoot_velocity(const LatentModel& model, const Eigen::VectorXd& alpha0,
                              const Eigen::VectorXd& velocity, int K,
                              const ShootingOptions& options = {},
                              std::shared_ptr<const H2Metric> metric = nullptr);

}  // namespace baresa
