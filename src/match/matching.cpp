#include <baresa/core/mesh_checks.hpp>
#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/error.hpp>
#include <baresa/core/option_range.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/match/stage.hpp>
#include <baresa/match/parametrization.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/path_preconditioner.hpp>
#include <baresa/match/path_resample.hpp>
#include <baresa/core/progress.hpp>
#include <chrono>
#include <cstdio>
#include <memory>

namespace baresa {
namespace {

double diagonal(const Mesh& m) {
  return (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
}

}  // namespace

void check_match_options(const MatchOptions& options) {
  if (options.points != 0) check_integer_range("match", "points", options.points, 2, 1000);
  if (options.schedule.stages.empty()) throw InputError("matching schedule has no stages");
}

MatchResult match(const Mesh& source, const Mesh& target_in, const MatchOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  // The path's H2 metric lives on the source's faces: degenerate ones are named here, before
  // the solver's first objective (else: "objective is not finite" with no face to blame).
  check_match_options(options);
  validate_nondegenerate(source, "source");
  validate(target_in, "target");

  MatchResult result;
  result.faces = source.F;
  result.target = target_in;
  if (options.align) {
    RigidAlignmentOptions ao = options.alignment;
    ao.compute = options.varifold_compute;
    ao.progress = options.progress;
    result.alignment = rigid_align(source, target_in, ao);
    result.target.V = result.alignment->target_to_source.apply(target_in.V);
  }
  const Mesh& target = result.target;
  const double diag = diagonal(target);

  // A device without doubles: fp32 energies still work, the last digits of convergence are lost.
  const ComputeChoice h2_choice = choose_compute(options.h2_compute, Fp64Fallback::Float32);
  const ComputeOptions h2c = h2_choice.compute;
  if (h2_choice.fell_back && options.progress) progress("match: device has no fp64, path energy in fp32");
  auto metric = std::make_shared<H2Metric>(source.F, source.V.rows(), options.parameters, h2c);
  auto param = std::make_shared<VertexParametrization>(source.V.rows());
  PathProblem problem;
  problem.parametrization = param;
  problem.energy = path_energy_function(metric);
  problem.start_fixed = !options.symmetric;
  problem.end_fixed = false;

  LinearOperator preconditioner;
  if (options.precondition) preconditioner = h2_vertex_preconditioner(source, options.parameters);

  const int nstages = static_cast<int>(options.schedule.stages.size());
  PathCodes path;
  for (int s = 0; s < nstages; ++s) {
    ScheduleStage stage = options.schedule.stages[s];
    if (options.points > 0) stage.points = (s == nstages - 1) ? options.points : std::min(stage.points, options.points);
    stage.points = std::max(stage.points, 2);

    if (path.empty())
      path = PathCodes(stage.points, param->encode(source.V));
    else if (static_cast<int>(path.size()) != stage.points)
      path = resample_path(path, stage.points);

    StageSetup setup;
    setup.index = s;
    setup.count = nstages;
    setup.stage = stage;
    setup.sigma = options.schedule.sigma_metres(stage, diag);
    setup.sum_method = options.sum_method != SumMethod::Auto ? options.sum_method : stage.sum_method;
    setup.truncate = options.truncate;
    setup.compute = options.varifold_compute;
    setup.end_target = &target;
    if (options.symmetric) setup.start_target = &source;
    setup.faces = source.F;
    setup.label = "match stage";
    setup.progress = options.progress;
    setup.point_preconditioner = preconditioner;
    const StageReport rep = solve_stage(problem, path, setup);
    result.stages.push_back(rep);
  }
  result.path = decode_path(*param, path);
  result.energy = metric->path_energy(result.path, nullptr, &result.terms);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace baresa
