#include <baresa/core/mesh_path_io.hpp>

#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>

namespace baresa {

MeshPath read_mesh_path(const std::vector<std::string>& files) {
  std::vector<Mesh> meshes;
  for (const auto& f : files) {
    if (mesh_format_from_path(f) == MeshFormat::Npy) {
      Mesh m;
      m.V = read_npy_vertices(f);
      meshes.push_back(std::move(m));
    } else {
      meshes.push_back(read_mesh(f));
    }
  }
  MeshPath path;
  while (path.faces_from < meshes.size() && meshes[path.faces_from].F.rows() == 0) ++path.faces_from;
  if (path.faces_from == meshes.size())
    throw InputError((files.empty() ? std::string("path") : files[0]) +
                     ": no point of the path is an OBJ/PLY mesh (NPY vertex arrays take the faces of one)");
  const Mesh& ref = meshes[path.faces_from];
  const std::string& ref_name = files[path.faces_from];
  for (size_t i = 0; i < meshes.size(); ++i) {
    const Mesh& m = meshes[i];
    if (m.V.rows() != ref.V.rows())
      throw InputError(files[i] + ": has " + std::to_string(m.V.rows()) + " vertices, " + ref_name + " has " +
                       std::to_string(ref.V.rows()) + " (all meshes of a path need one connectivity)");
    if (m.F.rows() != 0 && m.F != ref.F)
      throw InputError(files[i] + ": its faces differ from those of " + ref_name +
                       " (all meshes of a path need one connectivity)");
    if (m.F.rows() == 0) validate(Mesh{m.V, ref.F}, files[i]);
    path.points.push_back(m.V);
  }
  path.F = ref.F;
  return path;
}

}  // namespace baresa
