#include <baresa/core/mesh_checks.hpp>
#include <baresa/cl/context.hpp>
#include <baresa/core/error.hpp>
#include <baresa/match/matching.hpp>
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

// D_σ(q, T) / <T,T>_σ on the source connectivity F.
PointTermFunction normalised_distance(std::shared_ptr<const VarifoldKernel> kernel,
                                      std::shared_ptr<const VarifoldKernel::Target> target,
                                      const Faces& F) {
  const double tt = target->self_inner();
  if (!(tt > 0)) throw InputError("matching target has zero varifold mass (no area?)");
  return [kernel, target, F, tt](const Vertices& q, Vertices* gradient) {
    const Mesh m{q, F};
    const double d = kernel->distance(m, *target, gradient);
    if (gradient) *gradient /= tt;
    return d / tt;
  };
}

double diagonal(const Mesh& m) {
  return (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
}

}  // namespace

MatchResult match(const Mesh& source, const Mesh& target_in, const MatchOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  // The path's H2 metric lives on the source's faces: degenerate ones are named here, before
  // the solver's first objective (else: "objective is not finite" with no face to blame).
  validate_nondegenerate(source, "source");
  validate(target_in, "target");
  if (options.schedule.stages.empty()) throw InputError("matching schedule has no stages");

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

  ComputeOptions h2c = options.h2_compute;
  if (h2c.backend == Backend::OpenCL && h2c.precision == Precision::Float64 &&
      !cl::Context::get(h2c.device).device().fp64) {
    // A device without doubles: fp32 energies still work, the last digits of convergence are lost.
    h2c.precision = Precision::Float32;
    if (options.progress) progress("match: device has no fp64, path energy in fp32");
  }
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
    const auto st0 = std::chrono::steady_clock::now();
    ScheduleStage stage = options.schedule.stages[s];
    if (options.steps > 0) stage.steps = (s == nstages - 1) ? options.steps : std::min(stage.steps, options.steps);
    stage.steps = std::max(stage.steps, 2);

    if (path.empty())
      path = PathCodes(stage.steps, param->encode(source.V));
    else if (static_cast<int>(path.size()) != stage.steps)
      path = resample_path(path, stage.steps);

    VarifoldOptions vo;
    vo.sigma = options.schedule.sigma_metres(stage, diag);
    vo.kernel = stage.kernel;
    vo.method = options.method != SumMethod::Auto ? options.method : stage.method;
    vo.truncate = options.truncate;
    vo.compute = options.varifold_compute;
    auto kernel = std::make_shared<const VarifoldKernel>(vo);
    auto T = kernel->prepare_target(target);
    problem.end_term = normalised_distance(kernel, T, source.F);
    problem.end_weight = stage.lambda;
    if (options.symmetric) {
      problem.start_term = normalised_distance(kernel, kernel->prepare_target(source), source.F);
      problem.start_weight = stage.lambda;
    }

    PathSolverOptions so;
    so.lbfgs.max_iterations = stage.iterations;
    so.lbfgs.relative_gradient_tolerance = stage.tolerance;
    so.progress = options.progress;
    so.point_preconditioner = preconditioner;
    char label[96];
    std::snprintf(label, sizeof label, "match stage %d/%d (sigma %.4g, lambda %.3g, N %d)", s + 1,
                  nstages, vo.sigma, stage.lambda, stage.steps);
    so.label = label;
    const PathSolveReport r = solve_path(problem, path, so);

    MatchStageReport rep;
    rep.index = s;
    rep.stage = stage;
    rep.sigma = vo.sigma;
    rep.method = T->method();
    {
      const double end_area = face_samples(Mesh{param->decode(path.back()), source.F}).areas.sum();
      rep.error_bound = T->kernel_bound() * (end_area + T->area()) * (end_area + T->area());
    }
    rep.num_points = stage.steps;
    rep.energy = r.value.energy;
    rep.end_data = r.value.end_data;
    rep.start_data = r.value.start_data;
    rep.end_distance = r.value.end_data * T->self_inner();
    rep.objective = r.value.total;
    rep.gradient_norm = r.lbfgs.gradient_norm;
    rep.iterations = r.lbfgs.iterations;
    rep.evaluations = r.lbfgs.evaluations;
    rep.stop_reason = r.lbfgs.stop_reason;
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - st0).count();
    result.stages.push_back(rep);
  }
  result.path = decode_path(*param, path);
  result.energy = metric->path_energy(result.path, nullptr, &result.terms);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace baresa
