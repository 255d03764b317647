#pragma once
// Tangent PCA at a foot point q̄ under the split H2 metric (docs/theory.md §5.2, paper §3.1).
//
// Samples v_1..v_K are tangent vectors at q̄ (frame differences, geodesic velocities). With the
// uncentred Gram matrix of the metric
//
//   K_ij = G_q̄(v_i, v_j) = flat(q̄, v_i) · v_j        (H2Metric::flat gives G_q̄(v_i, ·))
//
// and its eigen-decomposition K = V Λ Vᵀ (λ_1 >= λ_2 >= ... >= 0), the principal directions are
//
//   b_k = Σ_j V_jk v_j / sqrt(λ_k),   G_q̄(b_k, b_l) = V_kᵀ K V_l / sqrt(λ_k λ_l) = δ_kl,
//
// and b_k carries the fraction λ_k / tr K of the samples' second moment Σ_i G(v_i, v_i)
// (its "explained variance"). Kept: min(max_dims, numerical rank), where the rank counts the
// λ_k > rank_tolerance · λ_1. A final pass re-orthonormalises the kept vectors against the
// metric itself (Cholesky of their Gram matrix, order kept), which removes the round-off that
// dividing by small λ_k amplifies; each vector is then signed so that its largest-magnitude
// coordinate is positive (a deterministic sign).
//
// With `orthogonal_to` (G-orthonormal columns P), every sample is first replaced by its part
// G-orthogonal to span P, v <- v - P Pᵀ flat(v), and the result is re-orthogonalised to P in
// the final pass, so [P | b] is G-orthonormal as a whole.
#include <Eigen/Core>
#include <baresa/core/backend.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <string>
#include <vector>

namespace baresa {

struct TangentPcaOptions {
  int max_dims = 0;               // requested number of basis vectors (>= 1)
  double rank_tolerance = 1e-9;   // relative eigenvalue threshold of the numerical rank
  const Eigen::MatrixXd* orthogonal_to = nullptr;  // (3V) x p, G-orthonormal at the foot point
  bool progress = true;
  std::string label = "pca";
};

struct TangentPcaResult {
  Eigen::MatrixXd basis;                    // (3V) x k, columns flattened row-major
  std::vector<double> eigenvalues;          // λ_1..λ_k of the kept directions
  std::vector<double> explained_variance;   // λ_k / tr K of the kept directions
  double total_variance = 0;                // tr K (after the projection, if any)
  double projected_out = 0;                 // second moment removed by `orthogonal_to` (tr before - tr after)
  int rank = 0;                             // numerical rank of K
  int samples = 0;                          // K
};

// G_q̄(v_i, ·) for every column v_i of `vectors` ((3V) x k, flattened row-major).
Eigen::MatrixXd flats(const H2Metric& metric, const Vertices& foot, const Eigen::MatrixXd& vectors);

// The Gram matrix [G_q̄(a_i, b_j)] through the flat map (symmetrised when a and b are the same).
// With a progress_label, a progress line every 30 s.
Eigen::MatrixXd metric_gram(const H2Metric& metric, const Vertices& foot, const Eigen::MatrixXd& a,
                            const Eigen::MatrixXd& b, const std::string& progress_label = "");

// `samples` are (3V) x K columns (consumed: the projection works in place). Throws InputError
// when there are no samples, max_dims < 1 or every sample is zero.
TangentPcaResult tangent_pca(const H2Metric& metric, const Vertices& foot, Eigen::MatrixXd samples,
                             const TangentPcaOptions& options);

}  // namespace baresa
