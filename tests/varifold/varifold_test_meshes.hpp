#pragma once
// Small meshes for the varifold tests: icospheres, deformed copies, perturbations.
#include <baresa/core/mesh.hpp>
#include <cmath>
#include <map>
#include <random>
#include <utility>

#include "test_shapes.hpp"

namespace baresa::test {

// icosphere(levels, radius, centre) comes from tests/test_shapes.hpp.

// A smooth non-convex deformation of the sphere (a bumpy ellipsoid), scaled to ~`size` m.
inline Mesh bumpy(const Mesh& sphere, double size, double phase = 0.0) {
  Mesh m = sphere;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const Eigen::Vector3d p = m.V.row(i);
    const double r = 1.0 + 0.25 * std::sin(3.0 * p.x() + phase) * std::cos(2.0 * p.y()) +
                     0.1 * std::sin(5.0 * p.z() - phase);
    m.V.row(i) = (size * 0.5 * r) * Eigen::Vector3d(p.x() * 0.7, p.y() * 1.3, p.z());
  }
  return m;
}

// Every vertex moved by a random vector of length `amount`.
inline Mesh jitter(const Mesh& mesh, double amount, unsigned seed) {
  Mesh m = mesh;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    Eigen::Vector3d d(n(rng), n(rng), n(rng));
    m.V.row(i) += amount * d.normalized().transpose();
  }
  return m;
}

// Every vertex moved by a smooth field of magnitude ~`amount`.
inline Mesh smooth_shift(const Mesh& mesh, double amount) {
  Mesh m = mesh;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const Eigen::Vector3d p = m.V.row(i);
    m.V.row(i) += amount * Eigen::Vector3d(std::sin(2.0 * p.y() + 0.3), std::cos(1.5 * p.z()),
                                           std::sin(p.x() - 0.7)).transpose() / std::sqrt(3.0);
  }
  return m;
}

inline double diagonal(const Mesh& m) {
  return (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
}

}  // namespace baresa::test
