#include <baresa/core/error.hpp>
#include <baresa/model/unexplained_scan.hpp>
#include <baresa/scan/surface_bvh.hpp>
#include <baresa/scan/surface_distances.hpp>
#include <cmath>
#include <cstdio>

namespace baresa {

UnexplainedScan unexplained_scan(const Mesh& scan, const Mesh& body, double distance, Eigen::Index samples) {
  if (!(distance > 0) || !std::isfinite(distance))
    throw InputError("unexplained scan: the distance must be positive and finite");
  if (body.F.rows() == 0) throw InputError("unexplained scan: the body has no faces");
  const Vertices x = sample_surface(scan, samples, kDefaultSampleSeed);
  const Eigen::VectorXd d = distances_to_surface(SurfaceBVH(body), x);
  UnexplainedScan u;
  u.distance = distance;
  u.samples = x.rows();
  u.fraction = x.rows() > 0 ? static_cast<double>((d.array() > distance).count()) / static_cast<double>(x.rows()) : 0.0;
  return u;
}

std::optional<std::string> unexplained_warning(const UnexplainedScan& u, double warning_above) {
  if (!(u.fraction > warning_above)) return std::nullopt;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "%.1f %% of the scan lies farther than %.0f mm from the registered body (warning above %.1f %%): "
                "a wrong pose or heading, or something in the scan that is not the body; compare registered.obj "
                "with the scan",
                100.0 * u.fraction, 1e3 * u.distance, 100.0 * warning_above);
  return std::string(buf);
}

}  // namespace baresa
