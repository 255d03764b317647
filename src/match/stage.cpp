#include <baresa/core/error.hpp>
#include <baresa/match/stage.hpp>
#include <chrono>
#include <cstdio>

namespace baresa {

PointTermFunction normalised_distance_term(std::shared_ptr<const VarifoldKernel> kernel,
                                           std::shared_ptr<const VarifoldKernel::Target> target,
                                           const Faces& faces) {
  const double tt = target->self_inner();
  if (!(tt > 0)) throw InputError("data term: target has zero kernel mass (no area?)");
  return [kernel, target, faces, tt](const Vertices& q, Vertices* gradient) {
    const Mesh m{q, faces};
    const double d = kernel->distance(m, *target, gradient);
    if (gradient) *gradient /= tt;
    return d / tt;
  };
}

VarifoldOptions stage_varifold_options(const StageSetup& setup) {
  VarifoldOptions vo;
  vo.sigma = setup.sigma;
  vo.kernel = setup.stage.kernel;
  vo.sum_method = setup.sum_method;
  vo.truncate = setup.truncate;
  vo.compute = setup.compute;
  return vo;
}

StageReport solve_stage(PathProblem& problem, PathCodes& path, const StageSetup& setup) {
  const auto t0 = std::chrono::steady_clock::now();
  const ScheduleStage& stage = setup.stage;
  const VarifoldOptions vo = stage_varifold_options(setup);
  auto kernel = std::make_shared<const VarifoldKernel>(vo);

  StageReport rep;
  rep.index = setup.index;
  rep.stage = stage;
  rep.sigma = setup.sigma;
  rep.points = static_cast<int>(path.size());
  std::shared_ptr<const VarifoldKernel::Target> end_target;
  problem.end_term = {};
  problem.end_weight = 0.0;
  problem.start_term = {};
  problem.start_weight = 0.0;
  if (setup.end_target) {
    end_target = kernel->prepare_target(*setup.end_target);
    problem.end_term = normalised_distance_term(kernel, end_target, setup.faces);
    problem.end_weight = stage.lambda;
    rep.sum_method = end_target->sum_method();
  }
  if (setup.start_target) {
    auto start_target = kernel->prepare_target(*setup.start_target);
    problem.start_term = normalised_distance_term(kernel, start_target, setup.faces);
    problem.start_weight = stage.lambda;
    if (!end_target) rep.sum_method = start_target->sum_method();
  }
  rep.error_model = sum_method_error_bound(rep.sum_method, vo);

  PathSolverOptions so;
  so.lbfgs.max_iterations = stage.iterations;
  so.lbfgs.relative_gradient_tolerance = stage.tolerance;
  so.progress = setup.progress;
  so.point_preconditioner = setup.point_preconditioner;
  if (setup.preconditioner) so.free_preconditioner = setup.preconditioner(problem, path, stage.lambda);
  char label[200];
  std::snprintf(label, sizeof label, "%s %d/%d (sigma %.4g, %s, lambda %.3g, N %d)", setup.label.c_str(),
                setup.index + 1, setup.count, setup.sigma, to_string(stage.kernel), stage.lambda,
                rep.points);
  so.label = label;
  const PathSolveReport r = solve_path(problem, path, so);

  rep.energy = r.value.energy;
  rep.end_data = r.value.end_data;
  rep.start_data = r.value.start_data;
  rep.end_distance = end_target ? r.value.end_data * end_target->self_inner() : 0.0;
  if (end_target) {
    const double end_area = face_samples(Mesh{problem.parametrization->decode(path.back()), setup.faces}).areas.sum();
    const double a = end_area + end_target->area();
    rep.error_bound = end_target->kernel_bound() * a * a;
  }
  rep.objective = r.value.total;
  rep.gradient_norm = r.lbfgs.gradient_norm;
  rep.iterations = r.lbfgs.iterations;
  rep.evaluations = r.lbfgs.evaluations;
  rep.stop_reason = r.lbfgs.stop_reason;
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace baresa
