#pragma once
// How well a fitted mesh matches a scan, for the result files of register, interpolate and
// the demo: the same metrics as `baresa compare` with its defaults (eval/metrics.hpp), from
// the same implementation (scan/surface_distances.hpp): Chamfer from 100000 area-uniform
// surface samples per mesh with exact closest points, the varifold D_σ with k = (n·n')² at
// σ = 0.025 m (truncated sums, fp64 where the device has it) and its square root.
#include <Eigen/Core>
#include <baresa/core/backend.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/scan/surface_distances.hpp>
#include <cstdint>

namespace baresa {

// `count` area-uniform points of `mesh` (sample_surface).
inline Vertices surface_samples(const Mesh& mesh, int count, std::uint64_t seed = kDefaultSampleSeed) {
  return sample_surface(mesh, count, seed);
}

// For every row of `points`, the Euclidean distance to the surface `mesh`.
inline Eigen::VectorXd distances_to_surface(const Vertices& points, const Mesh& mesh) {
  return vertex_distances_to_surface(Mesh{points, Faces()}, mesh);
}

struct FitMetrics {
  double chamfer = 0.0;          // mean_a d(a, B) + mean_b d(b, A), metres, unsquared
  double chamfer_squared = 0.0;  // the same with squared distances
  double varifold = 0.0;         // D_σ(A, B), σ = 0.025 m, k = (n·n')²
  double sqrt_varifold = 0.0;
  int samples = 0;               // per mesh
};

// The varifold width of the fit metrics (metres).
constexpr double kFitSigma = 0.025;

// Throws InputError for meshes without area.
FitMetrics fit_metrics(const Mesh& a, const Mesh& b, int samples = static_cast<int>(kDefaultSurfaceSamples),
                       ComputeOptions compute = {Backend::OpenCL, Precision::Float64, ""});

}  // namespace baresa
