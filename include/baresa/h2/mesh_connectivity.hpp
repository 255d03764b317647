#pragma once
// Vertex -> (face, corner) incidence of a triangle mesh in compressed-row form. Used for
// deterministic per-vertex gathers of per-corner contributions (no atomics): vertex v owns the
// entries corner[offset[v] .. offset[v+1]), each the index 3 f + c of corner c of face f, in
// increasing face order, so every gather sums in one fixed order.
#include <Eigen/Core>
#include <baresa/core/mesh.hpp>
#include <vector>

namespace baresa {

struct VertexFaceIncidence {
  std::vector<int> offset;  // num_vertices + 1 entries
  std::vector<int> corner;  // 3 * num_faces entries: 3 f + c

  Eigen::Index num_vertices() const { return static_cast<Eigen::Index>(offset.size()) - 1; }
  int valence(Eigen::Index v) const { return offset[v + 1] - offset[v]; }
};

// Throws InputError when a face index lies outside [0, num_vertices).
VertexFaceIncidence vertex_face_incidence(const Faces& F, Eigen::Index num_vertices);

}  // namespace baresa
