#include <baresa/core/error.hpp>
#include <baresa/core/option_range.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/match/path_resample.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/scan_units.hpp>
#include "model/view_rounds.hpp"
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

const char* to_string(ScanViewMode m) {
  switch (m) {
    case ScanViewMode::Auto: return "auto";
    case ScanViewMode::Whole: return "whole";
    case ScanViewMode::Single: return "single";
  }
  return "?";
}

ScanViewMode scan_view_mode_from_string(const std::string& name) {
  if (name == "auto") return ScanViewMode::Auto;
  if (name == "whole") return ScanViewMode::Whole;
  if (name == "single") return ScanViewMode::Single;
  throw UsageError("view: expected auto, whole or single, got '" + name + "'");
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
//  * κ 100 at the coarse widths, 300 at the fine ones. With κ 10 at σ 0.4 m the path energy
//    outweighed the data term (from the truth's projection of a full-size scan, 1.2 mm off: E
//    1.02 against λ D 0.02) and that stage alone shrank the code towards the template, 91.9 mm
//    off, a pose the later stages did not recover (11.9 mm at the end); the search's poses were
//    lost the same way (docs/registration.md "The coarse stages keep a start's pose");
//  * N = 2 -> 3 -> 5: the end point first, the path bent later;
//  * clustered sums at σ >= 0.2 m, where cells of σ/8 are larger than the faces.
struct RelativeStage {
  double sigma;
  OrientationKernel kernel;
  double kappa;
  int iterations;
  int points;
  SumMethod sum_method;
};
const RelativeStage calibrated_stages[] = {
    {0.4, OrientationKernel::Varifold, 100.0, 40, 2, SumMethod::Clustered},
    {0.2, OrientationKernel::Varifold, 100.0, 40, 2, SumMethod::Clustered},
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

bool compared_as_single_view(const ScanView& view, const RegistrationOptions& options) {
  return options.view == ScanViewMode::Single ||
         (options.view == ScanViewMode::Auto && view.openness >= options.single_view_openness);
}

Schedule calibrated_registration_schedule(double energy_scale, double edge_length) {
  if (!(energy_scale > 0) || !std::isfinite(energy_scale))
    throw InputError("calibrated registration schedule: energy scale must be a positive number");
  Schedule s;
  s.name = "latent-calibrated";
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "latent code retrieval calibrated to the model's energy scale %.4g: varifold 0.4 -> 0.2 m, "
                "current 0.1 -> 0.05 m, varifold 0.025 m, lambda = kappa x scale, kappa 100 -> 300",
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
    st.points = r.points;
    st.sum_method = r.sum_method;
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

double calibrated_code_prior_weight(double edge_length) { return edge_length <= 0.02 ? 0.03 : 0.1; }

const char* to_string(CodePriorStages s) {
  switch (s) {
    case CodePriorStages::Auto: return "auto";
    case CodePriorStages::Full: return "full";
    case CodePriorStages::FollowData: return "follow-data";
  }
  return "auto";
}

CodePriorStages calibrated_code_prior_stages(double edge_length) {
  return edge_length <= 0.02 ? CodePriorStages::Full : CodePriorStages::FollowData;
}

int calibrated_search_bank(double edge_length) { return edge_length <= 0.02 ? 64 : 24; }

int calibrated_single_view_starts(double edge_length) { return edge_length <= 0.02 ? 3 : 6; }

int calibrated_retry_bank(double edge_length) { return edge_length <= 0.02 ? 0 : 64; }

double default_code_prior_weight(const LatentModel& model) {
  return model.code_prior_weight >= 0 ? model.code_prior_weight
                                     : calibrated_code_prior_weight(mean_edge_length(model.template_mesh()));
}

double code_prior_mu(const LatentModel& model, double weight) {
  return weight * (model.energy_scale > 0 ? model.energy_scale : 1.0);
}

RegistrationOptions default_registration_options(const LatentModel& model) {
  RegistrationOptions o;
  o.schedule = registration_schedule(model);
  o.code_prior_weight = default_code_prior_weight(model);
  return o;
}

LinearOperator latent_data_preconditioner(const LatentContext& context, const Parametrization& param,
                                          const PathProblem& problem,
                                          const PathCodes& path, double lambda, double sigma,
                                          const Eigen::VectorXd* end_code_curvature) {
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
    if (i == N - 1 && end_code_curvature && end_code_curvature->size() == n)
      H.block(n * a, n * a, n, n).diagonal() += *end_code_curvature;
  }
  auto llt = std::make_shared<Eigen::LLT<Eigen::MatrixXd>>(H);
  if (llt->info() != Eigen::Success) return {};  // the solver falls back to the metric's
  return [llt](const Eigen::VectorXd& g) { return Eigen::VectorXd(llt->solve(g)); };
}

H2Parameters refinement_metric() {
  H2Parameters p;
  p.a0 = 1.0;
  p.a1 = 1000.0;  // shear
  p.b1 = 1000.0;  // stretch, charged like shear
  p.c1 = 100.0;   // bending (change of normal direction)
  p.d1 = 1.0;
  p.a2 = 0.01;
  return p;
}

Schedule refinement_schedule(const Schedule& latent) {
  Schedule s;
  s.name = "refine";
  s.description = "vertex-space refinement from the latent body: current 0.05 m, varifold at the latent "
                  "schedule's last sigma, N = 2, lambda 1e3";
  s.sigma_unit = SigmaUnit::Metres;
  const double last = latent.stages.empty() || latent.sigma_unit != SigmaUnit::Metres ? 0.025
                                                                                        : latent.stages.back().sigma;
  ScheduleStage st;
  st.lambda = 1e3;
  st.points = 2;
  st.tolerance = 1e-5;
  if (last < 0.05 - 1e-9) {
    st.sigma = 0.05;
    st.kernel = OrientationKernel::Current;
    st.iterations = 40;
    s.stages.push_back(st);
  }
  st.sigma = last;
  st.kernel = OrientationKernel::Varifold;
  st.iterations = 60;
  s.stages.push_back(st);
  return s;
}

namespace {

// What the steps of one registration share.
struct Registration {
  const LatentModel& model;
  const RegistrationOptions& options;
  const LatentContext& context;
  const Mesh& scan;  // as given
  std::shared_ptr<const AffineParametrization> param;
  PathProblem problem;
  int nstages = 0;
  double diag = 0.0;  // the scan's bounding-box diagonal
  bool upright = false;  // the scan's longest extent along the template's vertical
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  // A scan that fails the longest-extent test (align_frame, search_both_frames): the frame that
  // only moves it onto the template's centroid, searched at every heading beside the
  // pre-alignment's frame.
  std::optional<SimilarityTransform> upright_frame;
  // μ ∇²C of the code prior (empty without one): the preconditioner's end block, at the
  // last stage's weight (prior_scale scales it per stage).
  std::shared_ptr<const Eigen::VectorXd> prior_curvature;
  double prior_mu = 0.0;        // μ of the last stage (0: no prior)
  bool prior_follows = false;   // the prior's weight follows the stages' data weight

  // The code prior's weight in stage s relative to the last stage's: λ_s / λ_last when it
  // follows the data (CodePriorStages::FollowData), else 1.
  double prior_scale(int s) const {
    if (!prior_follows) return 1.0;
    const double last = options.schedule.stages.back().lambda;
    const double here = options.schedule.stages[static_cast<std::size_t>(s)].lambda;
    return last > 0 ? std::min(1.0, here / last) : 1.0;
  }
  // A single-view scan: its camera's direction in the scan's frame (zero: the whole body).
  Eigen::Vector3d toward = Eigen::Vector3d::Zero();
  // The template's mean edge length: the h of the calibrated rules (bank, single-view starts,
  // the prior's stages), measured once.
  double template_edge = 0.0;

  // The body's faces the data term compares with the scan placed by g: all of them, or those
  // the single-view scan's camera sees (its direction carried into the model frame by g).
  Faces data_faces(const Vertices& body, const SimilarityTransform& g) const {
    if (!(toward.norm() > 0)) return model.faces();
    return faces_seen_by_view(Mesh{body, model.faces()}, g.rotation * toward);
  }

  // Stage s of the schedule against `target` (the scan in the model frame).
  StageSetup setup_for(int s, const Mesh* target) const {
    ScheduleStage stage = options.schedule.stages[static_cast<std::size_t>(s)];
    stage.points = (s >= nstages - 1) ? options.points : std::max(2, std::min(stage.points, options.points));
    StageSetup setup;
    setup.index = s;
    setup.count = nstages;
    setup.stage = stage;
    setup.sigma = options.schedule.sigma_metres(stage, diag);
    setup.sum_method = options.sum_method != SumMethod::Auto ? options.sum_method : stage.sum_method;
    // Truncated sums pay off once the cutoff radius (4 σ) is small against the body.
    setup.truncate = options.truncate && 4.0 * setup.sigma < 0.25 * diag;
    setup.compute = options.varifold_compute;
    setup.end_target = target;
    setup.faces = model.faces();
    setup.label = options.label + " stage";
    setup.progress = options.progress;
    setup.point_preconditioner = context.preconditioner;
    if (options.data_preconditioner && context.mass_gram.size() > 0) {
      const double sigma = setup.sigma;
      const LatentContext* ctx = &context;
      const auto param_ptr = param;
      const double scale = prior_scale(s);
      const auto prior = !prior_curvature || scale == 1.0
                             ? prior_curvature
                             : std::make_shared<const Eigen::VectorXd>(scale * *prior_curvature);
      setup.preconditioner = [ctx, param_ptr, sigma, prior](const PathProblem& p, const PathCodes& x, double lambda) {
        return latent_data_preconditioner(*ctx, *param_ptr, p, x, lambda, sigma, prior.get());
      };
    }
    return setup;
  }
  // Runs stage s on `path` (resampled to the stage's N first) against `target`, the scan placed
  // by g; a single-view scan is compared with the faces seen of the path's end as it starts.
  StageReport run_stage(int s, PathCodes& path, const Mesh& target, const SimilarityTransform& g) {
    StageSetup setup = setup_for(s, &target);
    problem.end_code_weight = prior_mu * prior_scale(s);
    if (path.empty()) path = PathCodes(setup.stage.points, Eigen::VectorXd::Zero(model.code_size()));
    else if (static_cast<int>(path.size()) != setup.stage.points) path = resample_path(path, setup.stage.points);
    if (!(toward.norm() > 0)) return solve_stage(problem, path, setup);
    // Single view: the stage runs in rounds (view_rounds.hpp), the faces re-chosen from the
    // path's end before each.
    StageReport sum;
    solve_in_view_rounds(setup.stage.iterations, true, [&](int k, bool) {
      StageSetup round = setup;
      round.stage.iterations = k;
      round.faces = data_faces(param->decode(path.back()), g);
      const StageReport r = solve_stage(problem, path, round);
      const double seconds = sum.seconds + r.seconds;
      const int iterations = sum.iterations + r.iterations, evaluations = sum.evaluations + r.evaluations;
      sum = r;
      sum.stage = setup.stage;
      sum.seconds = seconds, sum.iterations = iterations, sum.evaluations = evaluations;
      return r.iterations;
    });
    return sum;
  }
};

}  // namespace

void check_registration_options(const RegistrationOptions& options) {
  check_integer_range("registration", "points", options.points, 2, 100);
  check_integer_range("registration", "single_view_starts", options.single_view_starts, 0, 32);
  check_integer_range("registration", "retry_bank", options.retry_bank, 0, 4096);
  check_integer_range("registration", "search_pose_iterations", options.search_pose_iterations, 0, 1000);
  check_non_negative("registration", "search_pose_prior", options.search_pose_prior);
  check_positive_at_most("registration", "single_view_openness", options.single_view_openness, 1.0);
  check_positive_at_most("registration", "unexplained_distance", options.unexplained_distance, 1.0);
  check_positive_at_most("registration", "unexplained_warning", options.unexplained_warning, 1.0);
}

void check_unexplained(const RegistrationOptions& options, RegistrationResult& result) {
  result.unexplained = unexplained_scan(result.scan, result.registered(), options.unexplained_distance);
  if (auto warning = unexplained_warning(result.unexplained, options.unexplained_warning))
    result.warnings.push_back(std::move(*warning));
}

namespace {

// Step 1, units and input: the schedule resolved, the scan checked before any work.
RegistrationOptions checked_options(const LatentModel& model, const Mesh& scan, const RegistrationOptions& in) {
  check_registration_options(in);
  RegistrationOptions options = in;
  if (options.schedule.stages.empty()) options.schedule = registration_schedule(model);
  validate(scan, "scan");
  if (scan.F.rows() == 0) throw InputError("scan: no faces");
  check_scan_units(scan, model, options.alignment, "scan");
  return options;
}

// Step 2, the frame: the scan in the model's frame up to its heading. An upright scan (its
// longest extent along the template's vertical) aligned rigidly is only moved (centroid onto
// the template's): the search turns it about the vertical, since a rigid fit of a posed body
// to the A-pose would tilt it (a squat leans forwards by 30° onto the template). Otherwise the
// rigid (or similarity) pre-alignment: about the vertical from four headings for an upright
// scan, from the 24 rotations of the cube for a scan in another frame; a scan that fails the
// longest-extent test also gets reg.upright_frame (search_both_frames).
SimilarityTransform align_frame(Registration& reg, RegistrationResult& result) {
  const RegistrationOptions& options = reg.options;
  SimilarityTransform frame;
  if (options.alignment == PreAlignment::None) return frame;
  const auto ta = std::chrono::steady_clock::now();
  const auto [up, up_ratio] = longest_axis(reg.model.template_mesh().V);
  const auto [scan_up, scan_ratio] = longest_axis(reg.scan.V);
  (void)scan_ratio;
  // A single-view scan also counts as upright when its extent along the vertical is at least
  // 60 % of the template's height and 75 % of its own longest: a body bent forwards or spread
  // wide keeps most of its height (one-camera scans of a trunk bent 59°: 1.08 m high, 1.09 deep;
  // of an arm and a leg out: 1.44 high, 1.55 wide), and the cube's rotations, fitted to one side
  // of a body against the whole template, are no start for it (those two scans: 711.7 and
  // 104.2 mm from the cube's rotations, 20.0 and 32.6 mm with the heading search). Whole scans
  // keep the longest-extent test: a tilted whole scan wider than tall came to 3.2 mm from the
  // cube's rotations and to 69.9 mm by the heading search (docs/registration.md).
  const Eigen::Vector3d template_extent =
      reg.model.template_mesh().V.colwise().maxCoeff() - reg.model.template_mesh().V.colwise().minCoeff();
  const Eigen::Vector3d scan_extent = reg.scan.V.colwise().maxCoeff() - reg.scan.V.colwise().minCoeff();
  const bool tall_view = reg.toward.norm() > 0 && scan_extent[up] >= 0.6 * template_extent[up] &&
                         scan_extent[up] >= 0.75 * scan_extent.maxCoeff();
  reg.upright = up_ratio > 1.2 && (scan_up == up || tall_view) && options.alignment_options.start_rotations.empty();
  reg.up = Eigen::Vector3d::Unit(up);
  const bool searched = options.starts > 0 && options.search_headings > 1;
  SimilarityTransform centred;  // the scan's centroid onto the template's, no rotation
  centred.translation = reg.model.template_mesh().V.colwise().mean().transpose() - reg.scan.V.colwise().mean().transpose();
  if (options.search_both_frames && !reg.upright && up_ratio > 1.2 && options.alignment == PreAlignment::Rigid &&
      searched && options.alignment_options.start_rotations.empty())
    reg.upright_frame = centred;
  if (reg.upright && options.alignment == PreAlignment::Rigid && searched) return centred;
  RigidAlignmentOptions ao = options.alignment_options;
  ao.scale = options.alignment == PreAlignment::Similarity;
  ao.compute = options.varifold_compute;
  ao.truncate = options.truncate;
  if (ao.sum_method == SumMethod::Auto)
    ao.sum_method = options.sum_method != SumMethod::Auto ? options.sum_method : SumMethod::Clustered;
  ao.progress = options.progress;
  if (ao.start_rotations.empty() && reg.upright) {
    ao.axis = reg.up;
    for (int q = 0; q < 4; ++q)
      ao.start_rotations.push_back(Eigen::AngleAxisd(q * M_PI / 2, ao.axis).toRotationMatrix());
  } else if (ao.start_rotations.empty()) {
    ao.starts = 24;
  }
  result.alignment = rigid_align(reg.model.template_mesh(), reg.scan, ao);
  result.alignment_seconds = seconds_since(ta);
  return result.alignment->target_to_source;
}

// Heading difference b − a in degrees, wrapped to (−180, 180].
double heading_difference(double a, double b) { return std::remainder(b - a, 360.0); }

// The leader's back view: the same body with the scan turned 180° about the vertical through
// the scan's centroid (in the model frame).
BasinCandidate turned_around(const Registration& reg, const BasinCandidate& leader) {
  BasinCandidate c = leader;
  const Eigen::Vector3d centre = leader.scan_to_model.apply(reg.scan.V).colwise().mean().transpose();
  SimilarityTransform turn;
  turn.rotation = Eigen::AngleAxisd(M_PI, reg.up).toRotationMatrix();
  turn.translation = centre - turn.rotation * centre;
  c.scan_to_model = turn.after(leader.scan_to_model);
  c.heading_degrees = heading_difference(0.0, leader.heading_degrees + 180.0);
  c.label = leader.label + " turned 180 deg";
  return c;
}

// A scan that failed the longest-extent test, searched in the cube's frame (`search`), also
// searched upright at every heading; the two searches' pairs ranked together (the same D/<T,T>
// of the same scan), every heading read as the turn about the vertical of the body onto the
// scan as given.
void search_upright_too(const Registration& reg, const BasinSearchOptions& so, BasinSearchResult& search) {
  BasinSearchOptions uo = so;
  uo.rotate = true;
  uo.headings = reg.options.search_headings;
  uo.toward = reg.upright_frame->rotation * reg.toward;
  BasinSearchResult upright = search_basin(reg.model, reg.scan, *reg.upright_frame, uo);
  for (BasinCandidate& c : search.candidates) c.heading_degrees = heading_about(c.scan_to_model.rotation.transpose(), reg.up);
  for (BasinCandidate& c : upright.candidates) search.candidates.push_back(std::move(c));
  std::stable_sort(search.candidates.begin(), search.candidates.end(),
                   [](const BasinCandidate& a, const BasinCandidate& b) { return a.fitted < b.fitted; });
  search.headings = upright.headings;
  search.frames = 2;
  search.evaluations += upright.evaluations;
  search.seconds += upright.seconds;
}

// Step 3, the global search: candidate (body, heading) pairs, best first, each kept body also
// facing the other way (so the leader's opposite heading half-plane is always represented). Without a search (starts = 0) the template at the frame's heading, or the offered
// starts alone.
// `bank`: the search's bank (0: the options' or the calibrated one; the retry's is larger).
std::vector<BasinCandidate> start_candidates(Registration& reg, const SimilarityTransform& frame, int bank,
                                             RegistrationResult& result) {
  const RegistrationOptions& options = reg.options;
  if (options.starts <= 0) {
    if (!options.offered_starts.empty()) return options.offered_starts;
    BasinCandidate c;
    c.label = "template";
    c.code = Eigen::VectorXd::Zero(reg.model.code_size());
    c.scan_to_model = frame;
    return {c};
  }
  BasinSearchOptions so;
  so.bank = bank > 0 ? bank
            : options.search_bank > 0 ? options.search_bank
                                      : calibrated_search_bank(reg.template_edge);
  // Headings about the vertical when the scan is upright and may be moved; a scan in the
  // model's frame (no alignment) is only ranked against the bank as it stands.
  so.move = options.alignment != PreAlignment::None;
  so.rotate = so.move && reg.upright;
  so.headings = so.rotate ? options.search_headings : 1;
  so.sigma = options.search_sigma;
  // A single-view scan keeps more of the search's pairs (RegistrationOptions::single_view_starts).
  const int view_starts = options.single_view_starts > 0
                              ? options.single_view_starts
                              : calibrated_single_view_starts(reg.template_edge);
  const int starts = reg.toward.norm() > 0 ? view_starts : options.starts;
  so.fits = std::max(options.search_fits, starts);
  so.fit_iterations = options.start_iterations;
  // The pose fit for scans all round only: on one-camera scans it turned good registrations into
  // back views (docs/registration.md).
  so.pose_fit_iterations = reg.toward.norm() > 0 ? 0 : options.search_pose_iterations;
  so.pose_fit_prior = options.search_pose_prior;
  so.pose_fit_start = options.search_pose_start;
  so.up = reg.up;
  so.toward = frame.rotation * reg.toward;
  so.compute = options.varifold_compute;
  so.progress = options.progress;
  result.search = search_basin(reg.model, reg.scan, frame, so);
  if (reg.upright_frame) search_upright_too(reg, so, result.search);
  if (!result.alignment) {
    // The search was the alignment: record it as one (its σ and distances).
    RigidAlignmentResult a;
    a.target_to_source = result.search.candidates.front().scan_to_model;
    a.sigma = result.search.sigma;
    a.distance_after = result.search.candidates.front().fitted;
    a.distance_before = result.search.candidates.front().coarse;
    a.seconds = result.search.seconds;
    if (options.alignment != PreAlignment::None) result.alignment = a;
  }
  result.alignment_seconds += result.search.seconds;
  const auto& all = result.search.candidates;
  std::vector<BasinCandidate> kept(all.begin(), all.begin() + std::min<std::ptrdiff_t>(starts, all.size()));
  if ((so.rotate || reg.upright_frame) && !kept.empty()) {
    // Every kept body also faces the other way (the search's best such pair, else the body
    // turned around), so that front and back are weighed on one body turned around, not only
    // between different bodies: the start that leads at the thinning stage is often not the
    // search's leader (a path from the template costs less energy than one from a training
    // code), and on a walking frame the template seen from behind won at sigma 0.05 m over a
    // training code facing the right way, while the template facing the right way, fourth in
    // the search's ranking, was the truth's basin.
    const std::vector<BasinCandidate> firsts = kept;
    for (const BasinCandidate& c : firsts) {
      auto twin = [&](const BasinCandidate& o) {
        return (o.label == c.label || o.label == c.label + " turned 180 deg") &&
               std::abs(heading_difference(c.heading_degrees, o.heading_degrees)) > 90.0;
      };
      if (std::any_of(kept.begin(), kept.end(), twin)) continue;
      const auto it = std::find_if(all.begin(), all.end(), twin);
      kept.push_back(it != all.end() ? *it : turned_around(reg, c));
    }
  }
  for (const BasinCandidate& c : options.offered_starts) kept.push_back(c);
  return kept;
}

// One start of the trials: its candidate, the scan moved by the candidate's motion, its path
// and stages so far, its figures, and whether it still runs.
struct StartTrial {
  const BasinCandidate* candidate;
  Mesh target;
  PathCodes path;
  std::vector<StageReport> stages;
  RegistrationStart start;
  bool alive = true;
};

// The first stage with σ <= decide_sigma (the last stage when none).
int decide_stage_index(Registration& reg) {
  for (int s = 0; s < reg.nstages; ++s)
    if (reg.setup_for(s, nullptr).sigma <= reg.options.decide_sigma * (1 + 1e-9)) return s;
  return reg.nstages - 1;
}

// A trial per candidate, its path the straight line from 0 to the candidate's code at the
// first stage's points.
std::vector<StartTrial> start_trials(Registration& reg, const std::vector<BasinCandidate>& candidates) {
  std::vector<StartTrial> trials;
  for (const BasinCandidate& c : candidates) {
    StartTrial t{&c, Mesh{c.scan_to_model.apply(reg.scan.V), reg.scan.F}, {}, {}, {c.label, c.heading_degrees, c.fitted, 0.0, {}}};
    const int points = reg.setup_for(0, &t.target).stage.points;
    t.path.resize(points);
    for (int i = 0; i < points; ++i) t.path[i] = (static_cast<double>(i) / (points - 1)) * c.code;
    trials.push_back(std::move(t));
  }
  return trials;
}

// The live trial of the lowest objective, the first of equals (trials.size(): none).
std::size_t leading_trial(const std::vector<StartTrial>& trials) {
  std::size_t w = trials.size();
  for (std::size_t i = 0; i < trials.size(); ++i)
    if (trials[i].alive && (w == trials.size() || trials[i].start.objective < trials[w].start.objective)) w = i;
  return w;
}

// Stage s of every live trial.
void run_trials_stage(Registration& reg, std::vector<StartTrial>& trials, int s, bool several) {
  const RegistrationOptions& options = reg.options;
  for (StartTrial& t : trials) {
    if (!t.alive) continue;
    t.stages.push_back(reg.run_stage(s, t.path, t.target, t.candidate->scan_to_model));
    t.start.objective = t.stages.back().objective;
    t.start.stage_objectives.push_back(t.start.objective);
    if (options.progress && several) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "%s: start %s at %.0f deg: stage %d F %.6e", options.label.c_str(),
                    t.start.label.c_str(), t.start.heading_degrees, s + 1, t.start.objective);
      progress(buf);
    }
  }
}

// Thins to the leader and the best of the other heading half-plane (else the second best).
void thin_trials(std::vector<StartTrial>& trials) {
  const std::size_t w = leading_trial(trials);
  std::size_t other = trials.size(), second = trials.size();
  for (std::size_t i = 0; i < trials.size(); ++i) {
    if (i == w || !trials[i].alive) continue;
    const bool away = std::abs(heading_difference(trials[w].start.heading_degrees, trials[i].start.heading_degrees)) > 90.0;
    if (away && (other == trials.size() || trials[i].start.objective < trials[other].start.objective)) other = i;
    if (second == trials.size() || trials[i].start.objective < trials[second].start.objective) second = i;
  }
  const std::size_t keep = other != trials.size() ? other : second;
  for (std::size_t i = 0; i < trials.size(); ++i) trials[i].alive = i == w || i == keep;
}

// The live trial second to the winner w at stage `last`: result's runner_up and, when it
// scores within the decision margin, its warning. Returns the start's reason.
std::string record_runner_up(const std::vector<StartTrial>& trials, std::size_t w, int last,
                             const RegistrationOptions& options, RegistrationResult& result) {
  const StartTrial& win = trials[w];
  std::size_t r = trials.size();
  for (std::size_t i = 0; i < trials.size(); ++i)
    if (i != w && trials[i].alive && (r == trials.size() || trials[i].start.objective < trials[r].start.objective)) r = i;
  const StartTrial& run = trials[r];
  RegistrationRunnerUp ru;
  ru.label = run.start.label;
  ru.heading_degrees = run.start.heading_degrees;
  ru.heading_difference = heading_difference(win.start.heading_degrees, run.start.heading_degrees);
  ru.code_distance = (run.path.back() - win.path.back()).norm();
  ru.objective = run.start.objective;
  ru.winner_objective = win.start.objective;
  ru.margin = win.start.objective > 0 ? (ru.objective - ru.winner_objective) / ru.winner_objective : 0.0;
  ru.stage = last;
  ru.sigma = win.stages.back().sigma;
  result.runner_up = ru;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "lowest objective at stage %d (sigma %.3g m) of %zu starts: F %.6g; runner-up %s at %.0f deg "
                "(%.0f deg from the winner, code distance %.3g): F %.6g, %.1f %% higher",
                last + 1, ru.sigma, trials.size(), ru.winner_objective, ru.label.c_str(), ru.heading_degrees,
                ru.heading_difference, ru.code_distance, ru.objective, 100.0 * ru.margin);
  if (ru.margin < options.decision_margin) {
    char warn[400];
    std::snprintf(warn, sizeof warn,
                  "the runner-up start (%s, %.0f deg from the winner's heading, code distance %.3g) scores within "
                  "%.1f %% of the winner at sigma %.3g m (margin %.0f %%): the heading or pose may be wrong; "
                  "compare registered.obj with the scan",
                  ru.label.c_str(), ru.heading_difference, ru.code_distance, 100.0 * ru.margin, ru.sigma,
                  100.0 * options.decision_margin);
    result.warnings.push_back(warn);
  }
  return buf;
}

// Step 4, the start trials. Every candidate runs the stages 0..decide_stage; then the leader
// and the best start of the other heading half-plane (the second best when none faces away)
// run on to the first stage with σ <= decide_sigma, where the lowest objective wins (F is
// invariant under the scan's rigid motion, so the candidates' objectives compare). Returns the
// winner's path; result gets its stages and frame, the runner-up and its warning.
PathCodes run_start_trials(Registration& reg, const std::vector<BasinCandidate>& candidates,
                           RegistrationResult& result, int* next_stage) {
  const RegistrationOptions& options = reg.options;
  const int decide = decide_stage_index(reg);
  const int thin = std::clamp(options.decide_stage, 0, decide);
  std::vector<StartTrial> trials = start_trials(reg, candidates);
  const bool several = trials.size() > 1;
  const int last = several ? decide : 0;
  for (int s = 0; s <= last; ++s) {
    run_trials_stage(reg, trials, s, several);
    if (s == thin && s < last) thin_trials(trials);
  }
  const std::size_t w = leading_trial(trials);
  StartTrial& win = trials[w];
  result.stages = win.stages;
  result.scan_to_model = win.candidate->scan_to_model;
  result.start_label = win.start.label;
  *next_stage = last + 1;
  if (several)
    for (const StartTrial& t : trials) result.starts.push_back(t.start);
  result.scan.V = result.scan_to_model.apply(reg.scan.V);
  if (several) {
    result.start_reason = record_runner_up(trials, w, last, options, result);
  } else {
    char buf[400];
    std::snprintf(buf, sizeof buf, "%s",
                  options.starts > 0 ? "the search's only candidate"
                                     : (options.offered_starts.empty() ? "no search (starts = 0)" : "the offered start"));
    result.start_reason = buf;
  }
  if (options.progress) progress(options.label + ": went on from " + result.start_label + ": " + result.start_reason);
  return win.path;
}

// Step 6, alignment refinement: the template differs from the scan in pose and shape, so the
// pre-alignment is biased (measured on the fixture: 4.2 mm mean vertex error with it, 1.3 mm
// without, on a scan already in the model frame), and the pose basis cannot absorb a global
// rotation. The registered body now resembles the scan: align the scan to it (one start, from
// the current motion), then repeat the last stage.
void refine_alignment(Registration& reg, PathCodes& path, RegistrationResult& result) {
  const RegistrationOptions& options = reg.options;
  const auto ta = std::chrono::steady_clock::now();
  // Minimise D_σ(g S, T') / <T',T'> over the motion g of the registered body S, starting
  // from the identity (not from matched centroids: a holed scan's centroid is off).
  const Vertices end = decode_path(*reg.param, {path.back()}).front();
  const Mesh current{end, reg.data_faces(end, result.scan_to_model)};
  VarifoldOptions vo;
  vo.sigma = options.refine_sigma > 0 ? options.refine_sigma : result.stages.back().sigma;
  vo.kernel = OrientationKernel::Current;
  vo.truncate = options.truncate && 4.0 * vo.sigma < 0.25 * reg.diag;
  vo.sum_method = options.sum_method;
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
  result.scan.V = c.apply(reg.scan.V);
  result.alignment_seconds += seconds_since(ta);
  result.stages.push_back(reg.run_stage(reg.nstages - 1, path, result.scan, result.scan_to_model));
  result.realigned_stage = static_cast<int>(result.stages.size()) - 1;
}

// The latent body's normalised data term under the refinement's last stage.
double refinement_data(const Registration& reg, const StageReport& last, const Mesh& target, const Vertices& body) {
  StageSetup ts;
  ts.stage = last.stage;
  ts.sigma = last.sigma;
  ts.sum_method = last.sum_method;
  ts.compute = reg.options.varifold_compute;
  ts.faces = reg.model.faces();
  const auto kernel = std::make_shared<const VarifoldKernel>(stage_varifold_options(ts));
  const auto prepared = std::shared_ptr<const VarifoldKernel::Target>(kernel->prepare_target(target));
  return normalised_distance_term(kernel, prepared, reg.model.faces())(body, nullptr);
}

// Step 9, the refinement below the model's floor: a vertex-space match from the latent body
// onto the aligned scan under a stiff elastic metric (the path energy measured from the latent
// body), kept only when it lowers the data term with a bounded strain.
RegistrationRefinement refine_below_floor(const Registration& reg, const RegistrationResult& result) {
  const RegistrationOptions& options = reg.options;
  MatchOptions mo;
  mo.parameters = options.refine_metric;
  mo.schedule = options.refine_schedule.stages.empty() ? refinement_schedule(options.schedule) : options.refine_schedule;
  mo.varifold_compute = options.varifold_compute;
  mo.h2_compute = options.h2_compute;
  mo.truncate = options.truncate;
  mo.sum_method = options.sum_method;
  mo.progress = options.progress;
  const Mesh latent = result.registered();
  const MatchResult m = match(latent, result.scan, mo);
  RegistrationRefinement r;
  r.stages = m.stages;
  r.metric = mo.parameters;
  r.energy = m.energy;
  r.terms = m.terms;
  r.seconds = m.seconds;
  r.latent_data = refinement_data(reg, m.stages.back(), result.scan, latent.V);
  r.refined_data = m.stages.back().end_data;
  // RMS strain of the displacement h = q_{N-1} − q_0 (a path of N equal steps h/(N−1) has
  // E = (N−1)² G(h/(N−1), h/(N−1)) = G(h, h)): the shear and stretch densities sum to |ε|² per
  // unit area.
  double area = 0;
  for (Eigen::Index f = 0; f < latent.F.rows(); ++f)
    area += 0.5 * (latent.V.row(latent.F(f, 1)) - latent.V.row(latent.F(f, 0)))
                      .cross(latent.V.row(latent.F(f, 2)) - latent.V.row(latent.F(f, 0)))
                      .norm();
  const double strain2 = (mo.parameters.a1 > 0 ? m.terms.a1 / mo.parameters.a1 : 0.0) +
                         (mo.parameters.b1 > 0 ? m.terms.b1 / mo.parameters.b1 : 0.0);
  r.strain = area > 0 ? std::sqrt(std::max(0.0, strain2) / area) : 0.0;
  const bool lower = r.refined_data < r.latent_data;
  const bool bounded = r.strain <= options.refine_max_strain;
  r.accepted = lower && bounded;
  char buf[300];
  std::snprintf(buf, sizeof buf, "%s: data %.4g -> %.4g at sigma %.3g m, RMS strain %.3g (bound %.3g)",
                r.accepted ? "kept" : (lower ? "refused, strain above the bound" : "refused, the data term did not fall"),
                r.latent_data, r.refined_data, m.stages.back().sigma, r.strain, options.refine_max_strain);
  r.reason = buf;
  r.vertices = r.accepted ? m.path.back() : latent.V;
  if (options.progress) progress(options.label + ": refinement " + r.reason);
  return r;
}

// Steps 5 to 7 from a start's path after stage next − 1: the remaining stages, the alignment
// refinement, the latent result and how much of the scan it leaves unexplained (with its
// warning: a retry that replaces the result replaces its warnings too).
void finish_latent(Registration& reg, PathCodes path, int next, RegistrationResult& result) {
  const RegistrationOptions& options = reg.options;
  for (int s = next; s < reg.nstages; ++s)
    result.stages.push_back(reg.run_stage(s, path, result.scan, result.scan_to_model));
  if (options.alignment != PreAlignment::None && options.refine_alignment) refine_alignment(reg, path, result);
  result.path = path;
  result.code = path.back();
  result.vertices = decode_path(*reg.param, path);
  result.energy = reg.context.metric->path_energy(result.vertices, nullptr, &result.terms);
  check_unexplained(options, result);
}

// Steps 3 to 7: the global search (its bank `bank`; 0: the options' or the calibrated one), the
// start trials and the winner's finish, into result.
void search_and_finish(Registration& reg, const SimilarityTransform& frame, int bank, RegistrationResult& result) {
  const std::vector<BasinCandidate> candidates = start_candidates(reg, frame, bank, result);
  int next = 0;
  const PathCodes path = run_start_trials(reg, candidates, result, &next);
  finish_latent(reg, path, next, result);
}

// Step 8, the retry when the latent body left more than the warning's fraction of the scan
// unexplained (what a wrong pose or heading leaves: a limb or the back with no body near it):
// the search again with a larger bank, its registration the result when its body explains the
// scan. Every good registration measured left none of its scan that far, so good scans do not
// pay for it; a larger first bank would (on the coarse template 64 bodies lost two of 20 good
// scans to a training body that ranks well at σ 0.2 m, docs/registration.md).
// `pre_alignment`: the first registration's pre-alignment before the search (none when the
// search was the alignment).
void retry_with_larger_bank(Registration& reg, const SimilarityTransform& frame,
                            const std::optional<RigidAlignmentResult>& pre_alignment, RegistrationResult& result) {
  const RegistrationOptions& options = reg.options;
  const int first = options.search_bank > 0 ? options.search_bank : calibrated_search_bank(reg.template_edge);
  const int bank = options.retry_bank > 0 ? options.retry_bank : calibrated_retry_bank(reg.template_edge);
  if (bank <= first) return;
  const auto t = std::chrono::steady_clock::now();
  if (options.progress) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s: %.2f %% of the scan unexplained: searching again with %d bodies",
                  options.label.c_str(), 100.0 * result.unexplained.fraction, bank);
    progress(buf);
  }
  RegistrationResult other;
  other.faces = result.faces;
  other.device = result.device;
  other.scan = reg.scan;
  other.schedule_name = result.schedule_name;
  other.alignment = pre_alignment;
  other.view = result.view;
  other.single_view = result.single_view;
  other.code_prior_weight = result.code_prior_weight;
  other.code_prior_stages = result.code_prior_stages;
  search_and_finish(reg, frame, bank, other);
  RegistrationRetry retry;
  retry.bank = bank;
  retry.label = other.start_label;
  // The winner's heading: the runner-up's less their difference (one start: the search's leader).
  if (other.runner_up)
    retry.heading_degrees = heading_difference(other.runner_up->heading_difference, other.runner_up->heading_degrees);
  else if (!other.search.candidates.empty())
    retry.heading_degrees = other.search.candidates.front().heading_degrees;
  retry.objective = other.stages.back().objective;
  retry.winner_objective = result.stages.back().objective;
  retry.unexplained = other.unexplained;
  retry.winner_unexplained = result.unexplained;
  retry.taken = other.unexplained.fraction <= options.unexplained_warning;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "; the first search's body (%d bodies) left %.2f %% of the scan unexplained (F %.6g), one with %d "
                "bodies from %s left %.2f %% (F %.6g): %s",
                first, 100.0 * retry.winner_unexplained.fraction, retry.winner_objective, bank, retry.label.c_str(),
                100.0 * retry.unexplained.fraction, retry.objective,
                retry.taken ? "it explains the scan and is the result" : "neither explains the scan, the first stays");
  if (retry.taken) {
    other.alignment_seconds += result.alignment_seconds;
    result = std::move(other);
  }
  result.start_reason += buf;
  retry.seconds = seconds_since(t);
  result.retry = retry;
  if (options.progress) progress(options.label + ": retry" + std::string(buf).substr(1));
}

}  // namespace

RegistrationResult register_scan(const LatentModel& model, const Mesh& scan,
                                 const RegistrationOptions& options_in, const LatentContext* context) {
  const auto t0 = std::chrono::steady_clock::now();
  const RegistrationOptions options = checked_options(model, scan, options_in);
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

  Registration reg{model, options, *context, scan, model.parametrization(), {}, 0, 0.0, false, Eigen::Vector3d::UnitY(), {}, {}};
  reg.problem.parametrization = reg.param;
  reg.problem.energy = path_energy_function(context->metric);
  reg.problem.start_fixed = true;  // α_0 = 0, the template
  reg.problem.end_fixed = false;
  reg.nstages = static_cast<int>(options.schedule.stages.size());
  reg.diag = (scan.V.colwise().maxCoeff() - scan.V.colwise().minCoeff()).norm();
  reg.template_edge = mean_edge_length(model.template_mesh());
  const double prior_weight = options.code_prior_weight < 0 ? default_code_prior_weight(model) : options.code_prior_weight;
  if (prior_weight > 0) {
    if (const std::optional<CodePrior> prior = code_prior(model)) {
      result.code_prior_weight = prior_weight;
      const double mu = code_prior_mu(model, prior_weight);
      reg.problem.end_code_term = [prior = *prior](const Eigen::VectorXd& x, Eigen::VectorXd* g) {
        return prior.value(x, g);
      };
      reg.problem.end_code_weight = mu;
      reg.prior_mu = mu;
      result.code_prior_stages = options.code_prior_stages != CodePriorStages::Auto
                                     ? options.code_prior_stages
                                     : calibrated_code_prior_stages(reg.template_edge);
      reg.prior_follows = result.code_prior_stages == CodePriorStages::FollowData;
      reg.prior_curvature = std::make_shared<const Eigen::VectorXd>(mu * prior->inverse_variance);
    }
  }

  result.view = scan_view(scan);
  result.single_view = compared_as_single_view(result.view, options);
  if (result.single_view) {
    reg.toward = result.view.toward;
    if (options.progress) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "%s: a single-view scan (openness %.2f): compared with the faces its camera sees",
                    options.label.c_str(), result.view.openness);
      progress(buf);
    }
  }
  const SimilarityTransform frame = align_frame(reg, result);
  const std::optional<RigidAlignmentResult> pre_alignment = result.alignment;
  search_and_finish(reg, frame, 0, result);
  if (options.retry_unexplained && options.starts > 0 && result.unexplained.fraction > options.unexplained_warning)
    retry_with_larger_bank(reg, frame, pre_alignment, result);
  if (options.refine && !result.single_view) result.refinement = refine_below_floor(reg, result);
  if (options.refine && result.single_view) {
    RegistrationRefinement skipped;
    skipped.vertices = result.vertices.back();
    skipped.reason = "skipped: a single-view scan (the vertex match would charge the side its camera did not see)";
    result.refinement = skipped;
  }
  result.seconds = seconds_since(t0);
  return result;
}

}  // namespace baresa
