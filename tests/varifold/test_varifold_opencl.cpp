// The OpenCL kernels (both variants, on whatever device PoCL offers) against the reference.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/varifold/varifold.hpp>

#include <baresa/cl/context.hpp>
#include <random>

#include "fd_check.hpp"
#include "test_support.hpp"
#include "varifold/varifold_test_meshes.hpp"

using namespace baresa;

namespace {

VarifoldOptions options(double sigma, OrientationKernel k, Backend backend,
                        VarifoldVariant variant = VarifoldVariant::Cpu, bool truncate = false) {
  VarifoldOptions o;
  o.sigma = sigma;
  o.kernel = k;
  o.compute.backend = backend;
  o.variant = variant;
  o.truncate = truncate;
  o.sum_method = truncate ? SumMethod::Truncated : SumMethod::Dense;  // compared with dense sums
  return o;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

double grad_error(const Vertices& g, const Vertices& ref) {
  return (g - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

struct Result {
  VarifoldBreakdown b;
  Vertices g;
};

Result evaluate(const VarifoldOptions& o, const Mesh& S, const Mesh& T) {
  VarifoldKernel vk(o);
  Result r;
  r.b = vk.breakdown(S, *vk.prepare_target(T), &r.g);
  return r;
}

const VarifoldVariant kVariants[] = {VarifoldVariant::Cpu, VarifoldVariant::Gpu};

}  // namespace

TEST_CASE("opencl: inner products, distance and gradient agree with the reference") {
  const Mesh S = test::bumpy(test::icosphere(3), 1.0);                              // 1280 faces
  const Mesh T = test::jitter(test::bumpy(test::icosphere(2), 1.0, 0.5), 0.01, 2);  // 320
  for (auto variant : kVariants)
    for (auto k : {OrientationKernel::Varifold, OrientationKernel::Current})
      for (double sigma : {0.05, 0.4}) {
        CAPTURE(std::string(to_string(variant)));
        CAPTURE(std::string(to_string(k)));
        CAPTURE(sigma);
        const Result ref = evaluate(options(sigma, k, Backend::Reference), S, T);
        const Result cl = evaluate(options(sigma, k, Backend::OpenCL, variant), S, T);
        CHECK(rel(cl.b.ss, ref.b.ss) < 1e-6);
        CHECK(rel(cl.b.st, ref.b.st) < 1e-6);
        CHECK(rel(cl.b.tt, ref.b.tt) < 1e-6);
        CHECK(rel(cl.b.distance(), ref.b.distance()) < 1e-5);
        CHECK(grad_error(cl.g, ref.g) < 1e-5);
        VarifoldKernel vk(options(sigma, k, Backend::OpenCL, variant));
        CHECK(vk.variant() == variant);
        CHECK(rel(vk.inner(S, T), ref.b.st) < 1e-6);
        CHECK(rel(vk.distance(S, T), ref.b.distance()) < 1e-5);
        // Energy alone (the energy kernel) gives the same breakdown as with the gradient.
        const auto target = vk.prepare_target(T);
        const VarifoldBreakdown e = vk.breakdown(S, *target);
        CHECK(rel(e.ss, cl.b.ss) < 1e-7);
        CHECK(rel(e.st, cl.b.st) < 1e-7);
      }
}

// fp32 (default): the fp32 terms leave an absolute error floor of a few 1e-9 <S,S> on D
// (measured; the accumulation itself is double-float): 1e-4 relative holds wherever
// D/<S,S> >= 1e-5, which covers every varifold case here; the current kernel under random
// jitter at the large σ reaches D/<S,S> = 7e-7, where only the floor is checked.
// fp64 (Precision::Float64): 1e-4 relative in every case.
TEST_CASE("opencl: near a match (T = S moved by 1e-3 of its size) D is accurate to 1e-4") {
  const Mesh S = test::bumpy(test::icosphere(4), 1.0);  // 5120 faces
  const double size = test::diagonal(S);
  const Mesh moved[] = {test::jitter(S, 1e-3 * size, 7), test::smooth_shift(S, 1e-3 * size)};
  const char* what[] = {"random", "smooth"};
  for (auto variant : kVariants)
    for (auto k : {OrientationKernel::Varifold, OrientationKernel::Current})
      for (int m = 0; m < 2; ++m)
        for (double sigma : {0.05, 0.25}) {
          CAPTURE(std::string(to_string(variant)));
          CAPTURE(std::string(to_string(k)));
          CAPTURE(std::string(what[m]));
          CAPTURE(sigma);
          const Result ref = evaluate(options(sigma, k, Backend::Reference), S, moved[m]);
          const Result cl = evaluate(options(sigma, k, Backend::OpenCL, variant), S, moved[m]);
          MESSAGE("D/<S,S> = " << ref.b.distance() / ref.b.ss << ", relative error of D "
                               << rel(cl.b.distance(), ref.b.distance()));
          CHECK(ref.b.distance() < 1e-2 * ref.b.ss);
          CHECK(std::abs(cl.b.distance() - ref.b.distance()) < 1e-8 * ref.b.ss);
          if (ref.b.distance() >= 1e-5 * ref.b.ss)
            CHECK(rel(cl.b.distance(), ref.b.distance()) < 1e-4);
          if (k == OrientationKernel::Varifold) CHECK(ref.b.distance() >= 1e-5 * ref.b.ss);
          CHECK(grad_error(cl.g, ref.g) < 1e-3);
          // fp64 terms (Precision::Float64): 1e-4 relative in every case, the current kernel
          // under random jitter included.
          VarifoldOptions o64 = options(sigma, k, Backend::OpenCL, variant);
          o64.compute.precision = Precision::Float64;
          const Result cl64 = evaluate(o64, S, moved[m]);
          MESSAGE("fp64: relative error of D " << rel(cl64.b.distance(), ref.b.distance()));
          CHECK(rel(cl64.b.distance(), ref.b.distance()) < 1e-4);
          CHECK(rel(cl64.b.ss, ref.b.ss) < 1e-10);
          CHECK(grad_error(cl64.g, ref.g) < 1e-6);
        }
}

TEST_CASE("opencl fp64: distance, gradient and truncation agree with the reference") {
  const Mesh S = test::bumpy(test::icosphere(3), 1.0);
  const Mesh T = test::jitter(test::bumpy(test::icosphere(2), 1.0, 0.5), 0.01, 2);
  for (auto variant : kVariants)
    for (auto k : {OrientationKernel::Varifold, OrientationKernel::Current})
      for (bool truncate : {false, true}) {
        CAPTURE(std::string(to_string(variant)));
        CAPTURE(std::string(to_string(k)));
        CAPTURE(truncate);
        // Against the dense reference: rounding only (dense), or the truncation error (the
        // device sums whole blocks, so it skips fewer pairs than the reference's cutoff).
        const Result ref = evaluate(options(0.1, k, Backend::Reference), S, T);
        VarifoldOptions o = options(0.1, k, Backend::OpenCL, variant, truncate);
        o.compute.precision = Precision::Float64;
        const Result cl = evaluate(o, S, T);
        const double tol = truncate ? 1e-7 : 1e-11, gtol = truncate ? 1e-6 : 1e-10;
        CHECK(rel(cl.b.ss, ref.b.ss) < tol);
        CHECK(rel(cl.b.st, ref.b.st) < tol);
        CHECK(rel(cl.b.tt, ref.b.tt) < tol);
        CHECK(grad_error(cl.g, ref.g) < gtol);
        VarifoldKernel vk(o);
        CHECK(rel(vk.inner(S, T), ref.b.st) < tol);
        // A target prepared in fp32 is refused by an fp64 kernel.
        VarifoldOptions o32 = o;
        o32.compute.precision = Precision::Float32;
        CHECK_THROWS_AS(vk.breakdown(S, *VarifoldKernel(o32).prepare_target(T)), InputError);
      }
}

TEST_CASE("opencl: gradient agrees with central differences of the OpenCL distance") {
  const Mesh S = test::bumpy(test::icosphere(3), 1.0);
  const Mesh T = test::bumpy(test::icosphere(3), 1.0, 0.6);
  const bool fp64 = cl::Context::get().device().fp64;
  if (!fp64) MESSAGE("SKIP: no fp64 on the device; random directions checked in fp32 only");
  for (auto variant : kVariants)
    for (auto k : {OrientationKernel::Varifold, OrientationKernel::Current}) {
      CAPTURE(std::string(to_string(variant)));
      CAPTURE(std::string(to_string(k)));
      // fp32: along one smooth field (the difference quotient of fp32 sums is too noisy for
      // more); fp64: a smooth and three random directions (tests/fd_check.hpp).
      for (Precision prec : {Precision::Float32, Precision::Float64}) {
        if (prec == Precision::Float64 && !fp64) continue;
        CAPTURE(std::string(to_string(prec)));
        VarifoldOptions o = options(0.1, k, Backend::OpenCL, variant);
        o.compute.precision = prec;
        VarifoldKernel vk(o);
        const auto target = vk.prepare_target(T);
        Vertices g;
        vk.distance(S, *target, &g);
        std::mt19937 rng(17);
        std::vector<Vertices> dirs = {test::smooth_shift(S, 1.0).V - S.V};
        if (prec == Precision::Float64)
          for (int i = 0; i < 3; ++i) dirs.push_back(test::random_like(S.V, rng, 0.3));
        test::FdTolerance tol;
        tol.eps = 1e-4;
        tol.rel = prec == Precision::Float64 ? 1e-6 : 1e-4;
        tol.richardson = prec == Precision::Float64;
        test::check_directional_derivatives(
            [&](const Vertices& x) { return vk.distance(Mesh{x, S.F}, *target, nullptr); }, S.V, g,
            dirs, tol);
      }
    }
}

TEST_CASE("opencl: results are bitwise identical from run to run") {
  const Mesh S = test::bumpy(test::icosphere(3), 1.0);
  const Mesh T = test::jitter(S, 0.003, 5);
  for (auto variant : kVariants)
    for (bool truncate : {false, true}) {
      VarifoldKernel vk(
          options(0.1, OrientationKernel::Varifold, Backend::OpenCL, variant, truncate));
      Vertices g1, g2;
      const auto t1 = vk.prepare_target(T);
      const auto t2 = vk.prepare_target(T);
      const double d1 = vk.distance(S, *t1, &g1);
      const double d2 = vk.distance(S, *t2, &g2);
      CHECK(t1->self_inner() == t2->self_inner());
      CHECK(d1 == d2);
      CHECK((g1.array() == g2.array()).all());
    }
}

TEST_CASE("opencl: truncation error against the dense sum") {
  // A body (MakeHuman low, 3112 faces) at the paper's σ = 0.025 m, else a bumpy sphere.
  Mesh S, T;
  double sigma = 0.025;
  if (test::have_makehuman()) {
    S = read_mesh(test::makehuman_dir() + "/template_low.obj");
    T = test::smooth_shift(S, 0.01);
  } else {
    S = test::bumpy(test::icosphere(4), 1.0);
    T = test::smooth_shift(S, 0.01);
    sigma = 0.05;
  }
  for (auto variant : kVariants)
    for (auto k : {OrientationKernel::Varifold, OrientationKernel::Current}) {
      CAPTURE(std::string(to_string(variant)));
      CAPTURE(std::string(to_string(k)));
      const Result dense = evaluate(options(sigma, k, Backend::OpenCL, variant, false), S, T);
      const Result cut = evaluate(options(sigma, k, Backend::OpenCL, variant, true), S, T);
      const double e_ss = rel(cut.b.ss, dense.b.ss), e_st = rel(cut.b.st, dense.b.st),
                   e_tt = rel(cut.b.tt, dense.b.tt),
                   e_d = rel(cut.b.distance(), dense.b.distance());
      MESSAGE("truncated vs dense: <S,S> " << e_ss << ", <S,T> " << e_st << ", <T,T> " << e_tt
                                           << ", D " << e_d << ", gradient "
                                           << grad_error(cut.g, dense.g));
      CHECK(e_ss < 1e-7);
      CHECK(e_st < 1e-7);
      CHECK(e_tt < 1e-7);
      CHECK(e_d < 1e-5);
      CHECK(grad_error(cut.g, dense.g) < 1e-5);
    }
}

TEST_CASE("opencl: zero-area faces and sizes that are not multiples of the blocks") {
  // 80 + 1 faces (one degenerate: collinear vertices) against 20·4 + 3 faces.
  Mesh S = test::bumpy(test::icosphere(1), 1.0);
  const Eigen::Index nv = S.num_vertices();
  S.V.conservativeResize(nv + 3, 3);
  S.V.row(nv) << 0.1, 0.2, 0.3;
  S.V.row(nv + 1) << 0.2, 0.4, 0.6;
  S.V.row(nv + 2) << 0.3, 0.6, 0.9;
  S.F.conservativeResize(S.num_faces() + 1, 3);
  S.F.row(S.num_faces() - 1) << static_cast<int>(nv), static_cast<int>(nv + 1), static_cast<int>(nv + 2);
  Mesh T = test::jitter(test::bumpy(test::icosphere(1), 1.0, 0.2), 0.02, 9);
  for (auto variant : kVariants)
    for (bool truncate : {false, true}) {
      CAPTURE(std::string(to_string(variant)));
      CAPTURE(truncate);
      VarifoldOptions o = options(0.3, OrientationKernel::Varifold, Backend::Reference);
      o.truncate = truncate;
      o.sum_method = truncate ? SumMethod::Truncated : SumMethod::Dense;
      const Result ref = evaluate(o, S, T);
      o.compute.backend = Backend::OpenCL;
      o.variant = variant;
      const Result cl = evaluate(o, S, T);
      CHECK(rel(cl.b.distance(), ref.b.distance()) < 1e-5);
      CHECK(cl.g.allFinite());
      CHECK(grad_error(cl.g, ref.g) < 1e-5);
      CHECK(rel(VarifoldKernel(o).inner(S, T), ref.b.st) < 1e-6);
    }
}
