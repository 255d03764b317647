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

#include "match/bvp_check.hpp"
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
  match_test::checked_reposed_bvp(metric, rest.V, moved.V);
}

TEST_CASE("mannequin: matching a re-meshed, slightly re-posed copy: D drops, the vertices reach "
          "the truth, each stage runs with its own sigma and kernel") {
  set_progress_enabled(false);
  const Mesh S = posed("knees", 0);
  const Vertices truth = posed("knees", 4).V;  // knees bending a little: up to ~9 cm
  const Mesh T = remesh_isosurface(Mesh{truth, S.F}, 0.02);  // another connectivity and resolution
  REQUIRE(T.V.rows() != S.V.rows());
  REQUIRE(report(T).boundary_edges == 0);
  MatchOptions mo;
  mo.schedule = parse_schedule(R"({"name": "test", "stages": [
      {"sigma": 0.1, "lambda": 1e3, "kernel": "current", "iterations": 25, "points": 2},
      {"sigma": 0.05, "lambda": 1e3, "kernel": "varifold", "iterations": 25, "points": 3}]})",
                               "test schedule");
  mo.progress = false;
  const MatchResult r = match(S, T, mo);
  REQUIRE(r.path.size() == 3);
  CHECK((r.path.front() - S.V).norm() == 0.0);
  const double d_start = relative_distance(S, T, 0.05);
  const double d_end = relative_distance(r.mesh(2), T, 0.05);
  const double err_start = (S.V - truth).rowwise().norm().mean();
  const double err_end = (r.path.back() - truth).rowwise().norm().mean();
  // Scale of E: the straight path to the truth.
  const H2Metric metric(S.F, S.V.rows(), mo.parameters);
  const double e_truth = metric.path_energy(straight_path(S.V, truth, 3));
  MESSAGE("D/<T,T> " << d_start << " -> " << d_end << ", mean vertex error " << err_start << " -> "
                     << err_end << " m, E " << r.energy << " (straight to the truth " << e_truth << ")");
  CHECK(d_end < 0.3 * d_start);
  CHECK(err_end < 0.5 * err_start);
  CHECK(r.energy < 2 * e_truth);
  // Each stage with its own σ and kernel: the reported σ, and the last stage's distance is
  // D_σ of the final path's end at stage 1's σ = 0.05 with the varifold kernel.
  REQUIRE(r.stages.size() == 2);
  CHECK(r.stages[0].sigma == 0.1);
  CHECK(r.stages[1].sigma == 0.05);
  CHECK(r.stages[0].stage.kernel == OrientationKernel::Current);
  CHECK(r.stages[1].stage.kernel == OrientationKernel::Varifold);
  for (auto [sigma, kernel] : {std::pair{0.05, OrientationKernel::Varifold},
                               std::pair{0.1, OrientationKernel::Varifold},
                               std::pair{0.05, OrientationKernel::Current}}) {
    VarifoldOptions vo;
    vo.sigma = sigma;
    vo.kernel = kernel;
    const VarifoldKernel k(vo);
    const double d = k.distance(r.mesh(2), *k.prepare_target(T), nullptr);
    const bool own = sigma == 0.05 && kernel == OrientationKernel::Varifold;
    INFO("sigma " << sigma << " " << to_string(kernel) << ": D " << d << ", stage 1 reports "
                  << r.stages[1].end_distance);
    if (own) CHECK(r.stages[1].end_distance == doctest::Approx(d).epsilon(1e-4));
    else CHECK(std::abs(r.stages[1].end_distance - d) > 1e-2 * d);
  }
}

TEST_CASE("mannequin: matching recovers a translation of a re-meshed copy; symmetric variant moves q_0") {
  set_progress_enabled(false);
  const Mesh S = posed("knees", 0);
  Mesh T = remesh_isosurface(S, 0.02);
  const Eigen::RowVector3d v(0.04, 0.0, -0.03);
  T.V.rowwise() += v;
  MatchOptions mo;
  mo.schedule = parse_schedule(R"({"name": "test", "stages": [
      {"sigma": 0.1, "lambda": 1e3, "kernel": "current", "iterations": 30, "points": 2}]})",
                               "test schedule");
  mo.progress = false;
  const MatchResult r = match(S, T, mo);
  const Eigen::RowVector3d mean_move = (r.path.back() - S.V).colwise().mean();
  MESSAGE("mean displacement " << mean_move << " (expected " << v << "), E " << r.energy);
  CHECK((mean_move - v).norm() < 0.15 * v.norm());
  CHECK(relative_distance(r.mesh(1), T, 0.05) < 0.3 * relative_distance(S, T, 0.05));

  mo.symmetric = true;
  const MatchResult rs = match(S, T, mo);
  REQUIRE(rs.stages.size() == 1);
  CHECK(rs.stages[0].start_data > 0.0);
  const double q0_move = (rs.path.front() - S.V).rowwise().norm().maxCoeff();
  MESSAGE("symmetric: q_0 moves up to " << q0_move << " m, start data " << rs.stages[0].start_data);
  CHECK(q0_move > 0.0);    // q_0 is free, pulled to S by its data term
  CHECK(q0_move < 0.02);
  const Eigen::RowVector3d sym_move = (rs.path.back() - rs.path.front()).colwise().mean();
  CHECK((sym_move - v).norm() < 0.25 * v.norm());
  // The non-symmetric run keeps q_0 exactly.
  CHECK((r.path.front() - S.V).norm() == 0.0);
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
