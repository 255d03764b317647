#pragma once
// Single-view scans: a scan taken by one camera holds only the side of the body that camera
// saw. Its oriented faces tell which side: the visible surface is one depth layer over the
// image plane, so its area vector Σ_f a_f n_f points towards the camera with length the
// projected area, while a closed surface's area vector vanishes (a scan from all around, with
// holes, keeps it near 0). openness = |Σ a_f n_f| / Σ a_f separates the two (≈ 0.5–0.7 for a
// body seen from one side, below 0.05 for a body scanned from all around with a few holes).
//
// A model body compared with such a scan must be compared by the faces the same camera would
// see of it: faces_seen_from is the depth test the simulated scans use (scan.hpp's
// visible_faces), for one orthographic camera in any direction.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <vector>

namespace baresa {

struct ScanView {
  // Unit, from the surface towards the camera: the direction that maximises the 10 % quantile
  // of n · t over the rim's faces (smoothed normals; along the silhouette they are the most
  // oblique faces seen), searched from the area vector's direction. Zero when the area vector is.
  Eigen::Vector3d toward = Eigen::Vector3d::Zero();
  double openness = 0.0;                              // |Σ a_f n_f| / Σ a_f, in [0, 1]
};

// The scan's openness and its camera's direction.
ScanView scan_view(const Mesh& scan);

// Which faces an orthographic camera in direction `toward` (unit, from the surface towards the
// camera) sees: facing it within grazing_deg, and the centroid passing a depth test against a
// buffer of pixel_size metres.
std::vector<bool> faces_seen_from(const Mesh& mesh, const Eigen::Vector3d& toward, double grazing_deg,
                                  double pixel_size);

// The faces of a body that a single-view scan's camera sees, `toward` in the body's frame: the
// depth test above at a grazing angle of 80° (the simulated scans') and pixels of half the
// body's mean edge length (at least 5 mm; `mean_edge` > 0 gives that length, e.g. the
// template's for a body of its connectivity, so that a caller testing one body at many
// directions measures it once; 0: measured on `body`). Every face when none is seen.
Faces faces_seen_by_view(const Mesh& body, const Eigen::Vector3d& toward, double mean_edge = 0.0);

}  // namespace baresa
