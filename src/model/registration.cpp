#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/path_resample.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/varifold/varifold.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>

namespace baresa {

const char* to_string(PreAlignment a) {
  switch (a) {
    case PreAlignment::None: return "none";
    case PreAlignment::Rigid: return "rigid";
    case PreAlignment::Similarity: return "similarity";
  }
  return "?";
}

PreAlignment pre_alignment_from_string(const std::string& name) {
  if (name == "none") return PreAlignment::None;
  if (name == "rigid") return PreAlignment::Rigid;
  if (name == "similarity") return PreAlignment::Similarity;
  throw UsageError("--align must be none, rigid or similarity (got '" + name + "')");
}

namespace {
double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

RegistrationResult register_scan(const LatentModel& model, const Mesh& scan,
                                 const RegistrationOptions& options, const LatentContext* context) {
  const auto t0 = std::chrono::steady_clock::now();
  validate(scan, "scan");
  if (scan.F.rows() == 0) throw InputError("scan: no faces");
  if (options.schedule.stages.empty()) throw InputError("registration schedule has no stages");
  if (options.steps < 2) throw InputError("registration needs N >= 2 path points");

  LatentContext own;
  if (!context) {
    own = make_latent_context(model, options.h2_compute);
    context = &own;
  }
  RegistrationResult result;
  result.faces = model.faces();
  result.device = context->device;
  result.scan = scan;

  // 1. Pre-alignment of the scan onto the template.
  if (options.alignment != PreAlignment::None) {
    const auto ta = std::chrono::steady_clock::now();
    RigidAlignmentOptions ao = options.alignment_options;
    ao.scale = options.alignment == PreAlignment::Similarity;
    ao.compute = options.varifold_compute;
    ao.truncate = options.truncate;
    ao.progress = options.progress;
    result.alignment = rigid_align(model.template_mesh(), scan, ao);
    result.scan_to_model = result.alignment->target_to_source;
    result.scan.V = result.scan_to_model.apply(scan.V);
    result.alignment_seconds = seconds_since(ta);
  }
  const double diag = (result.scan.V.colwise().maxCoeff() - result.scan.V.colwise().minCoeff()).norm();

  // 2. The latent path α_0 = 0 fixed, α_1..α_{N-1} free, through the schedule.
  auto param = model.parametrization();
  PathProblem problem;
  problem.parametrization = param;
  problem.energy = path_energy_function(context->metric);
  problem.start_fixed = true;
  problem.end_fixed = false;

  const int nstages = static_cast<int>(options.schedule.stages.size());
  PathCodes path;
  auto run_stage = [&](int s, ScheduleStage stage, const char* what) {
    const auto st0 = std::chrono::steady_clock::now();
    stage.steps = (s >= nstages - 1) ? options.steps : std::max(2, std::min(stage.steps, options.steps));
    if (path.empty())
      path = PathCodes(stage.steps, Eigen::VectorXd::Zero(model.code_size()));
    else if (static_cast<int>(path.size()) != stage.steps)
      path = resample_path(path, stage.steps);

    VarifoldOptions vo;
    vo.sigma = options.schedule.sigma_metres(stage, diag);
    vo.kernel = stage.kernel;
    // Truncated sums pay off once the cutoff radius (4 σ) is small against the body.
    vo.truncate = options.truncate && 4.0 * vo.sigma < 0.25 * diag;
    vo.compute = options.varifold_compute;
    auto kernel = std::make_shared<const VarifoldKernel>(vo);
    auto T = kernel->prepare_target(result.scan);
    problem.end_term = normalised_varifold_term(kernel, T, model.faces());
    problem.end_weight = stage.lambda;

    PathSolverOptions so;
    so.lbfgs.max_iterations = stage.iterations;
    so.lbfgs.relative_gradient_tolerance = stage.tolerance;
    so.progress = options.progress;
    so.point_preconditioner = context->preconditioner;
    char label[160];
    std::snprintf(label, sizeof label, "%s %s %d/%d (sigma %.4g, lambda %.3g, N %d)", options.label.c_str(), what,
                  s + 1, nstages, vo.sigma, stage.lambda, stage.steps);
    so.label = label;
    const PathSolveReport r = solve_path(problem, path, so);

    RegistrationStage rep;
    rep.index = s;
    rep.stage = stage;
    rep.sigma = vo.sigma;
    rep.num_points = stage.steps;
    rep.energy = r.value.energy;
    rep.data = r.value.end_data;
    rep.objective = r.value.total;
    rep.gradient_norm = r.lbfgs.gradient_norm;
    rep.iterations = r.lbfgs.iterations;
    rep.evaluations = r.lbfgs.evaluations;
    rep.stop_reason = r.lbfgs.stop_reason;
    rep.seconds = seconds_since(st0);
    result.stages.push_back(rep);
  };
  for (int s = 0; s < nstages; ++s) run_stage(s, options.schedule.stages[s], "stage");

  // 3. Alignment refinement: the template differs from the scan in pose and shape, so the
  // pre-alignment is biased (measured on the fixture: 4.2 mm mean vertex error with it,
  // 1.3 mm without, on a scan already in the model frame), and the pose basis cannot absorb
  // a global rotation. The registered body now resembles the scan: align the scan to it
  // (one start, from the current motion), then repeat the last stage.
  if (options.alignment != PreAlignment::None && options.refine_alignment) {
    const auto ta = std::chrono::steady_clock::now();
    RigidAlignmentOptions ao = options.alignment_options;
    ao.scale = options.alignment == PreAlignment::Similarity;
    ao.compute = options.varifold_compute;
    ao.truncate = options.truncate;
    ao.progress = options.progress;
    ao.starts = 1;
    ao.start_iterations = 0;
    ao.iterations = options.refine_iterations;
    ao.sigma = options.refine_sigma;
    const Mesh current{decode_path(*param, {path.back()}).front(), model.faces()};
    const RigidAlignmentResult ref = rigid_align(current, result.scan, ao);
    const SimilarityTransform& a = result.scan_to_model;
    const SimilarityTransform& b = ref.target_to_source;
    SimilarityTransform c;  // b ∘ a
    c.rotation = b.rotation * a.rotation;
    c.scale = b.scale * a.scale;
    c.translation = b.scale * b.rotation * a.translation + b.translation;
    result.scan_to_model = c;
    result.scan.V = c.apply(scan.V);
    result.alignment_seconds += seconds_since(ta);
    run_stage(nstages - 1, options.schedule.stages.back(), "refined");
  }
  result.path = path;
  result.code = path.back();
  result.vertices = decode_path(*param, path);
  result.energy = context->metric->path_energy(result.vertices, nullptr, &result.terms);
  result.seconds = seconds_since(t0);
  return result;
}

}  // namespace baresa
