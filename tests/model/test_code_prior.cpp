#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/match/path_problem.hpp>
#include <baresa/model/code_prior.hpp>

#include "fd_check.hpp"

using namespace baresa;

namespace {

// One triangle, 2 pose + 1 shape directions, and three start codes chosen by hand.
LatentModel hand_model() {
  Mesh t;
  t.V = Vertices(3, 3);
  t.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  t.F = Faces(1, 3);
  t.F << 0, 1, 2;
  Eigen::MatrixXd pose = Eigen::MatrixXd::Zero(9, 2), shape = Eigen::MatrixXd::Zero(9, 1);
  pose(2, 0) = 1.0;  // z of vertex 0
  pose(5, 1) = 1.0;  // z of vertex 1
  shape(3, 0) = 1.0;  // x of vertex 1
  LatentModel m(t, pose, shape);
  m.start_codes = Eigen::MatrixXd(3, 3);
  m.start_codes << 1.0, 0.0, 2.0,  //
      3.0, 0.5, 2.0,               //
      2.0, -0.5, 2.0;              // the last entry never varies: its variance is floored
  return m;
}

}  // namespace

TEST_CASE("the code prior is the start codes' Gaussian: mean, unbiased variance (floored), C and its gradient") {
  const LatentModel m = hand_model();
  const std::optional<CodePrior> p = code_prior(m);
  REQUIRE(p.has_value());
  CHECK(p->samples == 3);
  // Means 2, 0, 2; variances ((1 + 1 + 0) / 2, (0 + 0.25 + 0.25) / 2, 0) = (1, 0.25, 0), the
  // last floored at 1e-6 x 1.
  CHECK(p->mean[0] == doctest::Approx(2.0));
  CHECK(p->mean[1] == doctest::Approx(0.0));
  CHECK(p->mean[2] == doctest::Approx(2.0));
  CHECK(p->inverse_variance[0] == doctest::Approx(1.0));
  CHECK(p->inverse_variance[1] == doctest::Approx(4.0));
  CHECK(p->inverse_variance[2] == doctest::Approx(1e6));
  Eigen::VectorXd a(3);
  a << 3.0, 1.0, 2.001;
  // ½ (1² · 1 + 1² · 4 + 0.001² · 1e6) = ½ (1 + 4 + 1) = 3.
  Eigen::VectorXd g;
  CHECK(p->value(a, &g) == doctest::Approx(3.0));
  std::mt19937 rng(3);
  const std::vector<Eigen::VectorXd> dirs = {test::random_like(a, rng, 1e-3), test::random_like(a, rng, 1e-3)};
  test::check_directional_derivatives([&](const Eigen::VectorXd& x) { return p->value(x); }, a, g, dirs,
                                      {1e-3, 1e-7, 0.0, true});
  CHECK_THROWS_AS(p->value(Eigen::VectorXd::Zero(2)), InputError);

  LatentModel one = m;
  one.start_codes = m.start_codes.topRows(1);
  CHECK_FALSE(code_prior(one).has_value());
}

TEST_CASE("a path problem's end code term enters F as mu C(x_{N-1}) and its gradient at the end point only") {
  const LatentModel m = hand_model();
  const CodePrior prior = *code_prior(m);
  PathProblem problem;
  problem.parametrization = m.parametrization();
  problem.energy = [](const std::vector<Vertices>& q, std::vector<Vertices>* g) {
    if (g) {
      g->clear();
      for (const auto& x : q) g->push_back(Vertices::Zero(x.rows(), 3));
    }
    return 0.0;
  };
  problem.start_fixed = true;
  problem.end_fixed = false;
  problem.end_code_term = [&](const Eigen::VectorXd& x, Eigen::VectorXd* g) { return prior.value(x, g); };
  problem.end_code_weight = 2.5;
  PathCodes path(3, Eigen::VectorXd::Zero(3));
  path[1] << 0.5, 0.5, 0.5;
  path[2] << 3.0, 1.0, 2.001;
  PathCodes grad;
  const PathObjectiveValue v = evaluate(problem, path, &grad);
  CHECK(v.end_code == doctest::Approx(3.0));
  CHECK(v.total == doctest::Approx(7.5));
  CHECK(grad[1].norm() == 0.0);
  Eigen::VectorXd expected(3);
  expected << 2.5 * 1.0, 2.5 * 4.0, 2.5 * 0.001 * 1e6;
  CHECK((grad[2] - expected).norm() == doctest::Approx(0.0).epsilon(1e-9));
}
