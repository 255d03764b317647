#pragma once
// Surface samples and point-to-surface distances: the one implementation behind the
// evaluation metrics (eval/metrics.hpp, `baresa compare`, `baresa eval`) and the fit metrics
// of a registration (model/fit_metrics.hpp, register's result.json), so both report the same
// Chamfer for the same meshes.
//
// Samples: K points per mesh, area-uniform on its faces. Each point draws a face with
// probability a_f / Σa (inverse of the cumulative area table on one uniform u0), then the
// point x = (1-√u1) q0 + √u1(1-u2) q1 + √u1 u2 q2 (uniform on the triangle), from
// DeterministicRandom(seed); the same seed is used for both meshes, so every metric is
// bitwise symmetric in A and B. Distances are exact point-to-triangle distances (SurfaceBVH).
//   directed(A→B): d_i = min_{y ∈ B} |x_i - y| for the samples x_i of A,
//   Hausdorff  = max(max_i d_i(A→B), max_j d_j(B→A)),
//   Chamfer    = mean_i d_i(A→B) + mean_j d_j(B→A)                  (metres),
//   Chamfer²   = mean_i d_i(A→B)² + mean_j d_j(B→A)²                (m²).
#include <baresa/core/mesh.hpp>
#include <baresa/scan/surface_bvh.hpp>
#include <cstdint>

namespace baresa {

// Default number of surface samples per mesh and their seed.
constexpr Eigen::Index kDefaultSurfaceSamples = 100000;
constexpr std::uint64_t kDefaultSampleSeed = 20261216;

// K area-uniform points on the faces of `mesh` (see the header comment). Throws InputError
// when the mesh has no face of positive area or K < 1.
Vertices sample_surface(const Mesh& mesh, Eigen::Index count, std::uint64_t seed);

// Exact distance from every row of `points` to the surface of the BVH (parallel over points;
// each entry independent of the thread count).
Eigen::VectorXd distances_to_surface(const SurfaceBVH& surface, const Vertices& points);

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

// Per-vertex error map of A against B: the exact distance of each vertex of A to B's surface
// (what `compare --errors-ply` writes and `render --scalars` draws).
Eigen::VectorXd vertex_distances_to_surface(const Mesh& A, const Mesh& B);

}  // namespace baresa
