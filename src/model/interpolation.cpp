#include <baresa/core/error.hpp>
#include <baresa/core/option_range.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/path_resample.hpp>
#include <baresa/match/stage.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/varifold/varifold.hpp>
#include <chrono>
#include <cstdio>

namespace baresa {

InterpolationDataTerm interpolation_data_term(const LatentModel& model, const InterpolationOptions& o) {
  InterpolationDataTerm d;
  if (o.sigma > 0 && o.lambda > 0) {
    d.sigma = o.sigma, d.lambda = o.lambda, d.kernel = o.kernel;
    return d;
  }
  const Schedule schedule = registration_schedule(model);
  if (schedule.stages.empty()) throw InputError("interpolation: the model's registration schedule has no stages");
  if (schedule.sigma_unit != SigmaUnit::Metres)
    throw InputError("interpolation: the model's registration schedule gives sigma relative to the scan; give sigma (the data term's kernel width, metres)");
  const ScheduleStage& last = schedule.stages.back();
  d.sigma = o.sigma > 0 ? o.sigma : last.sigma;
  d.lambda = o.lambda > 0 ? o.lambda : last.lambda;
  d.kernel = o.sigma > 0 ? o.kernel : last.kernel;
  d.calibrated = true;
  return d;
}

InterpolationEnd interpolation_end(const RegistrationResult& r) {
  InterpolationEnd e;
  e.code = r.code;
  e.scan = r.scan;
  e.scan_to_model = r.scan_to_model;
  return e;
}

void check_interpolation_options(const InterpolationOptions& options) {
  check_integer_range("interpolation", "points", options.points, 2, 1000);
  check_non_negative("interpolation", "sigma", options.sigma);
  check_non_negative("interpolation", "lambda", options.lambda);
  check_integer_range("interpolation", "iterations", options.iterations, 1, 100000);
  check_positive("interpolation", "tolerance", options.tolerance);
}

InterpolationResult interpolate(const LatentModel& model, const InterpolationEnd& a, const InterpolationEnd& b,
                                const InterpolationOptions& options, const LatentContext* context) {
  const auto t0 = std::chrono::steady_clock::now();
  check_interpolation_options(options);
  for (const auto* e : {&a, &b}) {
    if (e->code.size() != model.code_size())
      throw InputError("interpolation: end code has " + std::to_string(e->code.size()) + " entries, model needs " +
                       std::to_string(model.code_size()));
    if (e->scan) validate(*e->scan, "interpolation end scan");
  }
  LatentContext own;
  if (!context) {
    own = make_latent_context(model, options.h2_compute);
    context = &own;
  }
  auto param = model.parametrization();
  InterpolationResult result;
  result.codes = resample_path(PathCodes{a.code, b.code}, options.points);
  if (!options.linear && (a.scan || b.scan)) result.data_term = interpolation_data_term(model, options);
  const InterpolationDataTerm& data = result.data_term;

  if (!options.linear && (a.scan || b.scan || options.points > 2)) {
    PathProblem problem;
    problem.parametrization = param;
    problem.energy = path_energy_function(context->metric);
    problem.start_fixed = !a.scan;
    problem.end_fixed = !b.scan;
    std::shared_ptr<const VarifoldKernel> kernel;
    if (a.scan || b.scan) {
      VarifoldOptions vo;
      vo.sigma = data.sigma;
      vo.kernel = data.kernel;
      vo.truncate = options.truncate;
      vo.compute = options.varifold_compute;
      kernel = std::make_shared<const VarifoldKernel>(vo);
    }
    if (a.scan) {
      problem.start_term = normalised_distance_term(kernel, kernel->prepare_target(*a.scan), model.faces());
      problem.start_weight = data.lambda;
    }
    if (b.scan) {
      problem.end_term = normalised_distance_term(kernel, kernel->prepare_target(*b.scan), model.faces());
      problem.end_weight = data.lambda;
    }
    PathSolverOptions so;
    so.lbfgs.max_iterations = options.iterations;
    so.lbfgs.relative_gradient_tolerance = options.tolerance;
    so.progress = options.progress;
    so.point_preconditioner = context->preconditioner;
    char label[96];
    std::snprintf(label, sizeof label, "interpolate (K %d, sigma %.4g, lambda %.3g)", options.points,
                  data.sigma, data.lambda);
    so.label = label;
    const PathSolveReport r = solve_path(problem, result.codes, so);
    result.start_data = r.value.start_data;
    result.end_data = r.value.end_data;
    result.iterations = r.lbfgs.iterations;
    result.stop_reason = r.lbfgs.stop_reason;
  } else {
    result.stop_reason = "linear";
  }
  result.model_frames = decode_path(*param, result.codes);
  result.energy = context->metric->path_energy(result.model_frames, nullptr, &result.terms);
  result.placements =
      interpolated_placements(a.scan_to_model.inverse(), b.scan_to_model.inverse(), options.points);
  result.frames = place_frames(result.model_frames, result.placements);
  const PathCodes straight = resample_path(PathCodes{result.codes.front(), result.codes.back()}, options.points);
  result.straight_energy = context->metric->path_energy(decode_path(*param, straight));
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace baresa
