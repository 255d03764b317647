#pragma once
// Closed test surfaces generated in code (outward-oriented, counter-clockwise seen from
// outside): tetrahedron, icosphere, torus, box. Shared by the test suites and the fuzz targets.
#include <array>
#include <baresa/core/mesh.hpp>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace baresa::test {

// The tetrahedron with vertices 0, e_x, e_y, e_z (4 vertices, 4 faces).
inline Mesh tetrahedron() {
  Mesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.F.resize(4, 3);
  m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return m;
}

// Icosahedron subdivided `levels` times, vertices on the sphere of `radius` about `centre`.
inline Mesh icosphere(int levels, double radius = 1.0,
                      const Eigen::Vector3d& centre = Eigen::Vector3d::Zero()) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0},  {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t},  {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},   {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4},  {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},   {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11},  {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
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
    std::vector<std::array<int, 3>> g;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], a, c});
      g.push_back({tri[1], b, a});
      g.push_back({tri[2], c, b});
      g.push_back({a, b, c});
    }
    f.swap(g);
  }
  Mesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (size_t i = 0; i < v.size(); ++i) m.V.row(i) = (centre + radius * v[i]).transpose();
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (size_t i = 0; i < f.size(); ++i) m.F.row(i) << f[i][0], f[i][1], f[i][2];
  return m;
}

// Torus about the Y axis: major radius R, minor radius r, n x m quads split in two.
inline Mesh torus(double R, double r, int n, int m) {
  Mesh t;
  t.V.resize(n * m, 3);
  t.F.resize(2 * n * m, 3);
  const double pi = 3.14159265358979323846;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2 * pi * i / n, w = 2 * pi * j / m;
      t.V.row(i * m + j) << (R + r * std::cos(w)) * std::cos(u), r * std::sin(w),
          -(R + r * std::cos(w)) * std::sin(u);
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const int a = i * m + j, b = ((i + 1) % n) * m + j, c = ((i + 1) % n) * m + (j + 1) % m,
                d = i * m + (j + 1) % m;
      t.F.row(2 * (i * m + j)) << a, b, c;
      t.F.row(2 * (i * m + j) + 1) << a, c, d;
    }
  return t;
}

// Axis-aligned box [lo, hi] as 12 triangles.
inline Mesh box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Mesh b;
  b.V.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    b.V.row(i) << ((i & 1) ? hi.x() : lo.x()), ((i & 2) ? hi.y() : lo.y()), ((i & 4) ? hi.z() : lo.z());
  b.F.resize(12, 3);
  b.F << 0, 2, 1, 1, 2, 3,  // z = lo
      4, 5, 6, 5, 7, 6,     // z = hi
      0, 1, 4, 1, 5, 4,     // y = lo
      2, 6, 3, 3, 6, 7,     // y = hi
      0, 4, 2, 2, 4, 6,     // x = lo
      1, 3, 5, 3, 7, 5;     // x = hi
  return b;
}

// Concatenation of meshes (vertex indices offset).
inline Mesh concatenate(const std::vector<Mesh>& parts) {
  Mesh out;
  Eigen::Index nv = 0, nf = 0;
  for (const auto& p : parts) nv += p.V.rows(), nf += p.F.rows();
  out.V.resize(nv, 3);
  out.F.resize(nf, 3);
  nv = nf = 0;
  for (const auto& p : parts) {
    out.V.middleRows(nv, p.V.rows()) = p.V;
    out.F.middleRows(nf, p.F.rows()) = p.F.array() + static_cast<int>(nv);
    nv += p.V.rows();
    nf += p.F.rows();
  }
  return out;
}

}  // namespace baresa::test
