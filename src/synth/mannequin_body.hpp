#pragma once
// Internals of the mannequin shared by mannequin.cpp and mannequin_motion.cpp: body
// dimensions, the skeleton they define, and the implicit primitives.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace baresa::synth::mannequin_detail {

enum Dim { Leg, AnkleH, Torso, NeckLen, HeadScale, ArmLen, HandScale, ShoulderW, HipW, ArmGirth, LegGirth, TorsoGirth, Belly, NumDims };
using Dims = std::array<double, NumDims>;

const double kBlend = 0.015;       // soft-min blend length k between body parts (metres)
const double kTorsoBlend = 0.05;  // polynomial smooth-min width inside the torso group

const std::vector<std::string>& joint_names();
const std::vector<int>& joint_parents();
const std::vector<std::string>& shape_names();
const std::vector<Dims>& shape_directions();
Dims mean_dims();
Dims dims_for(const Eigen::VectorXd& c);  // empty c: mean

// Joints (linear in the dimensions) and each bone's far end ("tip": the child joint, or an
// end point for head, hands and feet).
struct Skeleton3 {
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> joints, tips;
};
Skeleton3 skeleton_for(const Dims& d);

struct Primitive {
  enum class Kind { RoundCone, Ellipsoid } kind = Kind::RoundCone;
  int bone = 0;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  // cone ends / ellipsoid centre (a)
  double ra = 0, rb = 0;
  Eigen::Vector3d radii = Eigen::Vector3d::Ones();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // ellipsoid axes (columns)
  double zscale = 1.0;  // round cone squashed in z about its axis (elliptic cross-sections)
  bool torso = false;   // member of the torso group (blended more widely first)
  double distance(const Eigen::Vector3d& p) const;
  void bounds(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const;
};

double soft_min(const double* d, int n);

struct Body {
  Skeleton3 skeleton;
  std::vector<Primitive> primitives;
  // Torso group: polynomial smooth-min (width kTorsoBlend) of its primitives in order; then
  // the exponential soft-min (kBlend) of that and every other primitive.
  double value(const Eigen::Vector3d& x) const;
  double bone_distance(const Eigen::Vector3d& x, int bone) const;  // over the bone's primitives
  void bounds(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const;
};
Body body_for(const Dims& d);

}  // namespace baresa::synth::mannequin_detail
