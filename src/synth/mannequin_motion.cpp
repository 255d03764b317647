// Procedural motions of the mannequin, named after Dynamic FAUST's. Each motion is a function
// of time giving world-space aim directions for bones (the local rotation of a bone is the
// minimal rotation taking its rest direction to the aim, seen from its posed parent) or
// direct local rotations, a hop height and a root offset.
#include <Eigen/Geometry>
#include <baresa/core/error.hpp>
#include <baresa/synth/mannequin.hpp>
#include <cmath>
#include <map>
#include <optional>

#include "synth/mannequin_body.hpp"

namespace baresa::synth {
namespace {

using namespace mannequin_detail;
using V3 = Eigen::Vector3d;
using M3 = Eigen::Matrix3d;
const double kPi = 3.14159265358979323846;

enum J { Pelvis, Spine, Chest, Neck, Head, LClav, LSh, LEl, LWr, RClav, RSh, REl, RWr, LHip, LKnee, LAnkle, RHip, RKnee, RAnkle, NJ };

struct Spec {
  std::array<std::optional<V3>, NJ> aim;  // world direction of the bone (joint -> tip)
  std::array<M3, NJ> local;               // used where no aim is given
  V3 root_offset = V3::Zero();            // added to the root translation
  double hop = 0.0;                       // flight height above the floor
  bool floor = true;                      // lift the lowest vertex onto y = 0 (else only root_offset)
  Spec() { local.fill(M3::Identity()); }
};

M3 rotation_between(const V3& from, const V3& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
}
V3 log_map(const M3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}
M3 rot(const V3& r) { return rodrigues(r); }
V3 mirror(const V3& v) { return V3(-v.x(), v.y(), v.z()); }
// Direction at angle a (radians) from straight down towards +Z, with lateral component x.
V3 sagittal(double a, double x = 0.0) { return V3(x, -std::cos(a), std::sin(a)).normalized(); }
// Left-side direction in the frontal plane at angle phi above the horizontal (outwards).
V3 frontal(double phi, double z = 0.0) { return V3(std::cos(phi), std::sin(phi), z).normalized(); }
double smooth01(double t, double period) { return 0.5 * (1.0 - std::cos(2 * kPi * t / period)); }

struct Rig {
  Skeleton3 rest;  // mean-shape joints and tips
  std::array<V3, NJ> dir;
  Rig() : rest(skeleton_for(mean_dims())) {
    for (int j = 0; j < NJ; ++j) dir[j] = (rest.tips.row(j) - rest.joints.row(j)).transpose().normalized();
  }
  V3 joint(int j) const { return rest.joints.row(j).transpose(); }
};
const Rig& rig() {
  static const Rig r;
  return r;
}

// Legs: hip flexion hf (thigh forwards), knee flexion kf (shin backwards), abduction ab.
void set_leg(Spec& s, bool left, double hf, double kf, double ab = 0.0) {
  const double sx = left ? 1.0 : -1.0;
  const double base = 0.024;  // rest stance: ankles 2 cm wider than hips
  const double a = base + ab;
  s.aim[left ? LHip : RHip] = V3(sx * std::sin(a), -std::cos(hf) * std::cos(a), std::sin(hf) * std::cos(a)).normalized();
  s.aim[left ? LKnee : RKnee] =
      V3(sx * std::sin(a), -std::cos(hf - kf) * std::cos(a), std::sin(hf - kf) * std::cos(a)).normalized();
  s.aim[left ? LAnkle : RAnkle] = rig().dir[LAnkle];  // foot stays level, pointing forwards
}
// Arms from the left side's directions (mirrored for the right arm).
void set_arm(Spec& s, bool left, const V3& upper, const V3& fore, std::optional<V3> hand = {}) {
  auto m = [&](const V3& v) { return left ? v.normalized() : mirror(v).normalized(); };
  s.aim[left ? LSh : RSh] = m(upper);
  s.aim[left ? LEl : REl] = m(fore);
  s.aim[left ? LWr : RWr] = m(hand ? *hand : fore);
}
// Forearm direction for an elbow flexed by `flex` from the upper arm, bending towards +Z.
V3 flexed(const V3& upper, double flex, const V3& towards = V3(0, 0, 1)) {
  const V3 u = upper.normalized();
  V3 p = towards - u * u.dot(towards);
  if (p.norm() < 1e-9) p = V3(0, 1, 0) - u * u.y();
  return (std::cos(flex) * u + std::sin(flex) * p.normalized()).normalized();
}

// Two-bone leg IK: hip at H (posed), ankle planted at its rest position, knee forwards.
void plant_leg(Spec& s, bool left, const V3& H) {
  const int hip = left ? LHip : RHip;
  const V3 A = rig().joint(hip + 2), K0 = rig().joint(hip + 1), H0 = rig().joint(hip);
  const double L1 = (K0 - H0).norm(), L2 = (A - K0).norm();
  double D = (A - H).norm();
  D = std::min(D, 0.9995 * (L1 + L2));
  const V3 u = (A - H).normalized();
  V3 v = V3(0, 0, 1) - u * u.z();
  v.normalize();
  const double ca = std::max(-1.0, std::min(1.0, (L1 * L1 + D * D - L2 * L2) / (2 * L1 * D)));
  const V3 knee = H + L1 * (ca * u + std::sqrt(1 - ca * ca) * v);
  s.aim[hip] = (knee - H).normalized();
  s.aim[hip + 1] = (H + D * u - knee).normalized();
  s.aim[hip + 2] = rig().dir[LAnkle];
}

Spec jumping_jacks(double t) {
  Spec s;
  const double T = 0.8, e = smooth01(t, T), ph = 2 * kPi * t / T;
  const double phi = (-45.0 + 125.0 * e) * kPi / 180;
  for (bool left : {true, false}) {
    set_arm(s, left, frontal(phi), frontal(phi + 0.15 * e));
    const double land = 0.18 * (1 - std::abs(std::sin(ph)));
    set_leg(s, left, 0.5 * land, land, 0.21 * e);
  }
  s.hop = 0.05 * std::abs(std::sin(ph));
  return s;
}

Spec punching(double t) {
  Spec s;
  const double T = 0.6, ph = 2 * kPi * t / T;
  const double eL = std::pow(std::max(0.0, std::sin(ph)), 2), eR = std::pow(std::max(0.0, -std::sin(ph)), 2);
  const V3 guard_up(0.3, -0.6, 0.55), guard_fore(-0.15, 0.8, 0.5), punch(-0.12, 0.1, 1.0);
  for (bool left : {true, false}) {
    const double e = left ? eL : eR;
    set_arm(s, left, (1 - e) * guard_up.normalized() + e * punch.normalized(),
            (1 - e) * guard_fore.normalized() + e * punch.normalized());
    set_leg(s, left, 0.12, 0.25);
  }
  const double twist = 0.35 * (eR - eL);
  s.local[Spine] = rot(V3(0, 0.5 * twist, 0));
  s.local[Chest] = rot(V3(0, 0.5 * twist, 0));
  s.local[Neck] = rot(V3(0, -0.8 * twist, 0));
  return s;
}

Spec knees(double t) {
  Spec s;
  const double T = 1.3, ph = 2 * kPi * t / T;
  const double lL = std::pow(std::max(0.0, std::sin(ph)), 1.5), lR = std::pow(std::max(0.0, -std::sin(ph)), 1.5);
  set_leg(s, true, 85.0 * kPi / 180 * lL, 100.0 * kPi / 180 * lL);
  set_leg(s, false, 85.0 * kPi / 180 * lR, 100.0 * kPi / 180 * lR);
  for (bool left : {true, false}) {
    const double b = 0.6 * (left ? lR - lL : lL - lR);
    const V3 up = sagittal(b, 0.35);
    set_arm(s, left, up, flexed(up, 1.2));
  }
  return s;
}

Spec running_on_spot(double t) {
  Spec s;
  const double T = 0.7, ph = 2 * kPi * t / T;
  const double lL = std::max(0.0, std::sin(ph)), lR = std::max(0.0, -std::sin(ph));
  set_leg(s, true, 1.0 * lL, 0.25 + 1.5 * lL);
  set_leg(s, false, 1.0 * lR, 0.25 + 1.5 * lR);
  for (bool left : {true, false}) {
    const double b = 0.6 * (left ? -std::sin(ph) : std::sin(ph));
    const V3 up = sagittal(b, 0.25);
    set_arm(s, left, up, flexed(up, 1.5));
  }
  s.hop = 0.03 * std::pow(std::cos(ph), 2);
  return s;
}

Spec shake_arms(double t) {
  Spec s;
  const double ph = 2 * kPi * 3.2 * t;
  for (bool left : {true, false}) {
    const double p = ph + (left ? 0.0 : 0.5 * kPi);
    const V3 up = V3(0.3 + 0.06 * std::sin(p), -0.95, 0.1 + 0.08 * std::sin(p + 0.5)).normalized();
    const V3 fore = flexed(up, 0.5 + 0.35 * std::sin(p + 1.0));
    set_arm(s, left, up, fore, flexed(fore, 0.5 * std::sin(p + 2.0)));
    const double k = 0.15 + 0.1 * std::sin(2 * kPi * 1.6 * t);
    set_leg(s, left, 0.5 * k, k);
  }
  return s;
}

Spec chicken_wings(double t) {
  Spec s;
  const double e = smooth01(t, 0.8);
  for (bool left : {true, false}) {
    set_arm(s, left, frontal((-75.0 + 40.0 * e) * kPi / 180, -0.15), V3(-0.25, 0.55, 0.6));
    set_leg(s, left, 0.05, 0.1);
  }
  return s;
}

Spec one_leg_jump(double t) {
  Spec s;
  const double T = 0.75, u = t / T - std::floor(t / T);
  double k = 0.1;
  if (u < 0.5) s.hop = 4 * 0.07 * (u / 0.5) * (1 - u / 0.5);
  else k = 0.1 + 0.35 * std::sin(kPi * (u - 0.5) / 0.5);
  set_leg(s, true, 0.5 * k, k);
  set_leg(s, false, 0.25, 1.6);
  for (bool left : {true, false}) {
    const double w = 0.1 * std::sin(2 * kPi * u);
    set_arm(s, left, V3(0.8, -0.55 + w, 0.1), V3(0.85, -0.4 + w, 0.35));
  }
  return s;
}

Spec hips(double t) {
  Spec s;
  const double T = 1.1, ph = 2 * kPi * t / T;
  const V3 tilt(0.08 * std::sin(ph), 0.0, -0.08 * std::cos(ph));
  s.local[Pelvis] = rot(tilt);
  s.local[Spine] = rot(-0.6 * tilt);
  s.local[Chest] = rot(-0.4 * tilt);
  s.root_offset = V3(0.045 * std::cos(ph), -0.03, 0.045 * std::sin(ph));
  s.floor = false;
  const M3 R0 = rot(tilt);
  const V3 J0 = rig().joint(Pelvis);
  for (bool left : {true, false}) {
    const int hip = left ? LHip : RHip;
    plant_leg(s, left, R0 * (rig().joint(hip) - J0) + J0 + s.root_offset);
    set_arm(s, left, V3(0.45, -0.88, 0.05), V3(0.3, -0.9, 0.3));
  }
  return s;
}

struct MotionDef {
  Spec (*fn)(double);
  double duration;
};
const std::map<std::string, MotionDef>& motion_table() {
  static const std::map<std::string, MotionDef> t = {
      {"jumping_jacks", {jumping_jacks, 2.4}}, {"punching", {punching, 2.4}},         {"knees", {knees, 2.6}},
      {"running_on_spot", {running_on_spot, 2.1}}, {"shake_arms", {shake_arms, 2.0}}, {"chicken_wings", {chicken_wings, 2.4}},
      {"one_leg_jump", {one_leg_jump, 2.0}},   {"hips", {hips, 2.2}}};
  return t;
}

// Local rotations from a spec (aims resolved down the chain).
JointArray local_rotations(const Spec& s) {
  JointArray r(NJ, 3);
  std::array<M3, NJ> global;
  const auto& parents = joint_parents();
  for (int j = 0; j < NJ; ++j) {
    const M3 Gp = parents[j] < 0 ? M3::Identity() : global[parents[j]];
    const M3 L = s.aim[j] ? rotation_between(rig().dir[j], Gp.transpose() * *s.aim[j]) : s.local[j];
    global[j] = Gp * L;
    r.row(j) = log_map(L).transpose();
  }
  return r;
}

}  // namespace

const std::vector<std::string>& mannequin_motion_names() {
  static const std::vector<std::string> n = {"jumping_jacks", "punching",      "knees",        "running_on_spot",
                                             "shake_arms",    "chicken_wings", "one_leg_jump", "hips"};
  return n;
}

std::vector<std::string> mannequin_motion_split(const std::string& split) {
  if (split == "train") return {"jumping_jacks", "punching", "knees", "running_on_spot", "hips"};
  if (split == "test") return {"shake_arms", "chicken_wings", "one_leg_jump"};
  throw InputError("mannequin: no motion split named '" + split + "' (train, test)");
}

double mannequin_motion_duration(const std::string& name) {
  auto it = motion_table().find(name);
  if (it == motion_table().end()) throw InputError("mannequin: no motion named '" + name + "'");
  return it->second.duration;
}

Motion mannequin_motion(const BodyModel& model, const std::string& name, double fps, int frames) {
  auto it = motion_table().find(name);
  if (it == motion_table().end()) throw InputError("mannequin: no motion named '" + name + "'");
  if (model.skeleton.names != joint_names()) throw InputError(model.name + ": not a mannequin skeleton");
  if (!(fps > 0)) throw InputError("mannequin: fps must be positive");
  const int n = frames > 0 ? frames : std::max(1, static_cast<int>(std::lround(it->second.duration * fps)));
  Motion m;
  m.name = name;
  m.fps = fps;
  const double floor = model.rest.V.col(1).minCoeff();
  for (int i = 0; i < n; ++i) {
    const Spec s = it->second.fn(i / fps);
    Pose p;
    p.rotations = local_rotations(s);
    p.translation = s.root_offset;
    if (s.floor) {
      const auto G = global_transforms(model.skeleton.parents, model.skeleton.rest_joints, p);
      const Vertices V = skin(model.rest.V, model.weights, G);
      p.translation.y() += floor - V.col(1).minCoeff() + s.hop;
    }
    m.frames.push_back(std::move(p));
  }
  return m;
}

}  // namespace baresa::synth
