#include <baresa/core/error.hpp>
#include <baresa/match/path_solver.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/match/rigid_alignment.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

namespace baresa {

Vertices SimilarityTransform::apply(const Vertices& V) const {
  Vertices out = (scale * (V * rotation.transpose())).eval();
  out.rowwise() += translation.transpose();
  return out;
}

SimilarityTransform SimilarityTransform::inverse() const {
  SimilarityTransform inv;
  inv.rotation = rotation.transpose();
  inv.scale = 1.0 / scale;
  inv.translation = -inv.scale * (inv.rotation * translation);
  return inv;
}

SimilarityTransform SimilarityTransform::after(const SimilarityTransform& first) const {
  SimilarityTransform c;
  c.rotation = rotation * first.rotation;
  c.scale = scale * first.scale;
  c.translation = scale * (rotation * first.translation) + translation;
  return c;
}

std::vector<Eigen::Matrix3d> initial_rotations(int count) {
  if (count == 1) return {Eigen::Matrix3d::Identity()};
  if (count == 4) {
    std::vector<Eigen::Matrix3d> r(4, Eigen::Matrix3d::Identity());
    r[1].diagonal() << 1, -1, -1;  // half turn about x
    r[2].diagonal() << -1, 1, -1;  // about y
    r[3].diagonal() << -1, -1, 1;  // about z
    return r;
  }
  if (count == 24) {
    // Signed permutation matrices with determinant +1, identity first.
    std::vector<Eigen::Matrix3d> r;
    const int perms[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
    for (const auto& p : perms)
      for (int signs = 0; signs < 8; ++signs) {
        Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
        for (int i = 0; i < 3; ++i) m(i, p[i]) = (signs >> i & 1) ? -1.0 : 1.0;
        if (m.determinant() > 0) r.push_back(m);
      }
    return r;
  }
  throw InputError("rigid alignment: starts must be 1, 4 or 24, got " + std::to_string(count));
}

namespace {

// R(q / |q|) for an unnormalised quaternion q = (w, x, y, z) and dR/dq_k.
Eigen::Matrix3d quaternion_rotation(const Eigen::Vector4d& q, Eigen::Matrix3d* dR = nullptr) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double n = q.squaredNorm();
  Eigen::Matrix3d P;
  P << w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y),
      2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x),
      2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z;
  if (dR) {
    Eigen::Matrix3d dP[4];
    dP[0] << 2 * w, -2 * z, 2 * y, 2 * z, 2 * w, -2 * x, -2 * y, 2 * x, 2 * w;
    dP[1] << 2 * x, 2 * y, 2 * z, 2 * y, -2 * x, -2 * w, 2 * z, 2 * w, -2 * x;
    dP[2] << -2 * y, 2 * x, 2 * w, 2 * x, 2 * y, 2 * z, -2 * w, 2 * z, -2 * y;
    dP[3] << -2 * z, -2 * w, 2 * x, 2 * w, -2 * z, 2 * y, 2 * x, 2 * y, 2 * z;
    for (int k = 0; k < 4; ++k) dR[k] = dP[k] / n - P * (2.0 * q[k] / (n * n));
  }
  return P / n;
}

Eigen::Vector3d centroid(const Vertices& V) { return V.colwise().mean().transpose(); }

double box_diagonal(const Vertices& V) { return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm(); }

}  // namespace

double rigid_motion_objective(const VarifoldKernel& kernel, const VarifoldKernel::Target& target,
                              const Mesh& source, const Eigen::Vector3d& cS,
                              const Eigen::Vector3d& cT, const Eigen::VectorXd& p,
                              Eigen::VectorXd* gradient, Vertices* source_gradient) {
  if (p.size() != 7 && p.size() != 8)
    throw InputError("rigid motion parameters must have 7 or 8 entries, got " +
                     std::to_string(p.size()));
  const bool with_scale = p.size() == 8;
  const double tt = target.self_inner();
  Eigen::Matrix3d dR[4];
  const Eigen::Matrix3d R = quaternion_rotation(p.head<4>(), gradient ? dR : nullptr);
  const double s = with_scale ? std::exp(p[7]) : 1.0;
  Vertices W = source.V;
  W.rowwise() -= cS.transpose();
  const Vertices RW = W * R.transpose();  // rows R (x_i - c_S)
  Mesh moved{(s * RW).eval(), source.F};
  moved.V.rowwise() += (cT + p.segment<3>(4)).transpose();
  if (!gradient) return kernel.distance(moved, target, nullptr) / tt;
  Vertices G;
  const double D = kernel.distance(moved, target, &G) / tt;
  G /= tt;
  gradient->setZero(p.size());
  const Eigen::Matrix3d M = s * (G.transpose() * W);  // dD/dR = s Σ G_i W_iᵀ
  for (int k = 0; k < 4; ++k) (*gradient)[k] = (M.array() * dR[k].array()).sum();
  gradient->segment<3>(4) = G.colwise().sum().transpose();
  if (with_scale) (*gradient)[7] = s * (G.array() * RW.array()).sum();
  if (source_gradient) *source_gradient = s * (G * R);
  return D;
}

namespace {

// g x = s R (x - cS) + cT + t  as  s R x + b for the parameters p (quaternion, t, log s when
// with_scale); T is mapped onto S by g⁻¹.
SimilarityTransform source_motion(const Eigen::VectorXd& p, const Eigen::Vector3d& cS, const Eigen::Vector3d& cT,
                                  bool with_scale) {
  const Eigen::Matrix3d R = quaternion_rotation(p.head<4>());
  const double sc = with_scale ? std::exp(p[7]) : 1.0;
  SimilarityTransform g;
  g.rotation = R;
  g.scale = sc;
  g.translation = cT + p.segment<3>(4) - sc * (R * cS);
  return g;
}

// A short L-BFGS run from each start rotation (with scale: from the size ratio), each one's
// data term and motion recorded in res; returns the parameters of the best.
Eigen::VectorXd best_start(const LbfgsObjective& f, const std::vector<Eigen::Matrix3d>& starts,
                           const RigidAlignmentOptions& opt, double size_ratio, const LbfgsOptions& lo_start,
                           const Eigen::Vector3d& cS, const Eigen::Vector3d& cT, RigidAlignmentResult& res) {
  double best = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_p;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const Eigen::Quaterniond q0(starts[k]);
    Eigen::VectorXd p = Eigen::VectorXd::Zero(opt.scale ? 8 : 7);
    p.head<4>() << q0.w(), q0.x(), q0.y(), q0.z();
    if (opt.scale) p[7] = std::log(size_ratio);
    const LbfgsReport r = minimize_lbfgs(f, p, lo_start);
    res.start_distances.push_back(r.value);
    res.start_transforms.push_back(source_motion(p, cS, cT, opt.scale).inverse());
    if (opt.progress) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "align start %zu/%zu: data %.6e (%d it)", k + 1,
                    starts.size(), r.value, r.iterations);
      progress(buf);
    }
    if (r.value < best) {
      best = r.value;
      best_p = p;
      res.best_start = static_cast<int>(k);
    }
  }
  return best_p;
}

// A fitted scale more than kScaleMismatch away from the size ratio did not find the body (it
// fits a part of it, or shrinks onto a detail): refuse rather than return a body of the wrong
// size. `prescale`: the factor the target was divided by, for the messages.
void check_fitted_scale(const RigidAlignmentResult& res, double size_ratio, double prescale) {
  // A fit whose data term did not fall never overlapped the target (relative distance 1 is
  // no overlap at all; a current of the wrong orientation is minimised by shrinking the
  // source towards it): its scale is the optimiser's drift, not the target's size.
  if ((!(res.distance_after < res.distance_before) && res.distance_after > 1e-2) ||
      !(res.distance_after < kNoOverlap)) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "alignment with scale did not fit: its data term went %.4g -> %.4g (relative; 1 is no "
                  "overlap) with scale %.4g; check that the target is a whole body with outward normals, or "
                  "convert it to the source's units and align without scale",
                  res.distance_before, res.distance_after, prescale / res.target_to_source.scale);
    throw InputError(buf);
  }
  const double fitted = 1.0 / res.target_to_source.scale;
  if (!(fitted > size_ratio / kScaleMismatch && fitted < size_ratio * kScaleMismatch)) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "alignment with scale fitted %.4g, but the target is %.4g times the source's size "
                  "(bounding-box diagonals); convert it to the source's units and align without scale",
                  prescale * fitted, prescale * size_ratio);
    throw InputError(buf);
  }
}

// rigid_align on a target already brought to the source's size when opt.scale (`prescale`: the
// factor it was divided by, for the messages).
RigidAlignmentResult align_in_source_units(const Mesh& source, const Mesh& target, const RigidAlignmentOptions& opt,
                                           double prescale) {
  const auto t0 = std::chrono::steady_clock::now();
  validate(target, "alignment target");
  validate(source, "alignment source");
  const Eigen::Vector3d lo = target.V.colwise().minCoeff(), hi = target.V.colwise().maxCoeff();
  RigidAlignmentResult res;
  res.sigma = opt.sigma > 0 ? opt.sigma : 0.1 * (hi - lo).norm();

  VarifoldOptions vo;
  vo.sigma = res.sigma;
  vo.kernel = opt.kernel;
  vo.truncate = opt.truncate;
  vo.sum_method = opt.sum_method;
  vo.compute = opt.compute;
  const VarifoldKernel kernel(vo);
  const auto T = kernel.prepare_target(target);
  const double tt = T->self_inner();
  if (!(tt > 0)) throw InputError("alignment target has zero varifold mass (no area?)");

  const Eigen::Vector3d cS = centroid(source.V), cT = centroid(target.V);
  const double axis_norm = opt.axis.norm();
  if (axis_norm > 0 && !std::isfinite(axis_norm)) throw InputError("alignment axis is not finite");
  const Eigen::Vector3d axis = axis_norm > 0 ? Eigen::Vector3d(opt.axis / axis_norm) : Eigen::Vector3d::Zero();
  LbfgsObjective f = [&](const Eigen::VectorXd& p, Eigen::VectorXd& g) {
    const double d = rigid_motion_objective(kernel, *T, source, cS, cT, p, &g);
    // About one axis only: the quaternion's vector part moves along the axis alone.
    if (axis_norm > 0) g.segment<3>(1) = axis * axis.dot(g.segment<3>(1));
    return d;
  };

  res.distance_before = kernel.distance(source, *T, nullptr) / tt;
  const auto starts = opt.start_rotations.empty() ? initial_rotations(opt.starts) : opt.start_rotations;
  // With scale, every start begins at the ratio of the bounding-box diagonals, s₀ = diag T /
  // diag S: from s = 1 a few L-BFGS iterations cannot cross three orders of magnitude (a
  // millimetre scan ended at s = 1.77), and poses change the diagonal by tens of percent only.
  const double size_ratio = box_diagonal(target.V) / std::max(box_diagonal(source.V), 1e-300);
  if (opt.scale && !(size_ratio > 0 && std::isfinite(size_ratio)))
    throw InputError("alignment with scale: the source or the target has no extent");
  LbfgsOptions lo_start;
  lo_start.max_iterations = opt.start_iterations;
  lo_start.relative_gradient_tolerance = 1e-6;
  lo_start.initial_step_length = 1e-2;
  Eigen::VectorXd best_p = best_start(f, starts, opt, size_ratio, lo_start, cS, cT, res);
  LbfgsOptions lo_final = lo_start;
  lo_final.max_iterations = opt.iterations;
  const LbfgsReport r = minimize_lbfgs(f, best_p, lo_final);
  res.distance_after = r.value;
  if (opt.progress) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "align: data %.6e -> %.6e (start %d, %d more it)",
                  res.distance_before, r.value, res.best_start + 1, r.iterations);
    progress(buf);
  }
  res.target_to_source = source_motion(best_p, cS, cT, opt.scale).inverse();
  if (opt.scale) check_fitted_scale(res, size_ratio, prescale);
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace

RigidAlignmentResult rigid_align(const Mesh& source, const Mesh& target, const RigidAlignmentOptions& opt) {
  if (!opt.scale) return align_in_source_units(source, target, opt, 1.0);
  // With scale the target is first divided by the ratio of the bounding-box diagonals, so the
  // fit runs at the source's size (σ, step lengths and tolerances mean the same for a scan in
  // millimetres as in metres; at 1000× the kernel sums never overlapped), then the division
  // is composed into the result.
  validate(target, "alignment target");
  validate(source, "alignment source");
  const double ratio = box_diagonal(target.V) / std::max(box_diagonal(source.V), 1e-300);
  if (!(ratio > 0 && std::isfinite(ratio)))
    throw InputError("alignment with scale: the source or the target has no extent");
  const Mesh sized{(target.V / ratio).eval(), target.F};
  RigidAlignmentOptions o = opt;
  if (o.sigma > 0) o.sigma /= ratio;
  RigidAlignmentResult r = align_in_source_units(source, sized, o, ratio);
  SimilarityTransform shrink;
  shrink.scale = 1.0 / ratio;
  r.target_to_source = r.target_to_source.after(shrink);
  for (auto& t : r.start_transforms) t = t.after(shrink);
  r.sigma *= ratio;
  return r;
}

}  // namespace baresa
