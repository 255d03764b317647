#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/error.hpp>
#include <baresa/scan/surface_distances.hpp>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace baresa {

Vertices sample_surface(const Mesh& mesh, Eigen::Index count, std::uint64_t seed) {
  if (count < 1) throw InputError("sample_surface: need at least one sample, got " +
                                  std::to_string(count));
  const Eigen::Index nF = mesh.F.rows();
  // Cumulative face areas: face f owns [cum[f], cum[f+1]) of [0, Σa).
  std::vector<double> cum(static_cast<size_t>(nF) + 1, 0.0);
  for (Eigen::Index f = 0; f < nF; ++f) {
    const Eigen::Vector3d q0 = mesh.V.row(mesh.F(f, 0)).transpose();
    const Eigen::Vector3d e1 = mesh.V.row(mesh.F(f, 1)).transpose() - q0;
    const Eigen::Vector3d e2 = mesh.V.row(mesh.F(f, 2)).transpose() - q0;
    const double a = 0.5 * e1.cross(e2).norm();
    cum[f + 1] = cum[f] + (std::isfinite(a) ? a : 0.0);
  }
  const double total = cum.back();
  if (!(total > 0)) throw InputError("sample_surface: mesh has no face of positive area");

  DeterministicRandom rng(seed);
  Vertices points(count, 3);
  for (Eigen::Index k = 0; k < count; ++k) {
    const double u0 = rng.uniform() * total, u1 = rng.uniform(), u2 = rng.uniform();
    // First f with cum[f+1] > u0; zero-area faces own an empty interval and are never drawn.
    auto it = std::upper_bound(cum.begin() + 1, cum.end(), u0);
    if (it == cum.end()) --it;  // u0 rounds to the total
    Eigen::Index f = static_cast<Eigen::Index>(it - cum.begin()) - 1;
    while (f > 0 && cum[f + 1] == cum[f]) --f;  // never land on an empty interval
    const double s = std::sqrt(u1);
    const double w0 = 1.0 - s, w1 = s * (1.0 - u2), w2 = s * u2;
    points.row(k) = w0 * mesh.V.row(mesh.F(f, 0)) + w1 * mesh.V.row(mesh.F(f, 1)) +
                    w2 * mesh.V.row(mesh.F(f, 2));
  }
  return points;
}

Eigen::VectorXd distances_to_surface(const SurfaceBVH& surface, const Vertices& points) {
  const Eigen::Index n = points.rows();
  Eigen::VectorXd d(n);
#pragma omp parallel for schedule(dynamic, 256)
  for (Eigen::Index i = 0; i < n; ++i)
    d[i] = std::sqrt(surface.closest(points.row(i).transpose()).distance2);
  return d;
}

DirectedDistance summarize_distances(const Eigen::VectorXd& distances) {
  DirectedDistance r;
  if (distances.size() == 0) return r;
  double sum = 0.0, sum2 = 0.0, mx = 0.0;
  for (Eigen::Index i = 0; i < distances.size(); ++i) {
    const double x = distances[i];
    sum += x;
    sum2 += x * x;
    mx = std::max(mx, x);
  }
  const double n = static_cast<double>(distances.size());
  r.max = mx;
  r.mean = sum / n;
  r.mean_squared = sum2 / n;
  return r;
}

SurfaceDistances surface_distances(const Mesh& A, const Mesh& B,
                                   const SurfaceDistanceOptions& options) {
  validate(A, "first mesh");
  validate(B, "second mesh");
  const SurfaceBVH bvh_a(A), bvh_b(B);
  const Vertices xa = sample_surface(A, options.samples, options.seed);
  const Vertices xb = sample_surface(B, options.samples, options.seed);
  SurfaceDistances r;
  r.samples = options.samples;
  r.a_to_b = summarize_distances(distances_to_surface(bvh_b, xa));
  r.b_to_a = summarize_distances(distances_to_surface(bvh_a, xb));
  r.hausdorff = std::max(r.a_to_b.max, r.b_to_a.max);
  r.chamfer = r.a_to_b.mean + r.b_to_a.mean;
  r.chamfer_squared = r.a_to_b.mean_squared + r.b_to_a.mean_squared;
  return r;
}

Eigen::VectorXd vertex_distances_to_surface(const Mesh& A, const Mesh& B) {
  validate(B, "second mesh");
  const SurfaceBVH bvh(B);
  return distances_to_surface(bvh, A.V);
}

}  // namespace baresa
