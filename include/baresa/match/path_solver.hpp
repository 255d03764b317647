#pragma once
// L-BFGS (LBFGSpp's BFGS matrix and Wolfe backtracking line search) driven by baresa: one
// progress line per iteration, the best point seen is kept when a line search gives up (the
// float32 data terms are noisy near a match), and stopping tests that mean something for
// meshes (gradient norm relative to the start, relative change of the objective) instead of
// LBFGSpp's |g| <= ε |x|.
#include <Eigen/Core>
#include <baresa/match/path_problem.hpp>
#include <functional>
#include <string>

namespace baresa {

struct LbfgsOptions {
  int max_iterations = 100;
  // Converged when |g| <= max(gradient_tolerance, relative_gradient_tolerance * |g_0|).
  double gradient_tolerance = 0.0;
  double relative_gradient_tolerance = 1e-6;
  // Converged when the objective decreased by at most this fraction of |F| over each of the
  // last `function_window` iterations (0: off).
  double function_tolerance = 1e-10;
  int function_window = 3;
  int memory = 8;          // correction pairs kept
  int max_linesearch = 30;
  // Euclidean length of the first trial step in code units (then BFGS scaling takes over).
  double initial_step_length = 1e-2;
};

struct LbfgsReport {
  int iterations = 0;
  int evaluations = 0;
  double value = 0.0;
  double gradient_norm = 0.0;
  double initial_value = 0.0;
  double initial_gradient_norm = 0.0;
  bool converged = false;      // a stopping test other than max_iterations was met
  std::string stop_reason;     // "gradient", "function", "max_iterations", "line search: ..."
  double seconds = 0.0;
};

// A linear map on vectors, e.g. an approximate inverse Hessian.
using LinearOperator = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

// f(x, g) returns F(x) and writes dF/dx into g (already sized).
using LbfgsObjective = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd& g)>;
// Called after every accepted iteration (1-based) with the accepted point.
using LbfgsIterationCallback =
    std::function<void(int iteration, double value, double gradient_norm, const Eigen::VectorXd& x)>;

// Minimises f from x (in/out: the best point found). Never throws for a line-search failure:
// that ends the run with the best point and stop_reason "line search: ...". Throws
// InputError if f is not finite at the starting point.
// With a preconditioner H0 (symmetric positive definite, approximating the inverse Hessian)
// the two-loop recursion starts from γ H0 (γ = sᵀy / yᵀH0 y) instead of γ I, and the first
// direction is -H0 g; without, LBFGSpp's BFGS matrix is used as is.
LbfgsReport minimize_lbfgs(const LbfgsObjective& f, Eigen::VectorXd& x, const LbfgsOptions& options,
                           const LbfgsIterationCallback& on_iteration = {},
                           const LinearOperator& preconditioner = {});

struct PathSolverOptions {
  LbfgsOptions lbfgs;
  std::string label = "path";  // prefix of the progress lines
  bool progress = true;         // one baresa::progress line per iteration
  // Optional approximate inverse Hessian of ONE point's code gradient (e.g.
  // h2_vertex_preconditioner); the solver combines it with the path's time structure,
  // H0 = (2 (N-1) T ⊗ P)⁻¹ over the free points (see path_preconditioner.hpp).
  LinearOperator point_preconditioner;
  // Optional approximate inverse Hessian over ALL free points at once (packed in path order,
  // code_size entries per point); takes precedence over point_preconditioner.
  LinearOperator free_preconditioner;
};

struct PathSolveReport {
  LbfgsReport lbfgs;
  PathObjectiveValue value;  // at the returned path
  int points = 0;
};

// Minimises the problem's objective over the free points of `path` (in/out).
PathSolveReport solve_path(const PathProblem& problem, PathCodes& path,
                           const PathSolverOptions& options = {});

}  // namespace baresa
