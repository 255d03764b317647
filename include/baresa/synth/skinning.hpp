#pragma once
// Linear blend skinning exactly as ../shared/data/makehuman/README.md "Posing: linear blend
// skinning (exact definition)" defines it, for any skeleton whose parents precede children:
//   R(r)  = I + sin(θ) K + (1 - cos(θ)) K²  (Rodrigues; R = I when θ = |r| < 1e-12)
//   L_j   = [R_j | J_j - R_j J_j]           (rotation about the rest joint, world axes)
//   G_0   = [I | t] L_0,  G_j = G_p(j) L_j  (down the chain, parent on the left)
//   v'_i  = Σ_j w_ij (A_j v_i + b_j)        (evaluated as v_i + Σ_j w_ij ((A_j - I) v_i + b_j),
//                                            which equals it when Σ_j w_ij = 1 and reproduces
//                                            the rest mesh bit for bit when every r_j = 0, t = 0)
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <baresa/core/mesh.hpp>
#include <vector>

namespace baresa::synth {

// Per-joint rows of 3 values (joint positions, axis-angle rotations).
using JointArray = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
// Skinning weights w_ij, one row per vertex, one column per joint; rows sum to 1.
using SkinWeights = Eigen::SparseMatrix<double, Eigen::RowMajor>;

// A pose: local joint rotations r_j (axis-angle, radians, relative to the parent, expressed
// in the world axes of the rest pose) and the root translation t (metres).
struct Pose {
  JointArray rotations;  // nJ x 3
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

// All rotations zero, no translation.
Pose rest_pose(int num_joints);

// x -> A x + b.
struct RigidTransform {
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
};

Eigen::Matrix3d rodrigues(const Eigen::Vector3d& r);

// Global transforms G_j for rest joints J (nJ x 3) and parents (parents[j] < j, root -1).
// Throws InputError when sizes disagree or the order is not parents-first.
std::vector<RigidTransform> global_transforms(const std::vector<int>& parents,
                                              const JointArray& rest_joints, const Pose& pose);

// Posed joints J'_j = A_j J_j + b_j.
JointArray posed_joints(const std::vector<RigidTransform>& G, const JointArray& rest_joints);

// Skinned vertices (see the header comment for the exact formula).
Vertices skin(const Vertices& rest_vertices, const SkinWeights& weights,
              const std::vector<RigidTransform>& G);

}  // namespace baresa::synth
