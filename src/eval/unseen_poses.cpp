// The unseen-pose generator of Table 1 (see unseen_poses.hpp).
#include <baresa/eval/unseen_poses.hpp>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

namespace baresa::eval {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The joints the families turn, by role; each role's joint is found by name on the skeleton
// (the shared MakeHuman skeleton.json's name first, then the mannequin's).
enum Role {
  Hips, LeftUpLeg, LeftLeg, LeftFoot, RightUpLeg, RightLeg, RightFoot, LowerBack, Spine, Spine1,
  Neck, Head, LeftArm, LeftForeArm, LeftHand, RightArm, RightForeArm, RightHand, kRoles
};
const char* const kRoleNames[kRoles][2] = {
    {"Hips", "pelvis"},         {"LeftUpLeg", "l_hip"},      {"LeftLeg", "l_knee"},
    {"LeftFoot", "l_ankle"},    {"RightUpLeg", "r_hip"},     {"RightLeg", "r_knee"},
    {"RightFoot", "r_ankle"},   {"LowerBack", ""},           {"Spine", "spine"},
    {"Spine1", "chest"},        {"Neck", "neck"},            {"Head", "head"},
    {"LeftArm", "l_shoulder"},  {"LeftForeArm", "l_elbow"},  {"LeftHand", "l_wrist"},
    {"RightArm", "r_shoulder"}, {"RightForeArm", "r_elbow"}, {"RightHand", "r_wrist"}};

// World axes of the rest pose: +X the body's left, +Y up, +Z forwards. A positive turn about +X
// bends forwards (+Y towards +Z), about +Z bends to the body's right (+Y towards -X), about +Y
// twists to the body's left (+Z towards +X).
Eigen::Matrix3d rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

struct PoseBuilder {
  synth::Pose pose;
  DeterministicRandom& rng;
  int joint[kRoles];
  PoseBuilder(const std::vector<std::string>& names, DeterministicRandom& r)
      : pose(synth::rest_pose(static_cast<int>(names.size()))), rng(r) {
    for (int role = 0; role < kRoles; ++role) {
      joint[role] = -1;
      for (const char* name : kRoleNames[role])
        for (size_t j = 0; j < names.size() && joint[role] < 0; ++j)
          if (*name && names[j] == name) joint[role] = static_cast<int>(j);
    }
  }
  double u(double lo, double hi) { return lo + (hi - lo) * rng.uniform(); }
  double sign() { return rng.uniform() < 0.5 ? -1.0 : 1.0; }
  // Composes a local rotation (world axes) onto the joint's current one: R_j <- R R_j.
  void turn(int role, const Eigen::Matrix3d& R) {
    const int j = joint[role];
    if (j < 0) return;  // a skeleton without this joint
    const Eigen::Vector3d r = pose.rotations.row(j).transpose();
    const Eigen::Matrix3d cur = synth::rodrigues(r);
    const Eigen::AngleAxisd aa(R * cur);
    pose.rotations.row(j) = (aa.angle() * aa.axis()).transpose();
  }
  // A spine rotation spread over LowerBack, Spine, Spine1.
  void spine_x(double a) { for (int j : {LowerBack, Spine, Spine1}) turn(j, rx(a / 3)); }
  void spine_y(double a) { for (int j : {LowerBack, Spine, Spine1}) turn(j, ry(a / 3)); }
  void spine_z(double a) { for (int j : {LowerBack, Spine, Spine1}) turn(j, rz(a / 3)); }
  // Upper arm raised in the frontal plane by `raise` from the rest A-pose (side: +1 left,
  // -1 right; the left arm points to +X, raised by +Z), swung forwards by `forward`, elbow bent.
  void arm(int side, double raise, double forward, double elbow) {
    const int a = side > 0 ? LeftArm : RightArm, f = side > 0 ? LeftForeArm : RightForeArm;
    turn(a, ry(-side * forward) * rz(side * raise));
    turn(f, ry(-side * elbow));
  }
  // Hip flexion (+: thigh forwards), abduction (+: outwards), knee flexion (+: shank back).
  void leg(int side, double flex, double abduct, double knee) {
    const int h = side > 0 ? LeftUpLeg : RightUpLeg, k = side > 0 ? LeftLeg : RightLeg;
    const int ft = side > 0 ? LeftFoot : RightFoot;
    turn(h, rz(side * abduct) * rx(-flex));
    turn(k, rx(knee));
    turn(ft, rx(0.5 * (flex - knee)));  // the foot partly back towards flat
  }
  // Secondary joints inside modest limits: head and neck, wrists, a little of each arm.
  void secondary() {
    turn(Neck, rx(u(-15, 25) * kDeg) * ry(u(-30, 30) * kDeg));
    turn(Head, rz(u(-15, 15) * kDeg));
    turn(LeftHand, rx(u(-30, 30) * kDeg));
    turn(RightHand, rx(u(-30, 30) * kDeg));
  }
  void random_arms() {
    for (int side : {1, -1}) arm(side, u(-20, 70) * kDeg, u(-20, 60) * kDeg, u(0, 90) * kDeg);
  }
};

// The pose families: each turns the joints of one kind of pose (drawn in this order) and
// returns its description.

// Flexion at the hips (legs stay upright) and in the spine.
std::string trunk_flexion(PoseBuilder& b) {
  char buf[160] = "";
  const double f = b.u(45, 90) * kDeg;
  b.turn(Hips, rx(0.6 * f));
  b.turn(LeftUpLeg, rx(-0.6 * f));
  b.turn(RightUpLeg, rx(-0.6 * f));
  b.spine_x(0.4 * f);
  b.random_arms();
  std::snprintf(buf, sizeof buf, "trunk flexion %.0f deg", f / kDeg);
  return buf;
}

std::string side_bend(PoseBuilder& b) {
  char buf[160] = "";
  const double s = b.sign() * b.u(20, 45) * kDeg;
  b.spine_z(s);
  b.arm(s > 0 ? -1 : 1, b.u(60, 130) * kDeg, b.u(-10, 20) * kDeg, b.u(0, 30) * kDeg);
  b.arm(s > 0 ? 1 : -1, b.u(-20, 30) * kDeg, b.u(-10, 30) * kDeg, b.u(0, 60) * kDeg);
  std::snprintf(buf, sizeof buf, "side bend %.0f deg", s / kDeg);
  return buf;
}

std::string twist(PoseBuilder& b) {
  char buf[160] = "";
  const double t = b.sign() * b.u(25, 60) * kDeg;
  b.spine_y(t);
  b.random_arms();
  std::snprintf(buf, sizeof buf, "twist %.0f deg", t / kDeg);
  return buf;
}

std::string arms_overhead(PoseBuilder& b) {
  char buf[160] = "";
  const bool both = b.rng.uniform() < 0.5;
  const int side = static_cast<int>(b.sign());
  const double raise = b.u(100, 135) * kDeg;
  b.arm(side, raise, b.u(-10, 20) * kDeg, b.u(0, 40) * kDeg);
  if (both) b.arm(-side, b.u(100, 135) * kDeg, b.u(-10, 20) * kDeg, b.u(0, 40) * kDeg);
  else b.arm(-side, b.u(-20, 40) * kDeg, b.u(-10, 40) * kDeg, b.u(0, 90) * kDeg);
  std::snprintf(buf, sizeof buf, "%s overhead %.0f deg", both ? "arms" : (side > 0 ? "left arm" : "right arm"),
                raise / kDeg);
  return buf;
}

// Upper arms forwards and up, forearms folded across the chest.
std::string arms_crossed(PoseBuilder& b) {
  char buf[160] = "";
  for (int side : {1, -1}) b.arm(side, b.u(30, 50) * kDeg, b.u(60, 85) * kDeg, b.u(70, 110) * kDeg);
  std::snprintf(buf, sizeof buf, "arms crossed");
  return buf;
}

std::string squat(PoseBuilder& b) {
  char buf[160] = "";
  const double a = b.u(60, 105) * kDeg, lean = b.u(15, 35) * kDeg;
  b.turn(Hips, rx(lean));
  for (int side : {1, -1}) b.leg(side, a + lean, b.u(5, 20) * kDeg, std::min(130 * kDeg, 1.6 * a + lean));
  for (int side : {1, -1}) b.arm(side, b.u(20, 50) * kDeg, b.u(40, 80) * kDeg, b.u(0, 40) * kDeg);
  std::snprintf(buf, sizeof buf, "squat %.0f deg", a / kDeg);
  return buf;
}

std::string lunge(PoseBuilder& b) {
  char buf[160] = "";
  const int side = static_cast<int>(b.sign());
  const double front = b.u(50, 85) * kDeg;
  b.leg(side, front, b.u(0, 10) * kDeg, b.u(50, 95) * kDeg);
  b.leg(-side, -b.u(10, 30) * kDeg, b.u(0, 10) * kDeg, b.u(20, 60) * kDeg);
  b.spine_x(b.u(-10, 20) * kDeg);
  b.random_arms();
  std::snprintf(buf, sizeof buf, "lunge, %s leg forwards %.0f deg", side > 0 ? "left" : "right", front / kDeg);
  return buf;
}

std::string leg_raised(PoseBuilder& b) {
  char buf[160] = "";
  const int side = static_cast<int>(b.sign());
  if (b.rng.uniform() < 0.5) {
    const double f = b.u(60, 100) * kDeg;
    b.leg(side, f, b.u(0, 15) * kDeg, b.u(0, 100) * kDeg);
    std::snprintf(buf, sizeof buf, "%s leg raised forwards %.0f deg", side > 0 ? "left" : "right", f / kDeg);
  } else {
    const double s = b.u(30, 60) * kDeg;
    b.leg(side, b.u(0, 20) * kDeg, s, b.u(0, 40) * kDeg);
    std::snprintf(buf, sizeof buf, "%s leg raised sideways %.0f deg", side > 0 ? "left" : "right", s / kDeg);
  }
  b.spine_z(b.u(-10, 10) * kDeg);
  b.random_arms();
  return buf;
}

}  // namespace

// A random pose of family `family` (0..7) within joint limits.
synth::Pose unseen_pose(int family, const std::vector<std::string>& joint_names, DeterministicRandom& rng,
                        std::string* what) {
  PoseBuilder b(joint_names, rng);
  std::string description;
  switch (family) {
    case 0: description = trunk_flexion(b); break;
    case 1: description = side_bend(b); break;
    case 2: description = twist(b); break;
    case 3: description = arms_overhead(b); break;
    case 4: description = arms_crossed(b); break;
    case 5: description = squat(b); break;
    case 6: description = lunge(b); break;
    default: description = leg_raised(b);
  }
  b.secondary();
  *what = description;
  return b.pose;
}

}  // namespace baresa::eval
