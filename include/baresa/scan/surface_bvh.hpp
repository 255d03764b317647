#pragma once
// Closest points on a triangle surface: an axis-aligned bounding-box hierarchy over the
// faces (median splits, leaves of at most 4 faces), queried depth-first nearer child first
// with box-distance pruning. Exact (not approximate); thread-safe queries.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <vector>

namespace baresa {

struct ClosestPoint {
  double distance2 = 0.0;          // squared Euclidean distance to the surface
  int face = -1;                   // index of the nearest face
  Eigen::Vector3d point;           // the closest point on that face
  Eigen::Vector3d barycentric;     // its weights for the face's vertices 0, 1, 2 (sum 1, >= 0)
};

class SurfaceBVH {
 public:
  // Keeps a copy of the mesh; throws InputError for a mesh without faces.
  explicit SurfaceBVH(const Mesh& mesh);
  ClosestPoint closest(const Eigen::Vector3d& p) const;
  const Mesh& mesh() const { return mesh_; }

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int begin = 0, end = 0;     // faces order_[begin, end) of a leaf
  };
  int build(int begin, int end, const std::vector<Eigen::Vector3d>& centroids);
  Mesh mesh_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

// Closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5);
// returns it and writes its barycentric weights.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                          Eigen::Vector3d& barycentric);

}  // namespace baresa
