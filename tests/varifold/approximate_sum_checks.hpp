#pragma once
// What the suites of the approximate sum methods (clustered, grid) check alike: their cases on
// bodies, and the finite-difference check of the gradient.
#include <doctest/doctest.h>

#include <baresa/varifold/varifold.hpp>
#include <cmath>
#include <random>

namespace baresa::test {

// Runs f(k, sigma, T) for both kernels, σ = 0.4 and 0.2 m, and T = `far` (a posed body, the
// start of a registration) and `near` (a small smooth perturbation, near its end).
template <class F>
void for_each_body_case(const Mesh& far, const Mesh& near, F f) {
  for (auto k : {OrientationKernel::Current, OrientationKernel::Varifold})
    for (double sigma : {0.4, 0.2})
      for (const Mesh* T : {&far, &near}) {
        CAPTURE(to_string(k));
        CAPTURE(sigma);
        CAPTURE(T == &far);
        f(k, sigma, *T);
      }
}

// Along three random unit directions d (normal draws), <g, d> against the central difference
// (f(S + h d) - f(S - h d)) / 2h, h = 1e-6, of the distance to a prepared target:
// checks |fd - <g, d>| <= relative |<g, d>| + 1e-9 |g| for the gradient g of vk's distance
// from S to `target` at S.
inline void check_distance_gradient(const VarifoldKernel& vk, const Mesh& S, const VarifoldKernel::Target& target, const Vertices& g,
                             std::mt19937& rng, std::normal_distribution<double>& nd, double relative) {
  for (int trial = 0; trial < 3; ++trial) {
    Vertices dir(S.V.rows(), 3);
    for (Eigen::Index i = 0; i < dir.size(); ++i) dir.data()[i] = nd(rng);
    dir /= dir.norm();
    const double h = 1e-6;
    Mesh p = S, m = S;
    p.V += h * dir;
    m.V -= h * dir;
    const double fd = (vk.distance(p, target, nullptr) - vk.distance(m, target, nullptr)) / (2 * h);
    const double an = (g.array() * dir.array()).sum();
    CAPTURE(trial);
    CHECK(std::abs(fd - an) <= relative * std::abs(an) + 1e-9 * g.norm());
  }
}

}  // namespace baresa::test
