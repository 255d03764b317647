#pragma once
// Finite-difference checks of hand-written gradients, shared by every suite.
//
// A gradient g of f at x is checked along several directions d: one smooth (low-frequency in
// space, the motion a solver takes) and several random ones (which excite every vertex and
// coordinate independently, so an error confined to a few entries or a wrong sign in one
// component shows: along one smooth direction an order-one error in a small part of the
// gradient can move <g, d> by well under a percent). For each d, <g, d> is compared with
// the central difference of t -> f(x + t d), Richardson-extrapolated.
#include <doctest/doctest.h>

#include <Eigen/Core>
#include <algorithm>
#include <baresa/core/mesh.hpp>
#include <cmath>
#include <random>
#include <vector>

namespace baresa::test {

// (4 D(eps/2) - D(eps)) / 3 with D(e) = (f(e) - f(-e)) / (2e): truncation error O(eps^4).
template <class F>
double central_difference(F f, double eps) {
  auto D = [&](double e) { return (f(e) - f(-e)) / (2 * e); };
  return (4 * D(0.5 * eps) - D(eps)) / 3;
}

// <a, b> and x + t d for Eigen arrays and for lists of them (paths, path codes).
template <class X>
double fd_dot(const X& a, const X& b) {
  return (a.array() * b.array()).sum();
}
template <class X>
double fd_dot(const std::vector<X>& a, const std::vector<X>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += fd_dot(a[i], b[i]);
  return s;
}
template <class X>
X fd_step(const X& x, double t, const X& d) {
  return x + t * d;
}
template <class X>
std::vector<X> fd_step(const std::vector<X>& x, double t, const std::vector<X>& d) {
  std::vector<X> y = x;
  for (size_t i = 0; i < y.size(); ++i) y[i] = fd_step(x[i], t, d[i]);
  return y;
}

// Random Gaussian array shaped like x, entries of standard deviation `scale`.
template <class X>
X random_like(const X& x, std::mt19937& rng, double scale) {
  std::normal_distribution<double> nd(0.0, scale);
  X d = x;
  for (Eigen::Index i = 0; i < d.size(); ++i) d.data()[i] = nd(rng);
  return d;
}
template <class X>
std::vector<X> random_like(const std::vector<X>& x, std::mt19937& rng, double scale) {
  std::vector<X> d;
  for (const auto& xi : x) d.push_back(random_like(xi, rng, scale));
  return d;
}

// A smooth vertex field on q (each coordinate a sine of a random linear form of position,
// mixed by a random matrix), of size `scale`.
inline Vertices smooth_direction(const Vertices& q, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Matrix3d A, B;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      A(i, j) = u(rng);
      B(i, j) = 3 * u(rng);
    }
  Vertices h(q.rows(), 3);
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    const Eigen::Vector3d p = q.row(i).transpose();
    Eigen::Vector3d s;
    for (int c = 0; c < 3; ++c) s(c) = std::sin(B.row(c).dot(p) + c);
    h.row(i) = (scale * (A * s)).transpose();
  }
  return h;
}

// One smooth direction of size `scale` on q, then `random` random ones of the same size.
inline std::vector<Vertices> vertex_directions(const Vertices& q, std::mt19937& rng, double scale,
                                               int random = 3) {
  std::vector<Vertices> d = {smooth_direction(q, rng, scale)};
  for (int i = 0; i < random; ++i) d.push_back(random_like(q, rng, scale));
  return d;
}

struct FdTolerance {
  double eps = 1e-5;     // step along a direction (the directions carry the length scale)
  double rel = 1e-6;     // relative to |<g, d>|
  double abs = 0.0;      // absolute floor (e.g. a fraction of f)
  bool richardson = true;  // false: plain central difference (noisy or non-smooth f)
};

// CHECKs <grad, d> against the central difference of f along each d; returns the largest
// error relative to its tolerance (<= 1 when all pass).
template <class X, class F>
double check_directional_derivatives(F f, const X& x, const X& grad, const std::vector<X>& dirs,
                                     FdTolerance tol = {}) {
  double worst = 0;
  for (size_t k = 0; k < dirs.size(); ++k) {
    auto along = [&](double t) { return f(fd_step(x, t, dirs[k])); };
    const double fd = tol.richardson ? central_difference(along, tol.eps)
                                     : (along(tol.eps) - along(-tol.eps)) / (2 * tol.eps);
    const double an = fd_dot(grad, dirs[k]);
    const double allowed = tol.rel * std::abs(an) + tol.abs;
    INFO("direction " << k << (k == 0 ? " (smooth or first)" : " (random)") << ": analytic " << an
                      << ", finite difference " << fd);
    CHECK(std::abs(fd - an) <= allowed);
    worst = std::max(worst, std::abs(fd - an) / std::max(allowed, 1e-300));
  }
  return worst;
}

// The largest |fd - g| and |g| over single entries of a path's points (entrywise_fd).
struct EntrywiseFd {
  double max_err = 0, max_g = 0;
};

// Entry j of point i: the central difference (f(x + h e) - f(x - h e)) / 2h of f at `path`
// against that entry of `grad`, folded into `c`.
template <class F, class Path>
void entrywise_fd(F f, const Path& path, const Path& grad, std::size_t i, Eigen::Index j, double h, EntrywiseFd& c) {
  Path a = path, b = path;
  a[i][j] += h;
  b[i][j] -= h;
  const double fd = (f(a) - f(b)) / (2 * h);
  c.max_err = std::max(c.max_err, std::abs(fd - grad[i][j]));
  c.max_g = std::max(c.max_g, std::abs(grad[i][j]));
}

}  // namespace baresa::test
