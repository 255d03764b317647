// The double-precision reference (the oracle): invariances, closed forms, and its gradient
// against central finite differences.
#include <baresa/core/error.hpp>
#include <baresa/varifold/varifold.hpp>
#include <doctest/doctest.h>

#include <random>

#include "fd_check.hpp"
#include "varifold/varifold_test_meshes.hpp"

using namespace baresa;

namespace {

VarifoldOptions reference_options(double sigma, OrientationKernel k) {
  VarifoldOptions o;
  o.sigma = sigma;
  o.kernel = k;
  o.compute.backend = Backend::Reference;
  o.sum_method = SumMethod::Dense;
  return o;
}

Mesh rigid(const Mesh& m, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Mesh r = m;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    r.V.row(i) = (R * Eigen::Vector3d(m.V.row(i)) + t).transpose();
  return r;
}

}  // namespace

TEST_CASE("reference: single pair closed form") {
  Mesh s, t;
  s.V.resize(3, 3);
  s.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;  // area 1/2, n = +z, c = (1/3, 1/3, 0)
  s.F.resize(1, 3);
  s.F << 0, 1, 2;
  t = s;
  t.V.col(2).array() += 0.3;  // shifted along z by 0.3
  for (auto k : {OrientationKernel::Varifold, OrientationKernel::Current}) {
    VarifoldKernel vk(reference_options(0.5, k));
    const double expect = 0.25 * std::exp(-0.09 / 0.25);
    CHECK(vk.inner(s, t) == doctest::Approx(expect).epsilon(1e-14));
    CHECK(vk.inner(s, s) == doctest::Approx(0.25).epsilon(1e-14));
    CHECK(vk.distance(s, t) == doctest::Approx(0.5 - 2 * expect).epsilon(1e-13));
  }
  // Flipping T's orientation: the varifold does not see it, the current changes sign.
  Mesh flipped = t;
  flipped.F << 0, 2, 1;
  CHECK(VarifoldKernel(reference_options(0.5, OrientationKernel::Varifold)).inner(s, flipped) > 0);
  CHECK(VarifoldKernel(reference_options(0.5, OrientationKernel::Current)).inner(s, flipped) < 0);
}

TEST_CASE("reference: symmetry, D(S,S) = 0, D >= 0, rigid and relabelling invariance") {
  const Mesh S = test::bumpy(test::icosphere(2), 1.0);
  const Mesh T = test::bumpy(test::icosphere(2), 1.0, 0.7);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d tr(0.3, -1.0, 2.0);
  for (auto k : {OrientationKernel::Varifold, OrientationKernel::Current}) {
    VarifoldKernel vk(reference_options(0.2, k));
    CHECK(vk.inner(S, T) == doctest::Approx(vk.inner(T, S)).epsilon(1e-12));
    CHECK(std::abs(vk.distance(S, S)) < 1e-14 * vk.inner(S, S));
    const double d = vk.distance(S, T);
    CHECK(d > 0.0);
    CHECK(vk.distance(rigid(S, R, tr), rigid(T, R, tr)) == doctest::Approx(d).epsilon(1e-10));
    // Relabel: reverse vertex order, rotate each face's indices.
    Mesh P = S;
    const Eigen::Index n = S.num_vertices();
    for (Eigen::Index i = 0; i < n; ++i) P.V.row(n - 1 - i) = S.V.row(i);
    for (Eigen::Index f = 0; f < S.num_faces(); ++f)
      for (int c = 0; c < 3; ++c) P.F(f, c) = static_cast<int>(n - 1 - S.F(f, (c + 1) % 3));
    CHECK(vk.distance(P, T) == doctest::Approx(d).epsilon(1e-10));
  }
}

TEST_CASE("reference: gradient of D agrees with central differences") {
  const Mesh S = test::jitter(test::bumpy(test::icosphere(2), 1.0), 0.01, 1);
  const Mesh T = test::bumpy(test::icosphere(1), 1.0, 0.4);  // other connectivity
  for (auto k : {OrientationKernel::Varifold, OrientationKernel::Current}) {
    for (bool truncate : {false, true}) {
      CAPTURE(std::string(to_string(k)));
      CAPTURE(truncate);
      VarifoldOptions o = reference_options(0.3, k);
      o.truncate = truncate;
      o.sum_method = truncate ? SumMethod::Truncated : SumMethod::Dense;
      o.truncation_radius = truncate ? 2.0 : 0.0;  // a real cut at this size
      VarifoldKernel vk(o);
      const auto target = vk.prepare_target(T);
      Vertices g;
      vk.distance(S, *target, &g);
      const double h = 1e-6;
      double max_err = 0.0;
      for (Eigen::Index i = 0; i < S.num_vertices(); i += 7)
        for (int c = 0; c < 3; ++c) {
          Mesh p = S, q = S;
          p.V(i, c) += h;
          q.V(i, c) -= h;
          const double fd = (vk.distance(p, *target, nullptr) - vk.distance(q, *target, nullptr)) / (2 * h);
          max_err = std::max(max_err, std::abs(fd - g(i, c)));
        }
      // Truncation makes D discontinuous where a pair crosses the cut: tolerate that there.
      CHECK(max_err < (truncate ? 1e-5 : 1e-7) * g.cwiseAbs().maxCoeff());
      // Whole-field directions: a smooth and three random ones (tests/fd_check.hpp).
      if (!truncate) {
        std::mt19937 rng(5);
        test::FdTolerance tol;
        tol.eps = 1e-4;
        test::check_directional_derivatives(
            [&](const Vertices& x) { return vk.distance(Mesh{x, S.F}, *target, nullptr); }, S.V, g,
            test::vertex_directions(S.V, rng, 0.05), tol);
      }
    }
  }
}

TEST_CASE("options are validated; targets belong to their options") {
  VarifoldOptions o = reference_options(0.0, OrientationKernel::Varifold);
  CHECK_THROWS_AS(VarifoldKernel{o}, InputError);
  o.sigma = std::nan("");
  CHECK_THROWS_AS(VarifoldKernel{o}, InputError);
  o.sigma = 0.1;
  VarifoldKernel a(o);
  o.sigma = 0.2;
  VarifoldKernel b(o);
  const Mesh S = test::icosphere(1);
  const auto t = a.prepare_target(S);
  CHECK_THROWS_AS(b.distance(S, *t, nullptr), InputError);
  CHECK_NOTHROW(a.distance(S, *t, nullptr));
  CHECK_THROWS_AS(orientation_kernel_from_string("oriented"), UsageError);
  CHECK(std::exp(-std::pow(default_truncation_radius(), 2)) == doctest::Approx(1e-7));
}
