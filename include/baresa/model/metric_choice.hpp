#pragma once
// Choosing the split H2 metric on data (docs/models.md, "The metric").
//
// The six weights (a0, a1, b1, c1, d1, a2) are not portable between discretisations: the
// unweighted terms of a body's velocity differ by up to five orders of magnitude (the a2
// Laplacian term grows like 1/h² with the edge length h), so the paper's weights make the a2
// term carry 97–99.9 % of every path's energy on an exact discretisation. train therefore
// chooses the metric on the training data:
//
//   1. term scales: s_t = mean over frame differences v of the unweighted term t of G_q̄(v, v);
//      a candidate is described by the share γ_t it gives each term of a typical training
//      velocity's energy, a_t = γ_t s_a0 / s_t (a0 = 1), so candidates mean the same on any mesh;
//   2. selection bases that favour no candidate: the mass-weighted (a0 only) PCA of frame
//      differences of the fit motions, and of the identities' straight offsets q_j − q̄;
//   3. validation windows from training motions left out of the fit (every fourth motion
//      name, from the second): W + 1 frames `stride` frames apart; each candidate's latent
//      geodesic between the least-squares codes of the first and last frame (ends fixed,
//      W + 1 points) is compared with the true frames between them (mean vertex error), beside
//      the straight line between the same codes;
//   4. the candidate with the lowest mean error is chosen; the bases are then trained under it.
//
// Data with fewer than three motion names (sequence names "<identity>_<motion>") cannot leave
// motions out: the choice is skipped and said so.
#include <baresa/core/backend.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/model/training_data.hpp>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace baresa {

struct MetricCandidate {
  std::string label;
  H2Parameters params;
};

struct MetricChoiceOptions {
  int window = 6;               // W: frames 0..W of a window, the geodesic between 0 and W
  int stride = 4;               // frames between window points (4: 15 fps from 60 fps data)
  int max_windows = 12;         // validation windows at most
  int windows_per_sequence = 1;
  int selection_samples = 600;  // frame differences of the selection's pose PCA
  int iterations = 100;         // L-BFGS iterations of each geodesic
  std::vector<MetricCandidate> candidates;  // empty: metric_candidates(term scales)
  ComputeOptions h2_compute{Backend::OpenCL, Precision::Float64, ""};
  bool progress = true;
};

struct MetricScore {
  MetricCandidate candidate;
  double geodesic_error = 0.0;  // mean vertex error of the inner frames (metres)
  int wins = 0;                 // windows where the geodesic is below the line
  double seconds = 0.0;
};

struct MetricChoice {
  std::string skipped;  // non-empty: why no choice was made (the given metric is kept)
  MetricCandidate chosen;
  std::vector<MetricScore> scores;
  double line_error = 0.0;  // the straight line's mean vertex error on the same windows
  H2Terms term_scales;      // unweighted mean terms of frame differences at the template
  std::vector<std::string> fit_motions, validation_motions;
  int windows = 0;
  MetricChoiceOptions options;
  double seconds = 0.0;
  // model.json's "metric_choice": the measurement that chose the metric (a JSON object).
  nlohmann::json json() const;
};

// Mean over the columns v of `samples` ((3V) x K, flattened) of each unweighted term of
// G_q̄(v, v) (at most 64 columns, evenly spaced).
H2Terms metric_term_scales(const Mesh& template_mesh, const Eigen::MatrixXd& samples);

// The candidates for term scales s: the paper's weights as they are, and a0 = 1 with the
// strain terms (a1, b1 in equal shares) at shares 0.1, 0.3, 1, 3 and 10 of a0's, one with
// bending and rotation added and one with a small Laplacian share (γ_a2 = 0.01).
std::vector<MetricCandidate> metric_candidates(const H2Terms& scales);

// The motion of a sequence name "<identity>_<motion>" (the whole name without '_').
std::string sequence_motion(const std::string& sequence_name);

// Steps 1–4 above. shape_dims > 0 needs identities (template connectivity).
MetricChoice choose_metric(const Mesh& template_mesh, const SequenceSet& sequences,
                           const std::vector<Vertices>& identities, int pose_dims, int shape_dims,
                           std::uint64_t seed, const MetricChoiceOptions& options = {});

}  // namespace baresa
