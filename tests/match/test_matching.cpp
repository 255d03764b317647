// Unparametrised matching: a body against a re-meshed copy of itself (different
// connectivity), plain and moved; the symmetric variant; schedule plumbing.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/match/path_resample.hpp>
#include <baresa/core/progress.hpp>

#include "match/match_fixtures.hpp"
#include "test_support.hpp"

using namespace baresa;

namespace {

// Short schedule for tests: two stages of the coarse-body kind, few iterations.
Schedule test_schedule() {
  return parse_schedule(R"({"name": "test", "stages": [
      {"sigma": 0.1, "lambda": 1e4, "kernel": "current", "iterations": 25, "points": 2},
      {"sigma": 0.05, "lambda": 1e4, "kernel": "varifold", "iterations": 25, "points": 3}]})",
                        "test schedule");
}

double relative_distance(const Mesh& a, const Mesh& b, double sigma) {
  VarifoldOptions vo;
  vo.sigma = sigma;
  vo.kernel = OrientationKernel::Varifold;
  const VarifoldKernel k(vo);
  const auto t = k.prepare_target(b);
  return k.distance(a, *t, nullptr) / t->self_inner();
}

}  // namespace

TEST_CASE("matching a body to a re-meshed, re-posed copy: D drops, the vertices reach the truth") {
  if (!baresa::test::have_makehuman()) return;
  set_progress_enabled(false);
  const match_test::MakeHumanPoser poser(baresa::test::makehuman_dir());
  const Mesh S = poser.bind("template_low", poser.rest().V);
  // The truth is the same body re-posed in template_low's connectivity; the target is that
  // pose in another topology (13868 vertices).
  const Vertices truth = poser.bind("template_low", poser.example_pose(0.3)).V;
  const Mesh T = poser.bind("alt/female_generic", poser.example_pose(0.3));
  REQUIRE(T.F.rows() != S.F.rows());

  MatchOptions mo;
  mo.schedule = test_schedule();
  mo.progress = false;
  const MatchResult r = match(S, T, mo);
  REQUIRE(r.stages.size() == 2);
  REQUIRE(r.path.size() == 3);
  CHECK((r.path.front() - S.V).norm() == 0.0);  // q_0 = S is fixed
  const double d_start = relative_distance(S, T, 0.05);
  const double d_end = relative_distance(r.mesh(2), T, 0.05);
  const double err_start = (S.V - truth).rowwise().norm().mean();
  const double err_end = (r.path.back() - truth).rowwise().norm().mean();
  auto metric = std::make_shared<H2Metric>(S.F, S.V.rows(), mo.parameters);
  const double e_truth = metric->path_energy(straight_path(S.V, truth, 3));
  MESSAGE("D/<T,T> at sigma 0.05: " << d_start << " -> " << d_end << "; mean vertex error "
                                    << err_start << " -> " << err_end << " m; E " << r.energy
                                    << " (straight to the truth " << e_truth << ")");
  for (const auto& s : r.stages)
    MESSAGE("stage " << s.index << ": E " << s.energy << " D " << s.end_data << " it "
                     << s.iterations << " " << s.seconds << " s (" << s.stop_reason << ")");
  // The other topology's binding offsets leave a floor of D (measured 0.17 -> 0.067).
  CHECK(d_end < 0.5 * d_start);
  CHECK(err_end < 0.5 * err_start);
  CHECK(r.energy < 2 * e_truth);
  CHECK(r.energy == doctest::Approx(r.terms.total()).epsilon(1e-9));
}

TEST_CASE("matching recovers a translation of a re-meshed copy; symmetric variant moves q_0") {
  if (!baresa::test::have_makehuman()) return;
  set_progress_enabled(false);
  const match_test::MakeHumanPoser poser(baresa::test::makehuman_dir());
  const Mesh S = poser.bind("template_low", poser.rest().V);
  Mesh T = poser.bind("alt/female_generic", poser.rest().V);
  const Eigen::RowVector3d v(0.04, 0.0, -0.03);
  T.V.rowwise() += v;

  MatchOptions mo;
  mo.schedule = test_schedule();
  mo.schedule.stages.resize(1);  // sigma 0.1 only: a translation is a coarse motion
  mo.schedule.stages[0].iterations = 30;
  mo.progress = false;
  const MatchResult r = match(S, T, mo);
  const Eigen::RowVector3d mean_move = (r.path.back() - S.V).colwise().mean();
  MESSAGE("mean displacement " << mean_move << " (expected " << v << "), E " << r.energy);
  CHECK((mean_move - v).norm() < 0.006);

  mo.symmetric = true;
  mo.schedule.stages[0].iterations = 30;
  const MatchResult rs = match(S, T, mo);
  REQUIRE(rs.stages.size() == 1);
  CHECK(rs.stages[0].start_data > 0.0);
  CHECK((rs.path.front() - S.V).norm() > 0.0);  // q_0 is free, pulled to S by its data term
  CHECK((rs.path.front() - S.V).rowwise().norm().maxCoeff() < 0.02);
  const Eigen::RowVector3d sym_move = (rs.path.back() - rs.path.front()).colwise().mean();
  CHECK((sym_move - v).norm() < 0.01);
}

TEST_CASE("match rejects bad input") {
  const Mesh S = match_test::icosphere(1);
  MatchOptions mo;
  mo.schedule.stages.clear();
  CHECK_THROWS_AS(match(S, S, mo), InputError);
  Mesh bad = S;
  bad.F(0, 0) = 1000;
  CHECK_THROWS_AS(match(bad, S, MatchOptions{}), InputError);
}
