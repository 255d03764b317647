// The procedural mannequin: body dimensions -> skeleton + implicit primitives -> mesh,
// skinning weights and a shape basis (see mannequin.hpp for the construction).
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <baresa/core/error.hpp>
#include <baresa/synth/isosurface.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/synth/mannequin.hpp>
#include <cmath>

#include "synth/mannequin_body.hpp"

namespace baresa::synth::mannequin_detail {

const std::vector<std::string>& joint_names() {
  static const std::vector<std::string> n = {
      "pelvis",     "spine",      "chest",   "neck",    "head",       "l_clavicle", "l_shoulder",
      "l_elbow",    "l_wrist",    "r_clavicle", "r_shoulder", "r_elbow", "r_wrist", "l_hip",
      "l_knee",     "l_ankle",    "r_hip",   "r_knee",  "r_ankle"};
  return n;
}

const std::vector<int>& joint_parents() {
  static const std::vector<int> p = {-1, 0, 1, 2, 3, 2, 5, 6, 7, 2, 9, 10, 11, 0, 13, 14, 0, 16, 17};
  return p;
}

Dims mean_dims() {
  Dims d{};
  d[Leg] = 0.84;
  d[AnkleH] = 0.08;
  d[Torso] = 0.46;
  d[NeckLen] = 0.10;
  d[HeadScale] = 1.0;
  d[ArmLen] = 0.56;
  d[HandScale] = 1.0;
  d[ShoulderW] = 0.38;
  d[HipW] = 0.18;
  d[ArmGirth] = 1.0;
  d[LegGirth] = 1.0;
  d[TorsoGirth] = 1.0;
  d[Belly] = 0.0;
  return d;
}

const std::vector<std::string>& shape_names() {
  static const std::vector<std::string> n = {"stature",      "leg_length",    "arm_length",  "torso_length",
                                             "shoulder_width", "hip_width",   "arm_girth",   "leg_girth",
                                             "torso_girth",  "belly",         "head_size",   "neck_length"};
  return n;
}

// Change of the dimensions per unit of each shape coefficient (about one standard deviation).
const std::vector<Dims>& shape_directions() {
  static const std::vector<Dims> dirs = [] {
    std::vector<Dims> v(12, Dims{});
    v[0][Leg] = 0.045, v[0][Torso] = 0.022, v[0][NeckLen] = 0.006, v[0][HeadScale] = 0.025,
    v[0][ArmLen] = 0.033, v[0][HandScale] = 0.04, v[0][ShoulderW] = 0.012, v[0][HipW] = 0.005;
    v[1][Leg] = 0.03;
    v[2][ArmLen] = 0.03;
    v[3][Torso] = 0.025;
    v[4][ShoulderW] = 0.025;
    v[5][HipW] = 0.016;
    v[6][ArmGirth] = 0.12;
    v[7][LegGirth] = 0.10;
    v[8][TorsoGirth] = 0.08;
    v[9][Belly] = 1.0;
    v[10][HeadScale] = 0.05;
    v[11][NeckLen] = 0.015;
    return v;
  }();
  return dirs;
}

Dims dims_for(const Eigen::VectorXd& c) {
  Dims d = mean_dims();
  if (c.size() == 0) return d;
  if (c.size() != static_cast<Eigen::Index>(shape_directions().size()))
    throw InputError("mannequin: expected " + std::to_string(shape_directions().size()) + " shape coefficients");
  for (Eigen::Index k = 0; k < c.size(); ++k)
    for (int i = 0; i < NumDims; ++i) d[i] += c[k] * shape_directions()[k][i];
  return d;
}

namespace {
const double kA = 0.70710678118654752;  // cos 45 deg: A-pose arm angle
Eigen::Vector3d arm_dir(double side) { return {side * kA, -kA, 0.0}; }
}  // namespace

Skeleton3 skeleton_for(const Dims& d) {
  Skeleton3 s;
  s.joints.resize(19, 3);
  s.tips.resize(19, 3);
  const double hipY = d[AnkleH] + d[Leg];
  const double shY = hipY + d[Torso];
  auto set = [&](int j, const Eigen::Vector3d& p) { s.joints.row(j) = p.transpose(); };
  const Eigen::Vector3d pelvis(0, hipY + 0.04, -0.01), spine(0, hipY + 0.30 * d[Torso], -0.015),
      chest(0, hipY + 0.62 * d[Torso], -0.01), neck(0, shY + 0.03, -0.02);
  const Eigen::Vector3d head = neck + Eigen::Vector3d(0, d[NeckLen], 0.01);
  set(0, pelvis), set(1, spine), set(2, chest), set(3, neck), set(4, head);
  s.tips.row(0) = spine.transpose(), s.tips.row(1) = chest.transpose(), s.tips.row(2) = neck.transpose();
  s.tips.row(3) = head.transpose();
  s.tips.row(4) = (head + Eigen::Vector3d(0, 0.20 * d[HeadScale], 0)).transpose();
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const int base = side == 0 ? 5 : 9;
    const Eigen::Vector3d clav(sx * 0.03, shY - 0.005, -0.005), sh(sx * d[ShoulderW] / 2, shY, -0.015);
    const Eigen::Vector3d elbow = sh + 0.52 * d[ArmLen] * arm_dir(sx), wrist = sh + d[ArmLen] * arm_dir(sx);
    set(base, clav), set(base + 1, sh), set(base + 2, elbow), set(base + 3, wrist);
    s.tips.row(base) = sh.transpose(), s.tips.row(base + 1) = elbow.transpose();
    s.tips.row(base + 2) = wrist.transpose();
    s.tips.row(base + 3) = (wrist + 0.18 * d[HandScale] * arm_dir(sx)).transpose();
    const int lb = side == 0 ? 13 : 16;
    const Eigen::Vector3d hip(sx * d[HipW] / 2, hipY, 0.0), ankle(sx * (d[HipW] / 2 + 0.02), d[AnkleH], -0.01);
    const Eigen::Vector3d knee = 0.5 * (hip + ankle) + Eigen::Vector3d(0, 0, 0.012);
    set(lb, hip), set(lb + 1, knee), set(lb + 2, ankle);
    s.tips.row(lb) = knee.transpose(), s.tips.row(lb + 1) = ankle.transpose();
    s.tips.row(lb + 2) = (ankle + Eigen::Vector3d(0, -0.055, 0.15)).transpose();
  }
  return s;
}

// ---------------------------------------------------------------------------------------
double Primitive::distance(const Eigen::Vector3d& p_in) const {
  if (kind == Kind::RoundCone) {
    Eigen::Vector3d p = p_in;
    if (zscale != 1.0) p.z() = a.z() + (p.z() - a.z()) / zscale;
    // Exact distance to the convex hull of two spheres (after I. Quilez, "sdRoundCone").
    const Eigen::Vector3d ba = b - a, pa = p - a;
    const double l2 = ba.squaredNorm(), rr = ra - rb, a2 = l2 - rr * rr, il2 = 1.0 / l2;
    const double y = pa.dot(ba), z = y - l2;
    const double x2 = (pa * l2 - ba * y).squaredNorm(), y2 = y * y * l2, z2 = z * z * l2;
    const double k = (rr > 0 ? 1.0 : rr < 0 ? -1.0 : 0.0) * rr * rr * x2;
    const double sz = z > 0 ? 1.0 : z < 0 ? -1.0 : 0.0, sy = y > 0 ? 1.0 : y < 0 ? -1.0 : 0.0;
    if (sz * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - rb;
    if (sy * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - ra;
    return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - ra;
  }
  // Ellipsoid: the bound k0 (k0 - 1) / k1 (I. Quilez), exact on the surface.
  const Eigen::Vector3d q = axes.transpose() * (p_in - a);
  const Eigen::Vector3d q1 = q.cwiseQuotient(radii), q2 = q1.cwiseQuotient(radii);
  const double k0 = q1.norm(), k1 = q2.norm();
  if (k1 < 1e-12) return -radii.minCoeff();
  return k0 * (k0 - 1.0) / k1;
}

void Primitive::bounds(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const {
  if (kind == Kind::RoundCone) {
    lo = lo.cwiseMin(a - Eigen::Vector3d::Constant(ra)).cwiseMin(b - Eigen::Vector3d::Constant(rb));
    hi = hi.cwiseMax(a + Eigen::Vector3d::Constant(ra)).cwiseMax(b + Eigen::Vector3d::Constant(rb));
  } else {
    lo = lo.cwiseMin(a - Eigen::Vector3d::Constant(radii.maxCoeff()));
    hi = hi.cwiseMax(a + Eigen::Vector3d::Constant(radii.maxCoeff()));
  }
}

namespace {
Primitive cone(int bone, const Eigen::Vector3d& a, double ra, const Eigen::Vector3d& b, double rb) {
  Primitive p;
  p.kind = Primitive::Kind::RoundCone;
  p.bone = bone, p.a = a, p.b = b, p.ra = ra, p.rb = rb;
  return p;
}
Primitive ellipsoid(int bone, const Eigen::Vector3d& c, const Eigen::Vector3d& r,
                    const Eigen::Matrix3d& axes = Eigen::Matrix3d::Identity()) {
  Primitive p;
  p.kind = Primitive::Kind::Ellipsoid;
  p.bone = bone, p.a = c, p.radii = r.cwiseMax(0.01), p.axes = axes;
  return p;
}
}  // namespace

Body body_for(const Dims& d) {
  Body body;
  body.skeleton = skeleton_for(d);
  const auto J = [&](int j) { return Eigen::Vector3d(body.skeleton.joints.row(j).transpose()); };
  auto& P = body.primitives;
  const double hs = d[HeadScale], tg = d[TorsoGirth], ag = d[ArmGirth], lg = d[LegGirth], hd = d[HandScale];
  const double hipY = d[AnkleH] + d[Leg];
  // Head (bone 4): skull, jaw, nose, ears.
  const Eigen::Vector3d head = J(4);
  P.push_back(ellipsoid(4, head + hs * Eigen::Vector3d(0, 0.095, 0.012), hs * Eigen::Vector3d(0.078, 0.105, 0.097)));
  P.push_back(ellipsoid(4, head + hs * Eigen::Vector3d(0, 0.035, 0.04), hs * Eigen::Vector3d(0.058, 0.048, 0.058)));
  P.push_back(ellipsoid(4, head + hs * Eigen::Vector3d(0, 0.082, 0.103), hs * Eigen::Vector3d(0.012, 0.022, 0.018)));
  for (double sx : {1.0, -1.0})
    P.push_back(ellipsoid(4, head + hs * Eigen::Vector3d(sx * 0.077, 0.085, 0.0), hs * Eigen::Vector3d(0.012, 0.028, 0.018)));
  // Neck (bone 3).
  P.push_back(cone(3, J(3), 0.052 * tg, head + hs * Eigen::Vector3d(0, 0.05, 0), 0.047));
  // Chest (bone 2): the trunk from the waist to the rib cage (elliptic cross-sections) and
  // the shoulder line.
  Primitive trunk = cone(2, Eigen::Vector3d(0, hipY + 0.07, -0.005), 0.13 * tg,
                         Eigen::Vector3d(0, J(2).y() + 0.03, 0.0), 0.148 * tg + 0.5 * (d[ShoulderW] - 0.38));
  trunk.zscale = 0.7;
  P.push_back(trunk);
  P.push_back(cone(2, J(6), 0.055 * tg, J(10), 0.055 * tg));
  // Upper chest: carries the front of the rib cage up to the collar bones.
  P.push_back(ellipsoid(2, Eigen::Vector3d(0, J(6).y() - 0.07, 0.01),
                        Eigen::Vector3d(0.13 * tg + 0.5 * (d[ShoulderW] - 0.38), 0.10, 0.095 * tg)));
  // Clavicles (bones 5, 9): trapezius slopes from the neck to the shoulders.
  P.push_back(cone(5, J(3) + Eigen::Vector3d(0, 0.02, 0), 0.048 * tg, J(6), 0.05 * tg));
  P.push_back(cone(9, J(3) + Eigen::Vector3d(0, 0.02, 0), 0.048 * tg, J(10), 0.05 * tg));
  // Spine (bone 1): lower back and belly.
  P.push_back(ellipsoid(1, Eigen::Vector3d(0, J(1).y() + 0.01, -0.01), Eigen::Vector3d(0.13 * tg, 0.1, 0.085 * tg)));
  P.push_back(ellipsoid(1, Eigen::Vector3d(0, J(1).y(), 0.035),
                        Eigen::Vector3d((0.105 + 0.01 * d[Belly]) * tg, 0.10 + 0.01 * d[Belly],
                                        std::max(0.02, (0.065 + 0.03 * d[Belly]) * tg))));
  // Pelvis (bone 0): hips and buttocks.
  P.push_back(ellipsoid(0, Eigen::Vector3d(0, hipY + 0.02, -0.01), Eigen::Vector3d(d[HipW] / 2 + 0.075 * tg, 0.11, 0.10 * tg)));
  for (double sx : {1.0, -1.0})
    P.push_back(ellipsoid(0, Eigen::Vector3d(sx * 0.065, hipY - 0.035, -0.055), lg * Eigen::Vector3d(0.072, 0.085, 0.065)));
  for (size_t i = 5; i < P.size(); ++i) P[i].torso = true;  // neck .. buttocks
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const int sh = side == 0 ? 6 : 10, hip = side == 0 ? 13 : 16;
    const Eigen::Vector3d dir = arm_dir(sx), fwd(0, 0, 1);
    // Arms: upper arm, forearm, mitten hand with a thumb (palm facing the thigh).
    P.push_back(cone(sh, J(sh), 0.053 * ag, J(sh + 1), 0.039 * ag));
    P.push_back(cone(sh + 1, J(sh + 1), 0.036 * ag, J(sh + 2), 0.026 * ag));
    Eigen::Matrix3d axes;
    axes.col(0) = dir, axes.col(1) = fwd, axes.col(2) = dir.cross(fwd);
    const Eigen::Vector3d wrist = J(sh + 2);
    P.push_back(ellipsoid(sh + 2, wrist + 0.085 * hd * dir, hd * Eigen::Vector3d(0.088, 0.045, 0.021), axes));
    P.push_back(cone(sh + 2, wrist + hd * (0.035 * dir + 0.02 * fwd), 0.013 * hd, wrist + hd * (0.085 * dir + 0.06 * fwd), 0.01 * hd));
    // Legs: thigh, shin with calf, foot (heel-to-toe cone and forefoot).
    P.push_back(cone(hip, J(hip), 0.09 * lg, J(hip + 1), 0.053 * lg));
    P.push_back(cone(hip + 1, J(hip + 1), 0.047 * lg, J(hip + 2), 0.032 * lg));
    P.push_back(ellipsoid(hip + 1, J(hip + 1) + 0.28 * (J(hip + 2) - J(hip + 1)) + Eigen::Vector3d(0, 0, -0.022),
                          lg * Eigen::Vector3d(0.052, 0.11, 0.05)));
    const Eigen::Vector3d ankle = J(hip + 2);
    P.push_back(cone(hip + 2, ankle + Eigen::Vector3d(0, -0.035, -0.03), 0.035, ankle + Eigen::Vector3d(0, -0.048, 0.13), 0.022));
    P.push_back(ellipsoid(hip + 2, ankle + Eigen::Vector3d(0, -0.042, 0.085), Eigen::Vector3d(0.043, 0.028, 0.075)));
  }
  if (P.size() > 64) throw Error("mannequin: more primitives than Body::value's buffer holds");
  return body;
}

double soft_min(const double* d, int n) {
  double m = d[0];
  for (int i = 1; i < n; ++i) m = std::min(m, d[i]);
  double s = 0;
  for (int i = 0; i < n; ++i) {
    const double e = (d[i] - m) / kBlend;
    if (e < 30) s += std::exp(-e);
  }
  return m - kBlend * std::log(s);
}

double Body::value(const Eigen::Vector3d& x) const {
  double d[64];
  int n = 1;
  double torso = 1e9;
  for (const auto& p : primitives) {
    const double v = p.distance(x);
    if (p.torso) {
      // Polynomial smooth minimum (I. Quilez): min(a, b) - h^2 k / 4, h = max(k - |a - b|, 0) / k.
      const double h = std::max(kTorsoBlend - std::abs(torso - v), 0.0) / kTorsoBlend;
      torso = std::min(torso, v) - h * h * kTorsoBlend * 0.25;
    } else {
      d[n++] = v;
    }
  }
  d[0] = torso;
  return soft_min(d, n);
}

double Body::bone_distance(const Eigen::Vector3d& x, int bone) const {
  double d[64];
  int n = 0;
  for (const auto& p : primitives)
    if (p.bone == bone) d[n++] = p.distance(x);
  return n ? soft_min(d, n) : 1e9;
}

void Body::bounds(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const {
  lo = Eigen::Vector3d::Constant(1e9);
  hi = Eigen::Vector3d::Constant(-1e9);
  for (const auto& p : primitives) p.bounds(lo, hi);
}

}  // namespace baresa::synth::mannequin_detail

namespace baresa::synth {

using namespace mannequin_detail;

double mannequin_implicit(const Eigen::Vector3d& x, const Eigen::VectorXd& c) {
  return body_for(dims_for(c)).value(x);
}

namespace {

// Bone-wise carry of rest points from skeleton `from` to `to`: each bone's segment maps to
// the new segment (translation plus stretch along the bone), blended with the weights.
Eigen::Vector3d carry(const Eigen::Vector3d& x, const SkinWeights& W, Eigen::Index row, const Skeleton3& from,
                      const Skeleton3& to) {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (SkinWeights::InnerIterator it(W, row); it; ++it) {
    const auto b = it.col();
    const Eigen::Vector3d p0 = from.joints.row(b).transpose(), p1 = from.tips.row(b).transpose();
    const Eigen::Vector3d q0 = to.joints.row(b).transpose(), q1 = to.tips.row(b).transpose();
    const Eigen::Vector3d u = (p1 - p0).normalized();
    const double ratio = (q1 - q0).norm() / (p1 - p0).norm();
    const Eigen::Vector3d r = x - p0;
    out += it.value() * (q0 + r + (r.dot(u) * (ratio - 1.0)) * u);
  }
  return out;
}

SkinWeights skinning_weights(const Body& body, const Vertices& V) {
  const double s = 0.025;  // blend length
  const int nJ = static_cast<int>(joint_names().size());
  std::vector<Eigen::Triplet<double>> trip;
  std::vector<std::vector<std::pair<int, double>>> rows(static_cast<size_t>(V.rows()));
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector3d x = V.row(i).transpose();
    std::vector<std::pair<double, int>> w;
    for (int b = 0; b < nJ; ++b) {
      const double d = std::max(0.0, body.bone_distance(x, b)) / s;
      if (d < 6) w.emplace_back(std::exp(-d * d), b);
    }
    if (w.empty()) {  // cannot happen for surface points; nearest bone as a fallback
      int best = 0;
      double bd = 1e9;
      for (int b = 0; b < nJ; ++b) {
        const double d = body.bone_distance(x, b);
        if (d < bd) bd = d, best = b;
      }
      w.emplace_back(1.0, best);
    }
    std::sort(w.begin(), w.end(), [](auto& p, auto& q) { return p.first > q.first || (p.first == q.first && p.second < q.second); });
    if (w.size() > 4) w.resize(4);
    double sum = 0;
    for (auto& p : w) sum += p.first;
    for (auto& p : w)
      if (p.first / sum >= 1e-4) rows[static_cast<size_t>(i)].emplace_back(p.second, p.first);
    double s2 = 0;
    for (auto& p : rows[static_cast<size_t>(i)]) s2 += p.second;
    for (auto& p : rows[static_cast<size_t>(i)]) p.second /= s2;
  }
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (auto& [b, w] : rows[static_cast<size_t>(i)]) trip.emplace_back(static_cast<int>(i), b, w);
  SkinWeights W(V.rows(), nJ);
  W.setFromTriplets(trip.begin(), trip.end());
  W.makeCompressed();
  return W;
}

}  // namespace

BodyModel make_mannequin(const MannequinOptions& options) {
  if (options.resolution < 500 || options.resolution > 100000)
    throw InputError("mannequin: resolution " + std::to_string(options.resolution) +
                     " out of range (500 .. 100000 vertices)");
  const Dims d0 = mean_dims();
  const Body body = body_for(d0);
  const ScalarField f = [&body](const Eigen::Vector3d& x) { return body.value(x); };
  Eigen::Vector3d lo, hi;
  body.bounds(lo, hi);
  lo -= Eigen::Vector3d::Constant(0.02);
  hi += Eigen::Vector3d::Constant(0.02);
  // The polygonising grid must resolve the thinnest parts (hands 3.8 cm thick): at most
  // 9 mm, finer when the requested resolution needs more vertices than that gives.
  // Progress lines at each stage: a 100k-vertex body takes most of a minute.
  const std::string tag = "mannequin " + std::to_string(options.resolution) + ": ";
  double h = 0.009;
  progress(tag + "polygonising the implicit body (grid 9 mm)");
  Mesh fine = marching_tetrahedra(f, lo, hi, h, 1.5);
  if (fine.V.rows() < 2 * options.resolution) {
    h *= std::sqrt(static_cast<double>(fine.V.rows()) / (2.2 * options.resolution));
    progress(tag + "polygonising again on a finer grid (" + std::to_string(h * 1000).substr(0, 4) + " mm)");
    fine = marching_tetrahedra(f, lo, hi, h, 1.5);
  }
  progress(tag + "decimating " + std::to_string(fine.V.rows()) + " vertices");
  Mesh mesh = decimate(fine, options.resolution, f, 2.5 * h);
  progress(tag + "relaxing the surface");
  relax(mesh, f, 4);

  BodyModel m;
  m.name = "mannequin";
  m.rest = mesh;
  m.skeleton.names = joint_names();
  m.skeleton.parents = joint_parents();
  m.skeleton.rest_joints = body.skeleton.joints;
  m.weights = skinning_weights(body, mesh.V);
  m.shape_names = shape_names();

  const int K = static_cast<int>(shape_directions().size());
  const Eigen::Index nV = mesh.V.rows(), nJ = static_cast<Eigen::Index>(joint_names().size());
  m.shape_basis.resize(3 * nV, K);
  m.joint_shape_basis.resize(3 * nJ, K);
  const double eps = 0.5;  // central difference over c_k = -eps .. +eps
  for (int k = 0; k < K; ++k) {
    progress(tag + "shape mode " + std::to_string(k + 1) + "/" + std::to_string(K));
    Eigen::VectorXd cp = Eigen::VectorXd::Zero(K), cm = cp;
    cp[k] = eps, cm[k] = -eps;
    const Body bp = body_for(dims_for(cp)), bm = body_for(dims_for(cm));
    const ScalarField fp = [&bp](const Eigen::Vector3d& x) { return bp.value(x); };
    const ScalarField fm = [&bm](const Eigen::Vector3d& x) { return bm.value(x); };
#pragma omp parallel for schedule(static)
    for (Eigen::Index i = 0; i < nV; ++i) {
      const Eigen::Vector3d x = mesh.V.row(i).transpose();
      const Eigen::Vector3d xp = project_to_isosurface(fp, carry(x, m.weights, i, body.skeleton, bp.skeleton), 5);
      const Eigen::Vector3d xm = project_to_isosurface(fm, carry(x, m.weights, i, body.skeleton, bm.skeleton), 5);
      const Eigen::Vector3d col = (xp - xm) / (2 * eps);
      for (int c = 0; c < 3; ++c) m.shape_basis(3 * i + c, k) = col[c];
    }
    for (Eigen::Index j = 0; j < nJ; ++j)
      for (int c = 0; c < 3; ++c)
        m.joint_shape_basis(3 * j + c, k) = (bp.skeleton.joints(j, c) - bm.skeleton.joints(j, c)) / (2 * eps);
  }
  m.check();
  return m;
}

}  // namespace baresa::synth
