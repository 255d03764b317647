#pragma once
// A Gaussian prior over a latent model's codes, from the codes of its training frames:
//
//   C(α) = ½ Σ_i (α_i − m_i)² / v_i,   m_i, v_i the mean and variance of entry i over the
//   model's start codes (codes of training frames), v_i floored at 1e-6 max_j v_j.
//
// Why: the path energy charges a code by the body's deformation from the template, and the
// bases are G-orthonormal there, so every direction of the code space costs the same. The
// varifold data term cannot see a body sliding along its own surface, and a model with many
// pose directions can slide: the trailing directions, which the training frames barely use,
// carry a registration tens of millimetres along the scan's surface for a small gain in the
// data term (measured on the unseen-pose bench: docs/registration.md). C charges each
// direction by how rarely training bodies use it.
#include <baresa/model/latent_model.hpp>
#include <Eigen/Core>
#include <optional>

namespace baresa {

struct CodePrior {
  Eigen::VectorXd mean;              // m, n + m entries
  Eigen::VectorXd inverse_variance;  // 1 / v
  int samples = 0;                   // start codes it was estimated from

  // C(α) and, when gradient != nullptr, dC/dα = (α − m) / v.
  double value(const Eigen::VectorXd& code, Eigen::VectorXd* gradient = nullptr) const;
};

// The prior of a model with at least two start codes; nullopt otherwise (imported bases).
std::optional<CodePrior> code_prior(const LatentModel& model);

}  // namespace baresa
