// Hand-derived adjoints against central finite differences (directional derivatives along
// random directions), reference backend, for the paper's parameters and each one alone.
#include <doctest/doctest.h>

#include <baresa/h2/h2_metric.hpp>

#include "h2/h2_test_meshes.hpp"

using namespace baresa;
using namespace h2test;
using baresa::test::have_makehuman;

namespace {


// Central difference of f along t, Richardson-extrapolated: (4 D(eps/2) - D(eps)) / 3 with
// D(e) = (f(e) - f(-e)) / (2 e), error O(eps^4) (thin body triangles make the plain O(eps^2)
// truncation error visible at 1e-6 relative).
template <class F>
double central(F f, double eps) {
  auto D = [&](double e) { return (f(e) - f(-e)) / (2 * e); };
  return (4 * D(0.5 * eps) - D(eps)) / 3;
}

void check_path_gradient(const Mesh& m, const std::vector<Vertices>& path, const H2Parameters& p,
                         std::mt19937& rng, int directions) {
  const H2Metric G(m.F, m.V.rows(), p, kRef);
  std::vector<Vertices> grad;
  const double E = G.path_energy(path, &grad);
  REQUIRE(grad.size() == path.size());
  const double L = mean_edge_length(m);
  for (int d = 0; d < directions; ++d) {
    std::vector<Vertices> u;
    for (size_t i = 0; i < path.size(); ++i) u.push_back(random_field(m.V.rows(), rng, L));
    auto f = [&](double t) {
      std::vector<Vertices> pt = path;
      for (size_t i = 0; i < pt.size(); ++i) pt[i] += t * u[i];
      return G.path_energy(pt);
    };
    const double fd = central(f, 1e-5), an = dot(grad, u);
    INFO("params " << p.a0 << "," << p.a1 << "," << p.b1 << "," << p.c1 << "," << p.d1 << ","
                   << p.a2 << " E=" << E << " analytic " << an << " fd " << fd);
    CHECK(std::abs(fd - an) <= 1e-6 * std::abs(an) + 1e-9 * E);
  }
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
    const Vertices u = random_field(m.V.rows(), rng, L);
    const double fd = central([&](double t) { return G.inner(q + t * u, h, h); }, 1e-5);
    const double an = dot(gq, u);
    INFO("foot point: analytic " << an << " fd " << fd);
    CHECK(std::abs(fd - an) <= 1e-6 * std::abs(an) + 1e-10 * G.inner(q, h, h));
    // flat(h) is the row vector G_q(h, ·).
    const Vertices fl = G.flat(q, h);
    CHECK(dot(fl, k) == doctest::Approx(G.inner(q, h, k)).epsilon(1e-10));
    CHECK(dot(fl, h) == doctest::Approx(G.inner(q, h, h)).epsilon(1e-10));
  }
}
