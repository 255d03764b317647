// Registration of scans in poses that no training motion contains. Held-out identities (shape
// seed 7001) in poses of the library's pose sampler (synth/pose_sampler.hpp: every joint within
// the ranges of design/JOINT_LIMITS.md, coupled joints, self-intersecting poses rejected), scan
// s from pose_stream(seed, s), a stream no training motion (motion_stream) ever uses; with
// --poses test instead random frames of the shared held-out test motions. The body is stood on
// the floor, turned to a random heading about the vertical and moved up to
// 1.5 m from the origin, carried to one of the four other topologies (alt/*, 26–28k faces),
// noised (2 mm) and holed (3 holes, --holes K), as register_bench does. Per scan, in the same run:
//   * the model's floor: the least-squares projection of the rigidly aligned truth, found by
//     alternating Kabsch (truth onto its projection) and projection until the error settles;
//   * latent and refined mean vertex errors to the truth, Chamfer to the scan;
//   * the heading error: the turn about the vertical that best maps the registered body onto the
//     truth (Kabsch on the vertices; 180° for a body registered facing backwards);
//   * the objective of the truth: E of the latent geodesic from the template to the floor's code
//     plus λ D/<T,T> of the last stage, with the scan in the floor's frame, against the
//     objective registration reached (truth lower: a search defect; truth higher: the
//     objective prefers a wrong body, a model/metric defect);
//   * the truth's projection scored as the search scores its pairs (D/<T,T> at the search's σ,
//     clustered sums, at the floor's placement) and how many of the search's fitted candidates
//     scored lower (truth_coarse, truth_coarse_rank, search_best_coarse): whether the coarse
//     ranking could have found the truth's basin; search_candidates: every fitted pair (its
//     distance at the grid heading, after the heading fit and after the pose fit, its rotation's
//     angle from the floor's and its pose code's distance from the floor's), search_headings;
//   * the result from the truth's projection offered as the only start (its code and frame, no
//     search, no refinement): the objective's own verdict, without the search;
//   * the runner-up's objective margin and whether register warned (the margin's calibration);
//   * whether the refinement was kept, its strain;
//   * seconds, and the time of one dense σ = 0.025 m distance + gradient (template vs scan);
//   * the registration targets, met or unmet on these scans.
//
// --floor-only computes the floor alone (no scan, no registration): the floor curve of a model;
// --pose-prefix N keeps the first N pose vectors of the model (its shape basis whole).
//
//   build/bench/unseen_pose_bench --model DIR [--scans K] [--first I] [--seed S] [--no-refine]
//       [--starts K] [--no-truth-start] [--max-stages K] [--partial] [--view V] [--holes K] [--poses sampler|test]
//       [--floor-only [--pose-prefix N]] [--json FILE] [--dump DIR] [--prior-fixed|--prior-follows]
//       [--no-retry]
// --decide-sigma MM: the trials' deciding σ in millimetres (RegistrationOptions::decide_sigma).
// --kappa-min K: every stage's data weight at least K times the model's energy scale (the old
// models' schedules at κ 10 and 30 run as the new one, docs/registration.md).
// --pose-fit N, --pose-fit-prior MICRO, --pose-rank-only, --one-frame: the search's pose fit
// (RegistrationOptions::search_pose_iterations, search_pose_prior in millionths,
// search_pose_start off) and its second, upright frame off (search_both_frames), the ablations
// of docs/registration.md.
// --no-retry: no second search when the first body leaves the scan unexplained
// (RegistrationOptions::retry_unexplained), to measure what the retry changes.
// --starts K: the starts of every scan, single-view ones included (RegistrationOptions::starts and
// single_view_starts; default: the options' own).
// --prior-fixed / --prior-follows: the code prior at its full weight in every stage, or its weight
// following the stages' data weight (RegistrationOptions::code_prior_stages; default: the
// template's rule).
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/match/path_geodesic.hpp>
#include <baresa/eval/model_floor.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/makehuman.hpp>
#include <baresa/synth/pose_sampler.hpp>
#include <baresa/varifold/varifold.hpp>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "bench_main.hpp"
#include "dense_time_unit.hpp"

using namespace baresa;
using baresa::bench::cpu_name;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
constexpr double kDeg = M_PI / 180.0;


// Turn about the vertical (+Y): the scan's heading.
Eigen::Matrix3d ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }

// Turn about the vertical (model frame +Y) of a rotation, radians in (-π, π].
double yaw(const Eigen::Matrix3d& M) { return std::atan2(M(0, 2), M(2, 2)); }

// Degrees the registered body (scan frame) is turned about the vertical from the truth: the yaw
// of the rotation that best maps its vertices onto the truth's (Kabsch). Measured on the bodies,
// not on the scan-to-model transforms: the pose basis can turn the body itself (a root rotation),
// so a transform 20° from the floor's may carry a body that faces the right way.
double body_heading_error(const Vertices& registered, const Vertices& truth) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  eval::kabsch(registered, truth, &R, &t);
  return std::abs(yaw(R)) / kDeg;
}

int run(int argc, char** argv) {
  std::string model_dir, dump;
  int scans = 20, first = 0, starts = -1, max_stages = 0, bank = -1, decide_stage = -1, fits = -1, pose_fit = -1, decide_sigma_mm = 0;
  double pose_fit_prior = -1;
  bool one_frame = false, pose_rank_only = false;
  long long seed = 7001;
  std::string json_path;
  int holes = 3;  // holes cut per scan (0 with --partial)
  bool refine = true, truth_start = true, partial = false, floor_only = false, truth_only = false;
  bool prior_fixed = false;    // --prior-fixed: the code prior at its full weight in every stage
  bool retry = true;           // --no-retry: no second finish from the runner-up (retry_unexplained)
  bool prior_follows = false;  // --prior-follows: its weight following the stages' data weight
  double lambda_scale = 1.0, prior_weight = -1.0, kappa_min = 0.0;
  std::string poses = "sampler";
  ScanViewMode view = ScanViewMode::Auto;  // --view: how registration reads the scans
  int pose_prefix = 0;  // --floor-only: the floor of the model cut to its first N pose vectors
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return bench::option_value(argc, argv, i); };
    if (a == "--model") model_dir = next();
    else if (a == "--scans") scans = static_cast<int>(bench::parse_int(next(), "--scans", 1));
    else if (a == "--first") first = static_cast<int>(bench::parse_int(next(), "--first", 0));
    else if (a == "--seed") seed = bench::parse_int(next(), "--seed", 0);
    else if (a == "--starts") starts = static_cast<int>(bench::parse_int(next(), "--starts", 0));
    else if (a == "--bank") bank = static_cast<int>(bench::parse_int(next(), "--bank", 1));
    else if (a == "--fits") fits = static_cast<int>(bench::parse_int(next(), "--fits", 1));
    else if (a == "--one-frame") one_frame = true;
    else if (a == "--pose-rank-only") pose_rank_only = true;
    else if (a == "--decide-sigma") decide_sigma_mm = static_cast<int>(bench::parse_int(next(), "--decide-sigma", 1));
    else if (a == "--pose-fit") pose_fit = static_cast<int>(bench::parse_int(next(), "--pose-fit", 0));
    else if (a == "--pose-fit-prior") pose_fit_prior = bench::parse_int(next(), "--pose-fit-prior", 0) * 1e-6;
    else if (a == "--decide-stage") decide_stage = static_cast<int>(bench::parse_int(next(), "--decide-stage", 0));
    else if (a == "--no-refine") refine = false;
    else if (a == "--floor-only") floor_only = true;
    else if (a == "--pose-prefix") pose_prefix = static_cast<int>(bench::parse_int(next(), "--pose-prefix", 1));
    else if (a == "--poses") {
      poses = next();
      if (poses != "sampler" && poses != "test") throw UsageError("--poses must be sampler or test, got '" + poses + "'");
    }
    else if (a == "--dump") dump = next();
    else if (a == "--json") json_path = next();
    else if (a == "--no-truth-start") truth_start = false;
    else if (a == "--no-retry") retry = false;
    else if (a == "--truth-only") truth_only = true, truth_start = false;
    else if (a == "--prior") prior_weight = bench::parse_int(next(), "--prior", 0) * 1e-3;
    else if (a == "--prior-fixed") prior_fixed = true;
    else if (a == "--prior-follows") prior_follows = true;
    else if (a == "--kappa-min") kappa_min = bench::parse_positive(next(), "--kappa-min");
    else if (a == "--lambda-scale") lambda_scale = bench::parse_positive(next(), "--lambda-scale");
    else if (a == "--partial") partial = true;
    else if (a == "--view") view = scan_view_mode_from_string(next());
    else if (a == "--holes") holes = static_cast<int>(bench::parse_int(next(), "--holes", 0));
    else if (a == "--max-stages") max_stages = static_cast<int>(bench::parse_int(next(), "--max-stages", 1));
    else
      throw UsageError("usage: unseen_pose_bench --model DIR [--scans K] [--first I] [--seed S] [--starts K] [--bank N] [--fits N] [--decide-sigma MM] [--pose-fit ITERATIONS] [--pose-fit-prior MICRO] [--one-frame] [--pose-rank-only] "
                       "[--decide-stage K] [--no-retry] [--truth-only] [--lambda-scale X] [--kappa-min K] [--prior MILLI] [--prior-fixed|--prior-follows] "
                       "[--no-refine] [--no-truth-start] [--max-stages K] [--partial] [--view auto|whole|single] [--holes K] [--poses sampler|test] "
                       "[--floor-only [--pose-prefix N]] [--json FILE] [--dump DIR]");
  }
  if (model_dir.empty()) throw UsageError("--model DIR is required (a model trained on the shared MakeHuman data)");
  const std::string mh = bench::makehuman_dir();
  set_progress_enabled(std::getenv("BENCH_PROGRESS") != nullptr);
  const synth::BodySource source = synth::open_body(mh, false);
  const LatentModel model = [&] {
    LatentModel m = LatentModel::load(model_dir);
    if (pose_prefix <= 0) return m;
    if (!floor_only) throw UsageError("--pose-prefix needs --floor-only");
    if (pose_prefix > m.pose_dims())
      throw UsageError("--pose-prefix " + std::to_string(pose_prefix) + ": the model has " + std::to_string(m.pose_dims()) +
                       " pose dimensions");
    return LatentModel(m.template_mesh(), m.pose_basis().leftCols(pose_prefix), m.shape_basis(), m.metric());
  }();
  // A model on the low-resolution template is compared with the truth carried to it.
  std::optional<synth::SurfaceBinding> to_model;
  if (model.num_vertices() != source.model.rest.V.rows())
    to_model = synth::load_makehuman_binding(mh, "template_low", source.model.rest.F.rows());
  if (to_model && to_model->faces.size() != model.num_vertices())
    throw InputError(model_dir + ": the template is neither the shared template nor template_low");

  RegistrationOptions ro = default_registration_options(model);
  if (starts >= 0) {
    ro.starts = starts;
    ro.single_view_starts = std::max(1, starts);
  }
  if (bank >= 0) ro.search_bank = bank;
  if (fits >= 0) ro.search_fits = fits;
  if (pose_fit >= 0) ro.search_pose_iterations = pose_fit;
  if (decide_sigma_mm > 0) ro.decide_sigma = 1e-3 * decide_sigma_mm;
  if (one_frame) ro.search_both_frames = false;
  if (pose_rank_only) ro.search_pose_start = false;
  if (pose_fit_prior >= 0) ro.search_pose_prior = pose_fit_prior;
  if (decide_stage >= 0) ro.decide_stage = decide_stage;
  ro.retry_unexplained = retry;
  // --max-stages K: the schedule's first K stages only (the last kept takes the varifold), to
  // measure what the finest stages do to a true start.
  if (max_stages > 0 && max_stages < static_cast<int>(ro.schedule.stages.size())) {
    ro.schedule.stages.resize(static_cast<std::size_t>(max_stages));
    ro.schedule.stages.back().kernel = OrientationKernel::Varifold;
    ro.schedule.name += " (first " + std::to_string(max_stages) + " stages)";
  }
  // --lambda-scale X: every stage's data weight times X (what the path energy's pull costs).
  for (auto& st : ro.schedule.stages) st.lambda *= lambda_scale;
  // --kappa-min K: every stage's data weight at least K times the model's energy scale (the
  // early stages' pull of the path energy towards the template).
  if (kappa_min > 0)
    for (auto& st : ro.schedule.stages) st.lambda = std::max(st.lambda, kappa_min * model.energy_scale);
  if (prior_weight >= 0) ro.code_prior_weight = prior_weight;
  if (prior_fixed) ro.code_prior_stages = CodePriorStages::Full;
  if (prior_follows) ro.code_prior_stages = CodePriorStages::FollowData;
  ro.refine = refine;
  ro.view = view;
  ro.progress = std::getenv("BENCH_PROGRESS") != nullptr;
  const LatentContext context = make_latent_context(model, ro.h2_compute);
  auto param = model.parametrization();

  const std::vector<std::string> topologies = {"alt/male_generic", "alt/female_generic", "alt/male_muscle_13290",
                                               "alt/female_muscle_13442"};
  const double floor_y = source.model.rest.V.col(1).minCoeff();
  DeterministicRandom rng(static_cast<std::uint64_t>(seed));
  const synth::PoseSampler sampler = synth::PoseSampler::open(mh);
  std::vector<synth::Motion> test_motions;
  if (poses == "test")
    for (const auto& m : source.motion_selection("test")) test_motions.push_back(source.motion(m, 60.0));
  struct Row {
    double floor, latent, refined, heading, seconds, dense;
    bool truth_worse;
    double truth_start;  // latent error from the truth's projection as the only start (NaN: not run)
    double margin;       // the runner-up's relative objective margin (NaN: none)
    bool warned;
    double unexplained;  // the fraction of the scan farther than unexplained_distance from the body
  };
  std::vector<Row> sums;
  nlohmann::json rows = nlohmann::json::array();
  for (int s = 0; s < first + scans; ++s) {
    // Every scan draws the same numbers whether or not the earlier ones are registered.
    const Eigen::VectorXd shape = synth::sample_shape(rng, source.model.num_shapes());
    std::string what;
    synth::Pose pose;
    if (poses == "test") {
      const synth::Motion& mo = test_motions[s % test_motions.size()];
      const int frame = static_cast<int>(rng.below(static_cast<std::uint64_t>(mo.num_frames())));
      pose = mo.frames[frame];
      what = mo.name + " frame " + std::to_string(frame);
    }
    const double heading = 2 * M_PI * rng.uniform();
    const Eigen::Vector3d offset(3.0 * rng.uniform() - 1.5, 0.0, 3.0 * rng.uniform() - 1.5);
    if (s < first) continue;
    if (poses == "sampler") {
      synth::SampledPose sp = sampler.sample(synth::pose_stream(static_cast<std::uint64_t>(seed), static_cast<std::uint64_t>(s)));
      pose = std::move(sp.pose);
      what = sp.description;
    }
    Mesh body = synth::pose_body(source.model, shape, pose).mesh;
    body.V.col(1).array() += floor_y - body.V.col(1).minCoeff();  // stood on the floor
    const Eigen::Matrix3d H = ry(heading);
    body.V = (body.V * H.transpose()).rowwise() + offset.transpose();
    const Mesh truth = to_model ? Mesh{to_model->apply(body.V, body.F), to_model->output_faces} : body;
    if (floor_only) {
      const eval::ModelFloor fl = eval::model_floor(model, truth.V);
      sums.push_back({fl.mean_error, 0, 0, 0, 0, 0, false});
      rows.push_back({{"scan", s}, {"pose", what}, {"floor", fl.mean_error}});
      std::fprintf(stderr, "scan %2d %-60s: floor %5.2f mm\n", s, what.c_str(), 1e3 * fl.mean_error);
      continue;
    }

    const std::string topology = topologies[s % topologies.size()];
    ScanOptions so;
    so.voxel = 0.015;
    so.noise = 0.002;
    so.holes = partial ? 0 : holes;
    so.seed = 500 + s;
    // --partial: what one camera in front (+Z) sees of the turned body, no holes cut.
    so.partial = partial;
    so.cameras = 1;
    const synth::SurfaceBinding binding = synth::load_makehuman_binding(mh, topology, body.F.rows());
    const Mesh surface{binding.apply(body.V, body.F), binding.output_faces};
    const Mesh scan = scan_meshed_surface(surface, binding.faces, binding.bary, so).mesh;
    if (!dump.empty()) {
      write_mesh(dump + "/scan_" + std::to_string(s) + ".ply", scan);
      write_mesh(dump + "/truth_" + std::to_string(s) + ".obj", truth);
    }

    // The unit of time (dense_time_unit.hpp).
    const double dense_seconds = bench::dense_unit_seconds(model.template_mesh(), scan);

    const eval::ModelFloor fl = eval::model_floor(model, truth.V);

    auto t = Clock::now();
    // --truth-only: the registration is the truth-start run (no search): the objective's verdict.
    RegistrationOptions main_options = ro;
    if (truth_only) {
      BasinCandidate tc;
      tc.label = "truth's projection";
      tc.code = fl.code;
      tc.scan_to_model.rotation = fl.rotation;
      tc.scan_to_model.translation = fl.translation;
      main_options.starts = 0;
      main_options.offered_starts = {tc};
    }
    const RegistrationResult r = register_scan(model, scan, main_options, &context);
    const double seconds = since(t);
    const Mesh reg = r.registered_in_scan_frame();
    if (!dump.empty()) {
      write_mesh(dump + "/registered_" + std::to_string(s) + ".obj", reg);
      write_mesh(dump + "/floor_" + std::to_string(s) + ".obj",
                 Mesh{((model.decode(fl.code).rowwise() - fl.translation.transpose()) * fl.rotation), model.faces()});
    }
    const Eigen::VectorXd verr = (reg.V - truth.V).rowwise().norm();
    const FitMetrics lf = fit_metrics(reg, scan);
    double refined_err = std::numeric_limits<double>::quiet_NaN(), refined_chamfer = refined_err;
    if (r.refinement) {
      const Mesh rm = r.refined_in_scan_frame();
      refined_err = (rm.V - truth.V).rowwise().norm().mean();
      refined_chamfer = fit_metrics(rm, scan).chamfer;
    }
    const double heading_error = body_heading_error(reg.V, truth.V);

    // The truth's objective under the last latent stage: the scan in the floor's frame, the
    // latent geodesic from the template to the floor's code (N of that stage).
    const RegistrationStage& last = r.stages.back();
    const Mesh scan_f{(scan.V * fl.rotation.transpose()).rowwise() + fl.translation.transpose(), scan.F};
    StageSetup ts;
    ts.stage = last.stage;
    ts.sigma = last.sigma;
    ts.sum_method = last.sum_method;
    ts.compute = ro.varifold_compute;
    ts.faces = model.faces();
    const auto kernel = std::make_shared<const VarifoldKernel>(stage_varifold_options(ts));
    const auto target = std::shared_ptr<const VarifoldKernel::Target>(kernel->prepare_target(scan_f));
    // A single-view scan is compared with the faces its camera sees of the floor's body, as
    // the registration compares it.
    const Vertices floor_body = model.decode(fl.code);
    const Faces truth_faces =
        r.single_view ? faces_seen_by_view(Mesh{floor_body, model.faces()}, fl.rotation * r.view.toward) : model.faces();
    const double truth_data = normalised_distance_term(kernel, target, truth_faces)(floor_body, nullptr);
    // The camera's true direction (scan frame: in front, +Z, raised by the scan's elevation)
    // against the one the registration read from the scan's area vector.
    const double el = so.camera_elevation_deg * kDeg;
    const Eigen::Vector3d true_toward(0.0, std::sin(el), std::cos(el));
    const double view_error_deg = r.single_view ? std::acos(std::clamp(true_toward.dot(r.view.toward), -1.0, 1.0)) / kDeg : 0.0;
    const double truth_data_true_view =
        r.single_view ? normalised_distance_term(kernel, target, faces_seen_by_view(Mesh{floor_body, model.faces()},
                                                                                     fl.rotation * true_toward))(floor_body, nullptr)
                      : truth_data;
    // The search's decision seen from the truth: the floor's body at the floor's placement scored
    // as the search scores its pairs (D/<T,T> at its σ, clustered sums with cells of σ/4, the
    // compared faces as above), against the candidates it fitted (their heading and translation
    // optimised, so the truth's figure is an upper bound of what its pair would fit to).
    double truth_coarse = std::numeric_limits<double>::quiet_NaN();
    int truth_coarse_rank = -1;  // candidates of the search that scored lower than the truth
    if (!r.search.candidates.empty()) {
      BasinSearchOptions bo;
      bo.sigma = r.search.sigma;
      bo.compute = ro.varifold_compute;
      const auto ckernel = std::make_shared<const VarifoldKernel>(search_kernel_options(bo));
      const auto ctarget = std::shared_ptr<const VarifoldKernel::Target>(ckernel->prepare_target(scan_f));
      truth_coarse = normalised_distance_term(ckernel, ctarget, truth_faces)(floor_body, nullptr);
      truth_coarse_rank = 0;
      for (const BasinCandidate& c : r.search.candidates) truth_coarse_rank += c.fitted < truth_coarse;
    }
    GeodesicOptions go;
    go.points = {last.stage.points};
    go.progress = false;
    go.point_preconditioner = context.preconditioner;
    go.lbfgs.max_iterations = 100;
    const GeodesicResult geo = geodesic(context.metric, param, Eigen::VectorXd::Zero(model.code_size()), fl.code, go);
    // With a code prior, its term at the floor's code as the registration charged it (the
    // weight it ran with).
    const std::optional<CodePrior> prior = code_prior(model);
    const double truth_prior =
        prior && r.code_prior_weight > 0 ? code_prior_mu(model, r.code_prior_weight) * prior->value(fl.code) : 0.0;
    const double truth_objective = geo.energy + last.stage.lambda * truth_data + truth_prior;
    const bool truth_worse = truth_objective > last.objective;

    // The truth's projection offered as the only start (code and frame of the floor): where the
    // result drifts from it, the objective prefers another body.
    double truth_start_err = std::numeric_limits<double>::quiet_NaN(), truth_start_objective = truth_start_err;
    double truth_start_heading = truth_start_err, truth_start_seconds = 0.0;
    if (truth_start) {
      RegistrationOptions to = ro;
      to.starts = 0;
      to.refine = false;
      BasinCandidate tc;
      tc.label = "truth's projection";
      tc.code = fl.code;
      tc.scan_to_model.rotation = fl.rotation;
      tc.scan_to_model.translation = fl.translation;
      to.offered_starts = {tc};
      t = Clock::now();
      const RegistrationResult tr = register_scan(model, scan, to, &context);
      truth_start_seconds = since(t);
      truth_start_err = (tr.registered_in_scan_frame().V - truth.V).rowwise().norm().mean();
      truth_start_objective = tr.stages.back().objective;
      truth_start_heading = body_heading_error(tr.registered_in_scan_frame().V, truth.V);
    }
    const double margin = r.runner_up ? r.runner_up->margin : std::numeric_limits<double>::quiet_NaN();
    nlohmann::json runner_up = nullptr;
    if (r.runner_up)
      runner_up = {{"start", r.runner_up->label}, {"heading_difference_deg", r.runner_up->heading_difference},
                   {"code_distance", r.runner_up->code_distance}, {"objective", r.runner_up->objective},
                   {"margin", r.runner_up->margin}, {"sigma", r.runner_up->sigma}};

    sums.push_back({fl.mean_error, verr.mean(), refined_err, heading_error, seconds, dense_seconds, truth_worse,
                    truth_start_err, margin, !r.warnings.empty(), r.unexplained.fraction});
    nlohmann::json starts_json = nlohmann::json::array();
    for (const auto& st : r.starts) starts_json.push_back({{"start", st.label}, {"ranking", st.ranking}, {"objective", st.objective}});
    rows.push_back({{"scan", s}, {"pose", what}, {"heading_deg", heading / kDeg}, {"topology", topology},
                    {"scan_faces", scan.F.rows()}, {"openness", r.view.openness}, {"single_view", r.single_view},
                    {"view_error_deg", view_error_deg}, {"truth_data_true_view", truth_data_true_view},
                    {"floor", fl.mean_error}, {"latent", verr.mean()},
                    {"latent_max", verr.maxCoeff()}, {"latent_chamfer", lf.chamfer},
                    {"latent_truth_chamfer", fit_metrics(reg, truth).chamfer},
                    {"refined", r.refinement ? nlohmann::json(refined_err) : nlohmann::json(nullptr)},
                    {"refined_chamfer", r.refinement ? nlohmann::json(refined_chamfer) : nlohmann::json(nullptr)},
                    {"heading_error_deg", heading_error}, {"seconds", seconds},
                    {"refine_seconds", r.refinement ? r.refinement->seconds : 0.0},
                    {"search_seconds", r.search.seconds}, {"alignment_seconds", r.alignment_seconds},
                    {"stage_seconds", [&] {
                       std::vector<double> v;
                       for (const auto& st : r.stages) v.push_back(st.seconds);
                       return v;
                     }()},
                    {"start_reason", r.start_reason},
                    {"dense_distance_seconds", dense_seconds}, {"start", r.start_label}, {"starts", starts_json},
                    {"objective_reached", last.objective}, {"objective_truth", truth_objective},
                    {"truth_energy", geo.energy}, {"truth_data", truth_data}, {"truth_prior", truth_prior},
                    {"reached_energy", last.energy}, {"reached_data", last.end_data}, {"last_lambda", last.stage.lambda},
                    {"truth_coarse", truth_coarse}, {"truth_coarse_rank", truth_coarse_rank},
                    {"search_headings", r.search.headings},
                    {"search_candidates", [&] {
                       // Each fitted pair against the truth's projection: its rotation's angle from the
                       // floor's and its pose code's distance from the floor's pose part.
                       nlohmann::json v = nlohmann::json::array();
                       const int n = model.pose_dims();
                       for (const BasinCandidate& c : r.search.candidates) {
                         const Eigen::AngleAxisd d(c.scan_to_model.rotation * fl.rotation.transpose());
                         v.push_back({{"label", c.label}, {"heading_deg", c.heading_degrees}, {"coarse", c.coarse},
                                      {"rigid_fitted", c.rigid_fitted}, {"fitted", c.fitted},
                                      {"rotation_from_truth_deg", d.angle() / kDeg},
                                      {"pose_distance", (c.code.head(n) - fl.code.head(n)).norm()}});
                       }
                       return v;
                     }()},
                    {"search_best_coarse", r.search.candidates.empty() ? nlohmann::json(nullptr)
                                                                       : nlohmann::json(r.search.candidates.front().fitted)},
                    {"truth_start", truth_start ? nlohmann::json(truth_start_err) : nlohmann::json(nullptr)},
                    {"truth_start_objective", truth_start ? nlohmann::json(truth_start_objective) : nlohmann::json(nullptr)},
                    {"truth_start_heading_error_deg", truth_start ? nlohmann::json(truth_start_heading) : nlohmann::json(nullptr)},
                    {"truth_start_seconds", truth_start_seconds},
                    {"runner_up", runner_up}, {"warnings", r.warnings},
                    {"unexplained_fraction", r.unexplained.fraction},
                    {"retry", r.retry ? nlohmann::json({{"taken", r.retry->taken}, {"bank", r.retry->bank},
                                                        {"unexplained_fraction", r.retry->unexplained.fraction},
                                                        {"winner_unexplained_fraction", r.retry->winner_unexplained.fraction},
                                                        {"seconds", r.retry->seconds}})
                                      : nlohmann::json(nullptr)},
                    {"refinement_accepted", r.refinement ? nlohmann::json(r.refinement->accepted) : nlohmann::json(nullptr)},
                    {"refinement_reason", r.refinement ? nlohmann::json(r.refinement->reason) : nlohmann::json(nullptr)},
                    {"refinement_strain", r.refinement ? nlohmann::json(r.refinement->strain) : nlohmann::json(nullptr)},
                    {"verdict", truth_worse ? "model/metric defect (the truth scores worse)"
                                            : (verr.mean() > fl.mean_error + 0.008 ? "search defect" : "ok")}});
    std::fprintf(stderr,
                 "scan %2d %-34s heading %5.1f %-24s: floor %5.1f latent %6.1f refined %6.1f mm, heading err %5.1f deg, "
                 "F %.4g vs truth %.4g%s; from the truth %6.1f mm (F %.4g); runner-up margin %.3g, unexplained %.3f%s%s, %5.1f s = %5.1f x dense\n",
                 s, what.c_str(), heading / kDeg, topology.c_str(), 1e3 * fl.mean_error, 1e3 * verr.mean(),
                 1e3 * refined_err, heading_error, last.objective, truth_objective, truth_worse ? " (truth worse)" : "",
                 1e3 * truth_start_err, truth_start_objective, margin, r.unexplained.fraction, r.warnings.empty() ? "" : " (warned)",
                 !r.retry ? "" : (r.retry->taken ? ", retried: the second search taken" : ", retried: the first kept"), seconds,
                 seconds / dense_seconds);
  }
  // The registration targets, each met or not on these scans (NaN entries: not measured).
  double fsum = 0, lsum = 0, rsum = 0, rmax = 0, ssum = 0, dsum = 0, excess = 0, truth_excess = 0;
  int within = 0, worse = 0, heading_wrong = 0, refined_worse = 0, warned = 0, warned_wrong = 0, wrong_unwarned = 0;
  // Failed: latent error more than 20 mm above the floor (a wrong pose or heading, not a fit's
  // imprecision); how many of them the result warns of, and how many warnings are false alarms.
  constexpr double kFailedExcess = 0.020;
  int failed = 0, failed_warned = 0, false_alarms = 0;
  for (const Row& x : sums) {
    fsum += x.floor, lsum += x.latent, rsum += x.refined, rmax = std::max(rmax, x.refined), ssum += x.seconds,
        dsum += x.dense, excess = std::max(excess, x.latent - x.floor);
    if (!std::isnan(x.truth_start)) truth_excess = std::max(truth_excess, x.truth_start - x.floor);
    within += x.latent <= x.floor + 0.005;
    worse += x.truth_worse;
    heading_wrong += x.heading > 10.0;
    refined_worse += refine && x.refined > x.latent + 1e-6;
    warned += x.warned;
    warned_wrong += x.warned && x.heading > 10.0;
    wrong_unwarned += !x.warned && x.heading > 10.0;
    const bool fail = x.latent > x.floor + kFailedExcess;
    failed += fail;
    failed_warned += fail && x.warned;
    false_alarms += !fail && x.warned;
  }
  const double k = static_cast<double>(sums.size());
  if (floor_only) {
    std::vector<double> f;
    for (const Row& x : sums) f.push_back(x.floor);
    std::sort(f.begin(), f.end());
    const double fmax = f.back(), median = f[f.size() / 2];
    nlohmann::json doc = {{"model", model_dir}, {"vertices", model.num_vertices()}, {"pose_dims", model.pose_dims()},
                          {"shape_dims", model.shape_dims()}, {"seed", seed}, {"poses", poses}, {"cpu", cpu_name()},
                          {"scans", rows}, {"mean_floor", fsum / k}, {"median_floor", median},
                          {"max_floor", fmax}};
    if (!json_path.empty()) bench::write_json(json_path, doc);
    std::printf("unseen_pose_bench --floor-only: model %s (%lld vertices, %d + %d dims), poses %s, seed %lld, %d scans: "
                  "floor mean %.2f mm, median %.2f, max %.2f; CPU %s\n",
                  model_dir.c_str(), static_cast<long long>(model.num_vertices()), model.pose_dims(), model.shape_dims(),
                  poses.c_str(), seed, static_cast<int>(k), 1e3 * fsum / k, 1e3 * median, 1e3 * fmax,
                  cpu_name().c_str());
    return 0;
  }
  auto verdict = [](bool met) { return met ? "met" : "unmet"; };
  nlohmann::json targets = {
      {"floor_mean_le_3mm", verdict(fsum / k <= 0.003)},
      {"latent_le_floor_plus_5mm_every_scan", verdict(within == static_cast<int>(k))},
      {"heading_within_10deg_every_scan", verdict(heading_wrong == 0)},
      {"truth_start_within_floor_plus_3mm_every_scan",
       truth_start ? nlohmann::json(verdict(truth_excess <= 0.003)) : nlohmann::json(nullptr)},
      {"refined_le_latent_every_scan", refine ? nlohmann::json(verdict(refined_worse == 0)) : nlohmann::json(nullptr)},
      {"refined_mean_le_6mm_none_above_10mm",
       refine ? nlohmann::json(verdict(rsum / k <= 0.006 && rmax <= 0.010)) : nlohmann::json(nullptr)}};
  nlohmann::json doc = {{"model", model_dir}, {"vertices", model.num_vertices()}, {"pose_dims", model.pose_dims()},
                        {"shape_dims", model.shape_dims()}, {"schedule", ro.schedule.name}, {"seed", seed},
                        {"partial", partial},
                        {"holes", partial ? 0 : holes},
                        {"device", context.device}, {"cpu", cpu_name()}, {"load_average", bench::load_average()},
                        {"scans", rows},
                        {"mean_floor", fsum / k}, {"mean_latent", lsum / k},
                        {"mean_refined", refine ? nlohmann::json(rsum / k) : nlohmann::json(nullptr)},
                        {"max_refined", refine ? nlohmann::json(rmax) : nlohmann::json(nullptr)},
                        {"scans_within_floor_5mm", within}, {"max_latent_minus_floor", excess},
                        {"max_truth_start_minus_floor", truth_start ? nlohmann::json(truth_excess) : nlohmann::json(nullptr)},
                        {"refined_worse_than_latent", refine ? nlohmann::json(refined_worse) : nlohmann::json(nullptr)},
                        {"headings_off_10deg", heading_wrong}, {"truth_scores_worse", worse},
                        {"warned", warned}, {"warned_and_heading_off", warned_wrong},
                        {"heading_off_unwarned", wrong_unwarned}, {"decision_margin", ro.decision_margin},
                        {"failed_20mm_above_floor", failed}, {"failed_warned", failed_warned},
                        {"warned_not_failed", false_alarms}, {"unexplained_distance", ro.unexplained_distance},
                        {"unexplained_warning", ro.unexplained_warning},
                        {"targets", targets},
                        {"seconds_per_scan", ssum / k}, {"dense_distance_seconds", dsum / k}};
  if (!json_path.empty()) bench::write_json(json_path, doc);
  std::printf("unseen_pose_bench: model %s (%lld vertices, %d + %d dims), schedule %s, seed %lld; device %s; CPU %s; "
              "load %s\n",
              model_dir.c_str(), static_cast<long long>(model.num_vertices()), model.pose_dims(), model.shape_dims(),
              ro.schedule.name.c_str(), seed, context.device.c_str(), cpu_name().c_str(),
              bench::load_average().c_str());
  std::printf("  %d scans: floor %.2f mm, latent %.2f mm (%d within floor + 5 mm, worst excess %.1f mm), refined "
              "%.2f mm (max %.1f, worse than latent on %d)\n",
              static_cast<int>(k), 1e3 * fsum / k, 1e3 * lsum / k, within, 1e3 * excess, 1e3 * rsum / k, 1e3 * rmax,
              refined_worse);
  std::printf("  headings off by > 10 deg: %d (warned %d, unwarned %d); warnings %d; truth scores worse than the "
              "result: %d; from the truth's projection: worst excess over the floor %.1f mm\n",
              heading_wrong, warned_wrong, wrong_unwarned, warned, worse, 1e3 * truth_excess);
  std::printf("  failed (latent > floor + 20 mm): %d, warned %d; warnings on the others (false alarms): %d\n", failed,
              failed_warned, false_alarms);
  for (const auto& [name, v] : targets.items())
    std::printf("  target %-46s %s\n", name.c_str(), v.is_null() ? "not measured" : v.get<std::string>().c_str());
  std::printf("  time per scan %.1f s = %.1f x one dense sigma 0.025 distance + gradient (%.3f s)\n", ssum / k,
              ssum / dsum, dsum / k);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return bench::guarded_main("unseen_pose_bench", run, argc, argv); }
