// Hand-derived adjoints against central finite differences (directional derivatives along
// a smooth and several random directions, tests/fd_check.hpp), reference backend, for the paper's parameters and each one alone.
#include <doctest/doctest.h>

#include <baresa/h2/h2_metric.hpp>

#include "fd_check.hpp"
#include "h2/h2_test_meshes.hpp"

using namespace baresa;
using namespace h2test;
using baresa::test::have_makehuman;

namespace {


using baresa::test::central_difference;

// Along one smooth direction and `directions` random ones (tests/fd_check.hpp).
void check_path_gradient(const Mesh& m, const std::vector<Vertices>& path, const H2Parameters& p,
                         std::mt19937& rng, int directions) {
  const H2Metric G(m.F, m.V.rows(), p, kRef);
  std::vector<Vertices> grad;
  const double E = G.path_energy(path, &grad);
  REQUIRE(grad.size() == path.size());
  const double L = mean_edge_length(m);
  std::vector<std::vector<Vertices>> dirs(1 + directions);
  for (const Vertices& q : path) {
    const auto d = baresa::test::vertex_directions(q, rng, L, directions);
    for (size_t k = 0; k < d.size(); ++k) dirs[k].push_back(d[k]);
  }
  INFO("params " << p.a0 << "," << p.a1 << "," << p.b1 << "," << p.c1 << "," << p.d1 << ","
                 << p.a2 << " E=" << E);
  baresa::test::FdTolerance tol;
  tol.abs = 1e-9 * E;
  baresa::test::check_directional_derivatives(
      [&](const std::vector<Vertices>& pt) { return G.path_energy(pt); }, path, grad, dirs, tol);
}

std::vector<Vertices> random_path(const Mesh& m, int N, double scale, std::mt19937& rng) {
  std::vector<Vertices> path = {m.V + smooth_field(m.V, rng, scale)};
  for (int i = 1; i < N; ++i)
    path.push_back(path.back() + smooth_field(m.V, rng, scale) +
                   random_field(m.V.rows(), rng, 0.05 * scale));
  return path;
}

}  // namespace

TEST_CASE("h2 gradient: path energy on a small closed mesh, every parameter set") {
  const Mesh m = lumpy_sphere(2);
  std::mt19937 rng(11);
  for (const auto& p : parameter_sets()) {
    const auto path = random_path(m, 4, 0.1, rng);
    check_path_gradient(m, path, p, rng, 2);
  }
}

TEST_CASE("h2 gradient: open mesh with boundary edges and unreferenced vertices") {
  const Mesh m = open_lumpy_sphere(2);
  REQUIRE(m.F.rows() < lumpy_sphere(2).F.rows());
  std::mt19937 rng(14);
  for (const auto& p : parameter_sets()) {
    const auto path = random_path(m, 3, 0.1, rng);
    check_path_gradient(m, path, p, rng, 1);
  }
}

TEST_CASE("h2 gradient: path energy on the low-resolution body, every parameter set") {
  if (!have_makehuman()) return;
  const Mesh m = body_low();
  std::mt19937 rng(12);
  for (const auto& p : parameter_sets()) {
    const auto path = random_path(m, 3, 0.02, rng);
    check_path_gradient(m, path, p, rng, 1);
  }
}

TEST_CASE("h2 gradient: foot-point gradient and flat map") {
  const Mesh m = lumpy_sphere(2);
  std::mt19937 rng(13);
  const double L = mean_edge_length(m);
  for (const auto& p : parameter_sets()) {
    const H2Metric G(m.F, m.V.rows(), p, kRef);
    const Vertices q = m.V + smooth_field(m.V, rng, 0.1);
    const Vertices h = random_field(m.V.rows(), rng), k = random_field(m.V.rows(), rng);
    const Vertices gq = G.foot_point_gradient(q, h);
    baresa::test::FdTolerance tol;
    tol.abs = 1e-10 * G.inner(q, h, h);
    baresa::test::check_directional_derivatives([&](const Vertices& x) { return G.inner(x, h, h); },
                                                q, gq, baresa::test::vertex_directions(q, rng, L), tol);
    // flat(h) is the row vector G_q(h, ·).
    const Vertices fl = G.flat(q, h);
    CHECK(dot(fl, k) == doctest::Approx(G.inner(q, h, k)).epsilon(1e-10));
    CHECK(dot(fl, h) == doctest::Approx(G.inner(q, h, h)).epsilon(1e-10));
  }
}
