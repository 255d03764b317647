#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/error.hpp>
#include <baresa/synth/makehuman.hpp>
#include <baresa/synth/pose_sampler.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace baresa::synth {

namespace {

constexpr double kDeg = M_PI / 180.0;

using Vec = Eigen::Vector3d;
using Mat = Eigen::Matrix3d;

Mat rot(const Vec& axis, double angle) { return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix(); }
// exp of a rotation vector.
Mat expmap(const Vec& r) { return rodrigues(r); }

const char* kSides[2] = {"left", "right"};

std::vector<PoseDof> make_dofs() {
  auto d = [](const std::string& n, double lo, double hi) { return PoseDof{n, lo * kDeg, hi * kDeg}; };
  std::vector<PoseDof> v = {
      d("root_pitch", -10, 60),              // forward lean of the whole body at the hips
      d("spine_flexion", -25, 80),           // thoracolumbar, - = extension
      d("spine_lateral_flexion", -35, 35),   // + = to the body's right
      d("spine_rotation", -45, 45),          // + = to the body's left
      d("neck_flexion", -45, 45),
      d("neck_lateral_flexion", -45, 45),
      d("neck_rotation", -60, 60),
  };
  for (const char* s : kSides) {
    const std::string p = std::string(s) + "_";
    v.push_back(d(p + "shoulder_flexion", -60, 180));   // - = extension
    v.push_back(d(p + "shoulder_abduction", -30, 180)); // - = adduction across the front of the body
    v.push_back(d(p + "shoulder_rotation", -90, 70));   // + = medial, - = lateral
    v.push_back(d(p + "elbow_flexion", 0, 150));
    v.push_back(d(p + "forearm_pronation", -80, 80));   // - = supination
    v.push_back(d(p + "wrist_flexion", -70, 80));       // - = extension
    v.push_back(d(p + "wrist_deviation", -30, 20));     // + = radial, - = ulnar
    v.push_back(d(p + "hip_flexion", -30, 120));        // - = extension
    v.push_back(d(p + "hip_abduction", -30, 45));       // - = adduction
    v.push_back(d(p + "hip_rotation", -45, 45));        // + = medial
    v.push_back(d(p + "knee_flexion", 0, 135));
    v.push_back(d(p + "ankle_dorsiflexion", -50, 20));  // - = plantarflexion
    v.push_back(d(p + "ankle_inversion", -15, 35));     // - = eversion
    v.push_back(d(p + "toe_extension", -30, 70));       // - = flexion
  }
  return v;
}

enum Dof {
  RootPitch, SpineFlex, SpineLat, SpineRot, NeckFlex, NeckLat, NeckRot, SideBase,
};
enum SideDof {
  ShFlex, ShAbd, ShRot, Elbow, Pron, WristFlex, WristDev, HipFlex, HipAbd, HipRot, Knee, Ankle, Inv, Toe, PerSide
};
int side_dof(int side, int k) { return SideBase + side * PerSide + k; }

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Rotation vector of R closest to `previous` among the equivalent (θ + 2πm) k, m integer
// (the shared motions' unwrapping in time).
Vec unwrapped(const Mat& R, const Vec& previous) {
  const Eigen::AngleAxisd aa(R);
  if (aa.angle() < 1e-12) return Vec::Zero();
  Vec best = aa.angle() * aa.axis();
  for (int m = -2; m <= 2; ++m) {
    const Vec c = (aa.angle() + 2 * M_PI * m) * aa.axis();
    if ((c - previous).norm() < (best - previous).norm()) best = c;
  }
  return best;
}

// Monotone cubic Hermite interpolation (Fritsch-Carlson) of y over knots t, zero slope at the ends.
struct Pchip {
  std::vector<double> t, y, m;
  Pchip(std::vector<double> tt, std::vector<double> yy) : t(std::move(tt)), y(std::move(yy)), m(t.size(), 0.0) {
    const std::size_t n = t.size();
    for (std::size_t k = 1; k + 1 < n; ++k) {
      const double h0 = t[k] - t[k - 1], h1 = t[k + 1] - t[k];
      const double d0 = (y[k] - y[k - 1]) / h0, d1 = (y[k + 1] - y[k]) / h1;
      if (d0 * d1 <= 0) continue;
      const double w1 = 2 * h1 + h0, w2 = h1 + 2 * h0;
      m[k] = (w1 + w2) / (w1 / d0 + w2 / d1);
    }
  }
  double operator()(double x) const {
    std::size_t k = 0;
    while (k + 2 < t.size() && x > t[k + 1]) ++k;
    const double h = t[k + 1] - t[k], s = std::clamp((x - t[k]) / h, 0.0, 1.0);
    const double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * y[k] + (s3 - 2 * s2 + s) * h * m[k] + (-2 * s3 + 3 * s2) * y[k + 1] +
           (s3 - s2) * h * m[k + 1];
  }
};

}  // namespace

const std::vector<PoseDof>& pose_dofs() {
  static const std::vector<PoseDof> dofs = make_dofs();
  return dofs;
}

int pose_dof(const std::string& name) {
  const auto& d = pose_dofs();
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d[i].name == name) return static_cast<int>(i);
  throw InputError("pose sampler: no degree of freedom named '" + name + "'");
}

std::uint64_t pose_stream(std::uint64_t seed, std::uint64_t index) {
  return splitmix64((seed << 25) + 2 * (index & ((1ULL << 24) - 1)) + 1);
}
std::uint64_t motion_stream(std::uint64_t seed, std::uint64_t index) {
  return splitmix64((seed << 25) + 2 * (index & ((1ULL << 24) - 1)));
}

// The rig's joints and the frames of the anatomical angles, from the rest joints.
struct PoseSampler::Frames {
  int joints = 0;
  int hips, lower_back, spine, spine1, neck, neck1;
  struct Side {
    int clavicle, arm, forearm, hand, upleg, leg, foot, toe;
    Mat arm_neutral, thigh_neutral;  // rest bone direction -> vertical (minimal rotation)
    Vec elbow_axis, deviation_axis, forearm_axis;
    double elbow_rest = 0, knee_rest = 0;
    double sign = 1;  // +1 left (+X), -1 right
  } side[2];
};

PoseSampler::PoseSampler(BodyModel body, PoseSamplerOptions options) : body_(std::move(body)), options_(options) {
  const Skeleton& sk = body_.skeleton;
  auto F = std::make_shared<Frames>();
  F->joints = sk.num_joints();
  F->hips = sk.index("Hips"), F->lower_back = sk.index("LowerBack"), F->spine = sk.index("Spine");
  F->spine1 = sk.index("Spine1"), F->neck = sk.index("Neck"), F->neck1 = sk.index("Neck1");
  const JointArray& J = sk.rest_joints;
  auto at = [&](int j) { return Vec(J.row(j).transpose()); };
  const Vec down(0, -1, 0);
  for (int s = 0; s < 2; ++s) {
    const std::string L = s == 0 ? "Left" : "Right";
    Frames::Side& d = F->side[s];
    d.sign = s == 0 ? 1.0 : -1.0;
    d.clavicle = sk.index(L + "Shoulder"), d.arm = sk.index(L + "Arm"), d.forearm = sk.index(L + "ForeArm");
    d.hand = sk.index(L + "Hand"), d.upleg = sk.index(L + "UpLeg"), d.leg = sk.index(L + "Leg");
    d.foot = sk.index(L + "Foot"), d.toe = sk.index(L + "ToeBase");
    const int finger = sk.index(L + "FingerBase"), thumb = sk.index(s == 0 ? "LThumb" : "RThumb");
    const Vec u = (at(d.forearm) - at(d.arm)).normalized(), f = (at(d.hand) - at(d.forearm)).normalized();
    const Vec h = (at(finger) - at(d.hand)).normalized();
    d.arm_neutral = Eigen::Quaterniond::FromTwoVectors(u, down).toRotationMatrix();
    d.elbow_axis = u.cross(f).normalized();  // a positive turn about it opens the angle (u, f)
    d.elbow_rest = std::acos(std::clamp(u.dot(f), -1.0, 1.0));
    d.forearm_axis = f;
    Vec t = at(thumb) - at(d.hand);
    t -= t.dot(h) * h;
    d.deviation_axis = f.cross(d.elbow_axis).normalized();
    if (d.deviation_axis.cross(h).dot(t) < 0) d.deviation_axis = -d.deviation_axis;  // + towards the thumb
    const Vec th = (at(d.leg) - at(d.upleg)).normalized(), sh = (at(d.foot) - at(d.leg)).normalized();
    d.thigh_neutral = Eigen::Quaterniond::FromTwoVectors(th, down).toRotationMatrix();
    d.knee_rest = std::acos(std::clamp(th.dot(sh), -1.0, 1.0));
  }
  frames_ = F;

  // Body parts of the collision mesh: the segment of each output vertex's largest weight.
  const std::vector<std::vector<std::string>> parts = {
      {"Hips", "LHipJoint", "RHipJoint", "LowerBack", "Spine", "Spine1", "LeftShoulder", "RightShoulder"},
      {"Neck", "Neck1", "Head"},
      {"LeftArm"}, {"LeftForeArm"}, {"LeftHand", "LeftFingerBase", "LeftHandFinger1", "LThumb"},
      {"RightArm"}, {"RightForeArm"}, {"RightHand", "RightFingerBase", "RightHandFinger1", "RThumb"},
      {"LeftUpLeg"}, {"LeftLeg"}, {"LeftFoot", "LeftToeBase"},
      {"RightUpLeg"}, {"RightLeg"}, {"RightFoot", "RightToeBase"}};
  std::vector<int> joint_part(static_cast<std::size_t>(sk.num_joints()), 0);
  for (std::size_t p = 0; p < parts.size(); ++p)
    for (const auto& n : parts[p]) joint_part[sk.index(n)] = static_cast<int>(p);
  const int P = static_cast<int>(parts.size());
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> adj = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(P, P, false);
  auto link = [&](int a, int b) { adj(a, b) = adj(b, a) = true; };
  link(0, 1);
  for (int base : {2, 5}) link(0, base), link(base, base + 1), link(base + 1, base + 2);
  for (int base : {8, 11}) link(0, base), link(base, base + 1), link(base + 1, base + 2);
  const Eigen::MatrixXd W = Eigen::MatrixXd(body_.weights);  // nV x nJ (template)
  Eigen::MatrixXd Wout;
  if (body_.output) {
    const SurfaceBinding& b = *body_.output;
    Wout.resize(b.faces.size(), W.cols());
    for (Eigen::Index i = 0; i < b.faces.size(); ++i) {
      Wout.row(i).setZero();
      for (int k = 0; k < 3; ++k) Wout.row(i) += b.bary(i, k) * W.row(body_.rest.F(b.faces[i], k));
    }
  } else {
    Wout = W;
  }
  std::vector<int> vertex_part(static_cast<std::size_t>(Wout.rows()));
  for (Eigen::Index i = 0; i < Wout.rows(); ++i) {
    Eigen::Index j;
    Wout.row(i).maxCoeff(&j);
    vertex_part[i] = joint_part[j];
  }
  collision_ = std::make_shared<SelfIntersection>(body_.output_faces(), std::move(vertex_part), adj);
  floor_y_ = body_.output_mesh(body_.rest.V).V.col(1).minCoeff();
}

PoseSampler PoseSampler::open(const std::string& dir, PoseSamplerOptions options) {
  return PoseSampler(load_makehuman(dir, true), options);
}

Pose PoseSampler::to_pose(const Eigen::VectorXd& a) const {
  const int n = static_cast<int>(pose_dofs().size());
  if (a.size() != n) throw InputError("pose sampler: " + std::to_string(a.size()) + " angles, expected " + std::to_string(n));
  const Frames& F = *frames_;
  std::vector<Mat> R(static_cast<std::size_t>(F.joints), Mat::Identity());
  const Vec X = Vec::UnitX(), Y = Vec::UnitY(), Z = Vec::UnitZ();
  R[F.hips] = rot(X, a[RootPitch]);
  for (int j : {F.lower_back, F.spine, F.spine1})
    R[j] = expmap((a[SpineFlex] * X + a[SpineLat] * Z) / 3.0) * rot(Y, a[SpineRot] / 3.0);
  for (int j : {F.neck, F.neck1}) R[j] = expmap((a[NeckFlex] * X + a[NeckLat] * Z) / 2.0) * rot(Y, a[NeckRot] / 2.0);
  for (int s = 0; s < 2; ++s) {
    const Frames::Side& d = F.side[s];
    auto v = [&](int k) { return a[side_dof(s, k)]; };
    // Shoulder complex: swing s = -flexion X + abduction (±Z), twist about the neutral arm
    // (medial rotation turns the front of the arm towards the midline), clavicle rhythm.
    const Vec swing = -v(ShFlex) * X + d.sign * v(ShAbd) * Z;
    const double elevation = swing.norm();
    const double clavicle = 20 * kDeg * std::clamp((elevation - 30 * kDeg) / (150 * kDeg), 0.0, 1.0);
    const Vec axis = elevation > 1e-12 ? Vec(swing / elevation) : X;
    R[d.clavicle] = rot(axis, clavicle);
    R[d.arm] = rot(axis, elevation - clavicle) * rot(Y, -d.sign * v(ShRot)) * d.arm_neutral;
    R[d.forearm] = rot(d.elbow_axis, v(Elbow) - d.elbow_rest);
    R[d.hand] = rot(d.forearm_axis, d.sign * v(Pron)) * rot(d.elbow_axis, v(WristFlex)) * rot(d.deviation_axis, v(WristDev));
    const Vec hip = -v(HipFlex) * X + d.sign * v(HipAbd) * Z;
    R[d.upleg] = expmap(hip) * rot(Y, -d.sign * v(HipRot)) * d.thigh_neutral;
    R[d.leg] = rot(X, v(Knee) - d.knee_rest);
    R[d.foot] = rot(X, -v(Ankle)) * rot(Z, -d.sign * v(Inv));
    R[d.toe] = rot(X, -v(Toe));
  }
  Pose p = rest_pose(F.joints);
  for (int j = 0; j < F.joints; ++j) {
    const Eigen::AngleAxisd aa(R[j]);
    p.rotations.row(j) = (aa.angle() * aa.axis()).transpose();
  }
  return p;
}

Eigen::VectorXd PoseSampler::sample_angles(DeterministicRandom& rng) const {
  const auto& dofs = pose_dofs();
  const double amp = 0.25 + 0.75 * rng.uniform();
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * rng.uniform(); };
  Eigen::VectorXd a(static_cast<Eigen::Index>(dofs.size()));
  for (std::size_t i = 0; i < dofs.size(); ++i) a[i] = amp * u(dofs[i].lo, dofs[i].hi);
  const bool squat = rng.uniform() < 0.125;
  // The trunk leans at the hips in about a third of the poses; the hips flex with it.
  a[RootPitch] = rng.uniform() < 0.35 ? amp * u(0, 60 * kDeg) : amp * u(-10 * kDeg, 10 * kDeg);
  if (squat) {
    const double k = u(60, 130) * kDeg;
    a[RootPitch] = u(10, 40) * kDeg;
    for (int s = 0; s < 2; ++s) {
      a[side_dof(s, Knee)] = std::clamp(k + u(-10, 10) * kDeg, 0.0, 135 * kDeg);
      a[side_dof(s, HipFlex)] = 0.75 * a[side_dof(s, Knee)] + a[RootPitch];
      a[side_dof(s, Ankle)] = std::min(20 * kDeg, a[side_dof(s, Knee)] / 5);
      a[side_dof(s, HipAbd)] = u(0, 25) * kDeg;
    }
  } else {
    for (int s = 0; s < 2; ++s) a[side_dof(s, HipFlex)] += a[RootPitch];
  }
  auto clamp_dof = [&](int i) { a[i] = std::clamp(a[i], dofs[i].lo, dofs[i].hi); };
  for (int s = 0; s < 2; ++s) {
    // Swings inside the ellipse of their limits (one quadrant per sign pair).
    auto ellipse = [&](int fi, int bi) {
      clamp_dof(fi), clamp_dof(bi);
      const double F = a[fi] >= 0 ? dofs[fi].hi : -dofs[fi].lo, B = a[bi] >= 0 ? dofs[bi].hi : -dofs[bi].lo;
      const double e = std::hypot(a[fi] / F, a[bi] / B);
      if (e > 1) a[fi] /= e, a[bi] /= e;
    };
    ellipse(side_dof(s, ShFlex), side_dof(s, ShAbd));
    ellipse(side_dof(s, HipFlex), side_dof(s, HipAbd));
    // Hamstrings: a straight knee limits hip flexion to 80°.
    const double knee = a[side_dof(s, Knee)];
    double& hip = a[side_dof(s, HipFlex)];
    hip = std::min(hip, 80 * kDeg + 40 * kDeg * std::min(1.0, knee / (90 * kDeg)));
  }
  return a;
}

Pose PoseSampler::grounded(Pose p) const {
  p.translation.setZero();
  const Mesh m = pose_body(body_, Eigen::VectorXd::Zero(body_.num_shapes()), p).mesh;
  p.translation.y() = floor_y_ - m.V.col(1).minCoeff();
  return p;
}

int PoseSampler::intersections(const Pose& pose, int limit) const {
  const Mesh m = pose_body(body_, Eigen::VectorXd::Zero(body_.num_shapes()), pose).mesh;
  return collision_->count(m.V, limit);
}

SampledPose PoseSampler::sample(std::uint64_t stream) const {
  DeterministicRandom rng(stream);
  const int limit = options_.max_intersecting_pairs + 1;
  for (int t = 1; t <= options_.max_tries; ++t) {
    Eigen::VectorXd a = sample_angles(rng);
    Pose p = to_pose(a);
    if (intersections(p, limit) >= limit) continue;
    return {a, grounded(std::move(p)), t, describe(a)};
  }
  throw InputError("pose sampler: no pose without self-intersection in " + std::to_string(options_.max_tries) + " draws");
}

Motion PoseSampler::motion(std::uint64_t stream, const std::string& name, int keys, double fps) const {
  if (keys < 2) throw InputError("pose sampler: a motion needs at least 2 key poses");
  if (!(fps > 0)) throw InputError("pose sampler: fps must be positive");
  DeterministicRandom rng(stream);
  const int limit = options_.max_intersecting_pairs + 1;
  const int n = static_cast<int>(pose_dofs().size());
  auto draw_key = [&]() {
    for (int t = 0; t < options_.max_tries; ++t) {
      Eigen::VectorXd a = sample_angles(rng);
      if (intersections(to_pose(a), limit) < limit) return a;
    }
    throw InputError("pose sampler: no key pose without self-intersection in " + std::to_string(options_.max_tries) + " draws");
  };
  std::vector<Eigen::VectorXd> key;
  std::vector<double> time = {0.0};
  for (int k = 0; k < keys; ++k) {
    key.push_back(draw_key());
    if (k > 0) time.push_back(time.back() + options_.min_key_seconds + (options_.max_key_seconds - options_.min_key_seconds) * rng.uniform());
  }
  const int frames = static_cast<int>(std::floor(time.back() * fps + 1e-9)) + 1;
  std::vector<Eigen::VectorXd> angles(static_cast<std::size_t>(frames));
  for (int tries = 0;; ++tries) {
    std::vector<Pchip> spline;
    for (int i = 0; i < n; ++i) {
      std::vector<double> y;
      for (const auto& k : key) y.push_back(k[i]);
      spline.emplace_back(time, y);
    }
    int bad_key = -1;
    for (int f = 0; f < frames && bad_key < 0; ++f) {
      Eigen::VectorXd a(n);
      for (int i = 0; i < n; ++i) a[i] = spline[i](f / fps);
      angles[f] = a;
      if (f % options_.check_every == 0 && intersections(to_pose(a), limit) >= limit) {
        int k = 1;
        while (k + 1 < keys && time[k] < f / fps) ++k;
        bad_key = k;  // the key that ends the segment
      }
    }
    if (bad_key < 0) break;
    if (tries >= options_.max_tries)
      throw InputError("pose sampler: motion " + name + ": no intersection-free path between key poses");
    key[bad_key] = draw_key();
  }
  Motion m;
  m.name = name;
  m.fps = fps;
  JointArray previous = JointArray::Zero(frames_->joints, 3);
  for (int f = 0; f < frames; ++f) {
    Pose p = grounded(to_pose(angles[f]));
    for (int j = 0; j < frames_->joints; ++j) {
      const Vec r = p.rotations.row(j).transpose();
      p.rotations.row(j) = unwrapped(rodrigues(r), previous.row(j).transpose()).transpose();
    }
    previous = p.rotations;
    m.frames.push_back(std::move(p));
  }
  return m;
}

std::vector<Motion> PoseSampler::motions(std::uint64_t seed, int count, double fps) const {
  std::vector<Motion> out(static_cast<std::size_t>(std::max(count, 0)));
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < count; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "random_s%llu_%03d", static_cast<unsigned long long>(seed), i);
    out[i] = motion(motion_stream(seed, static_cast<std::uint64_t>(i)), name, 5, fps);
  }
  return out;
}

std::string PoseSampler::describe(const Eigen::VectorXd& a) {
  const auto& dofs = pose_dofs();
  std::vector<int> idx(dofs.size());
  std::iota(idx.begin(), idx.end(), 0);
  auto rel = [&](int i) { return std::abs(a[i]) / std::max(-dofs[i].lo, dofs[i].hi); };
  std::sort(idx.begin(), idx.end(), [&](int x, int y) { return rel(x) > rel(y); });
  std::string s;
  for (int k = 0; k < 3 && k < static_cast<int>(idx.size()); ++k) {
    std::string n = dofs[idx[k]].name;
    std::replace(n.begin(), n.end(), '_', ' ');
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s%s %.0f deg", k ? ", " : "", n.c_str(), a[idx[k]] / kDeg);
    s += buf;
  }
  return s;
}

}  // namespace baresa::synth
