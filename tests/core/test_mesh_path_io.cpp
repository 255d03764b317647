// read_mesh_path: a path of one connectivity from OBJ/PLY meshes and NPY vertex arrays that
// borrow the faces of the first mesh.
#include <doctest/doctest.h>

#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/mesh_path_io.hpp>
#include <baresa/core/npy.hpp>
#include <filesystem>

#include "test_shapes.hpp"
#include "test_support.hpp"

namespace {
std::string message_of(const std::vector<std::string>& files) {
  try {
    baresa::read_mesh_path(files);
  } catch (const baresa::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("read_mesh_path: NPY points take the faces of the first mesh; a mismatch names the file") {
  namespace fs = std::filesystem;
  const std::string d = baresa::test::scratch_dir("mesh-path");
  const baresa::Mesh tet = baresa::test::tetrahedron();
  const std::string npy0 = d + "/p0.npy", obj = d + "/p1.obj", npy2 = d + "/p2.npy", short_npy = d + "/short.npy";
  baresa::write_npy(npy0, Eigen::MatrixXd(tet.V * 2.0));
  baresa::write_mesh(obj, tet);
  baresa::write_npy(npy2, Eigen::MatrixXd(tet.V.array() + 1.0));
  baresa::write_npy(short_npy, Eigen::MatrixXd(tet.V.topRows(3)));

  const baresa::MeshPath path = baresa::read_mesh_path({npy0, obj, npy2});
  CHECK(path.faces_from == 1);  // the first file with faces, not the first file
  CHECK(path.F == tet.F);
  REQUIRE(path.points.size() == 3);
  CHECK(path.points[0].isApprox(tet.V * 2.0));
  CHECK(path.points[1].isApprox(tet.V));
  CHECK(path.points[2].isApprox(baresa::Vertices(tet.V.array() + 1.0)));

  CHECK(message_of({npy0, npy2}).find("no point of the path is an OBJ/PLY mesh") != std::string::npos);
  const std::string count = message_of({obj, short_npy});
  CHECK(count.find(short_npy + ": has 3 vertices, " + obj + " has 4") == 0);
  baresa::Mesh other = tet;
  other.F.row(0) << 0, 1, 2;
  const std::string other_obj = d + "/other.obj";
  baresa::write_mesh(other_obj, other);
  CHECK(message_of({obj, other_obj}).find(other_obj + ": its faces differ from those of " + obj) == 0);
  fs::remove_all(d);
}
