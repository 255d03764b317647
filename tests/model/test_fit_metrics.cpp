// Chamfer and surface sampling of model/fit_metrics.hpp against closed forms.
#include <doctest/doctest.h>

#include <baresa/model/fit_metrics.hpp>
#include <cmath>

using namespace baresa;

namespace {
// The unit square [0,1]² at height z, two triangles.
Mesh square(double z, double scale = 1.0) {
  Mesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, z, scale, 0, z, scale, scale, z, 0, scale, z;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 2, 3;
  return m;
}
}  // namespace

TEST_CASE("fit metrics: parallel unit squares at distance d have Chamfer 2d, squared 2d², a mesh itself 0") {
  const double d = 0.03;
  const FitMetrics f = fit_metrics(square(0.0), square(d), 2000, ComputeOptions{Backend::Reference});
  CHECK(f.chamfer == doctest::Approx(2 * d).epsilon(1e-9));
  CHECK(f.chamfer_squared == doctest::Approx(2 * d * d).epsilon(1e-9));
  CHECK(f.varifold > 0);
  const FitMetrics z = fit_metrics(square(0.0), square(0.0), 2000, ComputeOptions{Backend::Reference});
  CHECK(z.chamfer == doctest::Approx(0.0));
  CHECK(z.varifold == doctest::Approx(0.0));
}

TEST_CASE("fit metrics: samples are area-uniform on the surface") {
  // Square of side 2: the samples' mean is the centre (1, 1), their x variance 4/12.
  const Vertices s = surface_samples(square(0.5, 2.0), 40000, 3);
  // On the plane z = 0.5 up to the rounding of a convex combination of the corners.
  CHECK((s.col(2).array() - 0.5).abs().maxCoeff() <= 1e-15);
  CHECK(s.col(0).minCoeff() >= -1e-15);
  CHECK(s.col(0).maxCoeff() <= 2.0 + 1e-15);
  CHECK(s.col(0).mean() == doctest::Approx(1.0).epsilon(0.02));
  CHECK(s.col(1).mean() == doctest::Approx(1.0).epsilon(0.02));
  const double var = (s.col(0).array() - s.col(0).mean()).square().mean();
  CHECK(var == doctest::Approx(4.0 / 12.0).epsilon(0.03));
  // A point above a triangle's interior is its height away.
  Vertices p(1, 3);
  p << 0.7, 0.2, 0.4;
  CHECK(distances_to_surface(p, square(0.0))[0] == doctest::Approx(0.4));
}

TEST_CASE("fit metrics: a square against the same square tilted about an edge") {
  // B: z = t x over [0,1]². From A (z = 0): d = t x / sqrt(1 + t²), mean t / (2 sqrt(1 + t²));
  // from B to A: d = t u, mean t / 2 (u uniform along the tilted side).
  const double t = 0.2;
  Mesh a;
  a.V.resize(4, 3);
  a.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  a.F.resize(2, 3);
  a.F << 0, 1, 2, 0, 2, 3;
  Mesh b = a;
  b.V(1, 2) = t;
  b.V(2, 2) = t;
  const FitMetrics f = fit_metrics(a, b, 40000, ComputeOptions{Backend::Reference});
  const double expected = t / 2 + t / (2 * std::sqrt(1 + t * t));
  CHECK(f.chamfer == doctest::Approx(expected).epsilon(0.01));
  // Squared: t²/3 + t²/(3 (1 + t²)).
  CHECK(f.chamfer_squared == doctest::Approx(t * t / 3 + t * t / (3 * (1 + t * t))).epsilon(0.02));
}
