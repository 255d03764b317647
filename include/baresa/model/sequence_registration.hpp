#pragma once
// Registration of a sequence of scans T_0 … T_{T−1} (a 4D capture, frames at `fps`) as one
// latent path α_0 … α_{T−1} (docs/registration.md "Sequences"). The frames' codes minimise
//
//   F = Σ_k [ E(q̄, F(α_k)) + λ D_σ(F(α_k), g_k T_k) / <T_k,T_k>_σ ]
//     + μ Σ_k E(F(α_k), F(α_{k+1})),         μ = τ (fps / 15)²,
//
// the first sum the single-scan objective of every frame with a two-point path from the template
// (registration.hpp; σ, λ and the kernel of its schedule's last stage), the second the discrete
// path energy of the metric along the sequence (E(q_k, q_{k+1}) = G_m(Δ, Δ), the H2 energy of
// one step), so consecutive codes are tied by the metric. The fps factor keeps the balance per
// second of motion: at r times the frame rate the steps shrink by r, their energies by r², and
// there are r times more frames (data terms) per second. The shape part α_k[n:] is one code for
// the whole sequence (one body) unless `free_shape`; g_k is the frame's rigid alignment.
//
// Solved online, as a fixed-lag smoother:
//   1. the first readable frame by register_scan (the global pose and heading search);
//   2. frame k from its prediction α_{k−1} + (α_{k−1} − α_{k−2}) (the motion so far, pose part;
//      α_{k−1} itself when that fits the scan better), g_k from g_{k−1} with the translation
//      that keeps the scan where it lay on the previous body, then its own objective with
//      α_{k−1} fixed, coarse to fine through the
//      schedule's stages from where the prediction's error sits: the finest stage whose σ is at
//      least the largest vertex step of the last frame pair (the distance a body part moved),
//      but no coarser than `frame_sigma`; each stage with its σ and λ until converged (at most
//      `frame_iterations`); then g_k refitted rigidly to the solved body (about the vertical,
//      kept when it turns the scan by at most `max_turn_degrees`). A frame whose data term then
//      stays above `search_ratio` times the
//      median of the frames so far (the level a single-scan registration reaches: the first
//      frame is one) is searched by register_scan with the prediction offered as a start, and
//      keeps the lower objective of the two, unless the search turned the body by more than
//      90° from the sequence's heading (a flipped frame is the sequence's error, not the scan's);
//   3. a joint solve of the last `window` frames (α before the window fixed), after which the
//      frame leaving the window is final. The shape is solved jointly over the first window and
//      then frozen, so every frame carries the same shape code.
// A frame that is missing or unreadable has no data term: its code is the path energy's
// minimiser between its neighbours in the window (the code interpolated by the metric), its
// alignment the previous frame's; it is reported as "bridged" with the reason.
// With `refine`, every registered frame also gets register's vertex-space refinement
// (RegistrationOptions::refine; refined.obj).
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
#include <nlohmann/json_fwd.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace baresa {

struct SequenceOptions {
  // The single-scan registration (schedule, alignment, compute); its schedule's last stage is
  // the frames' data term and its whole run the global search. Empty schedule: the model's.
  RegistrationOptions registration;
  double fps = 15.0;             // frames per second of the capture (15..120 typical)
  // τ: μ = τ (fps / 15)²; 0: frames independent but started from their predictions. 1: chosen on
  // bench/sequence_bench (the lowest mean error at 15 fps, second differences 3 x smaller).
  double temporal_weight = 1.0;
  bool free_shape = false;       // every frame its own shape code
  int window = 4;                // frames solved jointly (>= 1)
  // The frame's own solve: from the stage with σ <= frame_sigma (metres) that the last step's
  // largest vertex motion calls for, to the last; at most frame_iterations L-BFGS iterations each.
  double frame_sigma = 0.1;
  int frame_iterations = 20;
  // The frame's stages before the last with clustered kernel sums (where the schedule leaves the
  // method to the kernel): they only bring the frame near, and cost most at their wide σ.
  bool coarse_clustered = true;
  int window_iterations = 10;    // L-BFGS iterations of each window solve
  // A frame whose data term after its own solve exceeds this multiple of the median over the
  // frames registered so far is searched globally (register_scan); 0: never.
  double search_ratio = 2.0;
  int rigid_iterations = 0;  // iterations of the rigid refit of a frame's alignment (0: none)
  // The refit is kept only when it turns the scan about the vertical by at most this much from
  // the frame's predicted alignment (degrees): the heading is the sequence's.
  double max_turn_degrees = 10.0;
  // register's vertex-space refinement of every registered frame (its result's refinement).
  bool refine = false;
  bool progress = true;
  std::string label = "register-sequence";
};

// A frame as read: a scan, or why there is none (missing or unreadable file).
struct SequenceFrame {
  std::string name;          // e.g. the file's stem
  std::optional<Mesh> scan;  // empty: bridged
  std::string problem;       // why there is no scan
};
// Reads frame k (0-based) of `count`; called once per frame, in order, so that a long sequence
// never sits in memory at once. Should not throw for a bad file: return no scan with the reason.
using SequenceReader = std::function<SequenceFrame(int k)>;

struct SequenceFrameResult {
  int index = 0;
  std::string name;
  std::string status;  // "registered" | "bridged"
  std::string reason;  // why bridged
  bool searched = false;     // register_scan ran on it (first frame, or it disagreed)
  bool search_kept = false;  // ... and its result was kept over the frame's own solve
  std::string search_note;   // why the search's result was not kept (e.g. it turned the body)
  double start_sigma = 0.0;  // σ of the stage the frame's own solve started at (metres; 0: none)
  double heading_degrees = 0.0;  // its turn about the vertical from the first frame's, (−180, 180]
  double predicted_data = 0.0;  // D/<T,T> at the prediction (0 when bridged)
  double data = 0.0;            // D/<T,T> at the final code, last stage's σ (0 when bridged)
  double energy_to_previous = 0.0;  // E(F(α_{k−1}), F(α_k)) (0 for the first frame)
  double seconds = 0.0;  // this frame's share: its own solves plus 1/window of each window solve
  // The frame as single-scan register reports it: code, two-point path {0, α_k}, its vertices,
  // the scan in the model frame, the alignment g_k, the solves it took part in as stages.
  RegistrationResult registration;
  Mesh scan;  // the scan in its own frame (empty when bridged)
};

struct SequenceResult {
  Eigen::MatrixXd codes;  // T x (n + m), row k = α_k
  std::vector<SequenceFrameResult> frames;
  double mu = 0.0;      // the temporal weight applied
  double seconds = 0.0;  // the whole run (without the callers' output)
  std::string device;
};

// Frames already final (a resumed run): their codes and alignments, frames 0..K−1.
struct SequencePrefix {
  std::vector<Eigen::VectorXd> codes;
  std::vector<SimilarityTransform> scan_to_model;
};

// Called once per frame, in order, when its code is final (e.g. to write its folder); a
// kill after it leaves that frame done. `prefix` frames are not reported again.
using SequenceFrameDone = std::function<void(const SequenceFrameResult&)>;

// The option ranges register_sequence (and the sequence folders) refuse before any work, as an
// InputError "sequence: NAME must be ..., got V" (core/option_range.hpp): window 1..64, fps in
// (0, 1000], temporal_weight >= 0, search_ratio >= 0, frame_sigma > 0, the iteration counts
// >= 0, and the registration's own (check_registration_options).
void check_sequence_options(const SequenceOptions& options);

// Throws InputError when `count` < 1, the options are invalid, or no frame of the sequence has a
// scan; a bridged frame is not an error. `context` is built when null.
SequenceResult register_sequence(const LatentModel& model, int count, const SequenceReader& read,
                                 const SequenceOptions& options = {}, const LatentContext* context = nullptr,
                                 const SequencePrefix& prefix = {}, const SequenceFrameDone& done = {});

// μ = τ (fps / 15)², the weight of the temporal term.
double sequence_temporal_weight(const SequenceOptions& options);

// Mean over interior frames of |α_{k+1} − 2 α_k + α_{k−1}| (Euclidean norm of the code's second
// difference; 0 for fewer than three frames): how smooth a latent path is.
double mean_second_difference(const Eigen::MatrixXd& codes);

// The turn of `b` relative to `a` about the unit axis `up`, degrees in (−180, 180]: the angle of
// the rotation b.rotation · a.rotationᵀ projected on the plane normal to `up` (how a frame's
// heading differs from another's).
double heading_difference_degrees(const SimilarityTransform& a, const SimilarityTransform& b,
                                  const Eigen::Vector3d& up);

// Reports (JSON objects, built once here). One frame's sequence figures: index, name, status, reason,
// searched, search_kept, search_note, start_sigma, heading_degrees, data, predicted_data,
// energy_to_previous, seconds.
nlohmann::json sequence_frame_json(const SequenceFrameResult& frame);
// A bridged frame's result.json body (it has no scan to report a fit against):
// model_fingerprint, units, code, pose_dims, shape_dims, alignment {scan_to_model_rotation,
// translation, scale} | null, status "bridged", reason.
nlohmann::json bridged_frame_report_json(const LatentModel& model, const SequenceFrameResult& frame);
// g_k of a frame's result.json ("alignment": scan_to_model_rotation, translation, scale; the
// identity when null), of the file's text or of its parsed object. Throws InputError naming
// `what` when malformed.
SimilarityTransform alignment_from_report(const std::string& result_json, const std::string& what);
SimilarityTransform alignment_from_report(const nlohmann::json& result, const std::string& what);
// The summary over frame rows (sequence_frame_json objects, every frame of the sequence in order)
// and the whole path's codes: frames, fps, temporal_weight, mu, window, free_shape,
// mean_second_difference, registered, bridged, searched.
nlohmann::json sequence_summary_json(const std::vector<nlohmann::json>& frame_rows, const Eigen::MatrixXd& codes,
                                     const SequenceOptions& options);
// The same frames as CSV: index,name,status,data,energy_to_previous,seconds,searched,reason.
std::string sequence_summary_csv(const std::vector<nlohmann::json>& frame_rows);

}  // namespace baresa
