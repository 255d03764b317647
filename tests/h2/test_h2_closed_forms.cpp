// Closed forms of every term of the split H2 metric (docs/theory.md §2), each worked out by hand on
// meshes whose geometry is known exactly, for every backend (reference, OpenCL fp64 and fp32)
// and through every entry point (terms with h = k and with h != k, the path energy of a
// two-point path whose midpoint is q, its gradient, the flat map, the foot-point gradient
// through Euler's identity for the terms' degrees of homogeneity in q). Each case runs with one
// weight at a time (the other five at zero), so a weight applied to the wrong term, or a
// term scaled inside one backend, fails here rather than only against the other backend.
//
// The flat patch is an n x n grid of spacing s on a tilted plane (tangent frame u, v, normal
// n = u x v), each cell split along its (i,j)-(i+1,j+1) diagonal into two right isosceles
// triangles. On it, with interior vertex p:
//   - cotangent weights: 1 on axis edges (two 45° opposite angles), 0 on diagonals (two 90°);
//   - lumped mass of an interior vertex: 6 triangles of area s²/2, a third each: M = s²;
//   - the hat function φ_p has ∫|∇φ_p|² = 4 and ∫(∂_u φ_p)² = ∫(∂_v φ_p)² = 2 (its six face
//     gradients are ±(1,0), ±(0,1), ±(1,-1) in grid units, each on area 1/2);
//   - a linear in-plane field h = L (x - o), L = [u v] A [u v]ᵀ, has on every face
//     shear |S|² - tr(S)²/2, stretch tr(S)²/2, rotation |Ω|² (S, Ω the symmetric and
//     antisymmetric parts of A), bending 0.
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <baresa/cl/context.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <cmath>
#include <optional>

#include "h2/h2_test_meshes.hpp"

using namespace baresa;
using namespace h2test;

namespace {

struct Grid {
  Mesh mesh;
  int n = 0;
  double s = 0;
  Eigen::Vector3d o, u, v, nrm;
  int at(int i, int j) const { return i * n + j; }
  double area() const { return (n - 1) * (n - 1) * s * s; }
};

Grid tilted_grid(int n, double s) {
  Grid g;
  g.n = n;
  g.s = s;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  g.u = R.col(0);
  g.v = R.col(1);
  g.nrm = g.u.cross(g.v);
  g.o = Eigen::Vector3d(0.2, -0.1, 0.4);
  g.mesh.V.resize(n * n, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) g.mesh.V.row(g.at(i, j)) = (g.o + s * (i * g.u + j * g.v)).transpose();
  g.mesh.F.resize(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const int a = g.at(i, j), b = g.at(i + 1, j), c = g.at(i + 1, j + 1), d = g.at(i, j + 1);
      g.mesh.F.row(f++) << a, b, c;  // right angle at b, counter-clockwise about n
      g.mesh.F.row(f++) << a, c, d;  // right angle at d
    }
  return g;
}

// The linear in-plane field of the 2x2 matrix A (in the u, v frame).
Vertices in_plane_linear(const Grid& g, const Eigen::Matrix2d& A) {
  Eigen::Matrix<double, 3, 2> P;
  P << g.u, g.v;
  const Eigen::Matrix3d L = P * A * P.transpose();
  return (g.mesh.V.rowwise() - g.o.transpose()) * L.transpose();
}

// Expected unweighted terms (a0, a1, b1, c1, d1, a2); empty where no closed form is used.
using Expected = std::array<std::optional<double>, 6>;

struct Case {
  std::string name;
  Mesh mesh;
  Vertices h;
  Expected expect;
};

double term(const H2Terms& t, int i) {
  const double v[6] = {t.a0, t.a1, t.b1, t.c1, t.d1, t.a2};
  return v[i];
}

std::vector<ComputeOptions> backends() {
  std::vector<ComputeOptions> b = {kRef, {Backend::OpenCL, Precision::Float32, ""}};
  if (cl::Context::get().device().fp64) b.push_back({Backend::OpenCL, Precision::Float64, ""});
  else MESSAGE("SKIP: the OpenCL device has no fp64; fp64 closed forms skipped");
  return b;
}

// Every entry point of H2Metric against the closed form, one weight at a time.
void check_case(const Case& c) {
  const char* names[6] = {"a0", "a1", "b1", "c1", "d1", "a2"};
  double scale = 0;  // size of the case: the largest expected term
  for (const auto& e : c.expect)
    if (e) scale = std::max(scale, std::abs(*e));
  REQUIRE(scale > 0);
  const Eigen::Index nV = c.mesh.V.rows();
  for (const ComputeOptions& co : backends()) {
    const double tol = co.precision == Precision::Float32 ? 2e-5 : 1e-10;
    for (int w = 0; w < 6; ++w) {
      if (!c.expect[w]) continue;
      double p[6] = {0, 0, 0, 0, 0, 0};
      p[w] = 1.7;  // not 1: a weight applied twice or dropped shows
      const H2Metric G(c.mesh.F, nV, {p[0], p[1], p[2], p[3], p[4], p[5]}, co);
      const double want = 1.7 * *c.expect[w];
      const double slack = tol * 1.7 * scale;
      CAPTURE(c.name);
      CAPTURE(G.device_description());
      CAPTURE(names[w]);
      CAPTURE(want);
      const H2Terms t = G.terms(c.mesh.V, c.h, c.h);
      CHECK(std::abs(term(t, w) - want) <= slack);
      for (int i = 0; i < 6; ++i)
        if (i != w) CHECK(term(t, i) == 0.0);  // zero weight: exactly nothing
      // h != k (the polarised path on the device): G(h, 2h) = 2 G(h, h).
      CHECK(std::abs(G.inner(c.mesh.V, c.h, 2.0 * c.h) - 2 * want) <= 4 * slack);
      // A two-point path with midpoint q: E = (N-1) G_q(Δ, Δ) with Δ = h.
      const std::vector<Vertices> path = {c.mesh.V - 0.5 * c.h, c.mesh.V + 0.5 * c.h};
      std::vector<Vertices> grad;
      H2Terms pt;
      const double E = G.path_energy(path, &grad, &pt);
      CHECK(std::abs(E - want) <= slack);
      CHECK(std::abs(term(pt, w) - want) <= slack);
      // E is quadratic in Δ at a fixed midpoint: moving the ends by ∓εh/2 gives dE/dε = 2E.
      CHECK(std::abs(0.5 * (dot(grad[1], c.h) - dot(grad[0], c.h)) - 2 * want) <= 4 * slack);
      // flat(h) · h = G(h, h).
      CHECK(std::abs(dot(G.flat(c.mesh.V, c.h), c.h) - want) <= 2 * slack);
      // Scaling q by λ at fixed h scales the a0 term by λ², a2 by λ⁻² and leaves the face terms
      // alone (Euler): ∂_q G(h, h) · q = 2 a0-term - 2 a2-term. For the path (both ends and
      // so Δ scaled) the extra λ² adds 2E.
      const double euler = w == 0 ? 2 : w == 5 ? -2 : 0;
      CHECK(std::abs(dot(G.foot_point_gradient(c.mesh.V, c.h), c.mesh.V) - euler * want) <= 8 * slack);
      CHECK(std::abs(dot(grad[0], path[0]) + dot(grad[1], path[1]) - (2 + euler) * want) <= 8 * slack);
    }
  }
}

}  // namespace

TEST_CASE("h2 closed form: rotation about the normal of a flat patch is d1 only (2 w^2 Area)") {
  const Grid g = tilted_grid(6, 0.1);
  const double w = 0.8;
  Eigen::Matrix2d A;
  A << 0, -w, w, 0;
  check_case({"in-plane rotation", g.mesh, in_plane_linear(g, A),
              {std::nullopt, 0.0, 0.0, 0.0, 2 * w * w * g.area(), std::nullopt}});
}

TEST_CASE("h2 closed form: pure shear, isotropic and anisotropic stretch of a flat patch (a1, b1)") {
  const Grid g = tilted_grid(6, 0.1);
  const double s = 0.6;
  Eigen::Matrix2d shear, iso, aniso;
  shear << 0, s, s, 0;      // |S|² = 2s², tr = 0
  iso << s, 0, 0, s;        // |S|² = 2s², tr = 2s
  aniso << 0.9, 0, 0, -0.3;  // |S|² = 0.9, tr = 0.6
  check_case({"pure shear", g.mesh, in_plane_linear(g, shear),
              {std::nullopt, 2 * s * s * g.area(), 0.0, 0.0, 0.0, std::nullopt}});
  check_case({"isotropic stretch", g.mesh, in_plane_linear(g, iso),
              {std::nullopt, 0.0, 2 * s * s * g.area(), 0.0, 0.0, std::nullopt}});
  const double sh = 0.5 * (0.9 + 0.3) * (0.9 + 0.3), st = 0.5 * 0.6 * 0.6;
  check_case({"anisotropic stretch", g.mesh, in_plane_linear(g, aniso),
              {std::nullopt, sh * g.area(), st * g.area(), 0.0, 0.0, std::nullopt}});
}

TEST_CASE("h2 closed form: normal bumps on a flat patch are bending (c1) only") {
  const Grid g = tilted_grid(7, 0.1);
  // A normal ramp φ n with φ = a x_u + b x_v: |∇φ|² = a² + b² on every face.
  const double a = 0.4, b = -0.7;
  Vertices ramp(g.mesh.V.rows(), 3);
  for (Eigen::Index i = 0; i < ramp.rows(); ++i) {
    const Eigen::Vector3d x = g.mesh.V.row(i).transpose() - g.o;
    ramp.row(i) = ((a * x.dot(g.u) + b * x.dot(g.v)) * g.nrm).transpose();
  }
  check_case({"normal ramp", g.mesh, ramp,
              {std::nullopt, 0.0, 0.0, (a * a + b * b) * g.area(), 0.0, std::nullopt}});
  // A one-vertex bump δ n at the centre: bending δ² ∫|∇φ|² = 4 δ², mass M δ² = s² δ²,
  // Laplacian (Wh)_p = 4δ n and -δ n at the four axis neighbours: a2 = 20 δ² / s².
  const double d = 0.03;
  Vertices bump = Vertices::Zero(g.mesh.V.rows(), 3);
  bump.row(g.at(3, 3)) = (d * g.nrm).transpose();
  check_case({"normal bump", g.mesh, bump,
              {g.s * g.s * d * d, 0.0, 0.0, 4 * d * d, 0.0, 20 * d * d / (g.s * g.s)}});
}

TEST_CASE("h2 closed form: the cotangent Laplacian term (a2) of in-plane bumps on the grid") {
  const Grid g = tilted_grid(7, 0.1);
  const double d = 0.02, s2 = g.s * g.s;
  // One vertex moved by δ u: shear δ²(∫g1² + ∫g2²)/2 = 2δ², stretch δ² ∫g1²/2 = δ², rotation
  // δ² ∫g2²/2 = δ² (g = ∇φ_p in the u, v frame), a2 = (16 + 4) δ² / s².
  Vertices one = Vertices::Zero(g.mesh.V.rows(), 3);
  one.row(g.at(3, 3)) = (d * g.u).transpose();
  check_case({"one in-plane bump", g.mesh, one,
              {s2 * d * d, 2 * d * d, d * d, 0.0, d * d, 20 * d * d / s2}});
  // Two axis neighbours p, p+u moved by δ v: (Wh) = 3δ at both and -δ at their six other
  // axis neighbours (the diagonal neighbour p+u+v is an axis neighbour of p+u only), so
  // a2 = (9 + 9 + 6) δ² / s²; mass 2 s² δ².
  Vertices two = Vertices::Zero(g.mesh.V.rows(), 3);
  two.row(g.at(3, 3)) = (d * g.v).transpose();
  two.row(g.at(4, 3)) = (d * g.v).transpose();
  check_case({"two in-plane bumps", g.mesh, two,
              {2 * s2 * d * d, std::nullopt, std::nullopt, 0.0, std::nullopt, 24 * d * d / s2}});
}

TEST_CASE("h2 closed form: an infinitesimal rotation of a curved closed mesh costs c1 and d1 only") {
  // h = ω × q on every face: no shear or stretch (dh is antisymmetric), tangential rotation
  // density 2 (ω·n)², bending density |n × ω|² (the normal part of dh is the covector n × ω).
  const Mesh m = lumpy_sphere(1);
  const Eigen::Vector3d w(0.3, -0.8, 0.5);
  Vertices h(m.V.rows(), 3);
  for (Eigen::Index i = 0; i < h.rows(); ++i) h.row(i) = w.cross(Eigen::Vector3d(m.V.row(i))).transpose();
  double bend = 0, rot = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const Eigen::Vector3d cr = (b - a).cross(c - a);
    const double A = 0.5 * cr.norm();
    const Eigen::Vector3d n = cr.normalized();
    bend += A * n.cross(w).squaredNorm();
    rot += A * 2 * std::pow(n.dot(w), 2);
  }
  check_case({"rotation of a lumpy sphere", m, h, {std::nullopt, 0.0, 0.0, bend, rot, std::nullopt}});
}

TEST_CASE("h2 defaults are the paper's (1, 1000, 100, 1, 1, 1)") {
  const H2Parameters p;
  CHECK(p.a0 == 1.0);
  CHECK(p.a1 == 1000.0);
  CHECK(p.b1 == 100.0);
  CHECK(p.c1 == 1.0);
  CHECK(p.d1 == 1.0);
  CHECK(p.a2 == 1.0);
}
