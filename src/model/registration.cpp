#include <baresa/core/error.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/path_resample.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/scan_units.hpp>
#include <baresa/varifold/varifold.hpp>
#include <Eigen/Geometry>
#include <cmath>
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
  throw UsageError("alignment: expected none, rigid or similarity, got '" + name + "'");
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
  check_scan_units(scan, model, options.alignment, "scan");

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
    // Minimise D_σ(g S, T') / <T',T'> over the motion g of the registered body S, starting
    // from the identity (not from matched centroids: a holed scan's centroid is off).
    const Mesh current{decode_path(*param, {path.back()}).front(), model.faces()};
    VarifoldOptions vo;
    vo.sigma = options.refine_sigma;
    vo.kernel = OrientationKernel::Current;
    vo.truncate = options.truncate && 4.0 * vo.sigma < 0.25 * diag;
    vo.compute = options.varifold_compute;
    const VarifoldKernel kernel(vo);
    const auto T = kernel.prepare_target(result.scan);
    const Eigen::Vector3d cS = current.V.colwise().mean().transpose();
    const Eigen::Vector3d cT = result.scan.V.colwise().mean().transpose();
    const bool scale = options.alignment == PreAlignment::Similarity;
    Eigen::VectorXd p = Eigen::VectorXd::Zero(scale ? 8 : 7);
    p[0] = 1.0;
    p.segment<3>(4) = cS - cT;
    LbfgsOptions lo;
    lo.max_iterations = options.refine_iterations;
    lo.relative_gradient_tolerance = 1e-6;
    lo.initial_step_length = 1e-3;
    const LbfgsReport lr = minimize_lbfgs(
        [&](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
          return rigid_motion_objective(kernel, *T, current, cS, cT, x, &g);
        },
        p, lo);
    if (options.progress) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s: alignment refinement D/<T,T> %.6e -> %.6e (%d it)", options.label.c_str(),
                    lr.initial_value, lr.value, lr.iterations);
      progress(buf);
    }
    // g x = s R(q/|q|) (x - cS) + cT + t maps S onto T'; T' is mapped onto S by g⁻¹.
    const Eigen::Quaterniond q(p[0], p[1], p[2], p[3]);
    SimilarityTransform g;
    g.rotation = q.normalized().toRotationMatrix();
    g.scale = scale ? std::exp(p[7]) : 1.0;
    g.translation = cT + p.segment<3>(4) - g.scale * (g.rotation * cS);
    const SimilarityTransform b = g.inverse();
    const SimilarityTransform& a = result.scan_to_model;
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
