// Discrete geodesic shooting (match/shooting.hpp, model/latent_shooting.hpp): critical point
// of the boundary value problem, time reversibility, second-order convergence and constant
// speed, exact conservation of the discrete linear and angular momenta (discrete Noether),
// translations, and the error a non-converging step raises.
#include <doctest/doctest.h>

#include <baresa/core/progress.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/path_problem.hpp>
#include <baresa/match/shooting.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <baresa/synth/mannequin.hpp>
#include <random>

#include "match/match_fixtures.hpp"
#include "match/shooting_fixtures.hpp"

using namespace baresa;

namespace {

const ComputeOptions kFp64{Backend::OpenCL, Precision::Float64, ""};

// A 10-dimensional latent model of the 1000-vertex mannequin (6 pose, 4 shape), and the codes
// of two consecutive frames of a motion at 15 fps (frames 5 and 6 of jumping jacks).
struct TinyModel {
  LatentModel model;
  Eigen::VectorXd frame5, frame6;
};

const TinyModel& tiny() {
  static const TinyModel t = [] {
    const synth::BodyModel body = synth::make_mannequin({1000});
    std::vector<synth::Motion> motions = {synth::mannequin_motion(body, "jumping_jacks", 15.0),
                                          synth::mannequin_motion(body, "punching", 15.0)};
    TinyModel out{shoot_test::body_latent_model(body, motions, 6, 4, 1), {}, {}};
    const Eigen::VectorXd c = Eigen::VectorXd::Zero(body.num_shapes());
    out.frame5 = out.model.encode(pose_body(body, c, motions[0].frames[5]).mesh.V);
    out.frame6 = out.model.encode(pose_body(body, c, motions[0].frames[6]).mesh.V);
    return out;
  }();
  return t;
}

const LatentModel& tiny_model() { return tiny().model; }

// α_0 = frame 5's code, α_1 = α_0 + step (frame 6 - frame 5). The default step is a quarter of
// a 15 fps frame (60 fps): with the body metric's a2 term on this coarse mesh, the discrete
// geodesic equation of a whole 15 fps step has no solution near the linear guess (Newton and
// Levenberg-Marquardt stall at |Phi| ~ 0.1 of the momentum).
std::pair<Eigen::VectorXd, Eigen::VectorXd> start_codes(double step = 0.25) {
  const TinyModel& t = tiny();
  return {t.frame5, t.frame5 + step * (t.frame6 - t.frame5)};
}

ShootingOptions quiet() {
  ShootingOptions o;
  o.progress = false;
  return o;
}

// p_k = D₂L(q_{k-1}, q_k), the discrete momentum carried into point k (vertex gradient).
Vertices momentum(const H2Metric& metric, const Vertices& a, const Vertices& b) {
  std::vector<Vertices> g;
  metric.path_energy({a, b}, &g);
  return g[1];
}

double interior_norm(const PathCodes& g) {
  double s = 0;
  for (std::size_t i = 1; i + 1 < g.size(); ++i) s += g[i].squaredNorm();
  return std::sqrt(s);
}

}  // namespace

TEST_CASE("latent shooting: a shot path is a critical point of the BVP with its ends fixed") {
  set_progress_enabled(false);
  const LatentModel& model = tiny_model();
  const auto metric = latent_metric(model, kFp64);
  const auto [a0, a1] = start_codes();
  const int K = 5;
  const ShootingResult r = shoot(model, a0, a1, K, quiet(), metric);
  REQUIRE(r.codes.size() == K + 1);
  REQUIRE(r.steps.size() == K - 1);
  CHECK(r.jacobian == "dense finite differences");
  CHECK((r.codes[0] - a0).norm() == 0.0);
  CHECK((r.codes[1] - a1).norm() == 0.0);
  for (const auto& s : r.steps) {
    MESSAGE("step " << s.index << ": |Phi| " << s.initial_residual << " -> " << s.residual
                    << " (scale " << s.scale << ") in " << s.iterations << " it, " << s.jacobians
                    << " Jacobians");
    CHECK(s.residual <= 1e-10 * s.scale);
    CHECK(s.initial_residual > 1e3 * s.residual);  // the linear guess is not already a solution
    // The full three-point energy's gradient (both segments at once, not the solver's split).
    const auto phi = geodesic_residual(*metric, *model.parametrization(), r.codes[s.index - 2],
                                       r.codes[s.index - 1], r.codes[s.index]);
    CHECK(phi.norm() <= 1e-9 * s.scale);
  }

  // The whole path's energy (N = K + 1) with both ends fixed: interior gradient ≈ 0, against
  // the gradient of the same path with its interior perturbed by a tenth of a step.
  PathProblem pb;
  pb.parametrization = model.parametrization();
  pb.energy = path_energy_function(metric);
  PathCodes g;
  evaluate(pb, r.codes, &g);
  PathCodes perturbed = r.codes;
  std::mt19937 rng(5);
  std::normal_distribution<double> nd(0.0, 0.1 * (a1 - a0).norm() / std::sqrt(a0.size()));
  for (int i = 1; i < K; ++i)
    for (Eigen::Index j = 0; j < perturbed[i].size(); ++j) perturbed[i][j] += nd(rng);
  PathCodes gp;
  evaluate(pb, perturbed, &gp);
  MESSAGE("interior gradient " << interior_norm(g) << ", perturbed " << interior_norm(gp));
  CHECK(interior_norm(g) <= 1e-6 * interior_norm(gp));

  // The linear extrapolation is not a critical point (the test can fail).
  PathCodes g_lin;
  evaluate(pb, linear_extrapolation(a0, a1, K), &g_lin);
  CHECK(interior_norm(g_lin) > 1e-3 * interior_norm(gp));
}

TEST_CASE("latent shooting: K steps forward then K steps back returns to the start") {
  set_progress_enabled(false);
  const LatentModel& model = tiny_model();
  const auto metric = latent_metric(model, kFp64);
  const auto [a0, a1] = start_codes();
  const int K = 6;
  const ShootingResult fwd = shoot(model, a0, a1, K, quiet(), metric);
  const ShootingResult back = shoot(model, fwd.codes[K], fwd.codes[K - 1], K, quiet(), metric);
  for (int k = 0; k <= K; ++k) {
    const double e = (back.codes[k] - fwd.codes[K - k]).norm();
    CHECK(e <= 1e-7 * (a1 - a0).norm());
  }
  MESSAGE("returned to alpha_0 within " << (back.codes[K] - a0).norm() << " (step "
                                        << (a1 - a0).norm() << ")");
}

TEST_CASE("latent shooting: constant speed, step length ~ 1/K, second-order convergence") {
  set_progress_enabled(false);
  const LatentModel& model = tiny_model();
  const auto metric = latent_metric(model, kFp64);
  const auto [a0, a1] = start_codes(1.0);
  const Eigen::VectorXd v = a1 - a0;  // velocity over the unit interval: one 15 fps frame
  std::vector<int> Ks = {4, 8, 16};
  std::vector<Eigen::VectorXd> ends;
  std::vector<double> spread, speed;
  for (int K : Ks) {
    const ShootingResult r = shoot_velocity(model, a0, v, K, quiet(), metric);
    REQUIRE(r.steps.size() == std::size_t(K));  // x_1 from the velocity, then x_2 .. x_K
    CHECK(r.steps[0].index == 1);
    std::vector<double> len;
    for (const auto& s : r.steps) len.push_back(s.step_length);
    // The reported step length is √G at the segment's midpoint (checked independently).
    CHECK(len.back() == doctest::Approx(segment_length(*metric, *model.parametrization(),
                                                       r.codes[K - 1], r.codes[K]))
                            .epsilon(1e-12));
    const auto [lo, hi] = std::minmax_element(len.begin(), len.end());
    double mean = 0;
    for (double l : len) mean += l / len.size();
    spread.push_back((*hi - *lo) / mean);
    speed.push_back(K * mean);
    ends.push_back(r.codes[K]);
    MESSAGE("K=" << K << ": step length " << mean << " (K * length " << K * mean
                 << "), relative spread " << spread.back());
  }
  // √G is constant along the path to the discretisation error, which falls like h².
  CHECK(spread[0] < 0.05);
  CHECK(spread[1] < 0.5 * spread[0]);
  CHECK(spread[2] < 0.5 * spread[1]);
  // The step length halves with the step size (K × length is the path's speed).
  CHECK(speed[1] == doctest::Approx(speed[0]).epsilon(0.01));
  CHECK(speed[2] == doctest::Approx(speed[1]).epsilon(0.005));
  // Time-1 points converge at second order: successive differences shrink ~4x.
  const double d1 = (ends[0] - ends[1]).norm(), d2 = (ends[1] - ends[2]).norm();
  MESSAGE("end point differences " << d1 << ", " << d2 << ", ratio " << d1 / d2);
  CHECK(d1 / d2 > 3.2);
  CHECK(d1 / d2 < 4.8);
  // The Euler start x_1 = x_0 + v/K is only first-order accurate (ratio ~2): the check above
  // distinguishes the two.
  std::vector<Eigen::VectorXd> euler;
  for (int K : Ks) euler.push_back(shoot(model, a0, a0 + v / K, K, quiet(), metric).codes[K]);
  const double e1 = (euler[0] - euler[1]).norm(), e2 = (euler[1] - euler[2]).norm();
  MESSAGE("Euler start: end point differences " << e1 << ", " << e2 << ", ratio " << e1 / e2);
  CHECK(e1 / e2 < 2.5);
}

TEST_CASE("vertex-space shooting of a translation: straight line up to the area term, exact momentum") {
  set_progress_enabled(false);
  const Mesh S = match_test::icosphere(2, 0.5);
  H2Parameters p;  // the body parameters
  auto metric = std::make_shared<H2Metric>(S.F, S.V.rows(), p, kFp64);
  auto param = std::make_shared<VertexParametrization>(S.V.rows());
  const int K = 4;
  const double area = [&] {
    double a = 0;
    for (Eigen::Index f = 0; f < S.F.rows(); ++f)
      a += 0.5 * (S.V.row(S.F(f, 1)) - S.V.row(S.F(f, 0)))
                     .cross(S.V.row(S.F(f, 2)) - S.V.row(S.F(f, 0)))
                     .norm();
    return a;
  }();
  std::vector<double> deviation;
  for (double scale : {1.0, 0.5}) {
    const Eigen::RowVector3d v = scale * Eigen::RowVector3d(0.3, -0.1, 0.2);
    Vertices q1 = S.V;
    q1.rowwise() += v / K;
    std::vector<PathCodes> paths;
    for (auto mode : {ShootingJacobian::Dense, ShootingJacobian::MatrixFree}) {
      ShootingOptions o = quiet();
      o.jacobian = mode;
      const ShootingResult r = shoot(metric, param, param->encode(S.V), param->encode(q1), K, o);
      for (const auto& s : r.steps) CHECK(s.residual <= 1e-10 * s.scale);
      paths.push_back(r.codes);
      if (mode == ShootingJacobian::MatrixFree) {
        CHECK(r.jacobian == "matrix-free Newton-Krylov (GMRES)");
        MESSAGE("matrix-free: " << r.steps[0].linear_iterations << " GMRES iterations in "
                                << r.steps[0].iterations << " Newton iterations (step 2)");
      }
    }
    double dev = 0, agree = 0;
    for (int k = 0; k <= K; ++k) {
      Vertices lin = S.V;
      lin.rowwise() += (double(k) / K) * v;
      dev = std::max(dev, (param->decode(paths[0][k]) - lin).rowwise().norm().maxCoeff());
      agree = std::max(agree, (paths[0][k] - paths[1][k]).cwiseAbs().maxCoeff());
    }
    CHECK(agree < 1e-9);  // both Jacobian modes solve the same equations
    deviation.push_back(dev);
    MESSAGE("|v| " << v.norm() << ": largest deviation from the straight line " << dev << " m");
    // Linear momentum Σ_i p_k,i is conserved (translation invariance); on a translation path
    // its closed form is 2 a0 Area v / K (only the a0 term sees a constant deformation).
    const auto q = decode_path(*param, paths[0]);
    const Eigen::RowVector3d P1 = momentum(*metric, q[0], q[1]).colwise().sum();
    CHECK((P1 - 2.0 * p.a0 * area * v / K).norm() <= 1e-9 * P1.norm());
    for (int k = 2; k <= K; ++k) {
      const Eigen::RowVector3d Pk = momentum(*metric, q[k - 1], q[k]).colwise().sum();
      CHECK((Pk - P1).norm() <= 1e-8 * P1.norm());
    }
  }
  // Translations are not exact geodesics of this metric: the foot-point term a0 |v|² ∇Area
  // bends the path inwards by O(|v|²), so halving v divides the deviation by about 4.
  CHECK(deviation[0] < 1e-2 * 0.374);
  CHECK(deviation[0] / deviation[1] > 3.5);
  CHECK(deviation[0] / deviation[1] < 5.0);
}

TEST_CASE("vertex-space shooting conserves the discrete linear and angular momenta") {
  set_progress_enabled(false);
  const Mesh S = match_test::icosphere(2, 0.5);
  auto metric = std::make_shared<H2Metric>(S.F, S.V.rows(), H2Parameters{1, 10, 5, 1, 1, 0.01}, kFp64);
  auto param = std::make_shared<VertexParametrization>(S.V.rows());
  // A rotation, a translation and a smooth non-rigid bulge.
  Vertices h(S.V.rows(), 3);
  const Eigen::RowVector3d w(0.4, -0.2, 0.3), t(0.1, 0.05, -0.05);
  for (Eigen::Index i = 0; i < S.V.rows(); ++i) {
    const Eigen::RowVector3d x = S.V.row(i);
    h.row(i) = w.cross(x) + t + 0.2 * Eigen::RowVector3d(x[0] * x[1], x[2] * x[2], -x[0]);
  }
  const int K = 5;
  const Vertices q1 = S.V + h / K;
  const ShootingResult r = shoot(metric, param, param->encode(S.V), param->encode(q1), K, quiet());
  CHECK(r.jacobian == "matrix-free Newton-Krylov (GMRES)");  // 486 unknowns > dense_limit
  const auto q = decode_path(*param, r.codes);
  Eigen::RowVector3d P0, L0;
  double scale = 0;
  for (int k = 1; k <= K; ++k) {
    const Vertices p = momentum(*metric, q[k - 1], q[k]);
    Eigen::RowVector3d P = p.colwise().sum(), L = Eigen::RowVector3d::Zero();
    for (Eigen::Index i = 0; i < p.rows(); ++i) L += q[k].row(i).cross(p.row(i));
    if (k == 1) {
      P0 = P;
      L0 = L;
      scale = p.rowwise().norm().sum();
      continue;
    }
    MESSAGE("k=" << k << ": |P - P_1| " << (P - P0).norm() << ", |L - L_1| " << (L - L0).norm()
                 << " of " << scale);
    CHECK((P - P0).norm() <= 1e-8 * scale);
    CHECK((L - L0).norm() <= 1e-8 * scale);
  }
  // The linear extrapolation breaks the conservation (the check has teeth).
  const auto lin = decode_path(*param, linear_extrapolation(r.codes[0], r.codes[1], K));
  const Vertices pl = momentum(*metric, lin[K - 1], lin[K]);
  Eigen::RowVector3d Ll = Eigen::RowVector3d::Zero();
  for (Eigen::Index i = 0; i < pl.rows(); ++i) Ll += lin[K].row(i).cross(pl.row(i));
  CHECK((Ll - L0).norm() > 1e-5 * scale);
}

TEST_CASE("shooting: a step that does not converge throws ShootingError naming the step") {
  set_progress_enabled(false);
  const LatentModel& model = tiny_model();
  const auto [a0, a1] = start_codes();
  ShootingOptions o = quiet();
  o.max_iterations = 1;
  o.tolerance = 1e-300;
  o.round_off_tolerance = 1e-300;
  try {
    shoot(model, a0, a1, 4, o);
    FAIL("no error");
  } catch (const ShootingError& e) {
    CHECK(e.step() == 2);
    CHECK(std::string(e.what()).find("step 2 of 4") != std::string::npos);
  }
  CHECK_THROWS_AS(shoot(model, a0, Eigen::VectorXd::Zero(3), 4, o), InputError);
  const auto fp32 = std::make_shared<H2Metric>(model.faces(), model.num_vertices(), model.metric(),
                                               ComputeOptions{Backend::OpenCL, Precision::Float32, ""});
  CHECK_THROWS_AS(shoot(model, a0, a1, 4, quiet(), fp32), InputError);
  // K = 1 returns the two given codes; linear extrapolation is x_0 + k (x_1 - x_0).
  CHECK(shoot(model, a0, a1, 1, quiet()).codes.size() == 2);
  const PathCodes lin = linear_extrapolation(a0, a1, 3);
  CHECK((lin[3] - (3 * a1 - 2 * a0)).norm() < 1e-12);
}

TEST_CASE("shooting sub-steps: a whole 15 fps step that fails as one step converges split") {
  set_progress_enabled(false);
  const LatentModel& model = tiny_model();
  const auto metric = latent_metric(model, kFp64);
  const auto [a0, a1] = start_codes(1.0);  // one whole 15 fps frame
  const int K = 3;
  // One step per frame: the discrete geodesic equation has no solution near the predictor.
  ShootingOptions one = quiet();
  one.substeps = 1;
  try {
    shoot(model, a0, a1, K, one, metric);
    FAIL("a whole 15 fps step converged without sub-steps: the test no longer tests sub-steps");
  } catch (const ShootingError& e) {
    MESSAGE("one sub-step: " << std::string(e.what()));
    CHECK(e.step() == 2);
    CHECK(e.kind() == ShootingError::Kind::TooFarApart);
    CHECK(e.input_fault());
    CHECK(std::string(e.what()).find("too far apart") != std::string::npos);
    // The library's own name of the setting by default (a Python user reads no CLI flag);
    // the CLI sets substeps_option = "--substeps".
    CHECK(std::string(e.what()).find("substeps 2") != std::string::npos);
    CHECK(std::string(e.what()).find("--") == std::string::npos);
  }
  // A caller without such options (eval, generate): the hint names none of them.
  ShootingOptions none = one;
  none.substeps_option = none.tolerance_option = "";
  try {
    shoot(model, a0, a1, K, none, metric);
    FAIL("converged without sub-steps");
  } catch (const ShootingError& e) {
    CHECK(std::string(e.what()).find("too far apart") != std::string::npos);
    CHECK(std::string(e.what()).find("--") == std::string::npos);
  }
  // Automatic: each step reports how many sub-steps it took; every fine step converged.
  const ShootingResult r = shoot(model, a0, a1, K, quiet(), metric);
  REQUIRE(r.codes.size() == K + 1);
  for (const auto& s : r.steps) {
    MESSAGE("step " << s.index << ": " << s.substeps << " sub-steps, " << s.refinements << " refinements, |Phi| "
                    << s.relative_residual << " of the momentum");
    CHECK(s.substeps >= 2);
    CHECK(s.relative_residual <= 1e-10);
  }
  CHECK(r.steps[0].refinements >= 1);
  // The automatic path (refined by halving fine steps from the frame-1 momentum) against the
  // path with 8 sub-steps throughout (the first interval an 8-segment boundary value problem):
  // the same geodesic up to the discretisation error, far below the motion itself.
  ShootingOptions eight = quiet();
  eight.substeps = 8;
  const ShootingResult r8 = shoot(model, a0, a1, K, eight, metric);
  const double gap = (r.codes[K] - r8.codes[K]).norm(), travel = (r8.codes[K] - a0).norm();
  const double lin_gap = (r8.codes[K] - (a0 + K * (a1 - a0))).norm();
  MESSAGE("automatic vs 8 sub-steps at x_K: " << gap << " (travel " << travel << ", linear model off by " << lin_gap << ")");
  CHECK(gap < 0.1 * lin_gap);
}

TEST_CASE("shooting: a fine step at the iteration limit below the round-off tolerance is accepted and counted") {
  set_progress_enabled(false);
  const LatentModel& model = tiny_model();
  const auto metric = latent_metric(model, kFp64);
  const auto [a0, a1] = start_codes();
  // An unreachable goal and four Newton iterations per fine step: each fine step stops at the
  // limit while Newton still contracts, below 1e-6 of the momentum.
  ShootingOptions o = quiet();
  o.tolerance = 1e-300;
  o.max_iterations = 4;
  o.substeps = 1;
  const ShootingResult r = shoot(model, a0, a1, 3, o, metric);
  REQUIRE(r.codes.size() == 4);
  for (const auto& s : r.steps) {
    MESSAGE("step " << s.index << ": |Phi| " << s.relative_residual << " of the momentum, " << s.round_off
                    << " fine steps accepted at the round-off tolerance");
    CHECK(s.round_off >= 1);
    CHECK(s.relative_residual <= o.round_off_tolerance);
  }
  // The same path as one solved to the default tolerance, to the accepted residual.
  const ShootingResult full = shoot(model, a0, a1, 3, quiet(), metric);
  CHECK((r.codes.back() - full.codes.back()).norm() < 1e-4 * (full.codes.back() - a0).norm());
  // Below that tolerance nothing is accepted at the limit: the step fails.
  o.round_off_tolerance = 1e-300;
  CHECK_THROWS_AS(shoot(model, a0, a1, 3, o, metric), ShootingError);
}

TEST_CASE("shooting: backtracking along the Newton direction converges where damping alone stops") {
  set_progress_enabled(false);
  const LatentModel& model = tiny_model();
  const auto metric = latent_metric(model, kFp64);
  // A whole 15 fps frame in two sub-steps: at some fine steps the full Newton step from a fresh
  // Jacobian overshoots. With 12 iterations per fine step, Levenberg-Marquardt damping alone
  // (a Jacobian per rejected step) runs out; trying fractions of the Newton step first does not.
  const auto [a0, a1] = start_codes(1.0);
  ShootingOptions o = quiet();
  o.substeps = 2;
  o.max_iterations = 12;
  o.line_search = false;
  CHECK_THROWS_AS(shoot(model, a0, a1, 4, o, metric), ShootingError);
  o.line_search = true;
  const ShootingResult r = shoot(model, a0, a1, 4, o, metric);
  REQUIRE(r.codes.size() == 5);
  for (const auto& s : r.steps) CHECK(s.relative_residual <= 100 * o.tolerance);  // what the iteration limit accepts
  // With the default iteration limit both converge, to the same path; backtracking with fewer
  // Jacobians (measured 7 against 9).
  o.max_iterations = ShootingOptions{}.max_iterations;
  const ShootingResult with = shoot(model, a0, a1, 4, o, metric);
  o.line_search = false;
  const ShootingResult without = shoot(model, a0, a1, 4, o, metric);
  int j_with = 0, j_without = 0;
  for (const auto& s : with.steps) j_with += s.jacobians;
  for (const auto& s : without.steps) j_without += s.jacobians;
  MESSAGE("Jacobians with backtracking " << j_with << ", without " << j_without);
  CHECK(j_with < j_without);
  CHECK((with.codes.back() - without.codes.back()).norm() < 1e-6 * (with.codes.back() - a0).norm());
}

TEST_CASE("shooting sub-steps: S, 2S and 4S agree to second order") {
  set_progress_enabled(false);
  const LatentModel& model = tiny_model();
  const auto metric = latent_metric(model, kFp64);
  const auto [a0, a1] = start_codes(0.5);  // half a 15 fps frame: converges with S = 1 too
  const int K = 3;
  std::vector<Eigen::VectorXd> ends;
  for (int S : {1, 2, 4, 8}) {
    ShootingOptions o = quiet();
    o.substeps = S;
    const ShootingResult r = shoot(model, a0, a1, K, o, metric);
    for (const auto& s : r.steps) CHECK(s.substeps == S);
    CHECK(r.start_substeps == S);
    CHECK((r.codes[1] - a1).norm() == 0.0);  // the given frames are kept
    ends.push_back(r.codes[K]);
  }
  const double d1 = (ends[0] - ends[1]).norm(), d2 = (ends[1] - ends[2]).norm(), d3 = (ends[2] - ends[3]).norm();
  MESSAGE("x_K differences S=1/2: " << d1 << ", 2/4: " << d2 << ", 4/8: " << d3 << "; ratios " << d1 / d2 << ", "
                                    << d2 / d3 << " (step " << (a1 - a0).norm() << ")");
  CHECK(d1 > 1e-6 * (a1 - a0).norm());  // sub-steps change the result (the check has teeth)
  CHECK(d2 / d3 > 3.0);                 // second order: differences fall ~4x per halving
  CHECK(d2 / d3 < 5.5);
  CHECK(d1 / d2 > 2.5);
}
