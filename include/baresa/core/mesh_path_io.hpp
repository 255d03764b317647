#pragma once
// A path of meshes of one connectivity read from files (the energy of a path, `baresa energy`):
// OBJ/PLY meshes, and NPY vertex arrays (n x 3), which take the faces of the first OBJ/PLY
// file among them.
#include <baresa/core/mesh.hpp>
#include <string>
#include <vector>

namespace baresa {

struct MeshPath {
  Faces F;                        // the connectivity of every point
  std::vector<Vertices> points;   // one per file, in order
  std::size_t faces_from = 0;     // the index of the file that gave F
};

// InputError naming the file when no file has faces, or when a point's vertex count or faces
// differ from those of the file that gave F; every NPY point is validated on F.
MeshPath read_mesh_path(const std::vector<std::string>& files);

}  // namespace baresa
