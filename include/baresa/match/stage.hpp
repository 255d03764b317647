#pragma once
// One stage of a schedule on a path problem, the one runner behind match(), register_scan()
// and interpolate(): it builds the stage's kernel (σ in metres, orientation kernel, sum
// method), prepares the targets, sets the normalised data terms
//
//   D_σ(q, T) / <T,T>_σ        (0 for a perfect fit, about 2 for disjoint shapes)
//
// at the free ends that have a target, runs the path solver with the stage's L-BFGS options
// and returns the stage's report (what match.json and result.json print).
#include <baresa/core/backend.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/match/path_problem.hpp>
#include <baresa/match/path_solver.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/varifold/varifold.hpp>
#include <functional>
#include <memory>
#include <string>

namespace baresa {

struct StageReport {
  int index = 0;
  ScheduleStage stage;                 // as run (points resolved)
  double sigma = 0.0;                  // metres
  SumMethod sum_method = SumMethod::Dense;  // how its kernel sums ran (Auto resolved)
  // |D~ - D| <= error_bound for the stage's final D (the method's ε times (|q_{N-1}| + |T|)²,
  // VarifoldBreakdown::error_bound; 0 for dense sums), and the method's error model in words
  // (sum_method_error_bound()).
  double error_bound = 0.0;
  std::string error_model;
  int points = 0;
  double energy = 0.0;        // E at the end of the stage
  double end_data = 0.0;      // D_σ(q_{N-1}, T) / <T,T>_σ (0 without an end target)
  double start_data = 0.0;    // D_σ(q_0, S) / <S,S>_σ (0 without a start target)
  double end_distance = 0.0;  // D_σ(q_{N-1}, T), unnormalised
  double objective = 0.0;
  double gradient_norm = 0.0;
  int iterations = 0;
  int evaluations = 0;
  std::string stop_reason;
  double seconds = 0.0;
};

// Builds the approximate inverse Hessian over the free points once the stage's data terms are
// set (e.g. the latent registration's data-aware preconditioner); empty: none.
using PreconditionerBuilder =
    std::function<LinearOperator(const PathProblem& problem, const PathCodes& path, double lambda)>;

struct StageSetup {
  int index = 0;      // 0-based, for the label and the report
  int count = 1;      // stages in the schedule
  ScheduleStage stage;  // points already resolved by the caller; path has that many points
  double sigma = 0.0;   // metres
  SumMethod sum_method = SumMethod::Auto;  // Auto: the kernel resolves it per target
  bool truncate = false;  // legacy spelling of sum_method = Truncated when sum_method is Auto
  ComputeOptions compute;
  const Mesh* end_target = nullptr;    // data term at q_{N-1} (requires a free end)
  const Mesh* start_target = nullptr;  // data term at q_0 (requires a free start)
  Faces faces;                         // connectivity of the decoded points
  std::string label = "stage";         // progress prefix, e.g. "register stage"
  bool progress = true;
  LinearOperator point_preconditioner;
  PreconditionerBuilder preconditioner;  // takes precedence over point_preconditioner
};

// The kernel options of a stage (σ, orientation kernel, sum method, compute).
VarifoldOptions stage_varifold_options(const StageSetup& setup);

// D_σ(q, T) / <T,T>_σ as a point term on `faces` (T prepared once by `kernel`). Throws
// InputError for a target of zero mass.
PointTermFunction normalised_distance_term(std::shared_ptr<const VarifoldKernel> kernel,
                                           std::shared_ptr<const VarifoldKernel::Target> target,
                                           const Faces& faces);

// Runs the stage on `path` (in/out). problem's data terms and weights are set from the setup
// (λ = stage.lambda at every end with a target); the rest of the problem is used as given.
StageReport solve_stage(PathProblem& problem, PathCodes& path, const StageSetup& setup);

}  // namespace baresa
