#pragma once
// Evaluation metrics between two surfaces (docs/theory.md §6, paper appendix A).
//
// Surface samples and distances are scan/surface_distances.hpp's (shared with the fit metrics
// of register, model/fit_metrics.hpp): K points per mesh, area-uniform on its faces. Each point draws a face with
// probability a_f / Σa (inverse of the cumulative area table on one uniform u0), then the
// point x = (1-√u1) q0 + √u1(1-u2) q1 + √u1 u2 q2 (uniform on the triangle), from
// DeterministicRandom(seed); the same seed is used for both meshes, so every metric is
// bitwise symmetric in A and B.
// Distances from a sample to the other surface are exact point-to-triangle distances
// (closest point on the nearest face through SurfaceBVH), so the only approximation is the
// finite sample of the first surface:
//   directed(A→B): d_i = min_{y ∈ B} |x_i - y| for the samples x_i of A,
//   Hausdorff  = max(max_i d_i(A→B), max_j d_j(B→A)),
//   Chamfer    = mean_i d_i(A→B) + mean_j d_j(B→A)                  (metres),
//   Chamfer²   = mean_i d_i(A→B)² + mean_j d_j(B→A)²                (m², deep-learning papers).
// Varifold: D_σ(A,B) of docs/theory.md §4 with k = (n·n')² at σ = 0.025 m, and sqrt(D) (metres·m²
// scale as in the paper's tables).
// Vertex errors (only when A and B share the connectivity: same vertex count and identical F):
//   MSE = mean_v |a_v - b_v|²  (m², squared Euclidean vertex distance),
//   mean vertex error = mean_v |a_v - b_v|  (m).
#include <baresa/core/backend.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/scan/surface_distances.hpp>
#include <baresa/varifold/face_samples.hpp>
#include <cstdint>
#include <optional>
#include <string>

namespace baresa {

// The paper's evaluation kernel width (metres).
constexpr double kEvaluationSigma = 0.025;

// Vertex errors; std::nullopt when A and B do not share the connectivity.
struct VertexErrors {
  double mse = 0.0;   // mean_v |a_v - b_v|²
  double mean = 0.0;  // mean_v |a_v - b_v|
};
bool same_connectivity(const Mesh& A, const Mesh& B);
std::optional<VertexErrors> vertex_errors(const Mesh& A, const Mesh& B);


// The most surface samples per mesh compare_meshes takes (its allocation bound).
constexpr long long kMaxSurfaceSamples = 100000000;

struct CompareOptions {
  SurfaceDistanceOptions surface;
  double sigma = kEvaluationSigma;  // varifold kernel width (metres, > 0)
  // compare_meshes refuses (InputError) a sigma that is not > 0 and samples outside
  // 1 .. kMaxSurfaceSamples.
  // Varifold evaluation: OpenCL fp64 by default (D near a match is ~1e-7 of <A,A>, below
  // what fp32 resolves), falling back to fp32 on devices without fp64; truncated at the
  // default radius (neglected kernel mass < 1e-7) unless `dense`.
  ComputeOptions compute = {Backend::OpenCL, Precision::Float64, ""};
  bool dense = false;
};

struct Comparison {
  SurfaceDistances surface;
  double varifold = 0.0;       // D_σ(A,B)
  double sqrt_varifold = 0.0;  // sqrt(max(D, 0))
  std::optional<VertexErrors> vertex;
  double sigma = kEvaluationSigma;
  std::string device;      // the varifold's device ("reference (double, CPU)" or OpenCL name)
  std::string precision;   // "fp32" / "fp64" / "double" (reference)
  double seconds = 0.0;    // wall time of the whole comparison
};

// All metrics of A against B. Throws InputError for meshes without faces of positive area.
Comparison compare_meshes(const Mesh& A, const Mesh& B, const CompareOptions& options = {});

}  // namespace baresa
