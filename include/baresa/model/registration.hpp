#pragma once
// Latent code retrieval of an unregistered scan T (docs/theory.md §5.3, the paper's Algorithm 1):
//
//   1. pre-alignment: T is moved onto the template q̄ by a rigid (or similarity) motion
//      minimising the kernel distance (match/rigid_alignment.hpp), T' = g T;
//   2. a latent path α_0 = 0 (the template, fixed), α_1 .. α_{N-1} free, minimising
//        E(F(α_0), …, F(α_{N-1})) + λ D_σ(F(α_{N-1}), T') / <T',T'>_σ
//      with L-BFGS through the stages of a Schedule (decreasing σ, increasing λ), each stage
//      starting from the path the last ended with; the code of T is α_{N-1};
//   3. (with alignment) the scan is re-aligned to the registered body F(α_{N-1}), which is
//      closer to it than the template, and the last stage is repeated.
//
// λ weighs the normalised data term, as in match() (schedule.hpp). Its scale must fit the
// model: the path energy of a body grows with the model's metric and bases (a typical training
// body of a 130 + 40 MakeHuman model lies at E ≈ 10⁴, of a small mannequin model at E ≈ 10²),
// while D/<T,T> is dimensionless and falls by at most about 2. The default schedule therefore
// weighs the data term in units of the model's energy scale ε (LatentModel::energy_scale, the
// median |α|² of training codes): λ = κ ε with κ per stage (calibrated_registration_schedule),
// so that F/ε = E/ε + κ D/<T,T> is the same problem for every model. train writes that
// schedule into model.json; a model without one (imported bases) uses the fixed "latent"
// schedule.
//
// Wrong-pose and wrong-heading minima: a global search (registration_search.hpp) ranks a bank
// of bodies (the template and training codes) at a grid of headings about the vertical on
// coarse data, fits the heading continuously for the best pairs, and the first stages run from
// the best `starts` of them; the registration goes on from the one whose objective is lowest
// at the stage `decide_stage` (a finer σ than the search's).
//
// Refinement below the model's floor (refine): from the latent body, a vertex-space H2 match
// (matching.hpp) onto the aligned scan, its path energy measured from the latent body; the
// code stays the latent fit.
//
// The registered mesh
// F(α_{N-1}) lives in the model's frame; registered_in_scan_frame() maps it back onto T by
// g⁻¹. The scan may have any connectivity, resolution, noise and holes.
#include <baresa/core/mesh.hpp>
#include <baresa/match/rigid_alignment.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/match/stage.hpp>
#include <baresa/model/code_prior.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration_search.hpp>
#include <baresa/model/unexplained_scan.hpp>
#include <baresa/scan/scan_view.hpp>
#include <optional>
#include <string>
#include <vector>

namespace baresa {

enum class PreAlignment { None, Rigid, Similarity };
const char* to_string(PreAlignment a);
// "none" | "rigid" | "similarity"; throws UsageError otherwise.
PreAlignment pre_alignment_from_string(const std::string& name);
// How the scan covers the body: all around (Whole), from one camera (Single), or decided from
// the scan's openness (Auto, scan/scan_view.hpp).
enum class ScanViewMode { Auto, Whole, Single };
const char* to_string(ScanViewMode m);
// "auto" | "whole" | "single"; throws UsageError otherwise.
ScanViewMode scan_view_mode_from_string(const std::string& name);

// The model's default registration schedule: the calibrated one model.json carries, else one
// calibrated to its energy scale, else the fixed built-in "latent".
Schedule registration_schedule(const LatentModel& model);
// The default schedule for a model of energy scale ε and template mean edge length h (0:
// unknown): varifold 0.4 -> 0.2 m, current 0.1 -> 0.05 m, varifold 0.025 m, λ = κ ε, the
// stages narrower than 1.4 h dropped (the last one kept becomes varifold).
Schedule calibrated_registration_schedule(double energy_scale, double edge_length = 0.0);
// The code prior's weight μ / ε for a template of mean edge length h (metres): 0.03 for a fine
// template (h ≤ 2 cm, e.g. the 13,380-vertex MakeHuman body, 1.05 cm), 0.1 for a coarse one
// (the 1,558-vertex MakeHuman body, 3.1 cm). Measured on bench/unseen_pose_bench
// (docs/registration.md): on the fine 300 + 40 model 0.03 gave a mean latent error of 19.3 mm
// over 10 scans against 29.2 at 0.1 and 23.5 at 0.01; on the coarse one 0.1 gave 22.1 mm over 20
// scans against 27.6 at 0.03. On a coarse template the data term cannot follow the scan's
// surface, and the prior keeps the body from sliding along it; on a fine one the prior's pull
// towards the training codes costs more on poses they do not contain than it saves.
double calibrated_code_prior_weight(double edge_length);
// The code prior's weight in stage s of the schedule: Full, μ in every stage; FollowData,
// μ λ_s / λ_last (the coarse stages weigh the data 10-30 times less than the last, and a prior at
// full weight there outweighs the data and pulls even a start at the truth's projection towards
// the training codes' mean). Measured (docs/registration.md): following the data helps a coarse
// template (the 1,558-vertex MakeHuman body: unseen-pose bench 22.1 -> 16.0 mm) and costs a fine
// one four basins (13,380 vertices: 8.4 -> 18.0 mm over 20 scans), so calibrated_code_prior_stages
// gives FollowData for a mean edge above 2 cm and Full otherwise.
enum class CodePriorStages { Auto, Full, FollowData };
const char* to_string(CodePriorStages s);
CodePriorStages calibrated_code_prior_stages(double edge_length);
// The global search's bank size for a template of mean edge length h (metres): 64 bodies for a
// fine template (h ≤ 2 cm), 24 for a coarse one. Measured on bench/unseen_pose_bench, 20 scans
// each (docs/registration.md): on the full-size 300 + 40 model 64 bodies gave a mean latent
// error of 8.4 mm against 11.6 with 24; on the low-resolution one 24 gave 20.8 mm against 23.2
// with 64 (two scans lost to a training body that ranks well at σ 0.2 m and ends in another
// basin), and the evaluation's unseen poses on that template 37.1 mm (24) against 62.9 (64).
int calibrated_search_bank(double edge_length);

// The starts kept for a single-view scan on a template of mean edge h (metres): 6 on a coarse
// template (h > 2 cm), whose 24-body bank ranks the truth's basin lower among one side's pairs,
// 3 (as a whole scan) on a fine one. Measured on bench/unseen_pose_bench --partial, 10 scans
// each (docs/registration.md "Single-view scans"): low-resolution recipe model 126.1 → 77.4 mm
// (seed 7001) and 137.7 → 107.3 mm (seed 9001), no scan worse; full-size recipe model 110.7 →
// 111.8 mm (one scan 41.4 → 52.5, the others unchanged) at 62 → 100 s per scan.
int calibrated_single_view_starts(double edge_length);
// The bank of the retry's search (RegistrationOptions::retry_unexplained) on a template of mean
// edge h (metres): 64 bodies on a coarse template (h > 2 cm; its first search has 24), none on
// a fine one (0: no retry). Measured on bench/unseen_pose_bench (docs/registration.md): on the
// low-resolution recipe model the six warned all-round scans of two seeds were searched again
// with 64 bodies (two then explained, 46.9 and 24.8 mm from the truth against 109.2 and 234.1)
// and with 256 (one explained, at 47.8 mm), and three of ten warned one-camera scans were
// explained by it (116.2 → 60.9, 167.3 → 59.2, 189.7 → 84.9 mm); on the full-size one, whose
// first search has 64, the six warned scans searched again with 128 bodies: none explained, at
// 67–201 s more each.
int calibrated_retry_bank(double edge_length);
// The model's own weight: the one its model.json stores (registration.code_prior_weight, which
// train writes; 0 turns the prior off), else the rule above for its template.
double default_code_prior_weight(const LatentModel& model);
// The code prior's coefficient in F for weight w: μ = w ε (ε the model's energy scale; 1
// without one).
double code_prior_mu(const LatentModel& model, double weight);

// The vertex refinement's elastic metric (registration.cpp: the measurement behind it).
H2Parameters refinement_metric();

struct RegistrationOptions {
  // Empty (no stages): the model's registration_schedule().
  Schedule schedule;
  int points = 5;  // N of the last stage (earlier stages use min(stage.points, N))
  PreAlignment alignment = PreAlignment::Rigid;
  RigidAlignmentOptions alignment_options;
  // After the schedule, re-align the scan to the registered body and repeat the last stage.
  bool refine_alignment = true;
  double refine_sigma = 0.0;  // metres; 0: the last stage's σ
  int refine_iterations = 40;
  ComputeOptions varifold_compute;
  ComputeOptions h2_compute{Backend::OpenCL, Precision::Float64, ""};
  // Truncated varifold sums in the stages whose cutoff 4σ is below a quarter of the scan's
  // bounding-box diagonal (there they skip most pairs; at large σ they would not).
  bool truncate = true;
  // Not Auto: every stage's sum method (e.g. Dense, to measure what the defaults save).
  SumMethod sum_method = SumMethod::Auto;
  // The global search: `search_bank` bodies (the template and start codes by farthest-point
  // sampling; 0: calibrated_search_bank of the template's mean edge) at `search_headings` headings about the vertical (upright scans aligned rigidly;
  // otherwise the pre-alignment's heading only), ranked by D/<T,T> at `search_sigma` (varifold,
  // clustered); the best `search_fits` distinct pairs get `start_iterations` L-BFGS iterations
  // of a heading and translation fit. The best `starts` run the stages 0..decide_stage each,
  // and the registration goes on from the lowest objective there. starts = 0: no search (the
  // template at the pre-alignment's heading).
  // search_bank 0: the template's own (calibrated_search_bank).
  int search_bank = 0;
  int search_headings = 12;
  double search_sigma = 0.2;
  int search_fits = 8;
  // The search's joint fit of each fitted pair's pose code and motion at search_sigma
  // (BasinSearchOptions::pose_fit_iterations, pose_fit_prior; 0 iterations: none), for scans
  // all round only: a bank body in the right basin but another pose scores like a wrong one
  // until its pose is fitted (docs/registration.md "Wrong poses and headings: the global search", step 8).
  int search_pose_iterations = 30;
  double search_pose_prior = 1e-4;
  bool search_pose_start = true;  // BasinSearchOptions::pose_fit_start
  // A scan that fails the longest-extent test (not upright: a sitting or bent body is as wide
  // or deep as it is tall) is searched both in the rigid pre-alignment's frame (the cube's
  // rotations) and upright at every heading, the two searches' pairs ranked together.
  bool search_both_frames = true;
  int starts = 3;
  // The starts of a single-view scan (with starts > 0; 0: calibrated_single_view_starts of the
  // template's mean edge): one side of a body at the search's σ says less of its pose than the
  // whole, and the truth's basin can rank lower among the search's pairs.
  int single_view_starts = 0;
  int start_iterations = 15;
  // Decisions where they can be seen: the kept starts (the best `starts`, each also facing the
  // other way: up to 2 × starts) run the stages 0..decide_stage, are then
  // thinned to the best of each heading half-plane (the leader and the best start facing more
  // than 90° away from it, the body's back view when the search kept none), and those two run
  // on until the first stage with σ <= decide_sigma (metres; the last stage when none is that
  // narrow). There the lowest objective wins and the other is the runner-up: a side-bent body
  // and its back view score alike at σ = 0.2 m, not at 0.05 m.
  int decide_stage = 1;
  double decide_sigma = 0.05;
  // Winner and runner-up closer than this relative objective margin, (F_runner − F_winner) /
  // F_winner, at the deciding stage: the result carries a warning that the heading or pose may
  // be wrong (calibrated on bench/unseen_pose_bench: docs/registration.md).
  double decision_margin = 0.05;
  // Starts offered besides the search's (a known code and frame, e.g. a previous registration):
  // each runs the trials like a kept start. With starts = 0 they are the only starts.
  std::vector<BasinCandidate> offered_starts;
  // After the latent fit, a vertex-space match from the latent body onto the scan (the code
  // stays the latent fit). Empty refine_schedule: refinement_schedule(schedule).
  bool refine = false;
  Schedule refine_schedule;
  // The refinement's metric: stiff and elastic (strain and bending charged, refinement_metric()),
  // not the model's, under which sliding along the surface is nearly free. The refined body is
  // kept only when it lowers the data term and its RMS strain from the latent body is at most
  // refine_max_strain; otherwise refined.obj is the latent body.
  H2Parameters refine_metric = refinement_metric();
  double refine_max_strain = 0.05;
  // Precondition each stage by the data term's curvature as well as the metric's
  // (latent_data_preconditioner); false: the metric's alone.
  bool data_preconditioner = true;
  // A Gaussian prior over the codes of the model's training frames (model/code_prior.hpp) in
  // every stage's objective, F = E + λ D/<T,T> + μ C(α_{N-1}), with μ = code_prior_weight × ε
  // (the model's energy scale; 1 without one). 0, or a model without start codes: none.
  // Negative: the model's own (default_code_prior_weight), as default_registration_options sets.
  double code_prior_weight = -1.0;
  // The prior's weight through the stages (CodePriorStages): Auto, the template's rule
  // (calibrated_code_prior_stages).
  CodePriorStages code_prior_stages = CodePriorStages::Auto;
  // Single-view scans (scan/scan_view.hpp): the scan holds one side of the body, so a data term
  // over the whole body charges the side the camera did not see, and a body that hides mass
  // (turned, flattened, folded) scores below the truth (measured: docs/registration.md). For
  // such a scan the search and every stage compare it with the faces of the body that its
  // camera sees (the camera's direction read from the scan's rim, scan_view, turned with the
  // scan by each start's motion; the faces re-chosen every kSingleViewRound L-BFGS
  // iterations), and the vertex refinement is skipped (it would charge the unseen side).
  // Auto: single when the scan's openness is at least single_view_openness.
  ScanViewMode view = ScanViewMode::Auto;
  double single_view_openness = 0.25;
  // The unexplained-scan check (model/unexplained_scan.hpp): the fraction of the scan's area
  // farther than unexplained_distance (metres, model frame) from the registered body; above
  // unexplained_warning the result carries a warning. A wrong pose or heading leaves a limb or
  // more of the scan that far from the body, a right one none of it (calibrated on the
  // unseen-pose bench, docs/registration.md "Wrong poses and headings: the global search").
  double unexplained_distance = 0.10;
  double unexplained_warning = 0.005;
  // A latent body that leaves more than unexplained_warning of the scan unexplained is a wrong
  // pose or heading (none of the right ones measured did): then the global search runs again
  // with a bank of `retry_bank` bodies (0: calibrated_retry_bank of the template's mean edge,
  // which is none on a fine template), and its registration is the result when its body leaves
  // at most unexplained_warning of the scan unexplained (RegistrationResult::retry;
  // docs/registration.md). Otherwise the first stays: between two bodies that both leave a limb
  // unexplained the fraction does not say which is nearer the truth. No retry without a search
  // (starts = 0) or when the retry's bank is not larger than the first search's.
  bool retry_unexplained = true;
  int retry_bank = 0;
  bool progress = true;
  std::string label = "register";
};

// Whether a scan read as `view` is compared as one camera's view under `options` (view Single,
// or Auto and openness >= single_view_openness): the one decision register_scan and
// register_sequence take.
bool compared_as_single_view(const ScanView& view, const RegistrationOptions& options);

// The L-BFGS iterations a single-view comparison runs before its seen faces are chosen again
// from the body as it is then (each round a smooth problem; a face charged as seen after it has
// turned away pulls the wrong way).
constexpr int kSingleViewRound = 10;

// The option ranges register_scan and register_batch refuse before any work, as an InputError
// "registration: NAME must be ..., got V" (core/option_range.hpp): points 2..100,
// single_view_starts 0..32, retry_bank 0..4096, search_pose_iterations 0..1000,
// search_pose_prior >= 0 (finite), single_view_openness in (0, 1],
// unexplained_distance in (0, 1] m, unexplained_warning in (0, 1].
void check_registration_options(const RegistrationOptions& options);

// Options with the model's schedule (what register, interpolate, transfer, extrapolate and
// Python use unless a schedule is given).
RegistrationOptions default_registration_options(const LatentModel& model);

using RegistrationStage = StageReport;  // match/stage.hpp

// The vertex-space refinement's schedule after a latent schedule: from the latent body, current
// at 0.05 m then varifold at the latent schedule's last σ (varifold only when that is 0.05 m or
// more), N = 2, λ = 10³ (the body match's weight, schedule_defaults.cpp).
Schedule refinement_schedule(const Schedule& latent);

// One candidate start of the first stages (a pair of the global search).
struct RegistrationStart {
  std::string label;       // "template" or "training code K"
  double heading_degrees = 0.0;  // about the vertical, relative to the pre-alignment
  double ranking = 0.0;    // D/<T,T> at the search σ after the heading fit (the ranking)
  double objective = 0.0;  // F at the end of the last stage it ran
  std::vector<double> stage_objectives;  // F at the end of each of its stages
};

// The start that lost the decision by the least (the other heading half-plane's best).
struct RegistrationRunnerUp {
  std::string label;
  double heading_degrees = 0.0;     // as RegistrationStart's
  double heading_difference = 0.0;  // degrees from the winner's heading, (−180, 180]
  double code_distance = 0.0;       // |α_runner − α_winner| at the deciding stage (code metric)
  double objective = 0.0;           // F at the deciding stage
  double winner_objective = 0.0;
  double margin = 0.0;              // (objective − winner_objective) / winner_objective
  int stage = 0;                    // the deciding stage (0-based)
  double sigma = 0.0;               // its σ, metres
};

// The second registration of a scan whose first latent body left more than
// RegistrationOptions::unexplained_warning of it unexplained: the global search again with a
// larger bank, kept when its body explains the scan.
struct RegistrationRetry {
  int bank = 0;                   // the second search's bank
  std::string label;              // the start the second registration went on from
  double heading_degrees = 0.0;   // as RegistrationStart's
  double objective = 0.0;         // F at the end of its last stage
  double winner_objective = 0.0;  // F at the end of the first registration's last stage
  UnexplainedScan unexplained;         // the scan the second body leaves unexplained
  UnexplainedScan winner_unexplained;  // and the first
  bool taken = false;  // the second body leaves at most unexplained_warning: it is the result
  double seconds = 0.0;
};
// The vertex-space refinement of a registration.
struct RegistrationRefinement {
  Vertices vertices;  // model frame, template connectivity (the latent body when not accepted)
  std::vector<StageReport> stages;
  H2Parameters metric;  // the elastic metric the match ran under
  double energy = 0.0;  // E of the match's path from the latent body, under `metric`
  H2Terms terms;
  double latent_data = 0.0;   // D/<T,T> of the latent body at the last refinement σ
  double refined_data = 0.0;  // of the match's end
  double strain = 0.0;        // RMS strain of the match's displacement: sqrt((shear + stretch) / area)
  bool accepted = false;      // refined_data < latent_data and strain <= the bound
  std::string reason;         // why (not) accepted, in words
  double seconds = 0.0;
};

struct RegistrationResult {
  Eigen::VectorXd code;          // α_{N-1}, n + m entries
  PathCodes path;                // α_0 = 0, …, α_{N-1}
  std::vector<Vertices> vertices;  // F(α_i), model frame, template connectivity
  Faces faces;                   // the template's
  Mesh scan;                     // the scan as fitted, in the model frame (T' = g T)
  SimilarityTransform scan_to_model;  // g (identity without alignment)
  std::optional<RigidAlignmentResult> alignment;
  std::vector<RegistrationStage> stages;
  std::vector<RegistrationStart> starts;  // tried (empty: the template only)
  std::optional<RegistrationRunnerUp> runner_up;  // with two or more starts
  // Things a user must know about this result (e.g. a runner-up within the decision margin),
  // one sentence each; register prints them on stderr, result.json lists them.
  std::vector<std::string> warnings;
  // Index in `stages` of the last stage's repeat after the alignment refinement (−1: none).
  int realigned_stage = -1;
  std::string start_label = "template";   // the start the first stage went on from
  std::string start_reason;               // why it won, in words
  BasinSearchResult search;               // every fitted pair (empty without a search)
  std::optional<RegistrationRefinement> refinement;
  // The fraction of the scan farther than options.unexplained_distance from the latent body
  // (registered.obj), in the model frame.
  UnexplainedScan unexplained;
  // The second registration (RegistrationOptions::retry_unexplained; empty: not run).
  std::optional<RegistrationRetry> retry;
  ScanView view;             // the scan's area vector (scan frame) and openness
  bool single_view = false;  // compared by the faces its camera sees (RegistrationOptions::view)
  std::string schedule_name;
  double energy = 0.0;  // E of the final path
  double code_prior_weight = 0.0;  // μ / ε of the code prior as run (0: none)
  CodePriorStages code_prior_stages = CodePriorStages::Full;  // as run (Auto resolved)
  H2Terms terms;
  double alignment_seconds = 0.0;
  double seconds = 0.0;  // all of it
  std::string device;    // the path energy's device

  Mesh registered() const { return Mesh{vertices.back(), faces}; }
  Mesh registered_in_scan_frame() const {
    return Mesh{scan_to_model.inverse().apply(vertices.back()), faces};
  }
  // The refinement's body (requires refinement).
  Mesh refined_in_scan_frame() const {
    return Mesh{scan_to_model.inverse().apply(refinement.value().vertices), faces};
  }
};

// The approximate inverse Hessian of a registration stage over the free path points:
//   [2 (N−1) T ⊗ G + λ c e_end e_endᵀ ⊗ A]⁻¹
// with G, A the context's metric and mass Grams, T the path's time matrix (solve_path) and c
// the end data term's curvature per unit L2 displacement, probed along its steepest descent
// direction at the path's end (two gradient evaluations). With a large λ the end point's
// curvature is the data term's, the interior points' the metric's: one L-BFGS scale cannot
// serve both. Empty when the Hessian model is not positive definite.
// With end_code_curvature (the diagonal of μ ∇²C, e.g. a code prior's μ / v), it is added to
// the end point's block.
LinearOperator latent_data_preconditioner(const LatentContext& context, const Parametrization& parametrization,
                                          const PathProblem& problem,
                                          const PathCodes& path, double lambda, double sigma,
                                          const Eigen::VectorXd* end_code_curvature = nullptr);

// Throws InputError for an invalid scan (no faces, non-finite, no area) or an empty
// schedule. `context` (from make_latent_context) is built when null.
RegistrationResult register_scan(const LatentModel& model, const Mesh& scan,
                                 const RegistrationOptions& options = {},
                                 const LatentContext* context = nullptr);

// The unexplained-scan check of a registration's latent body: result.unexplained measured
// (result.scan against result.registered(), model frame, at options.unexplained_distance), and
// its warning pushed onto result.warnings above options.unexplained_warning. register_scan and
// register_sequence's frames run it.
void check_unexplained(const RegistrationOptions& options, RegistrationResult& result);

}  // namespace baresa
