// Evaluation metrics against known answers: exact point-triangle distances against an
// independent formula, BVH against brute force, sampling, parallel squares, a point set over a
// plane, self-comparison, symmetry, varifold closed form, vertex errors.
#include <baresa/core/error.hpp>
#include <baresa/eval/metrics.hpp>
#include <baresa/core/deterministic_random.hpp>
#include <baresa/varifold/varifold.hpp>
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "test_shapes.hpp"

using namespace baresa;

namespace {

// Independent closest-point distance: the minimum over the three edge segments (projection
// clamped to [0, 1]) and, when the projection onto the plane has non-negative barycentric
// coordinates (solved from the 2x2 normal equations), the plane distance.
double reference_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  auto segment = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    const Eigen::Vector3d e = v - u;
    const double t = std::clamp((p - u).dot(e) / e.squaredNorm(), 0.0, 1.0);
    return (u + t * e - p).norm();
  };
  double best = std::min({segment(a, b), segment(b, c), segment(c, a)});
  const Eigen::Vector3d e1 = b - a, e2 = c - a, r = p - a;
  Eigen::Matrix2d G;
  G << e1.dot(e1), e1.dot(e2), e1.dot(e2), e2.dot(e2);
  const Eigen::Vector2d st = G.inverse() * Eigen::Vector2d(e1.dot(r), e2.dot(r));
  if (st[0] >= 0 && st[1] >= 0 && st[0] + st[1] <= 1)
    best = std::min(best, (a + st[0] * e1 + st[1] * e2 - p).norm());
  return best;
}

Mesh square(double z, double x0 = 0.0, bool flip_diagonal = false) {
  Mesh m;
  m.V.resize(4, 3);
  m.V << x0, 0, z, x0 + 1, 0, z, x0 + 1, 1, z, x0, 1, z;
  m.F.resize(2, 3);
  if (flip_diagonal)
    m.F << 0, 1, 3, 1, 2, 3;
  else
    m.F << 0, 1, 2, 0, 2, 3;
  return m;
}

// A square of side 1 split into n x n cells (2 n² triangles) at height z.
Mesh grid_square(int n, double z) {
  Mesh m;
  m.V.resize((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.V.row(j * (n + 1) + i) << double(i) / n, double(j) / n, z;
  m.F.resize(2 * n * n, 3);
  int f = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int v = j * (n + 1) + i;
      m.F.row(f++) << v, v + 1, v + n + 2;
      m.F.row(f++) << v, v + n + 2, v + n + 1;
    }
  return m;
}

Mesh single_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  Mesh m;
  m.V.resize(3, 3);
  m.V.row(0) = a;
  m.V.row(1) = b;
  m.V.row(2) = c;
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  return m;
}

Eigen::Vector3d random_vector(DeterministicRandom& rng, double scale) {
  return {scale * rng.normal(), scale * rng.normal(), scale * rng.normal()};
}

}  // namespace

TEST_CASE("closest_point_on_triangle: exact distance in the vertex, edge and face regions") {
  DeterministicRandom rng(7);
  const Eigen::Vector3d a(0, 0, 0), b(2, 0, 0), c(0.5, 1.5, 0);
  const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
  Eigen::Vector3d bary;
  // Face region: above an interior point, at height h.
  const Eigen::Vector3d inside = 0.2 * a + 0.5 * b + 0.3 * c;
  for (double h : {0.0, 0.3, -1.7}) {
    const Eigen::Vector3d q = closest_point_on_triangle(inside + h * n, a, b, c, bary);
    CHECK((q - inside).norm() < 1e-12);
    CHECK(bary[0] == doctest::Approx(0.2));
    CHECK(bary[1] == doctest::Approx(0.5));
    CHECK(std::abs((q - (inside + h * n)).norm() - std::abs(h)) < 1e-12);
  }
  // Vertex region of b: beyond b along the outward bisector, lifted off the plane.
  {
    const Eigen::Vector3d out = ((b - a).normalized() + (b - c).normalized()).normalized();
    const Eigen::Vector3d p = b + 0.7 * out + 0.4 * n;
    const Eigen::Vector3d q = closest_point_on_triangle(p, a, b, c, bary);
    CHECK((q - b).norm() < 1e-12);
    CHECK(bary[1] == doctest::Approx(1.0));
    CHECK((p - q).norm() == doctest::Approx(std::sqrt(0.49 + 0.16)));
  }
  // Edge region of ab: below the edge midpoint (away from c), lifted.
  {
    const Eigen::Vector3d mid = 0.5 * (a + b);
    const Eigen::Vector3d p = mid + Eigen::Vector3d(0, -0.6, 0) - 0.8 * n;
    const Eigen::Vector3d q = closest_point_on_triangle(p, a, b, c, bary);
    CHECK((q - mid).norm() < 1e-12);
    CHECK(bary[2] == doctest::Approx(0.0));
    CHECK((p - q).norm() == doctest::Approx(1.0));
  }
  // Random triangles and points (every region): against the independent formula.
  int regions[3] = {0, 0, 0};  // vertex, edge, face hits
  for (int trial = 0; trial < 4000; ++trial) {
    const Eigen::Vector3d ta = random_vector(rng, 1), tb = random_vector(rng, 1),
                          tc = random_vector(rng, 1), p = random_vector(rng, 1.5);
    const Eigen::Vector3d q = closest_point_on_triangle(p, ta, tb, tc, bary);
    const double d = (q - p).norm();
    CHECK(std::abs(d - reference_distance(p, ta, tb, tc)) < 1e-10);
    CHECK((bary[0] * ta + bary[1] * tb + bary[2] * tc - q).norm() < 1e-10);
    const int zeros = (bary.array().abs() < 1e-14).count();
    ++regions[zeros == 2 ? 0 : zeros == 1 ? 1 : 2];
  }
  CHECK(regions[0] > 100);
  CHECK(regions[1] > 100);
  CHECK(regions[2] > 100);
}

TEST_CASE("SurfaceBVH distances equal brute force over every face") {
  const Mesh m = test::concatenate({test::icosphere(3, 1.0), test::torus(2.0, 0.4, 24, 12)});
  const SurfaceBVH bvh(m);
  DeterministicRandom rng(11);
  FacePoints pts(500, 3);
  for (int i = 0; i < pts.rows(); ++i) pts.row(i) = random_vector(rng, 1.5).transpose();
  const Eigen::VectorXd d = distances_to_surface(bvh, pts);
  for (int i = 0; i < pts.rows(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      best = std::min(best, reference_distance(pts.row(i).transpose(), m.V.row(m.F(f, 0)).transpose(),
                                               m.V.row(m.F(f, 1)).transpose(),
                                               m.V.row(m.F(f, 2)).transpose()));
    CHECK(std::abs(d[i] - best) < 1e-10);
  }
}

TEST_CASE("sample_surface: points on the faces, area-proportional, reproducible") {
  // Two triangles of areas 1 and 3 (disjoint, in the plane z = 0).
  Mesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 2, 0, 0, 0, 1, 0,  10, 0, 0, 13, 0, 0, 10, 2, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 3, 4, 5;
  const int K = 40000;
  const FacePoints x = sample_surface(m, K, 5);
  CHECK(x == sample_surface(m, K, 5));
  CHECK(!(x == sample_surface(m, K, 6)));
  int second = 0;
  Eigen::Vector3d mean1 = Eigen::Vector3d::Zero();
  for (int i = 0; i < K; ++i) {
    CHECK(x(i, 2) == 0.0);
    const bool in_second = x(i, 0) >= 10;
    if (in_second) {
      ++second;
      CHECK(x(i, 0) - 10 >= -1e-12);
      CHECK((x(i, 0) - 10) / 3 + x(i, 1) / 2 <= 1 + 1e-12);
    } else {
      CHECK(x(i, 0) >= -1e-12);
      CHECK(x(i, 1) >= -1e-12);
      CHECK(x(i, 0) / 2 + x(i, 1) <= 1 + 1e-12);
      mean1 += x.row(i).transpose();
    }
  }
  // Binomial(K, 3/4): standard deviation sqrt(K·3/16) = 87; allow 4.5 of them.
  CHECK(std::abs(second - 0.75 * K) < 4.5 * std::sqrt(K * 3.0 / 16.0));
  // Uniform on a triangle: the mean is the centroid (2/3, 1/3); per-coordinate sd < 0.5.
  mean1 /= (K - second);
  CHECK(std::abs(mean1[0] - 2.0 / 3.0) < 4.5 * 0.5 / std::sqrt(K - second));
  CHECK(std::abs(mean1[1] - 1.0 / 3.0) < 4.5 * 0.25 / std::sqrt(K - second));
  // A zero-area face is never drawn; a mesh with no area is refused.
  Mesh z = m;
  z.V.row(4) = z.V.row(3);
  z.V.row(5) = z.V.row(3);
  const FacePoints y = sample_surface(z, 2000, 1);
  CHECK((y.col(0).array() < 2.0 + 1e-12).all());
  Mesh flat = z;
  flat.V.row(1) = flat.V.row(0);
  flat.V.row(2) = flat.V.row(0);
  CHECK_THROWS_AS(sample_surface(flat, 10, 1), InputError);
  CHECK_THROWS_AS(sample_surface(m, 0, 1), InputError);
}

TEST_CASE("two parallel unit squares at distance d: Hausdorff d, Chamfer 2d, MSE d²") {
  for (double d : {0.01, 0.25, 1.5}) {
    const Mesh A = square(0.0), B = square(d);
    SurfaceDistanceOptions o;
    o.samples = 5000;
    const SurfaceDistances s = surface_distances(A, B, o);
    CHECK(s.hausdorff == doctest::Approx(d).epsilon(1e-12));
    CHECK(s.chamfer == doctest::Approx(2 * d).epsilon(1e-12));
    CHECK(s.chamfer_squared == doctest::Approx(2 * d * d).epsilon(1e-12));
    CHECK(s.a_to_b.mean == doctest::Approx(d).epsilon(1e-12));
    const auto v = vertex_errors(A, B);
    REQUIRE(v);
    CHECK(v->mse == doctest::Approx(d * d).epsilon(1e-14));
    CHECK(v->mean == doctest::Approx(d).epsilon(1e-14));
    const Eigen::VectorXd per_vertex = vertex_distances_to_surface(A, B);
    CHECK((per_vertex.array() - d).abs().maxCoeff() < 1e-12);
    // Other triangulation of B: same surface, no vertex correspondence claimed.
    const Mesh B2 = square(d, 0.0, true);
    CHECK_FALSE(vertex_errors(A, B2).has_value());
    CHECK(surface_distances(A, B2, o).hausdorff == doctest::Approx(d).epsilon(1e-12));
  }
}

TEST_CASE("squares shifted by 1/2 in x: closed-form directed distances") {
  // A = [0,1]², B = [0.5,1.5]x[0,1] in one plane. A sample of A at x < 1/2 is 1/2 - x from B:
  // mean over A = ∫_0^{1/2} (1/2 - x) dx = 1/8, mean square = 1/24, sup = 1/2; B symmetric.
  const Mesh A = grid_square(4, 0.0);
  Mesh B = A;
  B.V.col(0).array() += 0.5;
  SurfaceDistanceOptions o;
  o.samples = 200000;
  const SurfaceDistances s = surface_distances(A, B, o);
  // Sampling error: sd of (1/2 - x)_+ is 0.15, / sqrt(K) = 3.4e-4.
  CHECK(std::abs(s.chamfer - 0.25) < 2 * 4.5 * 3.4e-4);
  CHECK(std::abs(s.chamfer_squared - 2.0 / 24.0) < 2e-3);
  CHECK(s.hausdorff <= 0.5 + 1e-12);
  CHECK(s.hausdorff > 0.499);
}

TEST_CASE("a unit square inside a 2 x 2 square: one-sided distances in closed form") {
  // A = [0,1]² lies in B = [0,2]²: A -> B is 0; B -> A has sup √2 (the far corner) and mean
  // (1/4)(1/2 + 1/2 + (√2 + ln(1 + √2))/3) (two strips and the corner square of B \ A).
  const Mesh A = grid_square(2, 0.0);
  Mesh B = grid_square(3, 0.0);
  B.V.leftCols(2) *= 2.0;
  SurfaceDistanceOptions o;
  o.samples = 100000;
  for (const bool swap : {false, true}) {
    const SurfaceDistances s = swap ? surface_distances(B, A, o) : surface_distances(A, B, o);
    const DirectedDistance& inner = swap ? s.b_to_a : s.a_to_b;
    const DirectedDistance& outer = swap ? s.a_to_b : s.b_to_a;
    CHECK(inner.max < 1e-12);
    CHECK(outer.max <= std::sqrt(2.0) + 1e-12);
    CHECK(outer.max > std::sqrt(2.0) - 0.02);
    CHECK(s.hausdorff == outer.max);
    const double mean = 0.25 * (1.0 + (std::sqrt(2.0) + std::log(1 + std::sqrt(2.0))) / 3.0);
    CHECK(std::abs(s.chamfer - mean) < 4.5 * 0.4 / std::sqrt(100000.0));
  }
}

TEST_CASE("a point set against a plane: distances are the heights") {
  const Mesh plane = grid_square(8, 0.0);
  const SurfaceBVH bvh(plane);
  DeterministicRandom rng(3);
  FacePoints pts(300, 3);
  Eigen::VectorXd heights(300);
  for (int i = 0; i < 300; ++i) {
    heights[i] = rng.normal() * 0.2;
    pts.row(i) << 0.05 + 0.9 * rng.uniform(), 0.05 + 0.9 * rng.uniform(), heights[i];
  }
  const Eigen::VectorXd d = distances_to_surface(bvh, pts);
  CHECK((d - heights.cwiseAbs()).cwiseAbs().maxCoeff() < 1e-14);
  const DirectedDistance s = summarize_distances(d);
  CHECK(s.max == doctest::Approx(heights.cwiseAbs().maxCoeff()));
  CHECK(s.mean == doctest::Approx(heights.cwiseAbs().mean()));
  CHECK(s.mean_squared == doctest::Approx(heights.squaredNorm() / 300));
  // A point beyond the plane's edge: distance to the edge (the square is not infinite).
  FacePoints far(1, 3);
  far << 1.3, 0.5, 0.4;
  CHECK(distances_to_surface(bvh, far)[0] == doctest::Approx(0.5));
}

TEST_CASE("compare_meshes: a mesh against itself is 0; symmetric in A and B") {
  const Mesh A = test::icosphere(3, 0.3);
  CompareOptions o;
  o.surface.samples = 20000;
  const Comparison self = compare_meshes(A, A, o);
  CHECK(self.surface.hausdorff < 1e-12);
  CHECK(self.surface.chamfer < 1e-12);
  REQUIRE(self.vertex);
  CHECK(self.vertex->mse == 0.0);
  const VarifoldOptions vo{kEvaluationSigma};
  const double aa = VarifoldKernel(vo).inner(A, A);
  CHECK(std::abs(self.varifold) < 1e-9 * aa);

  Mesh B = test::torus(0.25, 0.08, 32, 16);
  B.V.col(1).array() += 0.05;
  const Comparison ab = compare_meshes(A, B, o), ba = compare_meshes(B, A, o);
  CHECK(ab.surface.hausdorff == ba.surface.hausdorff);
  CHECK(ab.surface.chamfer == ba.surface.chamfer);
  CHECK(ab.surface.chamfer_squared == ba.surface.chamfer_squared);
  CHECK(ab.surface.a_to_b.mean == ba.surface.b_to_a.mean);
  CHECK(ab.varifold == doctest::Approx(ba.varifold).epsilon(1e-9));
  CHECK(ab.varifold > 0);
  CHECK_FALSE(ab.vertex.has_value());
  CHECK(ab.sqrt_varifold == doctest::Approx(std::sqrt(ab.varifold)));
  // Hausdorff bounds the Chamfer halves; the squared Chamfer halves are at most max².
  CHECK(ab.surface.a_to_b.mean <= ab.surface.hausdorff);
  CHECK(ab.surface.chamfer_squared <= 2 * ab.surface.hausdorff * ab.surface.hausdorff);

  // Truncated OpenCL varifold against the dense double reference.
  CompareOptions r = o;
  r.compute.backend = Backend::Reference;
  r.dense = true;
  CHECK(compare_meshes(A, B, r).varifold == doctest::Approx(ab.varifold).epsilon(1e-6));
}

TEST_CASE("compare_meshes varifold: closed form for two single triangles") {
  // One face each: D = a² + b² - 2ab exp(-|c_a - c_b|²/σ²) (n_a·n_b)².
  const Mesh S = single_triangle({0, 0, 0}, {0.02, 0, 0}, {0, 0.03, 0});
  const double angle = 0.6, shift = 0.017;
  const Mesh T = single_triangle({shift, 0, 0}, {shift + 0.04 * std::cos(angle), 0, 0.04 * std::sin(angle)},
                                 {shift, 0.01, 0});
  const double a = 0.5 * 0.02 * 0.03, b = 0.5 * 0.04 * 0.01;
  const Eigen::Vector3d ca(0.02 / 3, 0.01, 0);
  const Eigen::Vector3d cb(shift + 0.04 * std::cos(angle) / 3, 0.01 / 3, 0.04 * std::sin(angle) / 3);
  const Eigen::Vector3d nb = Eigen::Vector3d(0.04 * std::cos(angle), 0, 0.04 * std::sin(angle))
                                 .cross(Eigen::Vector3d(0, 0.01, 0)).normalized();
  const double cos2 = nb[2] * nb[2];
  const double expected =
      a * a + b * b - 2 * a * b * std::exp(-(ca - cb).squaredNorm() / (0.025 * 0.025)) * cos2;
  CompareOptions o;
  o.surface.samples = 100;
  o.compute.backend = Backend::Reference;
  CHECK(compare_meshes(S, T, o).varifold == doctest::Approx(expected).epsilon(1e-12));
  o.compute.backend = Backend::OpenCL;
  CHECK(compare_meshes(S, T, o).varifold == doctest::Approx(expected).epsilon(1e-6));
}

TEST_CASE("compare_meshes refuses samples outside 1 .. kMaxSurfaceSamples and a sigma not > 0, before any work") {
  const Mesh A = test::icosphere(1, 0.3);
  CompareOptions o;
  for (const long long samples : {0LL, -3LL, kMaxSurfaceSamples + 1}) {
    o.surface.samples = samples;
    CHECK_THROWS_AS(compare_meshes(A, A, o), InputError);
  }
  o.surface.samples = 100;
  o.sigma = 0.0;
  CHECK_THROWS_WITH_AS(compare_meshes(A, A, o), "compare: sigma must be a positive number of metres", InputError);
}
