#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/match/path_problem.hpp>
#include <baresa/model/code_prior.hpp>
#include <baresa/model/registration.hpp>

#include <fstream>
#include <iterator>

#include "fd_check.hpp"
#include "test_support.hpp"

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

TEST_CASE("the code prior's weight: the model's stored one, else 0.03 for a fine template and 0.1 for a coarse one; stored in model.json") {
  LatentModel coarse = hand_model();  // edges 1, 1 and 1.41 m
  CHECK(calibrated_code_prior_weight(0.0105) == 0.03);  // the 13,380-vertex MakeHuman body
  CHECK(calibrated_code_prior_weight(0.0308) == 0.1);   // the 1,558-vertex one
  // Its weight through the stages: full on a fine template, following the data on a coarse one.
  CHECK(calibrated_code_prior_stages(0.0105) == CodePriorStages::Full);
  CHECK(calibrated_code_prior_stages(0.0308) == CodePriorStages::FollowData);
  CHECK(std::string(to_string(CodePriorStages::FollowData)) == "follow-data");
  CHECK(default_code_prior_weight(coarse) == 0.1);
  CHECK(default_registration_options(coarse).code_prior_weight == 0.1);
  Mesh small = coarse.template_mesh();
  small.V *= 0.01;  // edges of 1-1.4 cm
  LatentModel fine(small, coarse.pose_basis(), coarse.shape_basis());
  fine.start_codes = coarse.start_codes;
  CHECK(default_code_prior_weight(fine) == 0.03);
  // A stored weight wins, 0 included (the prior off).
  coarse.code_prior_weight = 0.0;
  CHECK(default_code_prior_weight(coarse) == 0.0);
  coarse.code_prior_weight = 0.05;
  CHECK(default_registration_options(coarse).code_prior_weight == 0.05);
  const std::string dir = test::scratch_dir("code-prior-weight");
  coarse.save(dir);
  CHECK(LatentModel::load(dir).code_prior_weight == doctest::Approx(0.05));
  // Not stored: read back as absent, the rule applies.
  fine.save(dir + "/fine");
  CHECK(LatentModel::load(dir + "/fine").code_prior_weight < 0);
  CHECK(default_code_prior_weight(LatentModel::load(dir + "/fine")) == 0.03);
  // A negative or non-numeric weight in model.json is refused with the file's name.
  std::string json;
  {
    std::ifstream in(dir + "/model.json");
    json.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto at = json.find("\"code_prior_weight\": 0.05");
  REQUIRE(at != std::string::npos);
  for (const char* bad : {"\"code_prior_weight\": -1", "\"code_prior_weight\": \"x\""}) {
    std::string edited = json;
    edited.replace(at, std::string("\"code_prior_weight\": 0.05").size(), bad);
    std::ofstream(dir + "/model.json") << edited;
    try {
      LatentModel::load(dir);
      FAIL("accepted " << std::string(bad));
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find("code_prior_weight") != std::string::npos);
      CHECK(std::string(e.what()).find("model.json") != std::string::npos);
    }
  }
}

TEST_CASE("the search's bank follows the template: 64 bodies for a fine one, 24 for a coarse one") {
  CHECK(calibrated_search_bank(0.0105) == 64);  // the 13,380-vertex MakeHuman body
  CHECK(calibrated_search_bank(0.0308) == 24);  // the 1,558-vertex one
  CHECK(calibrated_search_bank(0.02) == 64);
  CHECK(RegistrationOptions{}.search_bank == 0);  // 0: the template's own
}

TEST_CASE("a single-view scan's starts follow the template: 3 on a fine one, 6 on a coarse one") {
  CHECK(calibrated_single_view_starts(0.0105) == 3);  // the 13,380-vertex MakeHuman body
  CHECK(calibrated_single_view_starts(0.0308) == 6);  // the 1,558-vertex one
  CHECK(calibrated_single_view_starts(0.02) == 3);
  CHECK(RegistrationOptions{}.single_view_starts == 0);  // 0: the template's own
}
