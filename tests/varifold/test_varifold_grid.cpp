// Grid Gauss transform (SumMethod::Grid) against closed forms and the dense double reference:
// polynomial reproduction of the spreading, the kernel bound on single faces, D and its
// gradient on bodies, finite differences, Auto's rule and bad input.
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
using varifold_detail::GridParameters;

namespace {

VarifoldOptions grid_opts(double sigma, OrientationKernel k, double ratio = 6, int order = 8) {
  VarifoldOptions o;
  o.sigma = sigma;
  o.kernel = k;
  o.sum_method = SumMethod::Grid;
  o.grid_ratio = ratio;
  o.grid_order = order;
  o.compute.backend = Backend::Reference;
  return o;
}

VarifoldOptions dense_opts(double sigma, OrientationKernel k) {
  VarifoldOptions o;
  o.sigma = sigma;
  o.kernel = k;
  o.sum_method = SumMethod::Dense;
  o.compute.backend = Backend::Reference;
  return o;
}

// A single triangle with centroid c, unit normal n and area a (a right isosceles triangle in
// the plane orthogonal to n, vertices placed so the centroid is c).
Mesh one_face(const Eigen::Vector3d& c, const Eigen::Vector3d& n, double a) {
  Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  const double L = std::sqrt(2.0 * a);  // legs of length L: area L²/2
  Mesh m;
  m.V.resize(3, 3);
  const Eigen::Vector3d q0 = Eigen::Vector3d::Zero(), q1 = L * u, q2 = L * v;
  const Eigen::Vector3d shift = c - (q0 + q1 + q2) / 3.0;
  m.V.row(0) = (q0 + shift).transpose();
  m.V.row(1) = (q1 + shift).transpose();
  m.V.row(2) = (q2 + shift).transpose();
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  return m;
}

const synth::BodySource& mannequin() {
  static const synth::BodySource body = synth::open_body("mannequin", false, 2500);
  return body;
}

Mesh posed_mannequin(int frame, double shape) {
  const auto& b = mannequin();
  Eigen::VectorXd c = Eigen::VectorXd::Zero(b.model.num_shapes());
  c[0] = shape;
  const synth::Motion m = b.motion("knees", 30.0, frame + 1);
  return synth::pose_body(b.model, c, m.frames.at(frame)).mesh;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace

TEST_CASE("grid spreading reproduces polynomials of degree below the order") {
  // Σ_g L_g(c) P(g) = P(c) for every polynomial of degree < p per axis: the charges' moments
  // Σ_g q(g) g^k equal w c^k (closed form), here up to degree 3 per axis at p = 4 and 7 at p = 8.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int order : {4, 8}) {
    CAPTURE(order);
    GridParameters gp;
    gp.order = order;
    gp.ratio = 3.0;
    const double sigma = 0.2, h = sigma / gp.ratio;
    const Eigen::Vector3d anchor(-0.41, 0.07, 0.3);
    varifold_detail::GridTransform G(sigma, OrientationKernel::Current, gp, anchor);
    const Eigen::Vector3d c(u(rng), u(rng), u(rng)), n = Eigen::Vector3d(1, 2, -2).normalized();
    FaceSamples s;
    s.centers = c.transpose();
    s.normals = n.transpose();
    s.areas = Eigen::VectorXd::Constant(1, 0.01);
    const auto box = G.support(s);
    CHECK(box.n == Eigen::Vector3i::Constant(order));
    const std::vector<double> q = G.spread(s, box);
    for (int deg = 0; deg < order; ++deg) {
      Eigen::Vector3d moment = Eigen::Vector3d::Zero();
      for (int z = 0; z < box.n[2]; ++z)
        for (int y = 0; y < box.n[1]; ++y)
          for (int x = 0; x < box.n[0]; ++x) {
            const Eigen::Vector3d g = anchor + h * Eigen::Vector3d(box.lo[0] + x, box.lo[1] + y, box.lo[2] + z);
            const double* v = &q[static_cast<size_t>(((z * box.n[1] + y) * box.n[0] + x) * 3)];
            // x-moment of degree deg, times y·z (degree 1 each): a mixed monomial.
            const double mono = std::pow(g.x(), deg) * g.y() * g.z();
            moment += mono * Eigen::Vector3d(v[0], v[1], v[2]);
          }
      const Eigen::Vector3d expect = 0.01 * n * std::pow(c.x(), deg) * c.y() * c.z();
      CAPTURE(deg);
      CHECK((moment - expect).norm() <= 1e-12 + 1e-9 * expect.norm());
    }
  }
}

TEST_CASE("single faces: the grid's kernel error stays within its computed bound") {
  // <S,T> of one face each is a b K(c - d) k(n·m) in closed form; the grid replaces K by K~
  // and |K~ - K| <= ε (grid_kernel_bound). Random positions and normals, both kernels.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto k : {OrientationKernel::Current, OrientationKernel::Varifold})
    for (auto [order, ratio] : {std::pair<int, double>{4, 3.0}, {6, 4.0}, {8, 6.0}}) {
      CAPTURE(to_string(k));
      CAPTURE(order);
      const double sigma = 0.3;
      const VarifoldOptions o = grid_opts(sigma, k, ratio, order);
      const double eps = sum_method_kernel_bound(SumMethod::Grid, o);
      GridParameters gp;
      gp.order = order;
      gp.ratio = ratio;
      gp.radius = 0.0;  // the method's: grid_radius(order, ratio)
      CHECK(eps == doctest::Approx(varifold_detail::grid_kernel_bound(gp).kernel));
      CHECK(varifold_detail::grid_radius(order, ratio) >= 3.5);
      double worst = 0.0;
      for (int trial = 0; trial < 40; ++trial) {
        const Eigen::Vector3d c(u(rng) * 0.2, u(rng) * 0.2, u(rng) * 0.2);
        const Eigen::Vector3d d = c + Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.6;
        const Eigen::Vector3d n = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
        const Eigen::Vector3d m = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
        const double a = 1e-3, b = 2e-3;
        VarifoldKernel vk(o);
        const VarifoldBreakdown g = vk.breakdown(one_face(c, n, a), *vk.prepare_target(one_face(d, m, b)));
        const double t = n.dot(m), orient = k == OrientationKernel::Varifold ? t * t : t;
        const double exact_st = a * b * std::exp(-(c - d).squaredNorm() / (sigma * sigma)) * orient;
        const double exact_ss = a * a;  // K(0) k(1) = 1
        CHECK(std::abs(g.st - exact_st) <= eps * a * b);
        CHECK(std::abs(g.ss - exact_ss) <= eps * a * a);
        CHECK(g.error_bound == doctest::Approx(eps * (a + b) * (a + b)));
        worst = std::max(worst, std::abs(g.st - exact_st) / (a * b));
      }
      MESSAGE("order " << order << " ratio " << ratio << ": worst |K~ - K| " << worst << ", bound " << eps);
      CHECK(worst > 0.0);  // the grid does approximate: a bound of 0 would be wrong
    }
}

TEST_CASE("grid sums against the dense reference on bodies (both kernels)") {
  const Mesh S = mannequin().model.rest;  // ~5k faces
  const Mesh far = posed_mannequin(10, 1.0);
  const Mesh near = test::smooth_shift(S, 0.01);
  test::for_each_body_case(far, near, [&](OrientationKernel k, double sigma, const Mesh& T) {
    Vertices gd, gg;
    VarifoldKernel dk(dense_opts(sigma, k));
    const VarifoldBreakdown d = dk.breakdown(S, *dk.prepare_target(T), &gd);
    VarifoldKernel vk(grid_opts(sigma, k, 6, 8));
    const auto target = vk.prepare_target(T);
    CHECK(target->sum_method() == SumMethod::Grid);
    CHECK(target->grid_ratio() == 6.0);
    CHECK(target->grid_order() == 8);
    const VarifoldBreakdown g = vk.breakdown(S, *target, &gg);
    MESSAGE("rel err D " << rel(g.distance(), d.distance()) << ", bound/D " << g.error_bound / d.distance()
                         << ", grad " << (gg - gd).norm() / gd.norm());
    // Within the computed bound, and (measured) far inside it.
    CHECK(std::abs(g.distance() - d.distance()) <= g.error_bound);
    CHECK(std::abs(g.ss - d.ss) <= g.error_bound);
    CHECK(std::abs(g.tt - d.tt) <= g.error_bound);
    CHECK(rel(g.distance(), d.distance()) < 1e-4);
    CHECK((gg - gd).norm() < 1e-3 * gd.norm());
  });
}

TEST_CASE("grid D is a squared norm: zero for equal meshes, and order 10 is closer than order 4") {
  const Mesh S = test::bumpy(test::icosphere(3), 1.0), T = test::smooth_shift(S, 0.02);
  for (auto k : {OrientationKernel::Current, OrientationKernel::Varifold}) {
    CAPTURE(to_string(k));
    VarifoldKernel vk(grid_opts(0.3, k));
    CHECK(std::abs(vk.distance(S, *vk.prepare_target(S), nullptr)) < 1e-14);
    VarifoldKernel dk(dense_opts(0.3, k));
    const double dense = dk.distance(S, *dk.prepare_target(T), nullptr);
    const double low = VarifoldKernel(grid_opts(0.3, k, 3, 4)).distance(S, T);
    const double high = VarifoldKernel(grid_opts(0.3, k, 6, 10)).distance(S, T);
    CHECK(low > 0);
    CHECK(rel(high, dense) < rel(low, dense));
    CHECK(rel(high, dense) < 1e-6);
  }
}

TEST_CASE("gradient of the grid objective matches central differences") {
  const Mesh T = posed_mannequin(6, 0.5);
  const Mesh S = test::smooth_shift(mannequin().model.rest, 0.02);
  std::mt19937 rng(7);
  std::normal_distribution<double> nd(0.0, 1.0);
  for (auto k : {OrientationKernel::Current, OrientationKernel::Varifold}) {
    CAPTURE(to_string(k));
    VarifoldKernel vk(grid_opts(0.2, k, 4, 6));
    auto target = vk.prepare_target(T);
    Vertices g;
    vk.distance(S, *target, &g);
    test::check_distance_gradient(vk, S, *target, g, rng, nd, 1e-6);
  }
}

TEST_CASE("grid results do not depend on the backend or on the face order") {
  const Mesh S = mannequin().model.rest, T = posed_mannequin(10, 1.0);
  VarifoldOptions o = grid_opts(0.4, OrientationKernel::Current);
  VarifoldKernel ref(o);
  Vertices g1, g2;
  const double d1 = ref.distance(S, *ref.prepare_target(T), &g1);
  o.compute.backend = Backend::OpenCL;
  VarifoldKernel ocl(o);
  const double d2 = ocl.distance(S, *ocl.prepare_target(T), &g2);
  CHECK(d1 == d2);
  CHECK(g1 == g2);
  // T's faces reversed in order: the same grid (anchor from the bounding box), the same sums
  // up to the order of floating-point additions.
  Mesh Tr = T;
  Tr.F = T.F.colwise().reverse();
  const double d3 = ref.distance(S, *ref.prepare_target(Tr), nullptr);
  CHECK(d3 == doctest::Approx(d1).epsilon(1e-12));
}

TEST_CASE("auto: grid at coarse sigma on large targets where the bound meets the tolerance") {
  const Mesh small = test::icosphere(3);                   // 1280 faces
  const Mesh big = test::bumpy(test::icosphere(5), 1.7);   // 20480 faces, body-sized
  VarifoldOptions o;
  o.kernel = OrientationKernel::Varifold;
  o.compute.backend = Backend::Reference;
  o.sigma = 0.4;
  {
    VarifoldKernel k(o);
    CHECK(k.prepare_target(small)->sum_method() == SumMethod::Dense);
    const auto t = k.prepare_target(big);
    REQUIRE(t->sum_method() == SumMethod::Grid);
    // The rule: ε (2|T|)² <= tolerance·<T,T>.
    CHECK(t->kernel_bound() * 4.0 * t->area() * t->area() <= default_auto_tolerance() * t->self_inner());
    const VarifoldBreakdown b = k.breakdown(test::smooth_shift(big, 0.01), *t);
    CHECK(b.error_bound > 0.0);
  }
  o.tolerance = 1e-12;  // no grid can promise this: the OpenCL sums (dense at this sigma)
  {
    VarifoldKernel k(o);
    CHECK(k.prepare_target(big)->sum_method() == SumMethod::Dense);
  }
  o.tolerance = 0.0;
  o.sigma = 0.02;  // fine sigma: the grid would not pay; truncation does
  {
    VarifoldKernel k(o);
    CHECK(k.prepare_target(big)->sum_method() == SumMethod::Truncated);
  }
  o.sum_method = SumMethod::Dense;  // an explicit method is kept
  o.sigma = 0.4;
  CHECK(VarifoldKernel(o).prepare_target(big)->sum_method() == SumMethod::Dense);
  CHECK(sum_method_from_string("grid") == SumMethod::Grid);
  CHECK(std::string(to_string(SumMethod::Grid)) == "grid");
}

TEST_CASE("grid: bad options and grids too large are input errors") {
  VarifoldOptions o = grid_opts(0.2, OrientationKernel::Current);
  o.grid_order = 5;
  CHECK_THROWS_AS(VarifoldKernel{o}, InputError);
  o.grid_order = 8;
  o.grid_ratio = -1;
  CHECK_THROWS_AS(VarifoldKernel{o}, InputError);
  o.grid_ratio = 6;
  o.sigma = 1e-4;  // 0.1 mm at σ/6 over a 1 m sphere: ~1e14 nodes
  VarifoldKernel k(o);
  CHECK_THROWS_AS(k.prepare_target(test::icosphere(2, 0.5)), InputError);
}
