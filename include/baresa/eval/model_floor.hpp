#pragma once
// The model's floor on a body: the least-squares projection of the truth X (template
// connectivity) onto the latent model up to a rigid motion,
//   min over codes α and rigid motions (R, t) of Σ_v |F(α)_v − (R x_v + t)|²,
// by alternating the projection α = encode(R X + t) (LatentModel::encode, the exact
// least-squares code) and Kabsch of X onto F(α), from the Kabsch of X onto the template, until
// the mean vertex error settles (< 1 µm) or 30 rounds. No registration can come closer to the
// truth in mean squared vertex error (up to the alternation's convergence), so Table 1 lists it
// beside every registration error.
#include <baresa/core/mesh.hpp>
#include <baresa/model/latent_model.hpp>
#include <Eigen/Core>

namespace baresa::eval {

struct ModelFloor {
  Eigen::VectorXd code;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // truth -> model frame: x -> R x + t
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Vertices in_truth_frame;  // F(α) mapped back onto the truth: Rᵀ (F(α) − t)
  double mean_error = 0.0;  // mean vertex error to the truth (metres)
  int rounds = 0;
};

// Kabsch: the rotation R and translation t minimising Σ |R a_i + t − b_i|² (det R = +1).
void kabsch(const Vertices& A, const Vertices& B, Eigen::Matrix3d* R, Eigen::Vector3d* t);

// Throws InputError when X does not have the model's vertex count.
ModelFloor model_floor(const LatentModel& model, const Vertices& X);

}  // namespace baresa::eval
