#pragma once
// Iso-surface re-meshing: the surface is replaced by the zero level set of its signed
// distance, sampled on a regular grid and polygonised by marching tetrahedra (six Kuhn
// tetrahedra per cube, sharing their diagonals, so the result is closed and manifold by
// construction). The sign is an inside test by winding numbers along rays parallel to the
// three axes (majority vote; exact edge and vertex hits resolved by symbolic perturbation),
// so overlapping closed parts (touching limbs) give their union and small holes in the
// input are tolerated; optionally the solid is closed against narrow outside space. Optionally each vertex is then moved to its closest point on the
// input surface (reverted where that would flip a face) and relaxed tangentially.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>

namespace baresa {

struct RemeshOptions {
  double voxel = 0.01;       // grid spacing in metres (> 0)
  bool project = true;       // move vertices onto the input surface (closest point)
  int relax_iterations = 2;  // tangential smoothing passes, each followed by re-projection
  // Morphological closing of the solid against the outside, in voxels (0 = off): outside
  // space a ball of this radius (a (2r+1)^3 cube of grid points) cannot reach from the grid's
  // border counts as inside, as a scanner would see it: cavities behind narrow openings
  // (mouth, eye sockets), slits and enclosed voids. The new surface spanning such an opening
  // is not projected (it is not on the input).
  int close_radius = 0;
  // Largest number of grid points (guards against a voxel far too small for the mesh).
  long long max_grid_points = 60'000'000;
};

struct RemeshResult {
  Mesh mesh;
  // For every output vertex, its closest point on the input surface: input face index and
  // barycentric weights (the ground-truth correspondence to the input's connectivity).
  Eigen::VectorXi source_face;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> source_barycentric;
  Eigen::Vector3i grid_size{0, 0, 0};  // grid points along x, y, z
  Eigen::Index closing_vertices = 0;    // vertices on the closing surface (not projected)
};

// Throws InputError for an invalid mesh, a non-positive voxel, a grid above
// max_grid_points, or a surface with no inside at this voxel size.
RemeshResult remesh_isosurface_detailed(const Mesh& surface, const RemeshOptions& opts);
Mesh remesh_isosurface(const Mesh& surface, double voxel);

// Inside test of the grid points o + h (i, j, k), i < n.x, ...: 1 inside, 0 outside, index
// i + n.x (j + n.y k). Exposed for tests.
std::vector<unsigned char> inside_grid(const Mesh& surface, const Eigen::Vector3d& origin,
                                       double h, const Eigen::Vector3i& n);

}  // namespace baresa
