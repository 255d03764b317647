#pragma once
// How much of a scan a registered body leaves unexplained: the fraction of the scan's area
// farther than a distance d from the body's surface,
//   u = |{ x_i : dist(x_i, body) > d }| / K
// over K area-uniform samples x_i of the scan (scan/surface_distances.hpp: the same samples
// and exact point-to-triangle distances as the Chamfer of the fit metrics). A body in the
// wrong pose or heading leaves a limb or the trunk of the scan tens of centimetres from any of
// its faces; a right one leaves the noise and the rims of holes, millimetres away. Holes in
// the scan and the side a single camera did not see cost nothing: only the scan is measured
// against the body, never the body against the scan.
#include <baresa/core/mesh.hpp>
#include <optional>
#include <string>

namespace baresa {

struct UnexplainedScan {
  double distance = 0.0;   // d, in the meshes' units (metres for a registration)
  double fraction = 0.0;   // u, in [0, 1]
  Eigen::Index samples = 0;  // K
};

// Throws InputError when the scan has no area or the body no faces, or d is not positive.
UnexplainedScan unexplained_scan(const Mesh& scan, const Mesh& body, double distance,
                                 Eigen::Index samples = 20000);

// The warning a result carries when u > warning_above (a sentence naming the fraction and the
// distance, d in metres); none otherwise.
std::optional<std::string> unexplained_warning(const UnexplainedScan& u, double warning_above);

}  // namespace baresa
