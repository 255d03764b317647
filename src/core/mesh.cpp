#include <baresa/core/error.hpp>
#include <baresa/core/mesh.hpp>
#include <cmath>

namespace baresa {

void validate_vertices(const Vertices& V, const std::string& name) {
  if (V.rows() == 0) throw InputError(name + ": no vertices");
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(V(i, k)))
        throw InputError(name + ": vertex " + std::to_string(i) + " has a non-finite coordinate");
}

void validate(const Mesh& mesh, const std::string& name) {
  validate_vertices(mesh.V, name);
  if (mesh.F.rows() == 0) throw InputError(name + ": mesh has no faces");
  const Eigen::Index n = mesh.V.rows();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int i = mesh.F(f, k);
      if (i < 0 || i >= n)
        throw InputError(name + ": face " + std::to_string(f) + " references vertex " +
                         std::to_string(i) + " but there are only " + std::to_string(n) +
                         " vertices");
    }
}

}  // namespace baresa
