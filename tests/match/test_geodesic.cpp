// Parametrised geodesics under the H2 metric, and the gradient of the whole matching
// objective (H2 path energy + varifold data terms at both ends) against central differences
// for both kinds of unknowns.
#include <doctest/doctest.h>

#include <baresa/h2/h2_metric.hpp>
#include <baresa/core/mesh_report.hpp>
#include <baresa/match/parametrization.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/path_preconditioner.hpp>
#include <baresa/match/path_problem.hpp>
#include <baresa/match/path_resample.hpp>
#include <baresa/match/path_solver.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/varifold/varifold.hpp>
#include <random>

#include "fd_check.hpp"
#include "match/bvp_check.hpp"
#include "match/mannequin_fixture.hpp"
#include "match/match_fixtures.hpp"
#include "test_support.hpp"

using namespace baresa;

namespace {
const ComputeOptions kFp64{Backend::OpenCL, Precision::Float64, ""};
const ComputeOptions kReference{Backend::Reference, Precision::Float64, ""};
}  // namespace

TEST_CASE("geodesic between a mesh and its translate is the straight path, E = a0 |v|^2 Area") {
  set_progress_enabled(false);
  const Mesh S = match_test::icosphere(2, 0.5);
  const Eigen::RowVector3d v(0.3, -0.1, 0.2);
  Vertices q1 = S.V;
  q1.rowwise() += v;
  H2Parameters p;
  p.a0 = 2.0;  // any a0: the other terms vanish on translations
  auto metric = std::make_shared<H2Metric>(S.F, S.V.rows(), p, kFp64);
  const double expected = p.a0 * v.squaredNorm() * report(S).area;

  // The straight path has E = a0 |v|² Area exactly. It is a critical point only up to the
  // foot-point term a0 |v|² ∇Area of the first variation (a path that shrinks in the middle
  // saves a little a0 energy and pays it in stretch): the optimum lies within 1e-4 of it.
  const GeodesicResult g = geodesic(metric, S.V, q1);
  CHECK(g.straight_energy == doctest::Approx(expected).epsilon(1e-12));
  CHECK(g.energy <= g.straight_energy);
  CHECK(g.energy == doctest::Approx(expected).epsilon(2e-4));

  // From a bent interior the solver returns to the straight path.
  auto param = std::make_shared<VertexParametrization>(S.V.rows());
  PathProblem pb;
  pb.parametrization = param;
  pb.energy = path_energy_function(metric);
  PathCodes path = encode_path(*param, straight_path(S.V, q1, 5));
  std::mt19937 rng(7);
  std::normal_distribution<double> nd(0.0, 0.01);
  for (int i = 1; i < 4; ++i)
    for (Eigen::Index j = 0; j < path[i].size(); ++j) path[i][j] += nd(rng);
  PathSolverOptions so;
  so.progress = false;
  so.lbfgs.max_iterations = 300;
  so.lbfgs.relative_gradient_tolerance = 1e-9;
  so.point_preconditioner = h2_vertex_preconditioner(S, p);
  const PathSolveReport r = solve_path(pb, path, so);
  CHECK(r.lbfgs.gradient_norm <= 1e-6 * r.lbfgs.initial_gradient_norm);
  CHECK(r.value.energy == doctest::Approx(g.energy).epsilon(1e-7));
  const auto q = decode_path(*param, path);
  double dev = 0;
  for (int i = 0; i < 5; ++i) {
    Vertices lin = S.V;
    lin.rowwise() += (i / 4.0) * v;
    dev = std::max(dev, (q[i] - lin).rowwise().norm().maxCoeff());
  }
  CHECK(dev < 2e-4);  // metres, on a sphere of radius 0.5 moved by 0.37
}

TEST_CASE("parametrised BVP: body to the same body slightly re-posed converges below straight") {
  if (!baresa::test::have_makehuman()) return;
  set_progress_enabled(false);
  const match_test::MakeHumanPoser poser(baresa::test::makehuman_dir());
  const Mesh rest = poser.bind("template_low", poser.rest().V);
  const Mesh posed = poser.bind("template_low", poser.example_pose(0.3));
  auto metric = std::make_shared<H2Metric>(rest.F, rest.V.rows(), H2Parameters{}, kFp64);
  const GeodesicResult g = match_test::checked_reposed_bvp(metric, rest.V, posed.V);
  for (const auto& lv : g.levels) CHECK(lv.solve.lbfgs.converged);
  CHECK(g.path.size() == 5);
  CHECK(g.energy == doctest::Approx(g.terms.total()).epsilon(1e-9));
}

TEST_CASE("whole objective gradient (H2 path energy + varifold terms) vs central differences") {
  // Small meshes, double-precision references, both ends free with data terms.
  const Mesh S = match_test::icosphere(1, 0.5);
  Mesh T = match_test::icosphere(2, 0.5);
  T.V.col(0) *= 1.3;
  T.V.col(2) *= 0.8;
  T.V.rowwise() += Eigen::RowVector3d(0.05, 0.02, -0.03);
  H2Parameters p{1.0, 10.0, 5.0, 1.0, 1.0, 0.1};
  auto metric = std::make_shared<H2Metric>(S.F, S.V.rows(), p, kReference);

  for (auto kernel_kind : {OrientationKernel::Current, OrientationKernel::Varifold}) {
    VarifoldOptions vo;
    vo.sigma = 0.3;
    vo.kernel = kernel_kind;
    vo.compute = kReference;
    auto kernel = std::make_shared<const VarifoldKernel>(vo);
    auto tT = kernel->prepare_target(T);
    auto tS = kernel->prepare_target(S);
    auto term = [&](std::shared_ptr<const VarifoldKernel::Target> tgt) {
      return PointTermFunction([kernel, tgt, F = S.F](const Vertices& q, Vertices* g) {
        const double tt = tgt->self_inner();
        const double d = kernel->distance(Mesh{q, F}, *tgt, g) / tt;
        if (g) *g /= tt;
        return d;
      });
    };
    std::mt19937 rng(3);
    std::normal_distribution<double> nd(0.0, 1.0);
    Eigen::MatrixXd B(3 * S.V.rows(), 6);
    for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = 0.05 * nd(rng);

    std::vector<std::shared_ptr<const Parametrization>> kinds = {
        std::make_shared<VertexParametrization>(S.V.rows()),
        std::make_shared<AffineParametrization>(S.V, B)};
    for (const auto& param : kinds) {
      PathProblem pb;
      pb.parametrization = param;
      pb.energy = path_energy_function(metric);
      pb.start_fixed = pb.end_fixed = false;
      pb.start_term = term(tS);
      pb.start_weight = 3.0;
      pb.end_term = term(tT);
      pb.end_weight = 7.0;
      // A path that is neither straight nor at either target.
      PathCodes path(4, Eigen::VectorXd::Zero(param->code_size()));
      std::normal_distribution<double> small(0.0, param->code_size() > 100 ? 0.02 : 0.5);
      for (auto& x : path) {
        x = param->encode(S.V);
        for (Eigen::Index j = 0; j < x.size(); ++j) x[j] += small(rng);
      }
      PathCodes grad;
      evaluate(pb, path, &grad);
      const double h = 1e-6;
      baresa::test::EntrywiseFd c;
      std::uniform_int_distribution<Eigen::Index> pick(0, param->code_size() - 1);
      const auto total = [&](const PathCodes& x) { return evaluate(pb, x).total; };
      for (int i = 0; i < 4; ++i)
        for (int rep = 0; rep < 12; ++rep) baresa::test::entrywise_fd(total, path, grad, i, pick(rng), h, c);
      INFO("kernel " << to_string(kernel_kind) << ", code size " << param->code_size());
      CHECK(c.max_g > 0);
      CHECK(c.max_err <= 1e-6 * c.max_g);
      // Whole-path directions too (tests/fd_check.hpp): three random ones.
      std::vector<PathCodes> dirs;
      for (int k = 0; k < 3; ++k)
        dirs.push_back(baresa::test::random_like(path, rng, param->code_size() > 100 ? 0.01 : 0.1));
      baresa::test::FdTolerance tol;
      tol.eps = 1e-4;
      tol.abs = 1e-9 * std::abs(evaluate(pb, path).total);
      baresa::test::check_directional_derivatives(
          [&](const PathCodes& x) { return evaluate(pb, x).total; }, path, grad, dirs, tol);
    }
  }
}

namespace {

// The latent preconditioner is the inverse of Bᵀ (P ⊗ I) B, and a latent geodesic with it
// converges below the straight path, on a basis of two pose displacements and the three
// translations about `rest`.
void check_latent_geodesic(const Mesh& rest, const Mesh& posed, const Mesh& posed2) {
  const Eigen::Index nV = rest.V.rows();
  Eigen::MatrixXd B(3 * nV, 5);
  B.col(0) = flatten(posed.V - rest.V);
  B.col(1) = flatten(posed2.V - rest.V);
  for (int c = 0; c < 3; ++c) {
    Vertices t = Vertices::Zero(nV, 3);
    t.col(c).setConstant(0.1);
    B.col(2 + c) = flatten(t);
  }
  auto param = std::make_shared<AffineParametrization>(rest.V, B);
  const H2Parameters p;
  const LinearOperator H = h2_latent_preconditioner(*param, rest, p);
  const Eigen::SparseMatrix<double> P = h2_preconditioner_matrix(rest, p);
  Eigen::VectorXd a(5);
  a << 0.3, -0.2, 0.1, 0.5, -0.4;
  const Vertices Ba = unflatten(B * a);
  const Vertices PBa = P * Ba;
  const Eigen::VectorXd BtPBa = B.transpose() * flatten(PBa);
  CHECK((H(BtPBa) - a).norm() < 1e-8 * a.norm());

  auto metric = std::make_shared<H2Metric>(rest.F, nV, p, kFp64);
  GeodesicOptions opt;
  opt.progress = false;
  opt.lbfgs.relative_gradient_tolerance = 1e-6;
  opt.point_preconditioner = H;
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(5), x1 = Eigen::VectorXd::Zero(5);
  x1[0] = 1.0;  // the re-pose
  x1[3] = 0.5;  // plus 5 cm along x
  const GeodesicResult g = geodesic(metric, param, x0, x1, opt);
  for (const auto& lv : g.levels) {
    CHECK(lv.solve.lbfgs.converged);
    CHECK(lv.solve.lbfgs.gradient_norm <= 1e-3 * lv.solve.lbfgs.initial_gradient_norm);
  }
  MESSAGE("latent geodesic E " << g.energy << ", straight " << g.straight_energy);
  CHECK(g.energy <= g.straight_energy);
  CHECK((g.path.front() - param->decode(x0)).norm() == 0.0);
  CHECK((g.path.back() - param->decode(x1)).norm() == 0.0);
  CHECK(g.codes.size() == 5);
  // The path's energy is the metric's energy of the decoded path.
  CHECK(g.energy == doctest::Approx(metric->path_energy(g.path)).epsilon(1e-9));
}

}  // namespace

TEST_CASE("latent geodesic (affine codes) with the latent preconditioner") {
  if (!baresa::test::have_makehuman()) return;
  set_progress_enabled(false);
  const match_test::MakeHumanPoser poser(baresa::test::makehuman_dir());
  check_latent_geodesic(poser.bind("template_low", poser.rest().V),
                        poser.bind("template_low", poser.example_pose(0.3)),
                        poser.bind("template_low", poser.example_pose(-0.2)));
}

TEST_CASE("latent geodesic with the latent preconditioner on the built-in mannequin") {
  set_progress_enabled(false);
  check_latent_geodesic(match_test::mannequin_posed("knees", 0), match_test::mannequin_posed("knees", 8),
                        match_test::mannequin_posed("shake_arms", 10));
}
