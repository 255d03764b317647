#pragma once
// Topological and geometric summary of a mesh (`baresa info`).
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>

namespace baresa {

struct MeshReport {
  Eigen::Index vertices = 0;
  Eigen::Index faces = 0;
  double area = 0.0;
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d bbox_max = Eigen::Vector3d::Zero();
  Eigen::Index edges = 0;
  Eigen::Index boundary_edges = 0;      // edges with exactly one incident face
  Eigen::Index non_manifold_edges = 0;  // edges with three or more incident faces
  Eigen::Index components = 0;          // connected components of the face graph (shared vertices)
  Eigen::Index zero_area_faces = 0;     // area <= 1e-12 * (bbox diagonal)^2
  Eigen::Index unreferenced_vertices = 0;
  Eigen::Index euler_characteristic = 0;  // V - E + F over referenced vertices
  double signed_volume = 0.0;             // > 0 for a closed, outward-oriented surface
};

MeshReport report(const Mesh& mesh);

// Per-face areas |e1 x e2| / 2.
Eigen::VectorXd face_areas(const Mesh& mesh);

}  // namespace baresa
