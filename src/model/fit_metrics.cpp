#include <baresa/core/error.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/scan/deterministic_random.hpp>
#include <baresa/scan/surface_bvh.hpp>
#include <baresa/varifold/varifold.hpp>
#include <algorithm>
#include <cmath>
#include <vector>

namespace baresa {

Vertices surface_samples(const Mesh& mesh, int count, std::uint64_t seed) {
  const Eigen::Index nF = mesh.F.rows();
  std::vector<double> cumulative(static_cast<size_t>(nF));
  double total = 0.0;
  for (Eigen::Index f = 0; f < nF; ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[static_cast<size_t>(f)] = total;
  }
  if (!(total > 0)) throw InputError("surface samples: mesh has no area");
  DeterministicRandom rng(seed);
  Vertices out(count, 3);
  for (int s = 0; s < count; ++s) {
    const double u = rng.uniform() * total;
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), u);
    const Eigen::Index f = std::min<Eigen::Index>(it - cumulative.begin(), nF - 1);
    double r1 = rng.uniform(), r2 = rng.uniform();
    if (r1 + r2 > 1.0) {  // reflect into the triangle: uniform barycentrics
      r1 = 1.0 - r1;
      r2 = 1.0 - r2;
    }
    const Eigen::RowVector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                             c = mesh.V.row(mesh.F(f, 2));
    out.row(s) = a + r1 * (b - a) + r2 * (c - a);
  }
  return out;
}

Eigen::VectorXd distances_to_surface(const Vertices& points, const Mesh& mesh) {
  const SurfaceBVH bvh(mesh);
  Eigen::VectorXd d(points.rows());
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    d[i] = std::sqrt(bvh.closest(points.row(i).transpose()).distance2);
  return d;
}

FitMetrics fit_metrics(const Mesh& a, const Mesh& b, int samples, ComputeOptions compute) {
  FitMetrics m;
  m.samples = samples;
  const Eigen::VectorXd dab = distances_to_surface(surface_samples(a, samples, 1), b);
  const Eigen::VectorXd dba = distances_to_surface(surface_samples(b, samples, 2), a);
  m.chamfer = dab.mean() + dba.mean();
  m.chamfer_squared = dab.squaredNorm() / samples + dba.squaredNorm() / samples;
  VarifoldOptions vo;
  vo.sigma = 0.025;
  vo.kernel = OrientationKernel::Varifold;
  vo.compute = compute;
  const VarifoldKernel k(vo);
  m.varifold = std::max(0.0, k.distance(a, b));
  m.sqrt_varifold = std::sqrt(m.varifold);
  return m;
}

}  // namespace baresa
