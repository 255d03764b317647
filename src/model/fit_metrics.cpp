#include <baresa/cl/compute_choice.hpp>
#include <baresa/core/error.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/varifold/varifold.hpp>
#include <algorithm>
#include <cmath>

namespace baresa {

FitMetrics fit_metrics(const Mesh& a, const Mesh& b, int samples, ComputeOptions compute) {
  FitMetrics m;
  m.samples = samples;
  SurfaceDistanceOptions so;
  so.samples = samples;
  const SurfaceDistances d = surface_distances(a, b, so);
  m.chamfer = d.chamfer;
  m.chamfer_squared = d.chamfer_squared;
  // As compare_meshes with its defaults: truncated sums, fp64 or the fp32 fallback.
  VarifoldOptions vo;
  vo.sigma = kFitSigma;
  vo.kernel = OrientationKernel::Varifold;
  vo.truncate = true;
  vo.compute = choose_compute(compute, Fp64Fallback::Float32).compute;
  const VarifoldKernel k(vo);
  m.varifold = std::max(0.0, k.distance(a, b));
  m.sqrt_varifold = std::sqrt(m.varifold);
  return m;
}

}  // namespace baresa
