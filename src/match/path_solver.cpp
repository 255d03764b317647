#include <LBFGS.h>
#include <baresa/core/error.hpp>
#include <baresa/match/path_solver.hpp>
#include <baresa/core/progress.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <vector>
#include <limits>
#include <stdexcept>

namespace baresa {
namespace {

// Wraps f, counts evaluations and remembers the best finite point seen.
struct TrackedObjective {
  const LbfgsObjective& f;
  int evaluations = 0;
  double best_value = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_x, best_g;

  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    ++evaluations;
    const double v = f(x, g);
    if (std::isfinite(v) && g.allFinite() && v < best_value) {
      best_value = v;
      best_x = x;
      best_g = g;
    }
    // LBFGSpp's line search treats NaN as "too far"; map inf the same way.
    return std::isfinite(v) ? v : std::numeric_limits<double>::quiet_NaN();
  }
};

// Limited-memory inverse Hessian with a preconditioned start (Nocedal & Wright, Alg. 7.4
// with H0 = γ P⁻¹).
class PreconditionedMemory {
 public:
  PreconditionedMemory(int m, const LinearOperator& h0) : m_(m), h0_(h0) {}
  void add(const Eigen::VectorXd& s, const Eigen::VectorXd& y) {
    const double sy = s.dot(y);
    if (!(sy > 1e-12 * s.norm() * y.norm())) return;  // no positive curvature: skip
    if (static_cast<int>(s_.size()) == m_) {
      s_.erase(s_.begin());
      y_.erase(y_.begin());
      rho_.erase(rho_.begin());
    }
    s_.push_back(s);
    y_.push_back(y);
    rho_.push_back(1.0 / sy);
    const Eigen::VectorXd hy = h0_(y);
    const double yhy = y.dot(hy);
    gamma_ = yhy > 0 ? sy / yhy : 1.0;
  }
  // d = -H g
  Eigen::VectorXd direction(const Eigen::VectorXd& g) const {
    const int k = static_cast<int>(s_.size());
    Eigen::VectorXd q = g;
    std::vector<double> a(k);
    for (int i = k - 1; i >= 0; --i) {
      a[i] = rho_[i] * s_[i].dot(q);
      q -= a[i] * y_[i];
    }
    Eigen::VectorXd r = gamma_ * h0_(q);
    for (int i = 0; i < k; ++i) {
      const double b = rho_[i] * y_[i].dot(r);
      r += (a[i] - b) * s_[i];
    }
    return -r;
  }

 private:
  int m_;
  const LinearOperator& h0_;
  std::vector<Eigen::VectorXd> s_, y_;
  std::vector<double> rho_;
  double gamma_ = 1.0;
};

// The report of a minimisation that stops at value fx, gradient g.
LbfgsReport finished_report(LbfgsReport& rep, double fx, const Eigen::VectorXd& g, const std::string& reason,
                            bool converged, int evaluations, std::chrono::steady_clock::time_point t0) {
  rep.value = fx;
  rep.gradient_norm = g.norm();
  rep.converged = converged;
  rep.stop_reason = reason;
  rep.evaluations = evaluations;
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

// Back to the best point seen after a failed line search (it leaves x at its last trial), else
// to the iteration's start (xp, gp, f_prev).
void back_to_best(const TrackedObjective& obj, const Eigen::VectorXd& xp, const Eigen::VectorXd& gp, double f_prev,
                  Eigen::VectorXd& x, Eigen::VectorXd& g, double& fx) {
  if (obj.best_x.size() == x.size()) {
    x = obj.best_x;
    g = obj.best_g;
    fx = obj.best_value;
  } else {
    x = xp;
    g = gp;
    fx = f_prev;
  }
}

// The relative decrease of the iteration (f_prev -> fx) added to the last function_window ones;
// true when every one of a full window is at most function_tolerance.
bool function_stalled(const LbfgsOptions& opt, double f_prev, double fx, std::deque<double>& recent_decrease) {
  recent_decrease.push_back((f_prev - fx) / std::max(std::abs(fx), 1e-300));
  if (static_cast<int>(recent_decrease.size()) > opt.function_window) recent_decrease.pop_front();
  bool stalled = static_cast<int>(recent_decrease.size()) == opt.function_window;
  for (double r : recent_decrease) stalled = stalled && r <= opt.function_tolerance;
  return stalled;
}

}  // namespace

LbfgsReport minimize_lbfgs(const LbfgsObjective& f, Eigen::VectorXd& x, const LbfgsOptions& opt,
                           const LbfgsIterationCallback& on_iteration,
                           const LinearOperator& preconditioner) {
  const auto t0 = std::chrono::steady_clock::now();
  LbfgsReport rep;
  TrackedObjective obj{f, 0, std::numeric_limits<double>::infinity(), {}, {}};

  LBFGSpp::LBFGSParam<double> param;
  param.m = std::max(1, opt.memory);
  param.max_linesearch = std::max(1, opt.max_linesearch);
  param.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_WOLFE;

  const Eigen::Index n = x.size();
  Eigen::VectorXd g(n), xp(n), gp(n), d(n);
  double fx = obj(x, g);
  if (!std::isfinite(fx) || !g.allFinite())
    throw InputError("objective is not finite at the starting point");
  rep.initial_value = fx;
  rep.initial_gradient_norm = g.norm();
  const double gtol = std::max(opt.gradient_tolerance,
                               opt.relative_gradient_tolerance * rep.initial_gradient_norm);
  auto finish = [&](const std::string& reason, bool converged) {
    return finished_report(rep, fx, g, reason, converged, obj.evaluations, t0);
  };
  if (n == 0 || rep.initial_gradient_norm <= gtol || rep.initial_gradient_norm == 0.0)
    return finish("gradient", true);
  if (opt.max_iterations <= 0) return finish("max_iterations", false);

  LBFGSpp::BFGSMat<double> bfgs;
  bfgs.reset(static_cast<int>(n), param.m);
  PreconditionedMemory pmem(param.m, preconditioner);
  d = preconditioner ? pmem.direction(g) : Eigen::VectorXd(-g);
  if (!(d.dot(g) < 0)) d = -g;
  double step = opt.initial_step_length / d.norm();
  std::deque<double> recent_decrease;

  for (int k = 1;; ++k) {
    xp = x;
    gp = g;
    const double f_prev = fx;
    try {
      LBFGSpp::LineSearchBacktracking<double>::LineSearch(obj, fx, x, g, step, d, xp, param);
    } catch (const std::exception& e) {
      back_to_best(obj, xp, gp, f_prev, x, g, fx);
      rep.iterations = k - 1;
      // Small gradient already: a noisy objective cannot be decreased further, call it done.
      return finish(std::string("line search: ") + e.what(), g.norm() <= gtol);
    }
    rep.iterations = k;
    const double gnorm = g.norm();
    if (on_iteration) on_iteration(k, fx, gnorm, x);
    if (gnorm <= gtol) return finish("gradient", true);
    if (opt.function_tolerance > 0 && opt.function_window > 0 && function_stalled(opt, f_prev, fx, recent_decrease))
      return finish("function", true);
    if (k >= opt.max_iterations) return finish("max_iterations", false);

    const Eigen::VectorXd s = x - xp, y = g - gp;
    // Skip pairs without positive curvature (keeps the inverse Hessian positive definite).
    if (preconditioner) {
      pmem.add(s, y);
      d = pmem.direction(g);
    } else {
      if (s.dot(y) > 1e-12 * s.norm() * y.norm()) bfgs.add_correction(s, y);
      bfgs.apply_Hv(g, -1.0, d);
    }
    if (!(d.dot(g) < 0)) d = -g;  // safety: fall back to steepest descent
    step = 1.0;
  }
}

PathSolveReport solve_path(const PathProblem& problem, PathCodes& path,
                           const PathSolverOptions& options) {
  check_problem(problem, path);
  const int N = static_cast<int>(path.size());
  const std::vector<int> free = free_points(problem, N);
  const Eigen::Index n = problem.parametrization->code_size();

  auto pack = [&](const PathCodes& p) {
    Eigen::VectorXd z(n * static_cast<Eigen::Index>(free.size()));
    for (std::size_t k = 0; k < free.size(); ++k) z.segment(n * k, n) = p[free[k]];
    return z;
  };
  auto unpack = [&](const Eigen::VectorXd& z, PathCodes& p) {
    for (std::size_t k = 0; k < free.size(); ++k) p[free[k]] = z.segment(n * k, n);
  };

  PathCodes work = path, grad;
  PathObjectiveValue last;
  LbfgsObjective f = [&](const Eigen::VectorXd& z, Eigen::VectorXd& gz) {
    unpack(z, work);
    last = evaluate(problem, work, &grad);
    gz.resize(z.size());
    for (std::size_t k = 0; k < free.size(); ++k) gz.segment(n * k, n) = grad[free[k]];
    return last.total;
  };
  auto line = [&](const std::string& head, double value, double gnorm) {
    char buf[320];
    std::snprintf(buf, sizeof buf, "%s %s: F %.6e  E %.6e  data %.6e  data_start %.6e  |g| %.3e",
                  options.label.c_str(), head.c_str(), value, last.energy, last.end_data,
                  last.start_data, gnorm);
    progress(buf);
  };
  LbfgsIterationCallback cb;
  if (options.progress)
    cb = [&](int it, double value, double gnorm, const Eigen::VectorXd&) {
      line("it " + std::to_string(it), value, gnorm);
    };

  // H0 = (2 (N-1) T ⊗ P)⁻¹ over the free points: T⁻¹ is small and dense, P⁻¹ the point
  // preconditioner. T: 2 on the diagonal (1 at a free end), -1 between neighbouring free
  // points, plus 1e-3 on the diagonal so that a path with both ends free stays definite.
  LinearOperator h0 = options.free_preconditioner;
  if (!h0 && options.point_preconditioner && !free.empty()) {
    const int k = static_cast<int>(free.size());
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(k, k);
    for (int a = 0; a < k; ++a) {
      const int i = free[a];
      T(a, a) = (i == 0 || i == N - 1) ? 1.0 : 2.0;
      T(a, a) += 1e-3;
      if (a + 1 < k && free[a + 1] == i + 1) T(a, a + 1) = T(a + 1, a) = -1.0;
    }
    const Eigen::MatrixXd Tinv = (2.0 * (N - 1) * T).inverse();
    const LinearOperator& P = options.point_preconditioner;
    h0 = [Tinv, k, n, &P](const Eigen::VectorXd& g) {
      std::vector<Eigen::VectorXd> pg(k);
      for (int a = 0; a < k; ++a) pg[a] = P(g.segment(n * a, n));
      Eigen::VectorXd out = Eigen::VectorXd::Zero(g.size());
      for (int a = 0; a < k; ++a)
        for (int b = 0; b < k; ++b)
          if (Tinv(a, b) != 0.0) out.segment(n * a, n) += Tinv(a, b) * pg[b];
      return out;
    };
  }

  PathSolveReport rep;
  rep.points = N;
  Eigen::VectorXd z = pack(path);
  rep.lbfgs = minimize_lbfgs(f, z, options.lbfgs, cb, h0);
  unpack(z, path);
  rep.value = evaluate(problem, path, nullptr);
  if (options.progress) {
    last = rep.value;
    line("done (" + rep.lbfgs.stop_reason + ", " + std::to_string(rep.lbfgs.iterations) +
             " it, " + std::to_string(rep.lbfgs.evaluations) + " eval)",
         rep.value.total, rep.lbfgs.gradient_norm);
  }
  return rep;
}

}  // namespace baresa
