#include <doctest/doctest.h>

#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/error.hpp>
#include <baresa/synth/makehuman.hpp>
#include <baresa/synth/pose_sampler.hpp>
#include <baresa/synth/self_intersection.hpp>
#include <Eigen/Geometry>
#include <cmath>
#include <set>

#include "test_support.hpp"

using namespace baresa;
using namespace baresa::synth;

namespace {

constexpr double kDeg = M_PI / 180.0;
using Vec = Eigen::Vector3d;

const PoseSampler& sampler() {
  static const PoseSampler s = PoseSampler::open(test::makehuman_dir());
  return s;
}

double angle_between(const Vec& a, const Vec& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Anatomical angles measured on the posed skeleton alone (global transforms and posed joint
// positions), independently of how the sampler builds its rotations: the table of
// design/JOINT_LIMITS.md is checked against these. Degrees.
struct Measured {
  double elbow[2], knee[2];
  double hip_sagittal[2], hip_frontal[2];
  double shoulder_extension[2], shoulder_adduction[2];
  double spine_flexion, spine_lateral, spine_twist;
  double neck_flexion, neck_lateral, neck_twist;
  double ankle[2];
};

// Flexion (about X), lateral bend (about Z) and twist (about Y) of a relative rotation, as the
// sagittal and frontal angles of its up axis and the swing-twist twist about Y.
void trunk_angles(const Eigen::Matrix3d& R, double& flex, double& lat, double& twist) {
  const Vec up = R * Vec::UnitY();
  flex = std::atan2(up.z(), up.y()) / kDeg;
  lat = std::asin(std::clamp(-up.x(), -1.0, 1.0)) / kDeg;
  const Eigen::Quaterniond q(R);
  twist = 2 * std::atan2(q.y(), q.w()) / kDeg;
  if (twist > 180) twist -= 360;
  if (twist < -180) twist += 360;
}

Measured measure(const BodyModel& m, const Pose& p) {
  const Skeleton& sk = m.skeleton;
  const auto G = global_transforms(sk.parents, sk.rest_joints, p);
  const JointArray J = posed_joints(G, sk.rest_joints);
  auto at = [&](const std::string& n) { return Vec(J.row(sk.index(n)).transpose()); };
  auto A = [&](const std::string& n) { return G[sk.index(n)].A; };
  Measured r{};
  for (int s = 0; s < 2; ++s) {
    const std::string L = s == 0 ? "Left" : "Right";
    const double side = s == 0 ? 1.0 : -1.0;
    const Vec upper = at(L + "ForeArm") - at(L + "Arm"), fore = at(L + "Hand") - at(L + "ForeArm");
    r.elbow[s] = angle_between(upper, fore) / kDeg;
    const Vec thigh = at(L + "Leg") - at(L + "UpLeg"), shank = at(L + "Foot") - at(L + "Leg");
    r.knee[s] = angle_between(thigh, shank) / kDeg;
    const Vec t = (A("Hips").transpose() * thigh).normalized();
    r.hip_sagittal[s] = std::atan2(t.z(), -t.y()) / kDeg;
    r.hip_frontal[s] = std::asin(std::clamp(side * t.x(), -1.0, 1.0)) / kDeg;
    const Vec a = (A("Spine1").transpose() * upper).normalized();
    // How far the arm points behind the frontal plane (extension 60°; horizontal abduction
    // 45° at 90° elevation) and across the sagittal plane of its shoulder (adduction 30°).
    r.shoulder_extension[s] = std::asin(std::clamp(-a.z(), -1.0, 1.0)) / kDeg;
    r.shoulder_adduction[s] = std::asin(std::clamp(-side * a.x(), -1.0, 1.0)) / kDeg;
    // Ankle: the foot's turn in the shank's frame against the rest, in the sagittal plane.
    const Vec f0 = (sk.rest_joints.row(sk.index(L + "ToeBase")) - sk.rest_joints.row(sk.index(L + "Foot"))).transpose();
    const Vec f = A(L + "Leg").transpose() * (at(L + "ToeBase") - at(L + "Foot"));
    r.ankle[s] = (std::atan2(f.y(), f.z()) - std::atan2(f0.y(), f0.z())) / kDeg;
  }
  trunk_angles(A("Hips").transpose() * A("Spine1"), r.spine_flexion, r.spine_lateral, r.spine_twist);
  trunk_angles(A("Spine1").transpose() * A("Neck1"), r.neck_flexion, r.neck_lateral, r.neck_twist);
  return r;
}

// The table's ranges (degrees) with the tolerance of a per-plane measurement of combined motions.
constexpr double kTol = 5.0;
bool within(double v, double lo, double hi) { return std::isnan(v) || (v >= lo - kTol && v <= hi + kTol); }

void check_table(const Measured& m) {
  for (int s = 0; s < 2; ++s) {
    CHECK(within(m.elbow[s], 0, 150));
    CHECK(within(m.knee[s], 0, 135));
    CHECK(within(m.hip_sagittal[s], -30, 120));
    CHECK(within(m.hip_frontal[s], -30, 45));
    CHECK(within(m.shoulder_extension[s], -90, 60));
    CHECK(within(m.shoulder_adduction[s], -90, 30));
    CHECK(within(m.ankle[s], -50, 20));
  }
  CHECK(within(m.spine_flexion, -25, 80));
  CHECK(within(m.spine_lateral, -35, 35));
  CHECK(within(m.spine_twist, -45, 45));
  CHECK(within(m.neck_flexion, -45, 45));
  CHECK(within(m.neck_lateral, -45, 45));
  CHECK(within(m.neck_twist, -60, 60));
}

}  // namespace

TEST_CASE("triangle intersection: crossing, separated and touching triangles (closed forms)") {
  const Vec a0(0, 0, 0), a1(1, 0, 0), a2(0, 1, 0);
  // A triangle standing through the interior of the first.
  CHECK(triangles_intersect(a0, a1, a2, Vec(0.2, 0.2, -1), Vec(0.3, 0.2, 1), Vec(0.2, 0.3, 1)));
  // The same lifted above the plane: no contact.
  CHECK_FALSE(triangles_intersect(a0, a1, a2, Vec(0.2, 0.2, 0.1), Vec(0.3, 0.2, 1), Vec(0.2, 0.3, 1)));
  // Crossing the plane beside the triangle (outside the hypotenuse x + y = 1).
  CHECK_FALSE(triangles_intersect(a0, a1, a2, Vec(0.8, 0.8, -1), Vec(0.9, 0.8, 1), Vec(0.8, 0.9, 1)));
  // Interlocked like chain links: neither contains a vertex of the other, edges cross.
  CHECK(triangles_intersect(a0, a1, a2, Vec(0.25, -0.5, 0.5), Vec(0.25, 0.5, -0.5), Vec(0.25, 0.5, 0.5)));
  // Touching at one vertex lying on the other's interior.
  CHECK(triangles_intersect(a0, a1, a2, Vec(0.25, 0.25, 0), Vec(0.3, 0.2, 1), Vec(0.2, 0.3, 1)));
  CHECK(segment_meets_triangle(Vec(0.1, 0.1, -1), Vec(0.1, 0.1, 1), a0, a1, a2));
  CHECK_FALSE(segment_meets_triangle(Vec(0.1, 0.1, 0.5), Vec(0.1, 0.1, 1), a0, a1, a2));
}

TEST_CASE("self-intersection: the hierarchy finds what testing every pair finds") {
  if (!test::have_makehuman()) return;
  const PoseSampler& s = sampler();
  DeterministicRandom rng(3);
  for (int k = 0; k < 3; ++k) {
    const Pose p = s.to_pose(s.sample_angles(rng));
    const Mesh m = pose_body(s.body(), Eigen::VectorXd::Zero(s.body().num_shapes()), p).mesh;
    CHECK(s.self_intersection().count(m.V) == s.self_intersection().count_all_pairs(m.V));
  }
}

TEST_CASE("pose sampler: a planted intersecting pose is rejected, the rest pose is not") {
  if (!test::have_makehuman()) return;
  const PoseSampler& s = sampler();
  const int n = static_cast<int>(pose_dofs().size());
  CHECK(s.intersections(rest_pose(s.body().num_joints())) == 0);
  // (The anatomical neutral itself, arms straight down, puts the thick A-pose arms into the
  // hips on this mesh: the sampler's poses hold the arms a little away from the body.)
  // Crossed thighs: both hips adducted 30° (each within its range), the knees through each other.
  Eigen::VectorXd crossed = Eigen::VectorXd::Zero(n);
  crossed[pose_dof("left_hip_abduction")] = -30 * kDeg;
  crossed[pose_dof("right_hip_abduction")] = -30 * kDeg;
  CHECK(s.intersections(s.to_pose(crossed)) > 0);
  // A forearm through the chest: the arm raised forwards, swung across and the elbow folded.
  Eigen::VectorXd hand_in_chest = Eigen::VectorXd::Zero(n);
  hand_in_chest[pose_dof("left_shoulder_flexion")] = 40 * kDeg;
  hand_in_chest[pose_dof("left_shoulder_abduction")] = -100 * kDeg;
  hand_in_chest[pose_dof("left_elbow_flexion")] = 60 * kDeg;
  CHECK(s.intersections(s.to_pose(hand_in_chest)) > 0);
  // Sampled poses never intersect (checked by testing every pair, not the hierarchy).
  int retried = 0;
  for (std::uint64_t i = 0; i < 12; ++i) {
    const SampledPose sp = s.sample(pose_stream(99, i));
    const Mesh m = pose_body(s.body(), Eigen::VectorXd::Zero(s.body().num_shapes()), sp.pose).mesh;
    CHECK(s.self_intersection().count_all_pairs(m.V) == 0);
    retried += sp.tries > 1;
  }
  MESSAGE("poses drawn again after an intersection: " << retried << " of 12");
}

TEST_CASE("pose sampler: sampled joint angles lie within the table of joint limits, measured on the skeleton") {
  if (!test::have_makehuman()) return;
  const PoseSampler& s = sampler();
  DeterministicRandom rng(17);
  double max_elbow = 0, max_knee = 0, max_hip = 0, max_spine = 0;
  for (int k = 0; k < 400; ++k) {
    const Eigen::VectorXd a = s.sample_angles(rng);
    for (std::size_t i = 0; i < pose_dofs().size(); ++i) {
      CHECK(a[i] >= pose_dofs()[i].lo - 1e-12);
      CHECK(a[i] <= pose_dofs()[i].hi + 1e-12);
    }
    const Measured m = measure(s.body(), s.to_pose(a));
    check_table(m);
    max_elbow = std::max({max_elbow, m.elbow[0], m.elbow[1]});
    max_knee = std::max({max_knee, m.knee[0], m.knee[1]});
    max_hip = std::max({max_hip, m.hip_sagittal[0], m.hip_sagittal[1]});
    max_spine = std::max(max_spine, m.spine_flexion);
  }
  // The ranges are used, not only their middle.
  CHECK(max_elbow > 120);
  CHECK(max_knee > 110);
  CHECK(max_hip > 90);
  CHECK(max_spine > 50);
  // The zero angles are the anatomical neutral: straight limbs, arms down, thighs vertical.
  const Measured neutral = measure(s.body(), s.to_pose(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(pose_dofs().size()))));
  for (int side = 0; side < 2; ++side) {
    CHECK(neutral.elbow[side] < 1e-4);
    CHECK(std::abs(neutral.hip_sagittal[side]) < 1e-6);
    CHECK(std::abs(neutral.hip_frontal[side]) < 1e-6);
  }
}

TEST_CASE("pose sampler: random motions are smooth (bounded angular acceleration), grounded and within the limits") {
  if (!test::have_makehuman()) return;
  const PoseSampler& s = sampler();
  const Motion mo = s.motion(motion_stream(5, 0), "m", 4);
  CHECK(mo.fps == 60.0);
  REQUIRE(mo.num_frames() > 60);
  const BodyModel& b = s.body();
  const double floor_y = b.output_mesh(b.rest.V).V.col(1).minCoeff();
  double worst_acc = 0, worst_speed = 0;
  const int nJ = b.num_joints();
  std::vector<Vec> w_prev(static_cast<std::size_t>(nJ), Vec::Zero());
  for (int f = 0; f + 1 < mo.num_frames(); ++f) {
    for (int j = 0; j < nJ; ++j) {
      const Eigen::Matrix3d R0 = rodrigues(mo.frames[f].rotations.row(j).transpose());
      const Eigen::Matrix3d R1 = rodrigues(mo.frames[f + 1].rotations.row(j).transpose());
      const Eigen::AngleAxisd d(R0.transpose() * R1);
      const Vec w = d.angle() * d.axis() * mo.fps;  // rad/s
      worst_speed = std::max(worst_speed, w.norm());
      if (f > 0) worst_acc = std::max(worst_acc, (w - w_prev[j]).norm() * mo.fps);
      w_prev[j] = w;
    }
    if (f % 20 == 0) {
      check_table(measure(b, mo.frames[f]));
      const Mesh m = pose_body(b, Eigen::VectorXd::Zero(b.num_shapes()), mo.frames[f]).mesh;
      CHECK(std::abs(m.V.col(1).minCoeff() - floor_y) < 1e-7);
    }
  }
  MESSAGE("max joint speed " << worst_speed << " rad/s, max angular acceleration " << worst_acc << " rad/s^2");
  // Key poses 0.6-1.4 s apart joined by C1 cubics: |a| <= 6 Δ / h² for a swing Δ <= 4.2 rad
  // (shoulder -60..180°) and h >= 0.6 s gives 70 rad/s²; a corner (linear interpolation
  // between keys) would jump the speed by up to ~14 rad/s in one frame, 840 rad/s².
  CHECK(worst_acc < 80);
  CHECK(worst_speed > 0.5);  // it moves
  // Rotation vectors are unwrapped in time like the shared motions.
  for (int f = 0; f + 1 < mo.num_frames(); ++f)
    CHECK((mo.frames[f + 1].rotations - mo.frames[f].rotations).rowwise().norm().maxCoeff() < 0.5);
}

TEST_CASE("pose sampler: a seed gives the same poses and motions, other seeds others; pose and motion streams are disjoint") {
  if (!test::have_makehuman()) return;
  const PoseSampler& s = sampler();
  const PoseSampler other = PoseSampler::open(test::makehuman_dir());
  const SampledPose a = s.sample(pose_stream(7001, 3)), b = other.sample(pose_stream(7001, 3));
  CHECK(a.angles == b.angles);
  CHECK(a.pose.rotations == b.pose.rotations);
  CHECK(a.pose.translation == b.pose.translation);
  CHECK(a.description == b.description);
  CHECK(s.sample(pose_stream(7001, 4)).angles != a.angles);
  CHECK(s.sample(pose_stream(7002, 3)).angles != a.angles);
  const auto m1 = s.motions(11, 2), m2 = other.motions(11, 2);
  REQUIRE(m1.size() == 2);
  CHECK(m1[0].name == "random_s11_000");
  CHECK(m1[1].name == "random_s11_001");
  for (int i = 0; i < 2; ++i) {
    REQUIRE(m1[i].num_frames() == m2[i].num_frames());
    for (int f = 0; f < m1[i].num_frames(); ++f) CHECK(m1[i].frames[f].rotations == m2[i].frames[f].rotations);
  }
  CHECK(m1[0].frames.back().rotations != m1[1].frames.back().rotations);
  std::set<std::uint64_t> poses;
  for (std::uint64_t seed = 0; seed < 64; ++seed)
    for (std::uint64_t i = 0; i < 64; ++i) poses.insert(pose_stream(seed, i));
  CHECK(poses.size() == 64 * 64);
  for (std::uint64_t seed = 0; seed < 64; ++seed)
    for (std::uint64_t i = 0; i < 64; ++i) CHECK(poses.count(motion_stream(seed, i)) == 0);
  CHECK_THROWS_AS(pose_dof("left_elbow_extension"), InputError);
}
