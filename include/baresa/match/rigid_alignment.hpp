#pragma once
// Rigid (optionally similarity) pre-alignment of a target T to a source S by minimising the
// kernel distance over the motion, from several initial rotations.
//
// The motion g(x) = s R (x - c_S) + c_T + t is applied to S and D_σ(g S, T) minimised over
// (R, t, log s) with L-BFGS (T is prepared once, and S is the cheaper side when T is a dense
// scan); because the kernel is invariant under rigid motions, D_σ(g S, T) = D_σ(S, g⁻¹ T)
// without scale, and the result maps T onto S by g⁻¹. R is parametrised by an unnormalised
// quaternion (R(q) = R(q/|q|), a rational function with a closed-form derivative), so the
// gradient is the exact chain rule of dD/dV through the motion.
#include <Eigen/Core>
#include <baresa/core/backend.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/varifold/varifold.hpp>
#include <vector>

namespace baresa {

// x -> scale * rotation * x + translation.
struct SimilarityTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;

  Vertices apply(const Vertices& V) const;
  SimilarityTransform inverse() const;
  // this ∘ first: first applied, then this.
  SimilarityTransform after(const SimilarityTransform& first) const;
};

struct RigidAlignmentOptions {
  double sigma = 0.0;  // metres; 0 = 0.1 x the target's bounding-box diagonal
  OrientationKernel kernel = OrientationKernel::Current;  // tells front from back
  bool scale = false;       // also fit a uniform scale
  int starts = 4;           // initial rotations: 1 (identity), 4 (+ half turns about x, y, z) or 24 (cube group)
  int start_iterations = 15;  // L-BFGS iterations from every start
  int iterations = 60;        // further iterations from the best start
  // Explicit initial rotations (used instead of `starts` when not empty).
  std::vector<Eigen::Matrix3d> start_rotations;
  // Non-zero: rotations are restricted to rotations about this axis (of the source's frame),
  // e.g. the vertical of an upright body, so the alignment cannot tilt it. The starts must be
  // rotations about it (the quaternion's vector part stays parallel to the axis).
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  ComputeOptions compute;
  SumMethod sum_method = SumMethod::Auto;  // the kernel sums' method (varifold.hpp)
  bool truncate = false;
  bool progress = true;
};

struct RigidAlignmentResult {
  SimilarityTransform target_to_source;  // maps T onto S
  double distance_before = 0.0;  // D_σ(S, T) / <T,T>_σ
  double distance_after = 0.0;   // D_σ(g S, T) / <T,T>_σ at the optimum
  int best_start = 0;
  std::vector<double> start_distances;  // relative D after each start's iterations
  std::vector<SimilarityTransform> start_transforms;  // T onto S after each start's iterations
  double sigma = 0.0;                   // σ used, metres
  double seconds = 0.0;
};

// The objective rigid_align minimises. With p = (q_w, q_x, q_y, q_z, t_x, t_y, t_z[, log s])
// (8 entries: with scale; 7: s = 1) and g_p(x) = s R(q/|q|) (x - source_centre) +
// target_centre + t, returns D_σ(g_p S, T) / <T,T>_σ and, if gradient != nullptr, its
// gradient with respect to p (chain rule through dD/dV), and if source_gradient != nullptr
// (with gradient) its gradient with respect to the source's vertices at fixed centres,
// s G R (rows: dD/dx_i = s Rᵀ dD/dy_i, y_i the moved vertex).
double rigid_motion_objective(const VarifoldKernel& kernel, const VarifoldKernel::Target& target,
                              const Mesh& source, const Eigen::Vector3d& source_centre,
                              const Eigen::Vector3d& target_centre, const Eigen::VectorXd& p,
                              Eigen::VectorXd* gradient, Vertices* source_gradient = nullptr);

// The initial rotations for `count` in {1, 4, 24}; throws InputError otherwise.
std::vector<Eigen::Matrix3d> initial_rotations(int count);

// With scale the fit starts at s = diag(T) / diag(S) (bounding boxes) and must end within a
// factor kScaleMismatch of it; otherwise InputError (the hint: convert the units).
// The fit must also lower the data term, and below kNoOverlap (a relative distance of 1 is no
// overlap at all); otherwise InputError as well.
inline constexpr double kScaleMismatch = 2.0;
inline constexpr double kNoOverlap = 0.9;

RigidAlignmentResult rigid_align(const Mesh& source, const Mesh& target,
                                 const RigidAlignmentOptions& options = {});

}  // namespace baresa
