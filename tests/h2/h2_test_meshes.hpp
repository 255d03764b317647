#pragma once
// Small meshes and random fields for the H2 tests.
#include <baresa/core/backend.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/core/mesh_io.hpp>
#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "fd_check.hpp"
#include "test_shapes.hpp"
#include "test_support.hpp"

namespace h2test {

// The double-precision reference backend (the oracle).
inline const baresa::ComputeOptions kRef{baresa::Backend::Reference, baresa::Precision::Float64, ""};

// The paper's defaults and each parameter alone.
inline std::vector<baresa::H2Parameters> parameter_sets() {
  std::vector<baresa::H2Parameters> sets = {baresa::H2Parameters{}};
  for (int i = 0; i < 6; ++i) {
    double v[6] = {0, 0, 0, 0, 0, 0};
    v[i] = 1;
    sets.push_back({v[0], v[1], v[2], v[3], v[4], v[5]});
  }
  return sets;
}

using baresa::Faces;
using baresa::Mesh;
using baresa::Vertices;

// Unit icosphere (closed, genus 0, outward-oriented) after `levels` 4:1 subdivisions.
inline Mesh icosphere(int levels) { return baresa::test::icosphere(levels); }

// An irregular closed mesh: icosphere with bumps, stretched and sheared (non-uniform triangles).
inline Mesh lumpy_sphere(int levels, unsigned seed = 7) {
  Mesh m = icosphere(levels);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const Eigen::Vector3d p = m.V.row(i).transpose();
    const double r = 1.0 + 0.15 * std::sin(3 * p.x()) * std::cos(2 * p.y()) + 0.05 * u(rng);
    m.V.row(i) = (r * p).transpose();
  }
  Eigen::Matrix3d S;
  S << 1.3, 0.2, 0.0, 0.0, 0.8, 0.1, 0.1, 0.0, 1.0;
  m.V = (m.V * S.transpose()).eval();
  return m;
}

// lumpy_sphere with the faces around +z removed: an open surface with a boundary loop and
// unreferenced vertices (the vertices are kept).
inline Mesh open_lumpy_sphere(int levels) {
  Mesh m = lumpy_sphere(levels);
  std::vector<int> keep;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    double z = 0;
    for (int c = 0; c < 3; ++c) z += m.V(m.F(f, c), 2) / 3.0;
    if (z < 0.6) keep.push_back(static_cast<int>(f));
  }
  Faces F(static_cast<Eigen::Index>(keep.size()), 3);
  for (size_t i = 0; i < keep.size(); ++i) F.row(i) = m.F.row(keep[i]);
  m.F = F;
  return m;
}

inline Vertices random_field(Eigen::Index n, std::mt19937& rng, double scale = 1.0) {
  std::normal_distribution<double> d(0, 1);
  Vertices h(n, 3);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) h(i, c) = scale * d(rng);
  return h;
}

// A smooth deformation field of a mesh (low-frequency in space), for path tests on bodies:
// the FD helper's smooth direction (same draws from rng).
inline Vertices smooth_field(const Vertices& q, std::mt19937& rng, double scale) {
  return baresa::test::smooth_direction(q, rng, scale);
}

inline double total_area(const Mesh& m) {
  double a = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d e1 = (m.V.row(m.F(f, 1)) - m.V.row(m.F(f, 0))).transpose();
    const Eigen::Vector3d e2 = (m.V.row(m.F(f, 2)) - m.V.row(m.F(f, 0))).transpose();
    a += 0.5 * e1.cross(e2).norm();
  }
  return a;
}

// template_low.obj (1558 vertices) when the shared data is present, else an empty mesh.
inline Mesh body_low() {
  const std::string d = baresa::test::makehuman_dir();
  if (d.empty()) return {};
  return baresa::read_mesh(d + "/template_low.obj");
}

inline Mesh body_full() {
  const std::string d = baresa::test::makehuman_dir();
  if (d.empty()) return {};
  return baresa::read_mesh(d + "/template.obj");
}

// The six terms of an H2Terms by index: a0, a1, b1, c1, d1, a2.
inline double term(const baresa::H2Terms& t, int i) {
  const double v[6] = {t.a0, t.a1, t.b1, t.c1, t.d1, t.a2};
  return v[i];
}

inline double dot(const Vertices& a, const Vertices& b) { return (a.array() * b.array()).sum(); }

inline double dot(const std::vector<Vertices>& a, const std::vector<Vertices>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += dot(a[i], b[i]);
  return s;
}

}  // namespace h2test
