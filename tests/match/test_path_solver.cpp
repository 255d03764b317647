// The optimiser plumbing on objectives with known answers: L-BFGS on quadratics and
// Rosenbrock, the path objective's gradient (both unknown kinds) against finite differences
// with a Euclidean path energy, and the straight line as the Euclidean geodesic.
#include <doctest/doctest.h>

#include "fd_check.hpp"

#include <baresa/core/error.hpp>
#include <baresa/match/parametrization.hpp>
#include <baresa/match/path_problem.hpp>
#include <baresa/match/path_resample.hpp>
#include <baresa/match/path_solver.hpp>
#include <baresa/core/progress.hpp>
#include <cmath>
#include <random>

using namespace baresa;

namespace {

Vertices random_vertices(int n, unsigned seed, double scale = 1.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, scale);
  Vertices V(n, 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) V(i, c) = nd(rng);
  return V;
}

// E = (N-1) Σ |q_{i+1} - q_i|² (the Euclidean path energy; its geodesic is the straight line).
double euclidean_energy(const std::vector<Vertices>& q, std::vector<Vertices>* g) {
  const int N = static_cast<int>(q.size());
  double e = 0;
  if (g) g->assign(N, Vertices::Zero(q[0].rows(), 3));
  for (int i = 0; i + 1 < N; ++i) {
    const Vertices d = q[i + 1] - q[i];
    e += (N - 1) * d.squaredNorm();
    if (g) {
      (*g)[i + 1] += 2.0 * (N - 1) * d;
      (*g)[i] -= 2.0 * (N - 1) * d;
    }
  }
  return e;
}

// D(q) = Σ w_i |q_i - p_i|⁴ (a non-quadratic point term).
PointTermFunction quartic_term(Vertices p) {
  return [p](const Vertices& q, Vertices* g) {
    const Vertices d = q - p;
    const Eigen::VectorXd r2 = d.rowwise().squaredNorm();
    if (g) *g = (4.0 * r2).asDiagonal() * d;
    return r2.squaredNorm();
  };
}

}  // namespace

TEST_CASE("minimize_lbfgs: ill-conditioned quadratic and Rosenbrock") {
  set_progress_enabled(false);
  const int n = 20;
  Eigen::VectorXd diag(n), b(n);
  for (int i = 0; i < n; ++i) {
    diag[i] = std::pow(10.0, 3.0 * i / (n - 1));  // condition number 1000
    b[i] = std::sin(i + 1.0);
  }
  LbfgsObjective quad = [&](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    g = diag.cwiseProduct(x) - b;
    return 0.5 * x.dot(diag.cwiseProduct(x)) - b.dot(x);
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  LbfgsOptions opt;
  opt.max_iterations = 500;
  opt.relative_gradient_tolerance = 1e-7;
  opt.function_tolerance = 0;
  const LbfgsReport r = minimize_lbfgs(quad, x, opt);
  CHECK(r.converged);
  CHECK(r.stop_reason == "gradient");
  CHECK((x - b.cwiseQuotient(diag)).norm() < 1e-6);
  CHECK(r.gradient_norm <= 1e-7 * r.initial_gradient_norm);

  LbfgsObjective rosen = [](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    const double a = 1 - x[0], c = x[1] - x[0] * x[0];
    g.resize(2);
    g[0] = -2 * a - 400 * x[0] * c;
    g[1] = 200 * c;
    return a * a + 100 * c * c;
  };
  Eigen::VectorXd y(2);
  y << -1.2, 1.0;
  opt.initial_step_length = 0.1;
  const LbfgsReport r2 = minimize_lbfgs(rosen, y, opt);
  CHECK(r2.converged);
  CHECK(std::abs(y[0] - 1) < 1e-6);
  CHECK(std::abs(y[1] - 1) < 1e-6);
}

TEST_CASE("minimize_lbfgs: non-finite regions, iteration callback, best point kept") {
  set_progress_enabled(false);
  // f = |x - c|² inside the unit ball around 0, NaN outside: the line search backs off.
  Eigen::VectorXd c(3);
  c << 0.3, -0.2, 0.1;
  LbfgsObjective f = [&](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    g = 2 * (x - c);
    if (x.norm() > 1) return std::nan("");
    return (x - c).squaredNorm();
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(3);
  LbfgsOptions opt;
  opt.initial_step_length = 100;  // first trial lands in the NaN region
  int calls = 0;
  double last = 1e300;
  bool monotone = true;
  const LbfgsReport r = minimize_lbfgs(f, x, opt, [&](int it, double v, double, const Eigen::VectorXd&) {
    monotone = monotone && v <= last && it == calls + 1;
    last = v;
    ++calls;
  });
  CHECK(monotone);
  CHECK(calls == r.iterations);
  CHECK((x - c).norm() < 1e-5);
  CHECK(r.evaluations > r.iterations);

  // A start that is not finite is the caller's error.
  Eigen::VectorXd far = Eigen::VectorXd::Constant(3, 5.0);
  CHECK_THROWS_AS(minimize_lbfgs(f, far, opt), InputError);
}

TEST_CASE("parametrizations: decode/encode round trip and pullback is the adjoint") {
  const int nV = 7;
  VertexParametrization vp(nV);
  const Vertices q = random_vertices(nV, 1);
  CHECK((vp.decode(vp.encode(q)) - q).norm() == 0.0);
  CHECK(vp.code_size() == 21);
  CHECK_THROWS_AS(vp.decode(Eigen::VectorXd::Zero(20)), InputError);

  const int k = 4;
  std::mt19937 rng(2);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd B(3 * nV, k);
  for (int i = 0; i < B.size(); ++i) B.data()[i] = nd(rng);
  const Vertices mean = random_vertices(nV, 3);
  AffineParametrization ap(mean, B);
  Eigen::VectorXd alpha(k);
  alpha << 0.5, -1.0, 2.0, 0.25;
  const Vertices qa = ap.decode(alpha);
  // Affine: decode(α) - decode(0) = B α (row-major layout of the basis columns).
  const Vertices d = qa - ap.decode(Eigen::VectorXd::Zero(k));
  CHECK((flatten(d) - B * alpha).norm() < 1e-12);
  CHECK((ap.encode(qa) - alpha).norm() < 1e-10);
  // <decode(α) - decode(0), g> = <α, pullback(g)>.
  const Vertices g = random_vertices(nV, 4);
  CHECK(std::abs((d.array() * g.array()).sum() - alpha.dot(ap.pullback(g))) < 1e-10);
  CHECK_THROWS_AS(AffineParametrization(mean, Eigen::MatrixXd(3 * nV + 1, 2)), InputError);
}

TEST_CASE("resample_path: ends kept, midpoints inserted, straight stays straight") {
  const Vertices a = random_vertices(5, 5), b = random_vertices(5, 6);
  const auto p3 = straight_path(a, b, 3);
  REQUIRE(p3.size() == 3);
  CHECK((p3[0] - a).norm() == 0.0);
  CHECK((p3[2] - b).norm() == 0.0);
  CHECK((p3[1] - 0.5 * (a + b)).norm() < 1e-14);
  const auto p5 = resample_path(p3, 5);
  for (int j = 0; j < 5; ++j) CHECK((p5[j] - (a + (b - a) * (j / 4.0))).norm() < 1e-14);
  // A bent path keeps its points when refined 3 -> 5 (the old points are at t = 0, 1/2, 1).
  std::vector<Vertices> bent = {a, b, a};
  const auto r = resample_path(bent, 5);
  CHECK((r[2] - b).norm() == 0.0);
  CHECK((r[1] - 0.5 * (a + b)).norm() < 1e-14);
  CHECK_THROWS_AS(resample_path(bent, 1), InputError);
}

TEST_CASE("path objective gradient agrees with central differences (both unknown kinds)") {
  const int nV = 6, N = 4;
  auto run = [&](std::shared_ptr<const Parametrization> param, bool start_fixed, bool end_fixed) {
    PathProblem pb;
    pb.parametrization = param;
    pb.energy = euclidean_energy;
    pb.start_fixed = start_fixed;
    pb.end_fixed = end_fixed;
    pb.start_term = quartic_term(random_vertices(nV, 11));
    pb.start_weight = 0.7;
    pb.end_term = quartic_term(random_vertices(nV, 12));
    pb.end_weight = 1.9;
    std::mt19937 rng(13);
    std::normal_distribution<double> nd(0, 0.3);
    PathCodes path(N, Eigen::VectorXd(param->code_size()));
    for (auto& x : path)
      for (int i = 0; i < x.size(); ++i) x[i] = nd(rng);
    PathCodes grad;
    const PathObjectiveValue v = evaluate(pb, path, &grad);
    CHECK(v.total == doctest::Approx(v.energy + 0.7 * v.start_data + 1.9 * v.end_data));
    const double h = 1e-6;
    baresa::test::EntrywiseFd c;
    const auto total = [&](const PathCodes& x) { return evaluate(pb, x).total; };
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < path[i].size(); ++j) baresa::test::entrywise_fd(total, path, grad, i, j, h, c);
    CHECK(c.max_err < 1e-6 * std::max(1.0, c.max_g));
    // Whole-path directions too (tests/fd_check.hpp): three random ones.
    std::mt19937 r2(19);
    std::vector<PathCodes> dirs;
    for (int k = 0; k < 3; ++k) dirs.push_back(baresa::test::random_like(path, r2, 0.1));
    baresa::test::FdTolerance tol;
    tol.eps = 1e-4;
    tol.abs = 1e-9 * std::max(1.0, std::abs(v.total));
    baresa::test::check_directional_derivatives([&](const PathCodes& x) { return evaluate(pb, x).total; },
                                                path, grad, dirs, tol);
  };
  run(std::make_shared<VertexParametrization>(nV), false, false);
  Eigen::MatrixXd B = Eigen::MatrixXd::Random(3 * nV, 5);
  run(std::make_shared<AffineParametrization>(random_vertices(nV, 14), B), false, true);
}

TEST_CASE("solve_path: Euclidean geodesic is the evenly spaced straight line") {
  set_progress_enabled(false);
  const int nV = 10, N = 5;
  auto param = std::make_shared<VertexParametrization>(nV);
  PathProblem pb;
  pb.parametrization = param;
  pb.energy = euclidean_energy;
  const Vertices a = random_vertices(nV, 21), b = random_vertices(nV, 22);
  // Start from a wiggly interior.
  PathCodes path = encode_path(*param, straight_path(a, b, N));
  for (int i = 1; i < N - 1; ++i) path[i] += flatten(random_vertices(nV, 30 + i, 0.2));
  PathSolverOptions so;
  so.lbfgs.relative_gradient_tolerance = 1e-8;
  so.lbfgs.function_tolerance = 0;
  const PathSolveReport r = solve_path(pb, path, so);
  CHECK(r.lbfgs.converged);
  const auto q = decode_path(*param, path);
  CHECK((q.front() - a).norm() == 0.0);  // fixed ends untouched
  CHECK((q.back() - b).norm() == 0.0);
  for (int i = 0; i < N; ++i) CHECK((q[i] - (a + (b - a) * (i / double(N - 1)))).norm() < 1e-7);
  // E of the straight line = |b - a|².
  CHECK(r.value.energy == doctest::Approx((b - a).squaredNorm()).epsilon(1e-10));

  // Free end with a quadratic pull towards p: minimiser of E + λ|q_end - p|² keeps the path
  // straight with q_end = (λ p + a) / (λ + 1)... for E = |q_end - a|² on a straight path.
  PathProblem free_end = pb;
  free_end.end_fixed = false;
  const Vertices p = random_vertices(nV, 40);
  free_end.end_term = [p](const Vertices& q, Vertices* g) {
    if (g) *g = 2 * (q - p);
    return (q - p).squaredNorm();
  };
  free_end.end_weight = 3.0;
  PathCodes path2 = encode_path(*param, std::vector<Vertices>(N, a));
  const PathSolveReport r2 = solve_path(free_end, path2, so);
  CHECK(r2.lbfgs.converged);
  const Vertices expect = (3.0 * p + a) / 4.0;
  CHECK((param->decode(path2.back()) - expect).norm() < 1e-7);
}
