#pragma once
// Marching tetrahedra on a regular grid: every cube of eight grid nodes is split into six Kuhn
// tetrahedra around its main diagonal (the split is the same in every cube, so neighbouring
// tetrahedra share faces), and each tetrahedron with inside and outside corners contributes
// one triangle or a quad (two triangles, split along the shorter diagonal). The result is a
// closed 2-manifold by construction; a vertex lies on the grid edge whose sign changes and is
// shared (welded) by every tetrahedron using that edge; faces point from inside to outside.
// Used by the scan component's iso-surface re-meshing and the synth component's implicit
// bodies.
#include <Eigen/Core>
#include <array>
#include <baresa/core/mesh.hpp>
#include <cstdint>
#include <functional>
#include <vector>

namespace baresa {

// Nodes origin + spacing (i, j, k), 0 <= i < size.x, ..., numbered i + size.x (j + size.y k).
struct IsoGrid {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double spacing = 1.0;
  Eigen::Vector3i size{0, 0, 0};

  std::int64_t nodes() const { return std::int64_t(size.x()) * size.y() * size.z(); }
  std::int64_t index(int i, int j, int k) const {
    return i + std::int64_t(size.x()) * (j + std::int64_t(size.y()) * k);
  }
  Eigen::Vector3d position(std::int64_t id) const;
};

// Where the surface crosses the grid edge from node a to node b (one inside, one outside):
// the vertex is position(a) + t (position(b) - position(a)), t in (0, 1).
using EdgeCrossing = std::function<double(std::int64_t a, std::int64_t b)>;

struct MarchedSurface {
  Mesh mesh;
  // Per vertex, the nodes (a, b) of its grid edge, as passed to the EdgeCrossing.
  std::vector<std::array<std::int64_t, 2>> vertex_edge;
};

// Polygonises the boundary of the inside nodes (inside[index] != 0, one entry per node). The
// crossing is asked only about sign-changing edges, so the field needs values only in the
// narrow band of nodes next to the surface. Throws InputError when `inside` does not match the
// grid or the grid has fewer than 2 nodes along an axis.
MarchedSurface marching_tetrahedra(const IsoGrid& grid, const std::vector<unsigned char>& inside,
                                   const EdgeCrossing& crossing);

// The zero set of a field sampled at every node (value < 0 inside): vertices at the linear
// zero crossing of their edge, t = v_a / (v_a - v_b), clamped to [t_margin, 1 - t_margin] so
// no vertex lands on a grid node.
MarchedSurface marching_tetrahedra(const IsoGrid& grid, const std::vector<double>& value, double t_margin = 1e-3);

}  // namespace baresa
