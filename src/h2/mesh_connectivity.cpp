#include <baresa/core/error.hpp>
#include <baresa/h2/mesh_connectivity.hpp>
#include <string>

namespace baresa {

VertexFaceIncidence vertex_face_incidence(const Faces& F, Eigen::Index num_vertices) {
  VertexFaceIncidence inc;
  inc.offset.assign(static_cast<size_t>(num_vertices) + 1, 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = F(f, c);
      if (v < 0 || v >= num_vertices)
        throw InputError("face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                         " of a mesh with " + std::to_string(num_vertices) + " vertices");
      ++inc.offset[static_cast<size_t>(v) + 1];
    }
  for (Eigen::Index v = 0; v < num_vertices; ++v) inc.offset[v + 1] += inc.offset[v];
  inc.corner.resize(static_cast<size_t>(3 * F.rows()));
  std::vector<int> fill(inc.offset.begin(), inc.offset.end() - 1);
  // Faces in increasing order, so each vertex's list is sorted by face.
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) inc.corner[fill[F(f, c)]++] = static_cast<int>(3 * f + c);
  return inc;
}

}  // namespace baresa
