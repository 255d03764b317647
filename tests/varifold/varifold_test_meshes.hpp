#pragma once
// Small meshes for the varifold tests: icospheres, deformed copies, perturbations.
#include <baresa/mesh.hpp>
#include <cmath>
#include <map>
#include <random>
#include <utility>

namespace baresa::test {

// Unit icosphere, `levels` times 4-split (20·4^levels faces), outward normals.
inline Mesh icosphere(int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0},  {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t},  {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> g;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], a, c});
      g.push_back({tri[1], b, a});
      g.push_back({tri[2], c, b});
      g.push_back({a, b, c});
    }
    f = std::move(g);
  }
  Mesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = v[i];
  for (size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i];
  return m;
}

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
