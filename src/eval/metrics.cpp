#include <algorithm>
#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/error.hpp>
#include <baresa/eval/metrics.hpp>
#include <baresa/core/deterministic_random.hpp>
#include <baresa/varifold/varifold.hpp>
#include <chrono>
#include <cmath>
#include <vector>

namespace baresa {

bool same_connectivity(const Mesh& A, const Mesh& B) {
  return A.V.rows() == B.V.rows() && A.F.rows() == B.F.rows() && A.F == B.F;
}

std::optional<VertexErrors> vertex_errors(const Mesh& A, const Mesh& B) {
  if (!same_connectivity(A, B) || A.V.rows() == 0) return std::nullopt;
  VertexErrors e;
  for (Eigen::Index v = 0; v < A.V.rows(); ++v) {
    const double d2 = (A.V.row(v) - B.V.row(v)).squaredNorm();
    e.mse += d2;
    e.mean += std::sqrt(d2);
  }
  e.mse /= static_cast<double>(A.V.rows());
  e.mean /= static_cast<double>(A.V.rows());
  return e;
}

Comparison compare_meshes(const Mesh& A, const Mesh& B, const CompareOptions& options) {
  if (!(options.sigma > 0) || !std::isfinite(options.sigma))
    throw InputError("compare: sigma must be a positive number of metres");
  if (options.surface.samples < 1 || options.surface.samples > kMaxSurfaceSamples)
    throw InputError("compare: samples: expected 1 .. " + std::to_string(kMaxSurfaceSamples) +
                     " points per mesh, got " + std::to_string(options.surface.samples));
  const auto t0 = std::chrono::steady_clock::now();
  Comparison c;
  c.sigma = options.sigma;
  c.surface = surface_distances(A, B, options.surface);
  c.vertex = vertex_errors(A, B);

  VarifoldOptions vo;
  vo.sigma = options.sigma;
  vo.kernel = OrientationKernel::Varifold;
  vo.truncate = !options.dense;
  vo.compute = choose_compute(options.compute, Fp64Fallback::Float32).compute;
  const VarifoldKernel kernel(vo);
  c.varifold = kernel.distance(A, B);
  c.sqrt_varifold = std::sqrt(std::max(c.varifold, 0.0));  // D >= 0; rounding may give -0
  c.device = kernel.device_name();
  c.precision = vo.compute.backend == Backend::Reference ? "double"
                                                          : to_string(vo.compute.precision);
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

}  // namespace baresa
