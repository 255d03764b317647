#pragma once
// How well a fitted mesh matches a scan (docs/theory.md §6), for the result files of register,
// interpolate and the demo: Chamfer distance from area-uniform surface samples with exact
// closest points (SurfaceBVH), the varifold D_σ with k = (n·n')² at σ = 0.025 m and its
// square root, and per-vertex distances to a surface (the colours of compare.png).
#include <Eigen/Core>
#include <baresa/core/backend.hpp>
#include <baresa/core/mesh.hpp>
#include <cstdint>

namespace baresa {

// `count` points uniformly distributed over the area of `mesh` (fixed seed), count x 3.
Vertices surface_samples(const Mesh& mesh, int count, std::uint64_t seed = 1);

// For every row of `points`, the Euclidean distance to the surface `mesh`.
Eigen::VectorXd distances_to_surface(const Vertices& points, const Mesh& mesh);

struct FitMetrics {
  double chamfer = 0.0;          // mean_a d(a, B) + mean_b d(b, A), metres, unsquared
  double chamfer_squared = 0.0;  // the same with squared distances
  double varifold = 0.0;         // D_σ(A, B), σ = 0.025 m, k = (n·n')²
  double sqrt_varifold = 0.0;
  int samples = 0;               // per mesh
};

// Throws InputError for meshes without area.
FitMetrics fit_metrics(const Mesh& a, const Mesh& b, int samples = 20000, ComputeOptions compute = {});

}  // namespace baresa
