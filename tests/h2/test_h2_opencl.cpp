// OpenCL kernels against the double-precision reference: <= 1e-6 relative in fp64 (when the
// device has it), <= 1e-4 in fp32; deterministic (bitwise repeatable) results.
#include <doctest/doctest.h>

#include <baresa/cl/context.hpp>
#include <baresa/h2/h2_metric.hpp>

#include "h2/h2_test_meshes.hpp"

using namespace baresa;
using namespace h2test;
using baresa::test::have_makehuman;

namespace {

double rel_diff(const std::vector<Vertices>& a, const std::vector<Vertices>& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    num += (a[i] - b[i]).squaredNorm();
    den += b[i].squaredNorm();
  }
  return std::sqrt(num / den);
}

double rel_diff(const Vertices& a, const Vertices& b) {
  return std::sqrt((a - b).squaredNorm() / b.squaredNorm());
}

std::vector<Precision> precisions() {
  std::vector<Precision> p = {Precision::Float32};
  if (cl::Context::get().device().fp64) p.push_back(Precision::Float64);
  else MESSAGE("SKIP: the OpenCL device has no fp64; fp64 comparisons skipped");
  return p;
}

double tolerance(Precision p) { return p == Precision::Float64 ? 1e-6 : 1e-4; }

std::vector<Vertices> random_path(const Mesh& m, int N, double scale, std::mt19937& rng) {
  std::vector<Vertices> path = {m.V};
  for (int i = 1; i < N; ++i)
    path.push_back(path.back() + smooth_field(m.V, rng, scale) +
                   random_field(m.V.rows(), rng, 0.02 * scale));
  return path;
}

void compare_path(const Mesh& m, const std::vector<Vertices>& path, const H2Parameters& p,
                  Precision prec) {
  const H2Metric ref(m.F, m.V.rows(), p, kRef);
  const H2Metric dev(m.F, m.V.rows(), p, {Backend::OpenCL, prec, ""});
  std::vector<Vertices> gr, gd;
  H2Terms tr, td;
  const double er = ref.path_energy(path, &gr, &tr);
  const double ed = dev.path_energy(path, &gd, &td);
  const double tol = tolerance(prec);
  INFO(dev.device_description() << " E ref " << er << " dev " << ed);
  CHECK(std::abs(ed - er) <= tol * std::abs(er));
  for (int i = 0; i < 6; ++i) {
    INFO("term " << i << " ref " << term(tr, i) << " dev " << term(td, i));
    CHECK(std::abs(term(td, i) - term(tr, i)) <= tol * std::abs(term(tr, i)) + 1e-12 * er);
  }
  const double g = rel_diff(gd, gr);
  INFO("gradient relative difference " << g);
  CHECK(g <= tol);
  // Energy-only call agrees with the energy of the gradient call.
  CHECK(dev.path_energy(path) == doctest::Approx(ed).epsilon(1e-12));
}

}  // namespace

TEST_CASE("h2 opencl: path energy, terms and gradient match the reference (closed mesh)") {
  const Mesh m = lumpy_sphere(3);
  std::mt19937 rng(21);
  for (Precision prec : precisions()) {
    for (int N : {2, 5}) compare_path(m, random_path(m, N, 0.05, rng), H2Parameters{}, prec);
    for (int i = 0; i < 6; ++i) {
      double v[6] = {0, 0, 0, 0, 0, 0};
      v[i] = 1;
      compare_path(m, random_path(m, 3, 0.05, rng), {v[0], v[1], v[2], v[3], v[4], v[5]}, prec);
    }
  }
}

TEST_CASE("h2 opencl: open mesh (boundary edges, unreferenced vertices) matches the reference") {
  const Mesh m = open_lumpy_sphere(3);
  std::mt19937 rng(25);
  for (Precision prec : precisions()) compare_path(m, random_path(m, 4, 0.05, rng), H2Parameters{}, prec);
  // Unreferenced vertices get no gradient.
  const H2Metric dev(m.F, m.V.rows(), H2Parameters{});
  std::vector<Vertices> g;
  dev.path_energy(random_path(m, 3, 0.05, rng), &g);
  std::vector<int> valence(m.V.rows(), 0);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) ++valence[m.F(f, c)];
  int unreferenced = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    if (valence[v] == 0) {
      ++unreferenced;
      for (const auto& gi : g) CHECK(gi.row(v).norm() == 0.0);
    }
  CHECK(unreferenced > 0);
}

TEST_CASE("h2 opencl: path energy on the bodies matches the reference") {
  if (!have_makehuman()) return;
  std::mt19937 rng(22);
  for (Precision prec : precisions()) {
    const Mesh low = body_low();
    compare_path(low, random_path(low, 5, 0.01, rng), H2Parameters{}, prec);
  }
  const Mesh full = body_full();
  compare_path(full, random_path(full, 3, 0.01, rng), H2Parameters{}, Precision::Float32);
}

TEST_CASE("h2 opencl: terms(q,h,k), foot-point gradient and flat match the reference") {
  const Mesh m = lumpy_sphere(2);
  std::mt19937 rng(23);
  const Vertices q = m.V + smooth_field(m.V, rng, 0.1);
  const Vertices h = smooth_field(m.V, rng, 1.0) + random_field(m.V.rows(), rng, 0.1);
  const Vertices k = smooth_field(m.V, rng, 1.0) + random_field(m.V.rows(), rng, 0.1);
  const H2Metric ref(m.F, m.V.rows(), H2Parameters{}, kRef);
  for (Precision prec : precisions()) {
    const H2Metric dev(m.F, m.V.rows(), H2Parameters{}, {Backend::OpenCL, prec, ""});
    const double tol = tolerance(prec);
    const H2Terms hh_r = ref.terms(q, h, h), hh_d = dev.terms(q, h, h);
    const H2Terms hk_r = ref.terms(q, h, k), hk_d = dev.terms(q, h, k);
    for (int i = 0; i < 6; ++i) {
      CHECK(std::abs(term(hh_d, i) - term(hh_r, i)) <= tol * std::abs(term(hh_r, i)));
      // Polarisation: absolute error relative to the norms of h and k.
      const double scale = std::sqrt(term(hh_r, i) * term(ref.terms(q, k, k), i));
      CHECK(std::abs(term(hk_d, i) - term(hk_r, i)) <= 4 * tol * scale);
    }
    CHECK(rel_diff(dev.foot_point_gradient(q, h), ref.foot_point_gradient(q, h)) <= tol);
    CHECK(rel_diff(dev.flat(q, h), ref.flat(q, h)) <= tol);
  }
}

TEST_CASE("h2 opencl: results are bitwise repeatable") {
  const Mesh m = lumpy_sphere(3);
  std::mt19937 rng(24);
  const auto path = random_path(m, 4, 0.05, rng);
  const H2Metric dev(m.F, m.V.rows(), H2Parameters{});
  std::vector<Vertices> g1, g2;
  const double e1 = dev.path_energy(path, &g1);
  const double e2 = dev.path_energy(path, &g2);
  CHECK(e1 == e2);
  for (size_t i = 0; i < g1.size(); ++i) CHECK((g1[i].array() == g2[i].array()).all());
}

TEST_CASE("h2 opencl: constant and translation paths") {
  const Mesh m = lumpy_sphere(2);
  const H2Metric dev(m.F, m.V.rows(), H2Parameters{});
  std::vector<Vertices> g;
  CHECK(dev.path_energy({m.V, m.V, m.V}, &g) == 0.0);
  for (const auto& gi : g) CHECK(gi.cwiseAbs().maxCoeff() == 0.0);
  const Eigen::RowVector3d v(0.2, 0.1, -0.4);
  std::vector<Vertices> tr;
  for (int i = 0; i < 4; ++i) tr.push_back(m.V.rowwise() + (i / 3.0) * v);
  CHECK(dev.path_energy(tr) == doctest::Approx(v.squaredNorm() * total_area(m)).epsilon(1e-5));
}
