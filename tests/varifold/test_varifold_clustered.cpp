// Clustered (multiscale) sums against the dense reference: exactness where the model is
// exact, the stated error model elsewhere, adversarial meshes, gradients by finite differences.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/motion.hpp>
#include <baresa/varifold/varifold.hpp>
#include <random>

#include "test_shapes.hpp"
#include "varifold/varifold_detail.hpp"
#include "varifold/approximate_sum_checks.hpp"
#include "varifold/varifold_test_meshes.hpp"

using namespace baresa;

namespace {

VarifoldOptions opts(double sigma, OrientationKernel k, SumMethod m, double kappa = 0,
                     Backend backend = Backend::Reference) {
  VarifoldOptions o;
  o.sigma = sigma;
  o.kernel = k;
  o.sum_method = m;
  o.cluster_ratio = kappa;
  o.compute.backend = backend;
  o.variant = VarifoldVariant::Cpu;
  return o;
}

double distance(const VarifoldOptions& o, const Mesh& S, const Mesh& T, Vertices* g = nullptr) {
  VarifoldKernel k(o);
  return k.distance(S, *k.prepare_target(T), g);
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

// Two parallel layers 1 mm apart with opposite orientation (a sheet folded onto itself):
// the current's orientation moments cancel inside every cell.
Mesh folded_sheet(int n, double size, double gap) {
  Mesh m;
  m.V.resize(2 * (n + 1) * (n + 1), 3);
  m.F.resize(4 * n * n, 3);
  int f = 0;
  for (int layer = 0; layer < 2; ++layer) {
    const int base = layer * (n + 1) * (n + 1);
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j)
        m.V.row(base + i * (n + 1) + j) << size * i / n, size * j / n, layer * gap;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const int a = base + i * (n + 1) + j, b = a + 1, c = a + n + 1, d = c + 1;
        if (layer == 0) {
          m.F.row(f++) << a, c, b;
          m.F.row(f++) << b, c, d;
        } else {
          m.F.row(f++) << a, b, c;
          m.F.row(f++) << b, d, c;
        }
      }
  }
  return m;
}

// Faces of very different sizes: a sphere whose vertices are pulled towards one pole, so
// face areas vary by two orders of magnitude.
Mesh graded_sphere() {
  Mesh m = test::icosphere(4, 0.3);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    Eigen::Vector3d p = m.V.row(i);
    const double t = 0.5 * (1.0 + p.z() / 0.3);  // 0 at the south pole, 1 at the north
    const double z = 0.3 * (2.0 * std::pow(t, 3.0) - 1.0);
    const double r = std::sqrt(std::max(0.3 * 0.3 - z * z, 0.0));
    const double rho = std::hypot(p.x(), p.y());
    if (rho > 0) p.head<2>() *= r / rho;
    p.z() = z;
    m.V.row(i) = p.transpose();
  }
  return m;
}

const synth::BodySource& mannequin() {
  static const synth::BodySource body = synth::open_body("mannequin", false, 2500);
  return body;
}

Mesh posed_mannequin(const std::string& motion, int frame, double shape) {
  const auto& b = mannequin();
  Eigen::VectorXd c = Eigen::VectorXd::Zero(b.model.num_shapes());
  c[0] = shape;
  const synth::Motion m = b.motion(motion, 30.0, frame + 1);
  return synth::pose_body(b.model, c, m.frames.at(frame)).mesh;
}

}  // namespace

TEST_CASE("one face per cluster reproduces the dense sums (both kernels)") {
  // Cells far smaller than any face spacing: every cluster is one face, so only the pseudo-face
  // weight floor (1e-9 of a cluster's area) separates the two.
  const Mesh S = test::bumpy(test::icosphere(3), 1.0), T = test::bumpy(test::icosphere(3), 1.0, 0.4);
  for (auto k : {OrientationKernel::Current, OrientationKernel::Varifold}) {
    CAPTURE(to_string(k));
    Vertices gd, gc;
    const double dense = distance(opts(0.2, k, SumMethod::Dense), S, T, &gd);
    const double clustered = distance(opts(0.2, k, SumMethod::Clustered, 1e5), S, T, &gc);
    CHECK(rel(clustered, dense) < 1e-7);
    CHECK((gc - gd).cwiseAbs().maxCoeff() < 1e-6 * gd.cwiseAbs().maxCoeff());
  }
}

TEST_CASE("orientation moments are exact: a mesh far smaller than a cell, at large sigma") {
  // Each mesh is one cluster. With σ = 10 m every kernel value is 1 to within |Δc|²/σ² ~ 1e-6,
  // so the dense sum is Σ a_i b_j k(n_i, m_j) and the clustered one the moment product.
  const Mesh S = test::bumpy(test::icosphere(2), 0.01), T = test::bumpy(test::icosphere(2), 0.012, 1.0);
  for (auto k : {OrientationKernel::Current, OrientationKernel::Varifold}) {
    CAPTURE(to_string(k));
    VarifoldKernel kc(opts(10.0, k, SumMethod::Clustered, 1.0));
    auto target = kc.prepare_target(T);
    CHECK(target->num_clusters() == 1);
    const double clustered = kc.breakdown(S, *target).st;
    // Independent closed form of the moment product.
    const FaceSamples a = face_samples(S), b = face_samples(T);
    double sum = 0.0;
    for (Eigen::Index i = 0; i < a.size(); ++i)
      for (Eigen::Index j = 0; j < b.size(); ++j) {
        const double t = a.normals.row(i).dot(b.normals.row(j));
        sum += a.areas[i] * b.areas[j] * (k == OrientationKernel::Varifold ? t * t : t);
      }
    CHECK(std::abs(clustered - sum) <= 1e-5 * std::abs(sum) + 1e-12);
  }
}

TEST_CASE("clustered sums follow the error model on a body at coarse sigma") {
  // Mannequin template against a shaped, posed body (the start of a registration) and against
  // a small smooth perturbation (near its end). Varifold: relative error of D about 0.15/κ²
  // (bench/cluster_bench); current: no such bound (see varifold.hpp), but it converges.
  const Mesh S = mannequin().model.rest;
  const Mesh far = posed_mannequin("knees", 10, 1.0);
  const Mesh near = test::smooth_shift(S, 0.01);
  test::for_each_body_case(far, near, [&](OrientationKernel k, double sigma, const Mesh& T) {
    const double dense = distance(opts(sigma, k, SumMethod::Dense), S, T);
    double errors[3];
    int e = 0;
    for (double kappa : {4.0, 8.0, 16.0})
      errors[e++] = rel(distance(opts(sigma, k, SumMethod::Clustered, kappa), S, T), dense);
    MESSAGE("relative errors at kappa 4, 8, 16: " << errors[0] << " " << errors[1] << " " << errors[2]);
    CHECK(errors[2] < errors[0]);
    if (k == OrientationKernel::Varifold) {
      // Measured up to 2.6e-3 at κ = 8 (0.17/κ²) and 1.1e-3 at κ = 16 (near fit at σ = 0.4,
      // where D is small and the error no longer shrinks like 1/κ²).
      CHECK(errors[1] < 4e-3);
      CHECK(errors[2] < 4e-3);
    }
  });
}

TEST_CASE("adversarial meshes: folded sheet and widely varying face sizes") {
  const Mesh sheet = folded_sheet(40, 0.5, 0.001);
  const Mesh sheet2 = test::smooth_shift(sheet, 0.02);
  const Mesh graded = graded_sphere(), graded2 = test::smooth_shift(graded, 0.03);
  for (auto k : {OrientationKernel::Current, OrientationKernel::Varifold}) {
    CAPTURE(to_string(k));
    // The folded sheet's current cancels (every current sum ~ 0): measure its error against
    // the unsigned mass of the sums, the varifold's <S,S> + <T,T> (n·n' = ±1 on a sheet).
    const VarifoldBreakdown mass =
        VarifoldKernel(opts(0.2, OrientationKernel::Varifold, SumMethod::Dense)).breakdown(sheet, sheet2);
    const double dense_sheet = distance(opts(0.2, k, SumMethod::Dense), sheet, sheet2);
    const double e_sheet =
        std::abs(distance(opts(0.2, k, SumMethod::Clustered, 8), sheet, sheet2) - dense_sheet) /
        (k == OrientationKernel::Current ? mass.ss + mass.tt : dense_sheet);
    const double e_graded = rel(distance(opts(0.2, k, SumMethod::Clustered, 8), graded, graded2),
                                distance(opts(0.2, k, SumMethod::Dense), graded, graded2));
    MESSAGE("folded sheet " << e_sheet << ", graded sphere " << e_graded);
    CHECK(e_sheet < 0.05);
    CHECK(e_graded < 0.05);
  }
}

TEST_CASE("gradient of the clustered objective matches central differences") {
  const Mesh T = posed_mannequin("knees", 6, 0.5);
  const Mesh S = test::smooth_shift(mannequin().model.rest, 0.02);
  std::mt19937 rng(7);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (auto k : {OrientationKernel::Current, OrientationKernel::Varifold}) {
    CAPTURE(to_string(k));
    VarifoldKernel vk(opts(0.2, k, SumMethod::Clustered, 6));
    auto target = vk.prepare_target(T);
    Vertices g;
    vk.distance(S, *target, &g);  // fixes the source's clusters
    test::check_distance_gradient(vk, S, *target, g, rng, nd, 1e-5);
  }
}

TEST_CASE("the source's assignment to clusters is fixed by the first evaluation") {
  const Mesh S = mannequin().model.rest;
  const Mesh T = posed_mannequin("knees", 6, 0.5);
  VarifoldKernel vk(opts(0.2, OrientationKernel::Current, SumMethod::Clustered, 4));
  auto target = vk.prepare_target(T);
  const double d0 = vk.distance(S, *target, nullptr);
  // Deform the source by about half a cell: a fresh clustering puts some faces into other
  // cells; the frozen one keeps them with their first clusters.
  const Mesh shifted = test::smooth_shift(S, 0.2 / 4 / 2);
  const double frozen = vk.distance(shifted, *target, nullptr);
  vk.reset_source_clusters();
  const double fresh = vk.distance(shifted, *target, nullptr);
  VarifoldKernel again(opts(0.2, OrientationKernel::Current, SumMethod::Clustered, 4));
  const double fresh2 = again.distance(shifted, *again.prepare_target(T), nullptr);
  CHECK(fresh == doctest::Approx(fresh2).epsilon(1e-12));
  CHECK(frozen != d0);
  CHECK(frozen != fresh);  // different cells, so a (slightly) different approximation
  CHECK(rel(frozen, fresh) < 0.1 / 16);
}

TEST_CASE("OpenCL clustered sums agree with the reference (both variants)") {
  const Mesh S = mannequin().model.rest;
  const Mesh T = posed_mannequin("knees", 10, 1.0);
  for (auto variant : {VarifoldVariant::Cpu, VarifoldVariant::Gpu})
    for (auto m : {SumMethod::Clustered, SumMethod::ClusteredTruncated})
      for (auto k : {OrientationKernel::Current, OrientationKernel::Varifold}) {
        CAPTURE(to_string(variant));
        CAPTURE(to_string(m));
        CAPTURE(to_string(k));
        VarifoldOptions ro = opts(0.1, k, m, 4);
        VarifoldOptions co = ro;
        co.compute.backend = Backend::OpenCL;
        co.compute.precision = Precision::Float64;
        co.variant = variant;
        Vertices gr, gc;
        const double dr = distance(ro, S, T, &gr), dc = distance(co, S, T, &gc);
        // fp64 device sums against the double reference (the dense ones agree to ~1e-9 too).
        CHECK(rel(dc, dr) < 1e-7);
        CHECK((gc - gr).cwiseAbs().maxCoeff() < 1e-6 * gr.cwiseAbs().maxCoeff());
        co.compute.precision = Precision::Float32;
        CHECK(rel(distance(co, S, T), dr) < 1e-4);
      }
}

TEST_CASE("auto: dense for small meshes, grid at coarse sigma, truncated at fine sigma on large ones") {
  const Mesh small = test::icosphere(3);  // 1280 faces
  const Mesh big = test::bumpy(test::icosphere(5), 1.7);  // 20480 faces, a body-sized blob
  VarifoldOptions o = opts(0.4, OrientationKernel::Current, SumMethod::Auto);
  {
    VarifoldKernel k(o);
    CHECK(k.prepare_target(small)->sum_method() == SumMethod::Dense);
    CHECK(k.prepare_target(big)->sum_method() == SumMethod::Grid);  // test_varifold_grid.cpp: the rule
  }
  o.sigma = 0.02;
  {
    VarifoldKernel k(o);
    CHECK(k.prepare_target(small)->sum_method() == SumMethod::Dense);
    CHECK(k.prepare_target(big)->sum_method() == SumMethod::Truncated);
  }
  o.truncate = true;  // the older spelling still means truncated
  o.sigma = 0.4;
  {
    VarifoldKernel k(o);
    CHECK(k.prepare_target(big)->sum_method() == SumMethod::Truncated);
  }
  o.truncate = false;
  o.sum_method = SumMethod::Clustered;
  {
    VarifoldKernel k(o);
    auto t = k.prepare_target(big);
    CHECK(t->sum_method() == SumMethod::Clustered);
    CHECK(t->num_clusters() > 0);
    CHECK(t->num_clusters() < big.num_faces());
  }
  CHECK(sum_method_from_string("both") == SumMethod::ClusteredTruncated);
  CHECK_THROWS_AS(sum_method_from_string("fast"), UsageError);
}
