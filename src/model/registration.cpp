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
#include <limits>
#include <Eigen/Cholesky>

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

// The default schedule in units of the model's energy scale ε: stage σ (m), kernel, κ (λ = κ ε),
// iterations, N, sum method. Chosen on held-out MakeHuman scans with a 130 + 40 model (README
// "Registration": the measurements behind each value):
//  * varifold at the coarse widths: a limb is a thin tube whose two sides cancel in the
//    current at σ = 0.2–0.4 m, so the current does not see a raised arm there; the unoriented
//    varifold sees its mass. The current takes over at 0.1 and 0.05 m (front/back faces of arms
//    against the torso), the varifold (the evaluation metric) finishes at 0.025 m;
//  * κ rises with the stages (coarse stages find the pose, late ones fit the detail);
//  * N = 2 -> 3 -> 5: the end point first, the path bent later;
//  * clustered sums at σ >= 0.2 m, where cells of σ/8 are larger than the faces.
struct RelativeStage {
  double sigma;
  OrientationKernel kernel;
  double kappa;
  int iterations;
  int steps;
  SumMethod method;
};
const RelativeStage calibrated_stages[] = {
    {0.4, OrientationKernel::Varifold, 10.0, 40, 2, SumMethod::Clustered},
    {0.2, OrientationKernel::Varifold, 30.0, 40, 2, SumMethod::Clustered},
    {0.1, OrientationKernel::Current, 100.0, 40, 3, SumMethod::Auto},
    {0.05, OrientationKernel::Current, 300.0, 40, 5, SumMethod::Auto},
    {0.025, OrientationKernel::Varifold, 300.0, 30, 5, SumMethod::Auto},
};

// Index of the longest axis of a point set's bounding box, and its ratio to the second.
std::pair<int, double> longest_axis(const Vertices& V) {
  const Eigen::Vector3d e = V.colwise().maxCoeff() - V.colwise().minCoeff();
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (e[i] > e[k]) k = i;
  double second = 0;
  for (int i = 0; i < 3; ++i)
    if (i != k) second = std::max(second, e[i]);
  return {k, second > 0 ? e[k] / second : 0.0};
}

}  // namespace

double mean_edge_length(const Mesh& mesh) {
  double sum = 0;
  long long count = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      sum += (mesh.V.row(mesh.F(f, k)) - mesh.V.row(mesh.F(f, (k + 1) % 3))).norm();
      ++count;
    }
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

Schedule calibrated_registration_schedule(double energy_scale, double edge_length) {
  if (!(energy_scale > 0) || !std::isfinite(energy_scale))
    throw InputError("calibrated registration schedule: energy scale must be a positive number");
  Schedule s;
  s.name = "latent-calibrated";
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "latent code retrieval calibrated to the model's energy scale %.4g: varifold 0.4 -> 0.2 m, "
                "current 0.1 -> 0.05 m, varifold 0.025 m, lambda = kappa x scale, kappa 10 -> 300",
                energy_scale);
  s.description = buf;
  s.sigma_unit = SigmaUnit::Metres;
  for (const RelativeStage& r : calibrated_stages) {
    // A kernel narrower than about two edges sees the template's facets, not its shape (the
    // low-resolution MakeHuman template, 3.6 cm edges, stops at σ = 0.05 m); the last stage
    // kept takes the varifold.
    if (edge_length > 0 && r.sigma < 1.4 * edge_length && !s.stages.empty()) {
      s.stages.back().kernel = OrientationKernel::Varifold;
      break;
    }
    ScheduleStage st;
    st.sigma = r.sigma;
    st.kernel = r.kernel;
    // Three significant digits: the schedule's JSON form reads back to the same value.
    char l[32];
    std::snprintf(l, sizeof l, "%.3g", r.kappa * energy_scale);
    st.lambda = std::stod(l);
    st.iterations = r.iterations;
    st.steps = r.steps;
    st.method = r.method;
    st.tolerance = 1e-5;
    s.stages.push_back(st);
  }
  return s;
}

Schedule registration_schedule(const LatentModel& model) {
  if (!model.registration_schedule_json.empty())
    return parse_schedule(model.registration_schedule_json, "model.json (schedules.register)");
  if (model.energy_scale > 0)
    return calibrated_registration_schedule(model.energy_scale, mean_edge_length(model.template_mesh()));
  return load_latent_schedule(latent_schedule_names().front());
}

RegistrationOptions default_registration_options(const LatentModel& model) {
  RegistrationOptions o;
  o.schedule = registration_schedule(model);
  return o;
}

LinearOperator latent_data_preconditioner(const LatentContext& context, const Parametrization& param,
                                          const PathProblem& problem,
                                          const PathCodes& path, double lambda, double sigma) {
  const int N = static_cast<int>(path.size());
  const std::vector<int> free = free_points(problem, N);
  const Eigen::Index n = param.code_size();
  const Eigen::Index k = static_cast<Eigen::Index>(free.size());
  const Eigen::MatrixXd& G = context.metric_gram;
  Eigen::MatrixXd A = context.mass_gram;
  A.diagonal().array() += 1e-12 * A.diagonal().cwiseAbs().maxCoeff();
  // Curvature of the end data term along u = A⁻¹ g (its steepest descent direction in the L2
  // metric of displacements), from two gradients: c = uᵀ(g(α+u) − g(α)) / (uᵀ A u), with |u|
  // scaled to an RMS displacement of σ/20 (the curvature at the kernel's own scale).
  double c = 0.0;
  if (problem.end_term && !problem.end_fixed) {
    const Eigen::VectorXd& alpha = path.back();
    Vertices gv;
    problem.end_term(param.decode(alpha), &gv);
    const Eigen::VectorXd g0 = param.pullback(gv);
    const Eigen::LLT<Eigen::MatrixXd> llt(A);
    Eigen::VectorXd u = llt.solve(g0);
    const double area = context.template_area;
    const double uau = u.dot(A * u);
    if (uau > 0 && area > 0) {
      u *= (sigma / 20.0) / std::sqrt(uau / area);
      problem.end_term(param.decode(alpha + u), &gv);
      const Eigen::VectorXd g1 = param.pullback(gv);
      const double curvature = u.dot(g1 - g0) / u.dot(A * u);
      if (std::isfinite(curvature) && curvature > 0) c = curvature;
    }
  }
  // H ≈ 2 (N−1) T ⊗ G + λ c e_end e_endᵀ ⊗ A over the free points (T as in solve_path).
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n * k, n * k);
  for (Eigen::Index a = 0; a < k; ++a) {
    const int i = free[a];
    const double t = ((i == 0 || i == N - 1) ? 1.0 : 2.0) + 1e-3;
    H.block(n * a, n * a, n, n) += 2.0 * (N - 1) * t * G;
    if (a + 1 < k && free[a + 1] == i + 1) {
      H.block(n * a, n * (a + 1), n, n) -= 2.0 * (N - 1) * G;
      H.block(n * (a + 1), n * a, n, n) -= 2.0 * (N - 1) * G;
    }
    if (i == N - 1) H.block(n * a, n * a, n, n) += lambda * c * A;
  }
  auto llt = std::make_shared<Eigen::LLT<Eigen::MatrixXd>>(H);
  if (llt->info() != Eigen::Success) return {};  // the solver falls back to the metric's
  return [llt](const Eigen::VectorXd& g) { return Eigen::VectorXd(llt->solve(g)); };
}

RegistrationResult register_scan(const LatentModel& model, const Mesh& scan,
                                 const RegistrationOptions& options_in, const LatentContext* context) {
  const auto t0 = std::chrono::steady_clock::now();
  RegistrationOptions options = options_in;
  if (options.schedule.stages.empty()) options.schedule = registration_schedule(model);
  validate(scan, "scan");
  if (scan.F.rows() == 0) throw InputError("scan: no faces");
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
  result.schedule_name = options.schedule.name;

  // 1. Pre-alignment of the scan onto the template. An upright scan (its longest extent along
  // the template's vertical) is only turned about that vertical, from four headings: a rigid fit
  // of a posed body to the template's A-pose would otherwise tilt it (a squat leans forward by
  // 30° onto the template). A scan in another frame is tried from the 24 rotations of the cube.
  if (options.alignment != PreAlignment::None) {
    const auto ta = std::chrono::steady_clock::now();
    RigidAlignmentOptions ao = options.alignment_options;
    ao.scale = options.alignment == PreAlignment::Similarity;
    ao.compute = options.varifold_compute;
    ao.truncate = options.truncate;
    if (ao.method == SumMethod::Auto)
      ao.method = options.sum_method != SumMethod::Auto ? options.sum_method : SumMethod::Clustered;
    ao.progress = options.progress;
    const auto [up, up_ratio] = longest_axis(model.template_mesh().V);
    const auto [scan_up, scan_ratio] = longest_axis(scan.V);
    (void)scan_ratio;
    if (ao.start_rotations.empty() && up_ratio > 1.2 && scan_up == up) {
      ao.axis = Eigen::Vector3d::Unit(up);
      for (int q = 0; q < 4; ++q)
        ao.start_rotations.push_back(Eigen::AngleAxisd(q * M_PI / 2, ao.axis).toRotationMatrix());
    } else if (ao.start_rotations.empty()) {
      ao.starts = 24;
    }
    result.alignment = rigid_align(model.template_mesh(), scan, ao);
    result.scan_to_model = result.alignment->target_to_source;
    result.scan.V = result.scan_to_model.apply(scan.V);
    result.alignment_seconds = seconds_since(ta);
  }
  const double diag = (result.scan.V.colwise().maxCoeff() - result.scan.V.colwise().minCoeff()).norm();
  // Headings the first stage tries: the alignment's, and its runner-up start when that fits
  // nearly as well (a body seen from behind differs from its front only in detail at the
  // alignment's σ, so the two headings are told apart by the posed fit, not by the rigid one).
  std::vector<std::pair<std::string, SimilarityTransform>> headings = {{"aligned", result.scan_to_model}};
  if (result.alignment && result.alignment->start_distances.size() > 1) {
    const auto& d = result.alignment->start_distances;
    const int b = result.alignment->best_start;
    int runner = -1;
    for (int i = 0; i < static_cast<int>(d.size()); ++i)
      if (i != b && (runner < 0 || d[i] < d[runner])) runner = i;
    if (runner >= 0 && d[runner] <= 2.0 * d[b])
      headings.push_back({"alignment start " + std::to_string(runner + 1),
                          result.alignment->start_transforms[runner]});
  }

  // 2. The latent path α_0 = 0 fixed, α_1..α_{N-1} free, through the schedule.
  auto param = model.parametrization();
  PathProblem problem;
  problem.parametrization = param;
  problem.energy = path_energy_function(context->metric);
  problem.start_fixed = true;
  problem.end_fixed = false;

  const int nstages = static_cast<int>(options.schedule.stages.size());
  PathCodes path;
  auto setup_for = [&](int s, ScheduleStage stage) {
    stage.steps = (s >= nstages - 1) ? options.steps : std::max(2, std::min(stage.steps, options.steps));
    StageSetup setup;
    setup.index = s;
    setup.count = nstages;
    setup.stage = stage;
    setup.sigma = options.schedule.sigma_metres(stage, diag);
    setup.method = options.sum_method != SumMethod::Auto ? options.sum_method : stage.method;
    // Truncated sums pay off once the cutoff radius (4 σ) is small against the body.
    setup.truncate = options.truncate && 4.0 * setup.sigma < 0.25 * diag;
    setup.compute = options.varifold_compute;
    setup.end_target = &result.scan;
    setup.faces = model.faces();
    setup.label = options.label + " stage";
    setup.progress = options.progress;
    setup.point_preconditioner = context->preconditioner;
    if (options.data_preconditioner && context->mass_gram.size() > 0) {
      const double sigma = setup.sigma;
      setup.preconditioner = [&, sigma](const PathProblem& p, const PathCodes& x, double lambda) {
        return latent_data_preconditioner(*context, *param, p, x, lambda, sigma);
      };
    }
    return setup;
  };
  auto fit_path = [&](PathCodes& x, int steps) {
    if (x.empty())
      x = PathCodes(steps, Eigen::VectorXd::Zero(model.code_size()));
    else if (static_cast<int>(x.size()) != steps)
      x = resample_path(x, steps);
  };
  auto straight = [&](const Eigen::VectorXd& end, int steps) {
    PathCodes x(steps);
    for (int i = 0; i < steps; ++i) x[i] = (static_cast<double>(i) / (steps - 1)) * end;
    return x;
  };

  for (int s = 0; s < nstages; ++s) {
    StageSetup setup = setup_for(s, options.schedule.stages[s]);
    const bool try_starts = options.starts > 0 && model.start_codes.rows() > 0;
    if (s == 0 && (try_starts || headings.size() > 1)) {
      // Candidate starts: for every heading of the scan, rank the model's start codes by the
      // first stage's data term, try the best few (and the template) for a few iterations
      // each, and go on from the lowest objective (D/<T,T> is invariant under the heading, so
      // the objectives compare).
      const VarifoldKernel kernel(stage_varifold_options(setup));
      StageSetup trial = setup;
      trial.stage.iterations = options.start_iterations;
      trial.label = options.label + " start";
      // Per heading: the best trial start, then the whole first stage from it; the heading whose
      // first stage ends lowest wins (a squat seen from behind fits the template's A-pose about
      // as well as from the front: the posed fit, not the rigid one, tells them apart).
      double best_stage = std::numeric_limits<double>::infinity();
      for (std::size_t h = 0; h < headings.size(); ++h) {
        const Mesh scan_h{headings[h].second.apply(scan.V), scan.F};
        const auto T = kernel.prepare_target(scan_h);
        const double tt = T->self_inner();
        auto rank = [&](const Mesh& m) {
          kernel.reset_source_clusters();
          return kernel.distance(m, *T, nullptr) / tt;
        };
        std::vector<std::pair<std::string, Eigen::VectorXd>> candidates = {
            {"template", Eigen::VectorXd::Zero(model.code_size())}};
        std::vector<double> rank_values = {rank(model.template_mesh())};
        if (try_starts) {
          std::vector<std::pair<double, int>> ranked;
          for (Eigen::Index i = 0; i < model.start_codes.rows(); ++i)
            ranked.push_back({rank(Mesh{param->decode(model.start_codes.row(i).transpose()), model.faces()}),
                              static_cast<int>(i)});
          std::sort(ranked.begin(), ranked.end());
          for (int c = 0; c < options.starts && c < static_cast<int>(ranked.size()); ++c) {
            candidates.push_back({"training code " + std::to_string(ranked[c].second),
                                  model.start_codes.row(ranked[c].second).transpose()});
            rank_values.push_back(ranked[c].first);
          }
        }
        trial.end_target = &scan_h;
        double best_trial = std::numeric_limits<double>::infinity();
        PathCodes x_h;
        std::string label_h;
        for (std::size_t c = 0; c < candidates.size(); ++c) {
          PathCodes x = straight(candidates[c].second, setup.stage.steps);
          const StageReport r = candidates.size() > 1 ? solve_stage(problem, x, trial) : StageReport{};
          const std::string label = candidates[c].first + (headings.size() > 1 ? ", " + headings[h].first : "");
          if (candidates.size() > 1) result.starts.push_back({label, rank_values[c], r.objective});
          if (candidates.size() == 1 || r.objective < best_trial) {
            best_trial = r.objective;
            x_h = x;
            label_h = label;
          }
        }
        StageSetup full = setup;
        full.end_target = &scan_h;
        const StageReport r = solve_stage(problem, x_h, full);
        if (headings.size() > 1 && options.progress) {
          char buf[200];
          std::snprintf(buf, sizeof buf, "%s: heading %s: first stage F %.6e", options.label.c_str(),
                        headings[h].first.c_str(), r.objective);
          progress(buf);
        }
        if (r.objective < best_stage) {
          best_stage = r.objective;
          path = x_h;
          result.scan_to_model = headings[h].second;
          result.start_label = label_h;
          if (result.stages.empty()) result.stages.push_back(r);
          else result.stages.back() = r;
        }
      }
      result.scan.V = result.scan_to_model.apply(scan.V);
      if (options.progress) progress(options.label + ": first stage went on from " + result.start_label);
      continue;
    }
    fit_path(path, setup.stage.steps);
    result.stages.push_back(solve_stage(problem, path, setup));
  }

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
    vo.sigma = options.refine_sigma > 0 ? options.refine_sigma : result.stages.back().sigma;
    vo.kernel = OrientationKernel::Current;
    vo.truncate = options.truncate && 4.0 * vo.sigma < 0.25 * diag;
    vo.method = options.sum_method;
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
    StageSetup setup = setup_for(nstages - 1, options.schedule.stages.back());
    setup.label = options.label + " refined";
    fit_path(path, setup.stage.steps);
    result.stages.push_back(solve_stage(problem, path, setup));
  }
  result.path = path;
  result.code = path.back();
  result.vertices = decode_path(*param, path);
  result.energy = context->metric->path_energy(result.vertices, nullptr, &result.terms);
  result.seconds = seconds_since(t0);
  return result;
}

}  // namespace baresa
