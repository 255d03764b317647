// Grid Gauss transform: kernel sums at coarse σ as a quadratic form on a regular grid whose
// spacing follows σ (varifold_detail.hpp, "Grid Gauss transform"; docs/multiscale.md).
#include <baresa/core/error.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <omp.h>

#include "varifold/varifold_detail.hpp"

namespace baresa::varifold_detail {

namespace {

// Stencil offsets of an even order p: o_m = m - (p/2 - 1), m = 0..p-1 (the node below the
// point is offset 0, the one above 1).
inline double offset(int m, int p) { return m - (p / 2 - 1); }

// Π_{j≠m} (f - o_j) and its derivative in f (product rule, accumulated).
inline void stencil_product(double f, int m, int p, double& value, double& derivative) {
  double v = 1.0, d = 0.0;
  for (int j = 0; j < p; ++j) {
    if (j == m) continue;
    const double x = f - offset(j, p);
    d = d * x + v;
    v *= x;
  }
  value = v;
  derivative = d;
}

double stencil_denominator(int m, int p) {
  double d = 1.0;
  for (int j = 0; j < p; ++j)
    if (j != m) d *= offset(m, p) - offset(j, p);
  return d;
}

// max_s |H_p(s)| exp(-s²) (physicists' Hermite polynomials; d^p/ds^p e^{-s²} = (-1)^p H_p e^{-s²}),
// sampled finely on [0, 12] (the function is even in s and below 1e-50 beyond 12 for p <= 16)
// with a relative margin for the sampling.
double hermite_function_max(int p) {
  double best = 0.0;
  const int samples = 240000;
  for (int k = 0; k <= samples; ++k) {
    const double s = 12.0 * k / samples;
    double h0 = 1.0, h1 = 2.0 * s;
    double hp = p == 0 ? h0 : h1;
    for (int n = 1; n < p; ++n) {
      const double h2 = 2.0 * s * h1 - 2.0 * n * h0;
      h0 = h1;
      h1 = h2;
      hp = h2;
    }
    best = std::max(best, std::abs(hp) * std::exp(-s * s));
  }
  return best * (1.0 + 1e-4);
}

}  // namespace

GridKernelBound grid_kernel_bound(const GridParameters& gp) {
  const int p = gp.order;
  GridKernelBound b;
  // max over f in [0, 1] of |Π_m (f - o_m)| and of the Lebesgue function Σ_m |l_m(f)|.
  double node_poly = 0.0, lebesgue = 0.0;
  for (int k = 0; k <= 20000; ++k) {
    const double f = k / 20000.0;
    double poly = 1.0, sum = 0.0;
    for (int m = 0; m < p; ++m) {
      poly *= f - offset(m, p);
      double v, d;
      stencil_product(f, m, p, v, d);
      sum += std::abs(v / stencil_denominator(m, p));
    }
    node_poly = std::max(node_poly, std::abs(poly));
    lebesgue = std::max(lebesgue, sum);
  }
  node_poly *= 1.0 + 1e-4;
  lebesgue *= 1.0 + 1e-4;
  double factorial = 1.0;
  for (int k = 2; k <= p; ++k) factorial *= k;
  const double r = gp.radius > 0 ? gp.radius : default_truncation_radius();
  b.interpolation = std::pow(1.0 / gp.ratio, p) * hermite_function_max(p) / factorial * node_poly;
  b.lebesgue = lebesgue;
  b.truncation = std::exp(-r * r);
  b.per_axis = (lebesgue + 1.0) * b.interpolation + lebesgue * lebesgue * b.truncation;
  b.kernel = std::pow(1.0 + b.per_axis, 3) - 1.0;
  return b;
}

GridTransform::GridTransform(double sigma, OrientationKernel kernel, const GridParameters& p,
                             const Eigen::Vector3d& anchor)
    : sigma_(sigma), h_(sigma / p.ratio), kernel_(kernel), params_(p), anchor_(anchor) {
  if (p.order < 2 || p.order % 2 != 0 || p.order > 16)
    throw InputError("varifold: grid order must be even, 2..16, got " + std::to_string(p.order));
  if (!(p.ratio > 0) || !std::isfinite(p.ratio))
    throw InputError("varifold: grid ratio must be a positive number");
  comps_ = kernel == OrientationKernel::Current ? 3 : 6;
  const double r = p.radius > 0 ? p.radius : default_truncation_radius();
  reach_ = static_cast<int>(std::ceil(r * p.ratio));
  taps_.resize(static_cast<size_t>(reach_) + 1);
  for (int d = 0; d <= reach_; ++d) {
    const double x = d / p.ratio;  // (d h / σ)
    taps_[static_cast<size_t>(d)] = x <= r ? std::exp(-x * x) : 0.0;
  }
  denom_.resize(static_cast<size_t>(p.order));
  for (int m = 0; m < p.order; ++m) denom_[static_cast<size_t>(m)] = stencil_denominator(m, p.order);
}

int GridTransform::weights(double t, double* w, double* dw) const {
  const int p = params_.order;
  const double i = std::floor(t);
  const double f = t - i;
  for (int m = 0; m < p; ++m) {
    double v, d;
    stencil_product(f, m, p, v, d);
    w[m] = v / denom_[static_cast<size_t>(m)];
    if (dw) dw[m] = d / denom_[static_cast<size_t>(m)];
  }
  return static_cast<int>(i) - (p / 2 - 1);
}

GridBox GridTransform::support(const FaceSamples& X) const {
  GridBox box;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (Eigen::Index i = 0; i < X.size(); ++i) {
    if (!(X.areas[i] > 0)) continue;
    const Eigen::Vector3d c = X.centers.row(i);
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  if (!(lo[0] <= hi[0])) return box;
  const int p = params_.order;
  for (int k = 0; k < 3; ++k) {
    const double tl = std::floor((lo[k] - anchor_[k]) / h_), th = std::floor((hi[k] - anchor_[k]) / h_);
    // A coordinate beyond ±2^30 nodes cannot be gridded (the caller checks the node count).
    if (!(std::abs(tl) < 1e9 && std::abs(th) < 1e9))
      throw InputError("varifold: mesh too far from the target for the grid method (" +
                       std::to_string(std::max(std::abs(tl), std::abs(th))) + " grid cells)");
    box.lo[k] = static_cast<int>(tl) - (p / 2 - 1);
    box.n[k] = static_cast<int>(th) - static_cast<int>(tl) + p;
  }
  return box;
}

GridBox GridTransform::grown(const GridBox& box) const {
  GridBox g = box;
  g.lo.array() -= reach_;
  g.n.array() += 2 * reach_;
  return g;
}

std::vector<double> GridTransform::spread(const FaceSamples& X, const GridBox& box) const {
  const int p = params_.order, C = comps_;
  const size_t total = static_cast<size_t>(box.nodes()) * static_cast<size_t>(C);
  const long long nx = box.n[0], ny = box.n[1];
  const Eigen::Index n = X.size();
  const int threads = std::max(1, std::min<int>(omp_get_max_threads(), static_cast<int>(n / 2048) + 1));
  // Per-thread grids over static ranges of faces, added in thread order: deterministic for a
  // given thread count.
  std::vector<std::vector<double>> parts(static_cast<size_t>(threads));
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    std::vector<double>& local = parts[static_cast<size_t>(t)];
    local.assign(total, 0.0);
    double wx[16], wy[16], wz[16], row[16 * 6], wc[6];
    const Eigen::Index begin = n * t / threads, end = n * (t + 1) / threads;
    for (Eigen::Index i = begin; i < end; ++i) {
      const double a = X.areas[i];
      if (!(a > 0)) continue;
      const Eigen::Vector3d c = X.centers.row(i), nn = X.normals.row(i);
      if (C == 3) {
        for (int k = 0; k < 3; ++k) wc[k] = a * nn[k];
      } else {
        wc[0] = a * nn[0] * nn[0], wc[1] = a * nn[1] * nn[1], wc[2] = a * nn[2] * nn[2];
        wc[3] = a * nn[0] * nn[1], wc[4] = a * nn[0] * nn[2], wc[5] = a * nn[1] * nn[2];
      }
      const long long x0 = weights((c[0] - anchor_[0]) / h_, wx, nullptr) - box.lo[0];
      const long long y0 = weights((c[1] - anchor_[1]) / h_, wy, nullptr) - box.lo[1];
      const long long z0 = weights((c[2] - anchor_[2]) / h_, wz, nullptr) - box.lo[2];
      for (int xx = 0; xx < p; ++xx)
        for (int k = 0; k < C; ++k) row[xx * C + k] = wx[xx] * wc[k];
      for (int zz = 0; zz < p; ++zz)
        for (int yy = 0; yy < p; ++yy) {
          const double s = wz[zz] * wy[yy];
          double* dst = &local[static_cast<size_t>(((z0 + zz) * ny + (y0 + yy)) * nx + x0) * C];
          for (int k = 0; k < p * C; ++k) dst[k] += s * row[k];
        }
    }
  }
  std::vector<double> q = std::move(parts[0]);
  const long long len = static_cast<long long>(total);
#pragma omp parallel for schedule(static)
  for (long long k = 0; k < len; ++k)
    for (int t = 1; t < threads; ++t) q[static_cast<size_t>(k)] += parts[static_cast<size_t>(t)][static_cast<size_t>(k)];
  return q;
}

std::vector<double> GridTransform::convolve(const std::vector<double>& q, const GridBox& box) const {
  return convolve(q, box, box);
}

std::vector<double> GridTransform::convolve(const std::vector<double>& q, const GridBox& in,
                                            const GridBox& out) const {
  // Three passes, x then y then z, each a sum of shifted rows: for every tap d, a contiguous
  // axpy over the rows of the pass (the sampled Gaussian is separable).
  const int C = comps_, R = reach_;
  GridBox cur = in;
  std::vector<double> src = q;
  for (int axis = 0; axis < 3; ++axis) {
    GridBox next = cur;
    next.lo[axis] = out.lo[axis];
    next.n[axis] = out.n[axis];
    std::vector<double> dst(static_cast<size_t>(next.nodes()) * C, 0.0);
    // Element strides (in doubles) of one step along `axis`, and the count of contiguous
    // doubles below it (the run each axpy covers), and of lines above it.
    const long long run = axis == 0 ? C : (axis == 1 ? static_cast<long long>(cur.n[0]) * C
                                                     : static_cast<long long>(cur.n[0]) * cur.n[1] * C);
    const long long outer = axis == 0 ? static_cast<long long>(cur.n[1]) * cur.n[2]
                                      : (axis == 1 ? cur.n[2] : 1);
    const int nin = cur.n[axis], nout = next.n[axis];
    const int shift = next.lo[axis] - cur.lo[axis];  // input index of output index 0
#pragma omp parallel for collapse(2) schedule(static)
    for (long long o = 0; o < outer; ++o) {
      for (int j = 0; j < nout; ++j) {
        const double* s = src.data() + o * nin * run;
        double* d = dst.data() + o * nout * run;
        const int lo = std::max(0, j + shift - R), hi = std::min(nin - 1, j + shift + R);
        double* dj = d + static_cast<long long>(j) * run;
        for (int k = lo; k <= hi; ++k) {
          const double w = taps_[static_cast<size_t>(std::abs(k - j - shift))];
          const double* sk = s + static_cast<long long>(k) * run;
          for (long long e = 0; e < run; ++e) dj[e] += w * sk[e];
        }
      }
    }
    src.swap(dst);
    cur = next;
  }
  return src;
}

double GridTransform::dot(const std::vector<double>& a, const GridBox& A, const std::vector<double>& b,
                          const GridBox& B) const {
  const int C = comps_;
  Eigen::Vector3i lo, hi;
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::max(A.lo[k], B.lo[k]);
    hi[k] = std::min(A.lo[k] + A.n[k], B.lo[k] + B.n[k]);
    if (hi[k] <= lo[k]) return 0.0;
  }
  double omega[6] = {1, 1, 1, 2, 2, 2};
  const int nz = hi[2] - lo[2];
  std::vector<double> planes(static_cast<size_t>(nz), 0.0);
#pragma omp parallel for schedule(static)
  for (int z = lo[2]; z < hi[2]; ++z) {
    double sum = 0.0;
    for (int y = lo[1]; y < hi[1]; ++y) {
      const double* pa = &a[static_cast<size_t>((((long long)(z - A.lo[2]) * A.n[1] + (y - A.lo[1])) * A.n[0] + (lo[0] - A.lo[0])) * C)];
      const double* pb = &b[static_cast<size_t>((((long long)(z - B.lo[2]) * B.n[1] + (y - B.lo[1])) * B.n[0] + (lo[0] - B.lo[0])) * C)];
      for (int x = 0; x < hi[0] - lo[0]; ++x)
        for (int c = 0; c < C; ++c) sum += omega[c] * pa[x * C + c] * pb[x * C + c];
    }
    planes[static_cast<size_t>(z - lo[2])] = sum;
  }
  double total = 0.0;
  for (double v : planes) total += v;
  return total;
}

void GridTransform::gather(const FaceSamples& X, const std::vector<double>& field, const GridBox& box,
                           FaceGradient& grad) const {
  const int p = params_.order, C = comps_;
  const Eigen::Index n = X.size();
  grad.dc = FacePoints::Zero(n, 3);
  grad.dn = FacePoints::Zero(n, 3);
  grad.da = Eigen::VectorXd::Zero(n);
  const long long nx = box.n[0], ny = box.n[1];
  const double omega[6] = {1, 1, 1, 2, 2, 2};
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < n; ++i) {
    const double a = X.areas[i];
    if (!(a > 0)) continue;
    const Eigen::Vector3d c = X.centers.row(i), nn = X.normals.row(i);
    double wx[16], wy[16], wz[16], dwx[16], dwy[16], dwz[16];
    const long long x0 = weights((c[0] - anchor_[0]) / h_, wx, dwx) - box.lo[0];
    const long long y0 = weights((c[1] - anchor_[1]) / h_, wy, dwy) - box.lo[1];
    const long long z0 = weights((c[2] - anchor_[2]) / h_, wz, dwz) - box.lo[2];
    // F = Σ_g L_g(c) field_g and its gradient (grid units) dF[axis].
    double F[6] = {0}, dF[3][6] = {{0}};
    for (int zz = 0; zz < p; ++zz)
      for (int yy = 0; yy < p; ++yy) {
        const double* r = &field[static_cast<size_t>(((z0 + zz) * ny + (y0 + yy)) * nx + x0) * C];
        double sx[6] = {0}, dsx[6] = {0};
        for (int xx = 0; xx < p; ++xx)
          for (int k = 0; k < C; ++k) {
            sx[k] += wx[xx] * r[xx * C + k];
            dsx[k] += dwx[xx] * r[xx * C + k];
          }
        const double wyz = wy[yy] * wz[zz], dy = dwy[yy] * wz[zz], dz = wy[yy] * dwz[zz];
        for (int k = 0; k < C; ++k) {
          F[k] += wyz * sx[k];
          dF[0][k] += wyz * dsx[k];
          dF[1][k] += dy * sx[k];
          dF[2][k] += dz * sx[k];
        }
      }
    // w = a n (current) or a (n_x², n_y², n_z², n_x n_y, n_x n_z, n_y n_z) (varifold);
    // dD/dw_c = ω_c F_c and dD/dc = Σ_c ω_c w_c ∇F_c.
    double wc[6];
    if (C == 3) {
      for (int k = 0; k < 3; ++k) wc[k] = a * nn[k];
    } else {
      wc[0] = a * nn[0] * nn[0], wc[1] = a * nn[1] * nn[1], wc[2] = a * nn[2] * nn[2];
      wc[3] = a * nn[0] * nn[1], wc[4] = a * nn[0] * nn[2], wc[5] = a * nn[1] * nn[2];
    }
    for (int axis = 0; axis < 3; ++axis) {
      double s = 0.0;
      for (int k = 0; k < C; ++k) s += omega[k] * wc[k] * dF[axis][k];
      grad.dc(i, axis) = s / h_;
    }
    if (C == 3) {
      grad.da[i] = nn[0] * F[0] + nn[1] * F[1] + nn[2] * F[2];
      for (int k = 0; k < 3; ++k) grad.dn(i, k) = a * F[k];
    } else {
      Eigen::Matrix3d G;
      G << F[0], F[3], F[4], F[3], F[1], F[5], F[4], F[5], F[2];
      const Eigen::Vector3d Gn = G * nn;
      grad.da[i] = nn.dot(Gn);
      grad.dn.row(i) = (2.0 * a) * Gn.transpose();
    }
  }
}

}  // namespace baresa::varifold_detail

namespace baresa::varifold_detail {

long long grid_nodes_estimate(const Eigen::Vector3d& extent, double h, int order) {
  double nodes = 1.0;
  for (int k = 0; k < 3; ++k) nodes *= std::floor(extent[k] / h) + 1 + order;
  return nodes > 1e18 ? static_cast<long long>(1e18) : static_cast<long long>(nodes);
}

namespace {

void check_grid_size(const GridBox& box, int comps, const char* what) {
  if (static_cast<double>(box.nodes()) * comps > static_cast<double>(kMaxGridValues))
    throw InputError(std::string("varifold: the ") + what + " spans " + std::to_string(box.nodes()) +
                     " grid nodes at this sigma and grid ratio (more than the grid method holds); "
                     "use --method dense or truncated");
}

}  // namespace

std::shared_ptr<GridTarget> make_grid_target(const FaceSamples& T, double sigma, OrientationKernel kernel,
                                             const GridParameters& p) {
  // Anchor: T's lowest centroid corner, so the nodes do not depend on where T's faces are listed.
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
  if (T.size() > 0) anchor = T.centers.colwise().minCoeff().transpose();
  auto g = std::make_shared<GridTarget>(sigma, kernel, p, anchor);
  g->box = g->transform.support(T);
  g->field_box = g->transform.grown(g->box);
  check_grid_size(g->field_box, g->transform.comps(), "target mesh");
  g->charges = g->transform.spread(T, g->box);
  g->field = g->transform.convolve(g->charges, g->box, g->field_box);
  g->tt = g->transform.dot(g->charges, g->box, g->field, g->field_box);
  return g;
}

void grid_distance(const GridTarget& T, const FaceSamples& S, double& ss, double& st, FaceGradient* grad) {
  const GridTransform& G = T.transform;
  const GridBox box = G.support(S);
  check_grid_size(box, G.comps(), "source mesh");
  ss = st = 0.0;
  if (box.nodes() == 0) {
    if (grad) {
      grad->dc = FacePoints::Zero(S.size(), 3);
      grad->dn = FacePoints::Zero(S.size(), 3);
      grad->da = Eigen::VectorXd::Zero(S.size());
    }
    return;
  }
  const std::vector<double> q = G.spread(S, box);
  std::vector<double> phi = G.convolve(q, box);  // K q_S on S's support
  ss = G.dot(q, box, phi, box);
  st = G.dot(q, box, T.field, T.field_box);  // q_S·K q_T (K symmetric)
  if (!grad) return;
  // dD~/dq_S = 2 ω (K q_S - K q_T): the field to read back at S's faces (ω applied there).
  const int C = G.comps();
  const GridBox& F = T.field_box;
  for (int z = 0; z < box.n[2]; ++z)
    for (int y = 0; y < box.n[1]; ++y)
      for (int x = 0; x < box.n[0]; ++x) {
        const long long k = ((static_cast<long long>(z) * box.n[1] + y) * box.n[0] + x) * C;
        const int fx = box.lo[0] + x - F.lo[0], fy = box.lo[1] + y - F.lo[1], fz = box.lo[2] + z - F.lo[2];
        const bool inside = fx >= 0 && fy >= 0 && fz >= 0 && fx < F.n[0] && fy < F.n[1] && fz < F.n[2];
        const double* t =
            inside ? &T.field[static_cast<size_t>(((static_cast<long long>(fz) * F.n[1] + fy) * F.n[0] + fx) * C)]
                   : nullptr;
        for (int c = 0; c < C; ++c)
          phi[static_cast<size_t>(k + c)] = 2.0 * (phi[static_cast<size_t>(k + c)] - (t ? t[c] : 0.0));
      }
  G.gather(S, phi, box, *grad);
}

}  // namespace baresa::varifold_detail
