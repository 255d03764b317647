#pragma once
// Evaluation metrics between two surfaces (docs/theory.md §6, paper appendix A).
//
// Surface samples: K points per mesh, area-uniform on its faces. Each point draws a face with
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
#include <baresa/scan/surface_bvh.hpp>
#include <baresa/varifold/face_samples.hpp>
#include <cstdint>
#include <optional>
#include <string>

namespace baresa {

// Default number of surface samples per mesh and their seed.
constexpr Eigen::Index kDefaultSurfaceSamples = 100000;
constexpr std::uint64_t kDefaultSampleSeed = 20261216;
// The paper's evaluation kernel width (metres).
constexpr double kEvaluationSigma = 0.025;

// K area-uniform points on the faces of `mesh` (see the header comment). Throws InputError
// when the mesh has no face of positive area or K < 1.
FacePoints sample_surface(const Mesh& mesh, Eigen::Index count, std::uint64_t seed);

// Exact distance from every row of `points` to the surface of the BVH (parallel over points;
// each entry independent of the thread count).
Eigen::VectorXd distances_to_surface(const SurfaceBVH& surface, const FacePoints& points);

// Summary of one direction: points of one set against the other surface.
struct DirectedDistance {
  double max = 0.0;           // sup of the point-to-surface distances
  double mean = 0.0;          // their mean
  double mean_squared = 0.0;  // mean of their squares
};
// Summary of `distances` (sums in index order: reproducible).
DirectedDistance summarize_distances(const Eigen::VectorXd& distances);

struct SurfaceDistanceOptions {
  Eigen::Index samples = kDefaultSurfaceSamples;  // K per mesh
  std::uint64_t seed = kDefaultSampleSeed;
};

struct SurfaceDistances {
  double hausdorff = 0.0;
  double chamfer = 0.0;
  double chamfer_squared = 0.0;
  DirectedDistance a_to_b, b_to_a;
  Eigen::Index samples = 0;  // per mesh
};

SurfaceDistances surface_distances(const Mesh& A, const Mesh& B,
                                   const SurfaceDistanceOptions& options = {});

// Vertex errors; std::nullopt when A and B do not share the connectivity.
struct VertexErrors {
  double mse = 0.0;   // mean_v |a_v - b_v|²
  double mean = 0.0;  // mean_v |a_v - b_v|
};
bool same_connectivity(const Mesh& A, const Mesh& B);
std::optional<VertexErrors> vertex_errors(const Mesh& A, const Mesh& B);

// Per-vertex error map of A against B: the exact distance of each vertex of A to B's surface
// (what `compare --errors-ply` writes and `render --scalars` draws).
Eigen::VectorXd vertex_distances_to_surface(const Mesh& A, const Mesh& B);

struct CompareOptions {
  SurfaceDistanceOptions surface;
  double sigma = kEvaluationSigma;  // varifold kernel width (metres, > 0)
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
