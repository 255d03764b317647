// Grid Gauss transform: kernel sums at coarse σ as a quadratic form on a regular grid whose
// spacing follows σ (varifold_detail.hpp, "Grid Gauss transform"; docs/multiscale.md).
#include <baresa/core/error.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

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

// Runs f(part, begin, end) over `parts` consecutive ranges of [0, n) on as many threads
// (plain std::thread, joined: no spinning workers against the OpenCL runtime's threads or
// other processes). Every part's range depends on n and parts only: reproducible results.
template <class F>
void parallel_ranges(long long n, int parts, F&& f) {
  if (parts <= 1 || n < 2) {
    f(0, 0LL, n);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 1; t < parts; ++t) pool.emplace_back([&, t] { f(t, n * t / parts, n * (t + 1) / parts); });
  f(0, 0LL, n / parts);
  for (auto& th : pool) th.join();
}

int worker_count(long long work) {
  const unsigned hw = std::thread::hardware_concurrency();
  const int cap = static_cast<int>(std::min(8u, std::max(1u, hw)));
  return static_cast<int>(std::max<long long>(1, std::min<long long>(cap, work / 4096 + 1)));
}

// Lagrange weights of the P-point stencil at fraction f (and derivatives).
template <int P>
inline void lagrange(double f, const double* denom, double* w, double* dw) {
  for (int m = 0; m < P; ++m) {
    double v = 1.0, d = 0.0;
    for (int j = 0; j < P; ++j) {
      if (j == m) continue;
      const double x = f - (j - (P / 2 - 1));
      d = d * x + v;
      v *= x;
    }
    w[m] = v / denom[m];
    if (dw) dw[m] = d / denom[m];
  }
}

// A face's weight: a n (C = 3) or a (n_x², n_y², n_z², n_x n_y, n_x n_z, n_y n_z) (C = 6).
template <int C>
inline void face_weight(double a, const Eigen::Vector3d& n, double* w) {
  if (C == 3) {
    for (int k = 0; k < 3; ++k) w[k] = a * n[k];
  } else {
    w[0] = a * n[0] * n[0], w[1] = a * n[1] * n[1], w[2] = a * n[2] * n[2];
    w[3] = a * n[0] * n[1], w[4] = a * n[0] * n[2], w[5] = a * n[1] * n[2];
  }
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

namespace {

// The order's constants of the bound: max_f |Π_m (f - o_m)|, the Lebesgue constant and
// max_s |H_p e^{-s²}| / p!, computed once per order.
struct OrderConstants {
  double node_poly = 0, lebesgue = 0, derivative = 0;
};

OrderConstants order_constants(int p) {
  static std::mutex mutex;
  static std::vector<OrderConstants> cache(17);
  static std::vector<bool> known(17, false);
  std::lock_guard<std::mutex> lock(mutex);
  if (p >= 0 && p <= 16 && known[static_cast<size_t>(p)]) return cache[static_cast<size_t>(p)];
  OrderConstants k;
  // max over f in [0, 1] of |Π_m (f - o_m)| and of the Lebesgue function Σ_m |l_m(f)|.
  double node_poly = 0.0, lebesgue = 0.0;
  for (int q = 0; q <= 20000; ++q) {
    const double f = q / 20000.0;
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
  double factorial = 1.0;
  for (int j = 2; j <= p; ++j) factorial *= j;
  k.node_poly = node_poly * (1.0 + 1e-4);
  k.lebesgue = lebesgue * (1.0 + 1e-4);
  k.derivative = hermite_function_max(p) / factorial;
  if (p >= 0 && p <= 16) {
    cache[static_cast<size_t>(p)] = k;
    known[static_cast<size_t>(p)] = true;
  }
  return k;
}

}  // namespace

GridKernelBound grid_kernel_bound(const GridParameters& gp) {
  const int p = gp.order;
  GridKernelBound b;
  const OrderConstants k = order_constants(p);
  const double lebesgue = k.lebesgue;
  const double r = gp.radius > 0 ? gp.radius : grid_radius(p, gp.ratio);
  b.interpolation = std::pow(1.0 / gp.ratio, p) * k.derivative * k.node_poly;
  b.lebesgue = lebesgue;
  b.truncation = std::exp(-r * r);
  b.per_axis = (lebesgue + 1.0) * b.interpolation + lebesgue * lebesgue * b.truncation;
  b.kernel = std::pow(1.0 + b.per_axis, 3) - 1.0;
  return b;
}

double grid_radius(int order, double ratio) {
  GridParameters p;
  p.order = order;
  p.ratio = ratio;
  p.radius = 5.0;
  const GridKernelBound b = grid_kernel_bound(p);
  const double target = 0.05 * (b.lebesgue + 1.0) * b.interpolation / (b.lebesgue * b.lebesgue);
  const double r = target > 0 ? std::sqrt(std::max(0.0, -std::log(target))) : 5.0;
  return std::clamp(r, 3.5, 5.0);
}

GridTransform::GridTransform(double sigma, OrientationKernel kernel, const GridParameters& p,
                             const Eigen::Vector3d& anchor)
    : sigma_(sigma), h_(sigma / p.ratio), kernel_(kernel), params_(p), anchor_(anchor) {
  if (p.order < 2 || p.order % 2 != 0 || p.order > 16)
    throw InputError("varifold: grid order must be even, 2..16, got " + std::to_string(p.order));
  if (!(p.ratio > 0) || !std::isfinite(p.ratio))
    throw InputError("varifold: grid ratio must be a positive number");
  comps_ = kernel == OrientationKernel::Current ? 3 : 6;
  const double r = p.radius > 0 ? p.radius : grid_radius(p.order, p.ratio);
  reach_ = static_cast<int>(std::ceil(r * p.ratio));
  taps_.resize(static_cast<size_t>(reach_) + 1);
  for (int d = 0; d <= reach_; ++d) {
    const double x = d / p.ratio;  // (d h / σ)
    taps_[static_cast<size_t>(d)] = x <= r ? std::exp(-x * x) : 0.0;
  }
  denom_.resize(static_cast<size_t>(p.order));
  for (int m = 0; m < p.order; ++m) denom_[static_cast<size_t>(m)] = stencil_denominator(m, p.order);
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

namespace {

#define BARESA_INLINE inline __attribute__((always_inline))

template <int P, int C>
BARESA_INLINE void spread_faces(const FaceSamples& X, const GridBox& box, const Eigen::Vector3d& anchor, double h,
                  const double* denom, long long begin, long long end, std::vector<double>& q) {
  const long long nx = box.n[0], ny = box.n[1];
  double wx[P], wy[P], wz[P], row[P * C], wc[C];
  for (long long i = begin; i < end; ++i) {
    const double a = X.areas[i];
    if (!(a > 0)) continue;
    const Eigen::Vector3d c = X.centers.row(i), nn = X.normals.row(i);
    face_weight<C>(a, nn, wc);
    long long first[3];
    double* ws[3] = {wx, wy, wz};
    for (int k = 0; k < 3; ++k) {
      const double t = (c[k] - anchor[k]) / h, fl = std::floor(t);
      lagrange<P>(t - fl, denom, ws[k], nullptr);
      first[k] = static_cast<long long>(fl) - (P / 2 - 1) - box.lo[k];
    }
    for (int xx = 0; xx < P; ++xx)
      for (int k = 0; k < C; ++k) row[xx * C + k] = wx[xx] * wc[k];
    for (int zz = 0; zz < P; ++zz)
      for (int yy = 0; yy < P; ++yy) {
        const double s = wz[zz] * wy[yy];
        double* dst = &q[static_cast<size_t>(((first[2] + zz) * ny + (first[1] + yy)) * nx + first[0]) * C];
        for (int k = 0; k < P * C; ++k) dst[k] += s * row[k];
      }
  }
}

template <int P, int C>
BARESA_INLINE void gather_faces(const FaceSamples& X, const std::vector<double>& field, const GridBox& box,
                  const Eigen::Vector3d& anchor, double h, const double* denom, long long begin,
                  long long end, FaceGradient& grad) {
  const long long nx = box.n[0], ny = box.n[1];
  const double omega[6] = {1, 1, 1, 2, 2, 2};
  for (long long i = begin; i < end; ++i) {
    const double a = X.areas[i];
    if (!(a > 0)) continue;
    const Eigen::Vector3d c = X.centers.row(i), nn = X.normals.row(i);
    double w[3][P], dw[3][P];
    long long first[3];
    for (int k = 0; k < 3; ++k) {
      const double t = (c[k] - anchor[k]) / h, fl = std::floor(t);
      lagrange<P>(t - fl, denom, w[k], dw[k]);
      first[k] = static_cast<long long>(fl) - (P / 2 - 1) - box.lo[k];
    }
    // F = Σ_g L_g(c) field_g and its gradient in grid units (dF[axis]).
    double F[C] = {0}, dF[3][C] = {{0}};
    for (int zz = 0; zz < P; ++zz) {
      double sy[C] = {0}, dsy_x[C] = {0}, dsy_y[C] = {0};
      for (int yy = 0; yy < P; ++yy) {
        const double* r = &field[static_cast<size_t>(((first[2] + zz) * ny + (first[1] + yy)) * nx + first[0]) * C];
        double sx[C] = {0}, dsx[C] = {0};
        for (int xx = 0; xx < P; ++xx)
          for (int k = 0; k < C; ++k) {
            sx[k] += w[0][xx] * r[xx * C + k];
            dsx[k] += dw[0][xx] * r[xx * C + k];
          }
        for (int k = 0; k < C; ++k) {
          sy[k] += w[1][yy] * sx[k];
          dsy_x[k] += w[1][yy] * dsx[k];
          dsy_y[k] += dw[1][yy] * sx[k];
        }
      }
      for (int k = 0; k < C; ++k) {
        F[k] += w[2][zz] * sy[k];
        dF[0][k] += w[2][zz] * dsy_x[k];
        dF[1][k] += w[2][zz] * dsy_y[k];
        dF[2][k] += dw[2][zz] * sy[k];
      }
    }
    // dD/dw_c = ω_c F_c and dD/dc = Σ_c ω_c w_c ∇F_c (metres: / h).
    double wc[C];
    face_weight<C>(a, nn, wc);
    for (int axis = 0; axis < 3; ++axis) {
      double s = 0.0;
      for (int k = 0; k < C; ++k) s += omega[k] * wc[k] * dF[axis][k];
      grad.dc(i, axis) = s / h;
    }
    if (C == 3) {
      grad.da[i] = nn[0] * F[0] + nn[1] * F[1] + nn[2] * F[2];
      for (int k = 0; k < 3; ++k) grad.dn(i, k) = a * F[k];
    } else {
      Eigen::Matrix3d G;
      G << F[0], F[3], F[4], F[3], F[1], F[C > 5 ? 5 : 0], F[4], F[C > 5 ? 5 : 0], F[2];
      const Eigen::Vector3d Gn = G * nn;
      grad.da[i] = nn.dot(Gn);
      grad.dn.row(i) = (2.0 * a) * Gn.transpose();
    }
  }
}

// The same loops compiled for AVX2 + FMA (4 doubles per instruction), chosen at run time on
// CPUs that have them; the library itself is built for the baseline x86-64.
#if defined(__x86_64__) && defined(__GNUC__)
#define BARESA_HAVE_AVX2_CLONES 1
template <int P, int C>
__attribute__((target("avx2,fma"))) void spread_faces_avx2(const FaceSamples& X, const GridBox& box,
                                                          const Eigen::Vector3d& anchor, double h,
                                                          const double* denom, long long begin, long long end,
                                                          std::vector<double>& q) {
  spread_faces<P, C>(X, box, anchor, h, denom, begin, end, q);
}
template <int P, int C>
__attribute__((target("avx2,fma"))) void gather_faces_avx2(const FaceSamples& X, const std::vector<double>& field,
                                                          const GridBox& box, const Eigen::Vector3d& anchor,
                                                          double h, const double* denom, long long begin,
                                                          long long end, FaceGradient& grad) {
  gather_faces<P, C>(X, field, box, anchor, h, denom, begin, end, grad);
}
__attribute__((target("avx2,fma"))) void axpy_avx2(double* y, const double* x, double a, long long n) {
  for (long long e = 0; e < n; ++e) y[e] += a * x[e];
}
bool have_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}
#endif

inline void axpy(double* y, const double* x, double a, long long n) {
#ifdef BARESA_HAVE_AVX2_CLONES
  if (have_avx2()) return axpy_avx2(y, x, a, n);
#endif
  for (long long e = 0; e < n; ++e) y[e] += a * x[e];
}

// Calls f.template operator()<P, C>() for the runtime order p and comps.
template <class F>
void dispatch(int p, int comps, F&& f) {
  auto with_c = [&](auto P) {
    if (comps == 3) f(P, std::integral_constant<int, 3>{});
    else f(P, std::integral_constant<int, 6>{});
  };
  switch (p) {
    case 2: with_c(std::integral_constant<int, 2>{}); break;
    case 4: with_c(std::integral_constant<int, 4>{}); break;
    case 6: with_c(std::integral_constant<int, 6>{}); break;
    case 8: with_c(std::integral_constant<int, 8>{}); break;
    case 10: with_c(std::integral_constant<int, 10>{}); break;
    case 12: with_c(std::integral_constant<int, 12>{}); break;
    case 14: with_c(std::integral_constant<int, 14>{}); break;
    default: with_c(std::integral_constant<int, 16>{}); break;
  }
}

}  // namespace

std::vector<double> GridTransform::spread(const FaceSamples& X, const GridBox& box) const {
  const size_t total = static_cast<size_t>(box.nodes()) * static_cast<size_t>(comps_);
  const long long n = X.size();
  const int parts = worker_count(n);
  // Per-part grids over fixed ranges of faces, added in part order: reproducible.
  std::vector<std::vector<double>> grids(static_cast<size_t>(parts));
  parallel_ranges(n, parts, [&](int t, long long begin, long long end) {
    std::vector<double>& q = grids[static_cast<size_t>(t)];
    q.assign(total, 0.0);
    dispatch(params_.order, comps_, [&](auto P, auto C) {
#ifdef BARESA_HAVE_AVX2_CLONES
      if (have_avx2())
        return spread_faces_avx2<decltype(P)::value, decltype(C)::value>(X, box, anchor_, h_, denom_.data(), begin,
                                                                          end, q);
#endif
      spread_faces<decltype(P)::value, decltype(C)::value>(X, box, anchor_, h_, denom_.data(), begin, end, q);
    });
  });
  std::vector<double> q = std::move(grids[0]);
  parallel_ranges(static_cast<long long>(total), parts, [&](int, long long begin, long long end) {
    for (int t = 1; t < parts; ++t) {
      const double* g = grids[static_cast<size_t>(t)].data();
      for (long long k = begin; k < end; ++k) q[static_cast<size_t>(k)] += g[k];
    }
  });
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
    // Rows that hold only zeros (a surface leaves most of its box empty) are skipped: for the
    // x pass whole lines, for the others single rows. Skipping adds nothing, so the result is
    // the same.
    const long long rows = outer * nin, row_len = axis == 0 ? nin * run : run;
    std::vector<char> nonzero(static_cast<size_t>(axis == 0 ? outer : rows), 0);
    for (long long r = 0; r < static_cast<long long>(nonzero.size()); ++r) {
      const double* x = src.data() + r * row_len;
      for (long long e = 0; e < row_len; ++e)
        if (x[e] != 0.0) {
          nonzero[static_cast<size_t>(r)] = 1;
          break;
        }
    }
    const long long items = outer * nout;
    parallel_ranges(items, worker_count(items * run / 64), [&](int, long long begin, long long end) {
    for (long long item = begin; item < end; ++item) {
      {
        const long long o = item / nout;
        if (axis == 0 && !nonzero[static_cast<size_t>(o)]) continue;
        const int j = static_cast<int>(item % nout);
        const double* s = src.data() + o * nin * run;
        double* d = dst.data() + o * nout * run;
        const int lo = std::max(0, j + shift - R), hi = std::min(nin - 1, j + shift + R);
        double* dj = d + static_cast<long long>(j) * run;
        for (int k = lo; k <= hi; ++k) {
          if (axis > 0 && !nonzero[static_cast<size_t>(o * nin + k)]) continue;
          const double w = taps_[static_cast<size_t>(std::abs(k - j - shift))];
          const double* sk = s + static_cast<long long>(k) * run;
          axpy(dj, sk, w, run);
        }
      }
    }
    });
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
  const long long n = X.size();
  grad.dc = FacePoints::Zero(n, 3);
  grad.dn = FacePoints::Zero(n, 3);
  grad.da = Eigen::VectorXd::Zero(n);
  parallel_ranges(n, worker_count(n), [&](int, long long begin, long long end) {
    dispatch(params_.order, comps_, [&](auto P, auto C) {
#ifdef BARESA_HAVE_AVX2_CLONES
      if (have_avx2())
        return gather_faces_avx2<decltype(P)::value, decltype(C)::value>(X, field, box, anchor_, h_,
                                                                          denom_.data(), begin, end, grad);
#endif
      gather_faces<decltype(P)::value, decltype(C)::value>(X, field, box, anchor_, h_, denom_.data(), begin,
                                                            end, grad);
    });
  });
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
                     "use the dense or truncated sum method");
}

}  // namespace

std::shared_ptr<GridTarget> make_grid_target(const FaceSamples& T, double sigma, OrientationKernel kernel,
                                             const GridParameters& p) {
  // Anchor: T's lowest centroid corner, so the nodes do not depend on where T's faces are listed.
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
  if (T.size() > 0) anchor = T.centers.colwise().minCoeff().transpose();
  auto g = std::make_shared<GridTarget>(sigma, kernel, p, anchor);
  g->box = g->transform.support(T);
  check_grid_size(g->box, g->transform.comps(), "target mesh");
  g->charges = g->transform.spread(T, g->box);
  g->tt = g->transform.dot(g->charges, g->box, g->transform.convolve(g->charges, g->box), g->box);
  return g;
}

std::shared_ptr<const std::vector<double>> GridTarget::field_on(const GridBox& source_box) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!field_ || field_box_.lo != source_box.lo || field_box_.n != source_box.n) {
    field_ = std::make_shared<const std::vector<double>>(transform.convolve(charges, box, source_box));
    field_box_ = source_box;
  }
  return field_;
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
  const auto phi_t = T.field_on(box);            // K q_T there
  ss = G.dot(q, box, phi, box);
  st = G.dot(q, box, *phi_t, box);  // q_S·K q_T (K symmetric)
  if (!grad) return;
  // dD~/dq_S = 2 ω (K q_S - K q_T): the field to read back at S's faces (ω applied there).
  for (size_t k = 0; k < phi.size(); ++k) phi[k] = 2.0 * (phi[k] - (*phi_t)[k]);
  G.gather(S, phi, box, *grad);
}

}  // namespace baresa::varifold_detail
