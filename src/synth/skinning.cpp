#include <baresa/core/error.hpp>
#include <baresa/synth/motion.hpp>
#include <baresa/synth/skinning.hpp>
#include <cmath>
#include <string>

namespace baresa::synth {

Pose rest_pose(int num_joints) {
  Pose p;
  p.rotations = JointArray::Zero(num_joints, 3);
  return p;
}

Eigen::Matrix3d rodrigues(const Eigen::Vector3d& r) {
  const double theta = r.norm();
  if (theta < 1e-12) return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d k = r / theta;
  Eigen::Matrix3d K;
  K << 0.0, -k.z(), k.y(),  //
      k.z(), 0.0, -k.x(),   //
      -k.y(), k.x(), 0.0;
  return Eigen::Matrix3d::Identity() + std::sin(theta) * K + (1.0 - std::cos(theta)) * (K * K);
}

std::vector<RigidTransform> global_transforms(const std::vector<int>& parents,
                                              const JointArray& rest_joints, const Pose& pose) {
  const int n = static_cast<int>(parents.size());
  if (rest_joints.rows() != n || pose.rotations.rows() != n)
    throw InputError("skinning: " + std::to_string(n) + " joints but " +
                     std::to_string(rest_joints.rows()) + " rest positions and " +
                     std::to_string(pose.rotations.rows()) + " rotations");
  std::vector<RigidTransform> G(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    const int p = parents[j];
    if (p >= j || (j == 0) != (p < 0))
      throw InputError("skinning: joint " + std::to_string(j) + " has parent " +
                       std::to_string(p) + " (parents must precede children, root first)");
    const Eigen::Matrix3d R = rodrigues(pose.rotations.row(j).transpose());
    const Eigen::Vector3d J = rest_joints.row(j).transpose();
    const Eigen::Vector3d local_b = J - R * J;  // L_j = [R | J - R J]
    if (p < 0) {
      G[j].A = R;
      G[j].b = local_b + pose.translation;  // [I | t] L_0
    } else {
      G[j].A = G[p].A * R;
      G[j].b = G[p].A * local_b + G[p].b;
    }
  }
  return G;
}

JointArray posed_joints(const std::vector<RigidTransform>& G, const JointArray& rest_joints) {
  JointArray out(rest_joints.rows(), 3);
  for (Eigen::Index j = 0; j < rest_joints.rows(); ++j)
    out.row(j) = (G[j].A * rest_joints.row(j).transpose() + G[j].b).transpose();
  return out;
}

Vertices skin(const Vertices& rest_vertices, const SkinWeights& weights,
              const std::vector<RigidTransform>& G) {
  if (weights.rows() != rest_vertices.rows() || weights.cols() != static_cast<Eigen::Index>(G.size()))
    throw InputError("skinning: weights are " + std::to_string(weights.rows()) + " x " +
                     std::to_string(weights.cols()) + " for " +
                     std::to_string(rest_vertices.rows()) + " vertices and " +
                     std::to_string(G.size()) + " joints");
  // (A_j - I) and b_j per joint, so that zero rotations add exact zeros.
  std::vector<Eigen::Matrix3d> D(G.size());
  for (size_t j = 0; j < G.size(); ++j) D[j] = G[j].A - Eigen::Matrix3d::Identity();
  Vertices out(rest_vertices.rows(), 3);
  const Eigen::Index n = rest_vertices.rows();
#pragma omp parallel for schedule(static) if (n > 20000)
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d v = rest_vertices.row(i).transpose();
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (SkinWeights::InnerIterator it(weights, i); it; ++it) {
      const auto j = static_cast<size_t>(it.col());
      d += it.value() * (D[j] * v + G[j].b);
    }
    out.row(i) = (v + d).transpose();
  }
  return out;
}

Motion resample(const Motion& motion, double fps, int frames) {
  if (motion.frames.empty()) throw InputError("motion " + motion.name + ": no frames");
  if (!(fps > 0)) throw InputError("motion " + motion.name + ": fps must be positive");
  Motion out;
  out.name = motion.name;
  out.fps = fps;
  if (fps == motion.fps && (frames <= 0 || frames <= motion.num_frames())) {
    const int n = frames <= 0 ? motion.num_frames() : frames;
    out.frames.assign(motion.frames.begin(), motion.frames.begin() + n);
    return out;
  }
  const int n = frames > 0 ? frames
                           : std::max(1, static_cast<int>(std::floor(motion.duration() * fps + 1e-9)));
  out.frames.reserve(static_cast<size_t>(n));
  const int last = motion.num_frames() - 1;
  for (int i = 0; i < n; ++i) {
    const double s = i / fps * motion.fps;  // fractional source frame
    const int a = std::min(last, static_cast<int>(std::floor(s)));
    const int b = std::min(last, a + 1);
    const double u = std::min(1.0, std::max(0.0, s - a));
    Pose p;
    p.rotations = (1.0 - u) * motion.frames[a].rotations + u * motion.frames[b].rotations;
    p.translation = (1.0 - u) * motion.frames[a].translation + u * motion.frames[b].translation;
    out.frames.push_back(std::move(p));
  }
  return out;
}

}  // namespace baresa::synth
