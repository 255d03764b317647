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
//   2. frame k warm-started from its prediction α_{k−1} + (α_{k−1} − α_{k−2}) (the motion so far,
//      pose part), g_k from g_{k−1} refined by a rigid fit of the scan to the predicted body, then
//      a few iterations of its own objective with α_{k−1} fixed; a frame that disagrees with its
//      prediction (its data term above `search_ratio` times the median of the frames so far) is
//      also registered by register_scan, and keeps whichever of the two has the lower objective;
//   3. a joint solve of the last `window` frames (α before the window fixed), after which the
//      frame leaving the window is final. The shape is solved jointly over the first window and
//      then frozen, so every frame carries the same shape code.
// A frame that is missing or unreadable has no data term: its code is the path energy's
// minimiser between its neighbours in the window (the code interpolated by the metric), its
// alignment the previous frame's; it is reported as "bridged" with the reason.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/model/latent_model.hpp>
#include <baresa/model/registration.hpp>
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
  double temporal_weight = 10.0;  // τ: μ = τ (fps / 15)²; 0: frames independent but warm-started
  bool free_shape = false;       // every frame its own shape code
  int window = 4;                // frames solved jointly (>= 1)
  int warm_iterations = 15;      // L-BFGS iterations of a frame's own solve (per stage)
  int warm_stages = 2;           // the frame's own solve runs the schedule's last this many stages
  int window_iterations = 10;    // L-BFGS iterations of each window solve
  // A frame whose data term after its warm solve exceeds this multiple of the median over the
  // frames registered so far is searched globally (register_scan); 0: never.
  double search_ratio = 2.0;
  int rigid_iterations = 20;  // iterations of the rigid refit of a frame's alignment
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
  bool search_kept = false;  // ... and its result was kept over the warm start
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

// Reports (JSON object text). One frame's sequence figures: index, name, status, reason,
// searched, search_kept, data, predicted_data, energy_to_previous, seconds.
std::string sequence_frame_json(const SequenceFrameResult& frame);
// A bridged frame's result.json body (it has no scan to report a fit against):
// model_fingerprint, units, code, pose_dims, shape_dims, alignment {scan_to_model_rotation,
// translation, scale} | null, status "bridged", reason.
std::string bridged_frame_report_json(const LatentModel& model, const SequenceFrameResult& frame);
// g_k of a frame's result.json ("alignment": scan_to_model_rotation, translation, scale; the
// identity when null). Throws InputError naming `what` when malformed.
SimilarityTransform alignment_from_report(const std::string& result_json, const std::string& what);
// The summary over frame rows (sequence_frame_json texts, every frame of the sequence in order)
// and the whole path's codes: frames, fps, temporal_weight, mu, window, free_shape,
// mean_second_difference, registered, bridged, searched.
std::string sequence_summary_json(const std::vector<std::string>& frame_rows, const Eigen::MatrixXd& codes,
                                  const SequenceOptions& options);
// The same frames as CSV: index,name,status,data,energy_to_previous,seconds,searched,reason.
std::string sequence_summary_csv(const std::vector<std::string>& frame_rows);

}  // namespace baresa
