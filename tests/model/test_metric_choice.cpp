// The metric chosen on data (model/metric_choice.hpp): term scales against closed forms, the
// candidates' shares, and on the shared MakeHuman data (low-resolution template, seconds) a
// choice whose geodesics predict left-out training motions no worse than the straight line,
// where the paper's weights do far worse.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/model/metric_choice.hpp>
#include <baresa/model/training.hpp>
#include <baresa/synth/body_source.hpp>
#include <algorithm>
#include <nlohmann/json.hpp>

#include "test_shapes.hpp"
#include "test_support.hpp"

using namespace baresa;

TEST_CASE("metric term scales: a scaling of a closed surface is pure stretch, 2 s^2 per unit area") {
  const Mesh sphere = test::icosphere(3, 0.7);
  const double s = 0.3;
  const Eigen::Index nV = sphere.V.rows();
  Eigen::MatrixXd samples(3 * nV, 1);
  for (Eigen::Index i = 0; i < nV; ++i) samples.col(0).segment<3>(3 * i) = s * sphere.V.row(i).transpose();
  const H2Terms t = metric_term_scales(sphere, samples);
  double area = 0, kinetic = 0;
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(nV);
  for (Eigen::Index f = 0; f < sphere.F.rows(); ++f) {
    const Eigen::Vector3d a = sphere.V.row(sphere.F(f, 0)), b = sphere.V.row(sphere.F(f, 1)),
                          c = sphere.V.row(sphere.F(f, 2));
    const double af = 0.5 * (b - a).cross(c - a).norm();
    area += af;
    for (int k = 0; k < 3; ++k) mass[sphere.F(f, k)] += af / 3;
  }
  for (Eigen::Index i = 0; i < nV; ++i) kinetic += mass[i] * s * s * sphere.V.row(i).squaredNorm();
  CHECK(t.b1 == doctest::Approx(2 * s * s * area).epsilon(1e-9));
  CHECK(t.a0 == doctest::Approx(kinetic).epsilon(1e-9));
  CHECK(std::abs(t.a1) < 1e-12 * t.b1);
  CHECK(std::abs(t.c1) < 1e-12 * t.b1);
  CHECK(std::abs(t.d1) < 1e-12 * t.b1);
  CHECK_THROWS_AS(metric_term_scales(sphere, Eigen::MatrixXd(3, 1)), InputError);
}

TEST_CASE("metric candidates give each term its share of a0's energy") {
  H2Terms s;
  s.a0 = 2, s.a1 = 3, s.b1 = 5, s.c1 = 7, s.d1 = 11, s.a2 = 13;
  const std::vector<MetricCandidate> c = metric_candidates(s);
  REQUIRE(c.size() >= 4);
  CHECK(c.front().params.a2 == 1.0);  // the paper's weights, as they are
  bool found = false;
  for (const auto& m : c) {
    CHECK(m.params.a0 == 1.0);
    if (m.label == "strain 3 x a0") {
      found = true;
      CHECK(m.params.a1 * s.a1 / s.a0 == doctest::Approx(1.5));
      CHECK(m.params.b1 * s.b1 / s.a0 == doctest::Approx(1.5));
      CHECK(m.params.c1 == 0.0);
      CHECK(m.params.a2 == 0.0);
    }
    if (m.label == "strain 1 x a0, Laplacian 0.01 x a0") CHECK(m.params.a2 * s.a2 / s.a0 == doctest::Approx(0.01));
  }
  CHECK(found);
  s.a2 = 0;
  CHECK_THROWS_AS(metric_candidates(s), InputError);
}

TEST_CASE("metric choice on MakeHuman: geodesics of the chosen metric predict left-out motions as well as the line") {
  if (!test::have_makehuman()) return;
  set_progress_enabled(false);
  const synth::BodySource body = synth::open_body(test::makehuman_dir(), true);
  const auto motions = body.motion_selection("train");
  const BodySequences seqs(body, draw_shapes(body, 3, 11), motions, 60.0);
  const Mesh tmpl = body_template(body);
  const std::vector<Vertices> ids = body_identities(body, draw_shapes(body, 8, 12));
  MetricChoiceOptions o;
  o.max_windows = 4;
  o.iterations = 60;
  o.selection_samples = 300;
  o.progress = false;
  const MetricChoice c = choose_metric(tmpl, seqs, ids, 40, 8, 11, o);
  REQUIRE(c.skipped.empty());
  // Every fourth motion name from the second (sorted) is left out of the fit.
  std::vector<std::string> sorted = motions;
  std::sort(sorted.begin(), sorted.end());
  REQUIRE(c.validation_motions.size() == (sorted.size() + 2) / 4);
  CHECK(c.validation_motions.front() == sorted[1]);
  for (const auto& v : c.validation_motions)
    CHECK(std::find(c.fit_motions.begin(), c.fit_motions.end(), v) == c.fit_motions.end());
  CHECK(c.windows == 4);
  REQUIRE(c.scores.size() == metric_candidates(c.term_scales).size());
  double best = 1e300, paper = 0;
  for (const auto& s : c.scores) {
    best = std::min(best, s.geodesic_error);
    if (s.candidate.label.rfind("paper", 0) == 0) paper = s.geodesic_error;
    MESSAGE(s.candidate.label << ": " << 1e3 * s.geodesic_error << " mm (line " << 1e3 * c.line_error << " mm)");
  }
  const MetricScore* chosen = nullptr;
  for (const auto& s : c.scores)
    if (s.candidate.label == c.chosen.label) chosen = &s;
  REQUIRE(chosen != nullptr);
  CHECK(chosen->geodesic_error == best);
  CHECK(chosen->geodesic_error <= 1.01 * c.line_error);
  // The paper's weights on this exact discretisation: the a2 term bends the geodesics away.
  CHECK(paper > 1.2 * c.line_error);
  // model.json's record of the choice.
  const nlohmann::json j = c.json();
  CHECK(j["chosen"]["label"] == c.chosen.label);
  CHECK(j["candidates"].size() == c.scores.size());
}

TEST_CASE("metric choice is skipped, and said so, without three motions") {
  set_progress_enabled(false);
  const Mesh sphere = test::icosphere(1);
  std::vector<std::vector<Vertices>> seq(2, std::vector<Vertices>(40, sphere.V));
  const InMemorySequences two(seq, {"id0_walk", "id1_walk"});
  const MetricChoice c = choose_metric(sphere, two, {}, 2, 0, 1);
  CHECK(!c.skipped.empty());
  CHECK(c.skipped.find("fewer than 3 motions") != std::string::npos);
  CHECK(c.json().contains("skipped"));
}
