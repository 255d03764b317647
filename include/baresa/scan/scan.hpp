#pragma once
// Simulated 3-D scans of a (posed) body: an unregistered mesh of a different connectivity
// and resolution (iso-surface re-meshing), optionally seen only from a few cameras, with
// holes and Gaussian noise along the normals. Deterministic: the same input, options and
// seed give bitwise the same scan.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <cstdint>
#include <vector>

namespace baresa {

// Upper bound on ScanOptions::holes: placing H patches apart costs O(100 H^2) distance
// checks (1000 holes: well under a second; 100000 would take hours).
constexpr int max_scan_holes = 1000;

struct ScanOptions {
  double voxel = 0.01;       // re-meshing grid spacing (m)
  double noise = 0.0;        // standard deviation of the offset along vertex normals (m)
  int holes = 0;             // patches removed around random surface points
  double hole_radius = 0.05; // mean patch radius (m); each radius is uniform in [0.5, 1.5] x this
  bool partial = false;      // keep only faces seen by the cameras
  int cameras = 4;           // cameras evenly spaced in azimuth around +Y, the first in front (+Z)
  double camera_elevation_deg = 20.0;  // cameras look down at the body by this angle
  double grazing_deg = 80.0; // faces seen more obliquely than this are not captured
  bool project = true;       // project re-meshed vertices onto the input surface
  int relax_iterations = 2;  // tangential smoothing passes of the re-meshing
  // Closing radius in voxels (RemeshOptions::close_radius): outside space that a ball of this
  // radius cannot reach (mouth and eye-socket cavities, narrow slits) is filled, as a scanner
  // sees the body. 0 keeps every cavity of the input.
  int close_radius = 1;
  // Components with fewer faces than this fraction of the largest one are dropped.
  double min_component_fraction = 0.01;
  std::uint64_t seed = 0;
};

struct ScanResult {
  Mesh mesh;
  // Ground truth per scan vertex: the input face and barycentric weights of the point the
  // vertex came from (its closest point on the input before noise).
  Eigen::VectorXi source_face;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> source_barycentric;
  Eigen::VectorXd noise_offset;  // signed offset along the normal applied to each vertex (m)
  int holes_cut = 0;             // hole centres placed
  Eigen::Index remeshed_vertices = 0;  // before partial view, holes and clean-up
};

// Throws InputError for an invalid mesh or options.
// The option ranges simulate_scan and scan_meshed_surface refuse before any work, as an
// InputError "scan: NAME must be ..., got V" (core/option_range.hpp): voxel > 0, noise >= 0,
// holes 0..max_scan_holes, hole_radius > 0 (with holes), cameras 1..64, close_radius 0..16.
void check_scan_options(const ScanOptions& opts);
ScanResult simulate_scan_detailed(const Mesh& posed_body, const ScanOptions& opts);
Mesh simulate_scan(const Mesh& posed_body, const ScanOptions& opts);

// The steps of a scan after meshing, on a surface that is already meshed (by
// remesh_isosurface_detailed, or an alternative topology bound to the body), in scan order:
// partial view (depth pixels of opts.voxel / 4 metres), holes, clean-up (pinched vertices,
// components below min_component_fraction), noise along the normals. source_face and
// source_barycentric give each input vertex's ground truth on the body and are carried to
// the scan's vertices. The re-meshing options (project, relax_iterations, close_radius) are
// not used. simulate_scan_detailed is remesh_isosurface_detailed followed by this.
// Throws InputError for an invalid mesh, mismatched ground truth, invalid options or when
// nothing of the surface is left.
ScanResult scan_meshed_surface(const Mesh& surface, const Eigen::VectorXi& source_face,
                               const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& source_barycentric,
                               const ScanOptions& opts);

// The individual steps, for reuse and tests.

// Offsets every vertex along its area-weighted normal by sigma * N(0, 1); returns the
// offsets (in vertex order, drawn in that order from DeterministicRandom(seed)).
Eigen::VectorXd add_normal_noise(Mesh& mesh, double sigma, std::uint64_t seed);

// Which faces lie within a patch around `count` random surface points (area-uniform;
// centres kept at least 2.5 radii apart where possible). Writes the centres if asked.
std::vector<bool> hole_faces(const Mesh& mesh, int count, double mean_radius, std::uint64_t seed,
                             std::vector<Eigen::Vector3d>* centres = nullptr);

// Which faces are seen by at least one of `cameras` orthographic cameras around the vertical
// axis (a depth buffer per camera with pixels of pixel_size metres; a face counts as seen
// when it faces the camera within grazing_deg and its centroid passes the depth test).
std::vector<bool> visible_faces(const Mesh& mesh, int cameras, double elevation_deg,
                                double grazing_deg, double pixel_size);

}  // namespace baresa
