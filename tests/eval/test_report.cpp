// The report's pieces on synthetic data with known answers: line charts, the linear model,
// Tables 1, 2 and 4 with oracle methods, the latent methods on a hand-built model.
#include <baresa/core/error.hpp>
#include <baresa/eval/latent_methods.hpp>
#include <baresa/eval/line_chart.hpp>
#include <baresa/eval/report.hpp>
#include <doctest/doctest.h>

#include <regex>

#include "test_shapes.hpp"

using namespace baresa;
using namespace baresa::eval;

namespace {

// A sphere translating along x by `step` per frame: frames of an exactly linear motion.
EvalData translating_sphere(int n, double step) {
  EvalData d;
  d.template_mesh = test::icosphere(2, 0.3);
  EvalSequence s;
  s.motion = "slide";
  for (int k = 0; k < n; ++k) {
    Mesh m = d.template_mesh;
    m.V.col(0).array() += step * k;
    s.frames.push_back(k);
    s.truth.push_back(m);
  }
  d.sequences.push_back(s);
  EvalScan sc;
  sc.label = "slide frame 2";
  sc.kind = "exact";
  sc.truth = s.truth[2];
  sc.scan = s.truth[2];
  sc.set = "test motion";
  d.scans.push_back(sc);
  return d;
}

CompareOptions small_metrics() {
  CompareOptions o;
  o.surface.samples = 4000;
  return o;
}

}  // namespace

TEST_CASE("nice_ticks and the SVG line chart map data to the plot area") {
  const auto t = nice_ticks(0.0, 0.37);
  REQUIRE(t.size() >= 3);
  CHECK(t.front() == 0.0);
  CHECK(t.back() >= 0.37);
  CHECK(t[1] - t[0] == doctest::Approx(0.1));
  const auto u = nice_ticks(1.0, 4.0);
  CHECK(u.front() <= 1.0);
  CHECK(u.back() >= 4.0);
  LineChart c;
  c.title = "a < b";
  c.series.push_back({"one", {1, 2, 3}, {0.1, 0.2, 0.4}});
  c.series.push_back({"two", {1, 2, 3}, {0.3, NAN, 0.1}});
  const std::string svg = line_chart_svg(c);
  CHECK(svg.find("<svg") == 0);
  CHECK(svg.find("a &lt; b") != std::string::npos);
  const std::regex poly("class=\"series\"[^>]*points=\"([^\"]*)\"");
  std::vector<std::string> lines;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), poly); it != std::sregex_iterator(); ++it)
    lines.push_back((*it)[1]);
  REQUIRE(lines.size() == 2);
  // Series one: three points; the first at the pixel of (1, 0.1). Series two skips the NaN.
  const ChartFrame f = chart_frame(c);
  std::istringstream first(lines[0]);
  double x = 0, y = 0;
  char comma = 0;
  first >> x >> comma >> y;
  CHECK(x == doctest::Approx(f.px(1.0)));
  CHECK(y == doctest::Approx(f.py(0.1)));
  CHECK(f.py(0.0) == doctest::Approx(f.bottom));  // errors start at 0
  CHECK(std::count(lines[0].begin(), lines[0].end(), ',') == 3);
  CHECK(std::count(lines[1].begin(), lines[1].end(), ',') == 2);
}

TEST_CASE("Table 2: the linear model is exact on a linear motion; a frozen path is not") {
  const double step = 0.05;
  const EvalData d = translating_sphere(5, step);
  SequenceMethod frozen;
  frozen.name = "frozen";
  frozen.interpolate = [](const Mesh& a, const Mesh&, int n) { return std::vector<Mesh>(n, a); };
  frozen.extrapolate = frozen.interpolate;
  const SequenceTable t = sequence_table(d, {linear_method(), frozen}, small_metrics());
  REQUIRE(t.results.size() == 4);
  for (const auto& r : t.results) {
    REQUIRE(r.per_frame.size() == 5);  // every window position is measured
    CHECK(r.input == "ground truth");
    if (r.method == "frozen") {
      // Frame k of a translated sphere: Hausdorff = the translation, sampled from below.
      for (int k = 0; k < 5; ++k) {
        const double shift = step * k;
        CHECK(r.per_frame[k].hausdorff <= shift + 1e-12);
        CHECK(r.per_frame[k].hausdorff >= 0.95 * shift);
        REQUIRE(r.per_frame[k].mse);
        CHECK(*r.per_frame[k].mse == doctest::Approx(shift * shift));
        CHECK(*r.per_frame[k].vertex_error == doctest::Approx(shift));
      }
      // Strict: the positions not given; the paper's protocol: all five.
      const double strict = r.task == "interpolation" ? (1 + 2 + 3) / 3.0 : (2 + 3 + 4) / 3.0;
      CHECK(*r.mean.vertex_error == doctest::Approx(step * strict));
      CHECK(*r.paper.vertex_error == doctest::Approx(step * (0 + 1 + 2 + 3 + 4) / 5.0));
    } else {
      CHECK(r.mean.hausdorff < 1e-12);
      CHECK(r.mean.chamfer < 1e-12);
      CHECK(*r.mean.mse < 1e-24);
    }
  }
  const auto mean = sequence_mean(d, t, "extrapolation", "frozen");
  REQUIRE(mean);
  CHECK(*mean->mse == doctest::Approx(step * step * (4 + 9 + 16) / 3.0));
  CHECK_FALSE(sequence_mean(d, t, "extrapolation", "nobody").has_value());
  const auto t4 = model_comparison_table(d, t, {"linear (vertex space)", "frozen"});
  CHECK(t4.size() == 4);  // two tasks x two methods
  CHECK(t4[0].sequences == 1);
  CHECK(t4[0].failed == 0);
}

TEST_CASE("a failing method keeps its rows, and means compare the methods over the same windows") {
  // Two windows; "fragile" fails on the second. The linear model's mean must then be over the
  // first window only (the same inputs), and the failure is counted, not dropped.
  EvalData d = translating_sphere(5, 0.05);
  EvalSequence second = d.sequences[0];
  second.motion = "slide2";
  for (auto& m : second.truth) m.V.col(0).array() *= 1.5;  // a different motion: another mean
  d.sequences.push_back(second);
  SequenceMethod fragile = linear_method("fragile");
  const auto base = fragile.interpolate;
  fragile.interpolate = [base](const Mesh& a, const Mesh& b, int n) {
    if (a.V.col(0).maxCoeff() > 0.3 * 1.4) throw InputError("does not converge");
    return base(a, b, n);
  };
  fragile.extrapolate = nullptr;
  const SequenceMethod frozen = [] {
    SequenceMethod m;
    m.name = "frozen";
    m.interpolate = [](const Mesh& a, const Mesh&, int n) { return std::vector<Mesh>(n, a); };
    return m;
  }();
  const SequenceTable t = sequence_table(d, {frozen, fragile}, small_metrics());
  REQUIRE(t.results.size() == 4);  // 2 windows x 2 methods, the failure included
  int failures = 0;
  for (const auto& r : t.results) failures += !r.failure.empty();
  CHECK(failures == 1);
  CHECK(sequence_failures(t, "interpolation", "ground truth", "fragile") == 1);
  int n_alone = 0, n_common = 0;
  const auto alone = sequence_mean(d, t, "interpolation", "frozen", {}, "ground truth", {}, false, &n_alone);
  const auto common = sequence_mean(d, t, "interpolation", "frozen", {}, "ground truth", {"frozen", "fragile"},
                                    false, &n_common);
  CHECK(n_alone == 2);
  CHECK(n_common == 1);
  REQUIRE(common);
  // Over the first window alone: positions 1..3 at 0.05 k.
  CHECK(*common->vertex_error == doctest::Approx(0.05 * 2.0));
  CHECK(*alone->vertex_error > *common->vertex_error);
  const auto t4 = model_comparison_table(d, t, {"frozen", "fragile"});
  REQUIRE(t4.size() == 2);  // interpolation only
  CHECK(t4[0].sequences == 1);
  CHECK(t4[1].sequences == 1);
  CHECK(t4[1].failed == 1);
  Report rep;
  rep.table2 = t;
  const auto failed = failed_cells(rep, d);
  REQUIRE(failed.size() == 1);
  CHECK(failed[0].find("fragile interpolation of slide2") != std::string::npos);
}

TEST_CASE("Table 1 with an oracle and a wrong registration; Table 3 sums the times") {
  const EvalData d = translating_sphere(5, 0.05);
  const RegistrationMethod oracle{{"oracle"}, [](const EvalScan& scan) {
                                    return std::vector<RegistrationOutput>{{scan.scan, 1.0, std::nullopt}};
                                  }};
  const RegistrationMethod offset{{"offset", "offset twice"}, [](const EvalScan& scan) {
                                    Mesh m = scan.scan, m2 = scan.scan;
                                    m.V.col(1).array() += 0.02;
                                    m2.V.col(1).array() += 0.04;
                                    return std::vector<RegistrationOutput>{{m, 1.0, std::nullopt}, {m2, 2.0, std::nullopt}};
                                  }};
  const RegistrationMethod broken{{"broken"}, [](const EvalScan&) -> std::vector<RegistrationOutput> {
                                    throw InputError("no basin");
                                  }};
  const RegistrationTable t = registration_table(d, {oracle, offset, broken}, small_metrics());
  REQUIRE(t.results.size() == 4);
  CHECK(t.methods == std::vector<std::string>{"oracle", "offset", "offset twice", "broken"});
  CHECK(t.results[3].failure == "no basin");
  CHECK(*t.results[2].metrics.vertex_error == doctest::Approx(0.04));
  // The broken method failed on the only scan: no scan is common to all, every mean is empty
  // and the failure is counted.
  const auto means = registration_means(d, t);
  REQUIRE(means.size() == 4);
  CHECK(means[0].scans == 0);
  CHECK(means[3].failed == 1);
  const auto ok = registration_means(d, registration_table(d, {oracle, offset}, small_metrics()));
  CHECK(ok[1].scans == 1);
  CHECK(*ok[1].mean.vertex_error == doctest::Approx(0.02));
  CHECK(*t.results[0].metrics.mse == 0.0);
  CHECK(t.results[0].metrics.hausdorff < 1e-12);
  CHECK(*t.results[1].metrics.mse == doctest::Approx(0.02 * 0.02));
  CHECK(t.results[1].metrics.hausdorff <= 0.02 + 1e-12);
  CHECK(t.results[1].metrics.hausdorff > 0.019);
  const auto rows = timing_table(t, SequenceTable{}, {{"data", "synth", 1, 2.0, 2.0, ""}});
  REQUIRE(rows.size() == 4);  // data + three methods that succeeded
  CHECK(rows[0].total_seconds == 2.0);
  CHECK(rows[1].count == 1);
  const MachineInfo m = machine_info();
  CHECK(!m.cpu.empty());
  CHECK(!m.device.empty());
}

TEST_CASE("latent methods on a hand-built model: linear codes decode to the vertex line") {
  // Model: the sphere, a pose basis of two translations and a shape basis of one scaling.
  const Mesh S = test::icosphere(2, 0.3);
  const Eigen::Index n = S.V.rows();
  Eigen::MatrixXd pose = Eigen::MatrixXd::Zero(3 * n, 2), shape(3 * n, 1);
  for (Eigen::Index v = 0; v < n; ++v) {
    pose(3 * v, 0) = 1.0;      // x translation
    pose(3 * v + 1, 1) = 1.0;  // y translation
    for (int c = 0; c < 3; ++c) shape(3 * v + c, 0) = S.V(v, c);  // scaling
  }
  auto model = std::make_shared<const LatentModel>(S, pose, shape);
  const EvalData d = translating_sphere(5, 0.05);
  const SequenceMethod lin = latent_linear_method(model);
  const auto path = lin.extrapolate(d.sequences[0].truth[0], d.sequences[0].truth[1], 5);
  for (int k = 0; k < 5; ++k)
    CHECK((path[k].V - d.sequences[0].truth[k].V).cwiseAbs().maxCoeff() < 1e-12);

  // The latent geodesic keeps its ends and, between a sphere and a grown, moved copy, gives
  // intermediate frames on the line of codes up to the path energy's preference.
  EvalProtocol p;
  p.geodesic_iterations = 30;
  auto context = std::make_shared<const LatentContext>(make_latent_context(*model));
  const SequenceMethod geo = latent_geodesic_method(model, context, p);
  Mesh B = S;
  B.V *= 1.2;
  B.V.col(0).array() += 0.1;
  const auto g = geo.interpolate(S, B, 5);
  REQUIRE(g.size() == 5);
  CHECK((g.front().V - S.V).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((g.back().V - B.V).cwiseAbs().maxCoeff() < 1e-9);
  // Every decoded frame is a scaled, moved sphere: radius between the ends.
  for (const auto& m : g) {
    const Eigen::RowVector3d c = m.V.colwise().mean();
    const double r = (m.V.rowwise() - c).rowwise().norm().mean();
    CHECK(r >= 0.3 - 1e-9);
    CHECK(r <= 0.36 + 1e-9);
  }
  // Extrapolation by shooting from a sphere and its translate: the first two frames are the
  // inputs (in the model's span), the motion continues along +x.
  REQUIRE(static_cast<bool>(geo.extrapolate));
  Mesh moved = S;
  moved.V.col(0).array() += 0.02;
  const auto shot = geo.extrapolate(S, moved, 5);
  REQUIRE(shot.size() == 5);
  CHECK((shot[0].V - S.V).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((shot[1].V - moved.V).cwiseAbs().maxCoeff() < 1e-9);
  for (int k = 1; k < 5; ++k)
    CHECK(shot[k].V.col(0).mean() > shot[k - 1].V.col(0).mean() + 0.01);
  CHECK(shot[4].V.col(0).mean() == doctest::Approx(0.08).epsilon(0.25));
}

TEST_CASE("Table 1 keeps what a latent registration says of itself; a path from warned ends says so when it fails") {
  EvalData d = translating_sphere(5, 0.05);
  RegistrationSelfCheck warned;
  warned.unexplained = 0.034;
  warned.warnings = {"3.4 % of the scan lies farther than 100 mm from the registered body"};
  warned.retried = true;
  const RegistrationMethod checked{{"fit", "fit + refinement"}, [&](const EvalScan& scan) {
                                     return std::vector<RegistrationOutput>{{scan.scan, 1.0, warned}, {scan.scan, 2.0, warned}};
                                   }};
  const RegistrationMethod plain{{"plain"}, [](const EvalScan& scan) {
                                   return std::vector<RegistrationOutput>{{scan.scan, 1.0, std::nullopt}};
                                 }};
  const RegistrationTable t = registration_table(d, {checked, plain}, small_metrics());
  REQUIRE(t.results.size() == 3);
  REQUIRE(t.results[0].check);
  CHECK(t.results[0].check->unexplained == 0.034);
  CHECK(t.results[0].check->warnings == warned.warnings);
  CHECK(t.results[0].check->retried);
  CHECK_FALSE(t.results[0].check->retry_taken);
  CHECK_FALSE(t.results[2].check);
  const auto means = registration_means(d, t);
  REQUIRE(means.size() == 3);
  CHECK(means[0].warned == 1);
  CHECK(means[1].warned == 1);
  CHECK(means[2].warned == 0);
  // The report's words, and the JSON the cells keep (a cell without one reads as none).
  CHECK(self_check_words(warned) == "warned: 3.4 % of the scan unexplained, searched again, the first kept");
  RegistrationSelfCheck taken = warned;
  taken.retry_taken = true;
  taken.warnings.clear();
  taken.unexplained = 0.0;
  CHECK(self_check_words(taken) == "no warning, searched again, the second kept");
  CHECK(self_check_words(RegistrationSelfCheck{}) == "no warning");
  CHECK(self_check_words(std::nullopt).empty());
  const auto back = self_check_from_json(self_check_json(warned));
  REQUIRE(back);
  CHECK(back->unexplained == warned.unexplained);
  CHECK(back->warnings == warned.warnings);
  CHECK(back->retried);
  CHECK_FALSE(self_check_from_json(self_check_json(std::nullopt)));

  // Table 2 from scans: an extrapolation that fails from ends one of which warned says which.
  EvalSequence& seq = d.sequences[0];
  for (int k : {0, 1}) seq.scans.push_back({k, seq.truth[static_cast<std::size_t>(k)], 0});
  WindowRegistrations w;
  w.done.resize(1);
  w.failure.resize(1);
  for (int k : {0, 1}) {
    ScanRegistration r;
    r.code = Eigen::VectorXd::Zero(1);
    r.scan_in_model_frame = seq.truth[static_cast<std::size_t>(k)];
    if (k == 0) r.check = warned;
    else r.check = RegistrationSelfCheck{};
    w.done[0].push_back(r);
    w.failure[0].push_back("");
  }
  SequenceMethod shooting;
  shooting.name = "shooting";
  shooting.extrapolate_scans = [](const ScanRegistration&, const ScanRegistration&, int) -> std::vector<Mesh> {
    throw InputError("step 4 of 4 did not converge");
  };
  const SequenceTable st = sequence_table(d, {shooting}, small_metrics(), nullptr, &w);
  bool found = false;
  for (const auto& r : st.results)
    if (r.input == "scans" && r.task == "extrapolation") {
      found = true;
      CHECK(r.failure == "step 4 of 4 did not converge (the first end's registration warned: 3.4 % of the scan "
                         "unexplained, searched again, the first kept)");
    }
  CHECK(found);
}
