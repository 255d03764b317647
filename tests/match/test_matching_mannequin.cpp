// The matching checks of the issue on built-in data only (the procedural mannequin), so they
// run on any machine; test_matching.cpp and test_geodesic.cpp repeat them on the shared
// MakeHuman body when it is present.
#include <doctest/doctest.h>

#include <baresa/h2/h2_metric.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/core/mesh_report.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/path_resample.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/scan/remesh.hpp>
#include <baresa/synth/mannequin.hpp>
#include <baresa/varifold/varifold.hpp>

#include "match/mannequin_fixture.hpp"

using namespace baresa;

namespace {

Mesh posed(const std::string& motion, int frame) { return match_test::mannequin_posed(motion, frame); }

double relative_distance(const Mesh& a, const Mesh& b, double sigma) {
  VarifoldOptions vo;
  vo.sigma = sigma;
  const VarifoldKernel k(vo);
  const auto t = k.prepare_target(b);
  return k.distance(a, *t, nullptr) / t->self_inner();
}

}  // namespace

TEST_CASE("mannequin: parametrised BVP to a slightly re-posed copy converges below the straight path") {
  set_progress_enabled(false);
  const Mesh rest = posed("knees", 0);
  const Mesh moved = posed("knees", 3);
  const double max_move = (moved.V - rest.V).rowwise().norm().maxCoeff();
  MESSAGE("max displacement " << max_move << " m");
  REQUIRE(max_move > 0.005);
  auto metric = std::make_shared<H2Metric>(rest.F, rest.V.rows(), H2Parameters{},
                                           ComputeOptions{Backend::OpenCL, Precision::Float64, ""});
  GeodesicOptions opt;
  opt.steps = {3, 5};
  opt.progress = false;
  opt.lbfgs.max_iterations = 150;
  opt.lbfgs.relative_gradient_tolerance = 1e-4;
  const GeodesicResult g = geodesic(metric, rest.V, moved.V, opt);
  REQUIRE(g.levels.size() == 2);
  for (const auto& lv : g.levels) {
    MESSAGE("N=" << lv.num_points << ": " << lv.solve.lbfgs.iterations << " it, |g| "
                 << lv.solve.lbfgs.gradient_norm << " of " << lv.solve.lbfgs.initial_gradient_norm);
    CHECK(lv.solve.lbfgs.gradient_norm <= 1e-3 * lv.solve.lbfgs.initial_gradient_norm);
  }
  CHECK((g.path.front() - rest.V).norm() == 0.0);
  CHECK((g.path.back() - moved.V).norm() == 0.0);
  MESSAGE("E geodesic " << g.energy << ", straight " << g.straight_energy);
  CHECK(g.energy < g.straight_energy);
}

TEST_CASE("mannequin: matching to a re-meshed copy of itself ends with small D and small E") {
  set_progress_enabled(false);
  const Mesh S = posed("knees", 0);
  const Mesh T = remesh_isosurface(S, 0.02);  // another connectivity and resolution
  REQUIRE(T.V.rows() != S.V.rows());
  REQUIRE(report(T).boundary_edges == 0);
  MatchOptions mo;
  mo.schedule = parse_schedule(R"({"name": "test", "stages": [
      {"sigma": 0.1, "lambda": 1e3, "kernel": "current", "iterations": 25, "steps": 2},
      {"sigma": 0.05, "lambda": 1e3, "kernel": "varifold", "iterations": 25, "steps": 3}]})",
                               "test schedule");
  mo.progress = false;
  const MatchResult r = match(S, T, mo);
  REQUIRE(r.path.size() == 3);
  CHECK((r.path.front() - S.V).norm() == 0.0);
  const double d_start = relative_distance(S, T, 0.05);
  const double d_end = relative_distance(r.mesh(2), T, 0.05);
  // Scale of E: the straight path to a mild re-pose of the same body.
  const H2Metric metric(S.F, S.V.rows(), mo.parameters);
  const double e_pose = metric.path_energy(straight_path(S.V, posed("knees", 6).V, 2));
  const double max_move = (r.path.back() - S.V).rowwise().norm().maxCoeff();
  MESSAGE("D/<T,T> " << d_start << " -> " << d_end << ", E " << r.energy << " (re-pose "
                     << e_pose << "), max move " << max_move);
  CHECK(d_end <= d_start * 1.0001);
  CHECK(d_end < 0.05);
  CHECK(r.energy < 0.05 * e_pose);
  CHECK(max_move < 0.03);
}

TEST_CASE("mannequin: matching pulls the template onto a re-posed, re-meshed body") {
  set_progress_enabled(false);
  const Mesh S = posed("knees", 0);
  const Mesh target_registration = posed("knees", 12);
  const Mesh T = remesh_isosurface(target_registration, 0.02);
  MatchOptions mo;
  mo.schedule = builtin_schedule("body-coarse");
  for (auto& st : mo.schedule.stages) st.iterations = 30;
  mo.progress = false;
  const MatchResult r = match(S, T, mo);
  const double err_start = (S.V - target_registration.V).rowwise().norm().mean();
  const double err_end = (r.path.back() - target_registration.V).rowwise().norm().mean();
  MESSAGE("mean vertex error to the ground truth " << err_start << " -> " << err_end << " m");
  CHECK(err_end < 0.5 * err_start);
  CHECK(relative_distance(r.mesh(r.path.size() - 1), T, 0.05) <
        relative_distance(S, T, 0.05));
}
