#include <doctest/doctest.h>

#include <baresa/scan/mesh_cleanup.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/mesh_report.hpp>
#include <baresa/core/npy.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_shapes.hpp"
#include "test_support.hpp"

using namespace baresa;

namespace {
int run(const std::string& args) {
  const std::string cmd = test::cli() + " " + args + " >/dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
std::string read_all(const std::string& path) { return test::read_file(path); }
}  // namespace

TEST_CASE("baresa scan CLI") {
  const std::string dir = test::scratch_dir("scan-cli");
  const Mesh t = test::torus(0.1, 0.04, 48, 24);
  write_mesh(dir + "/t.ply", t);
  CHECK(run("scan " + dir + "/t.ply --out " + dir + "/a.ply --voxel 0.01") == 0);
  const Mesh a = read_mesh(dir + "/a.ply");
  const MeshReport r = report(a);
  CHECK(r.boundary_edges == 0);
  CHECK(r.euler_characteristic == 0);
  CHECK(a.V.rows() != t.V.rows());
  // Holes, noise, partial, correspondence; the same seed twice gives the same bytes.
  const std::string opts = " --voxel 0.01 --noise 0.5 --holes 2 --hole-radius 0.015 --partial --seed 3 --json";
  CHECK(run("scan " + dir + "/t.ply --out " + dir + "/b.ply --correspondence " + dir + "/b" + opts) == 0);
  CHECK(run("scan " + dir + "/t.ply --out " + dir + "/c.ply" + opts) == 0);
  CHECK(read_all(dir + "/b.ply") == read_all(dir + "/c.ply"));
  const Mesh b = read_mesh(dir + "/b.ply");
  CHECK(boundary_loops(b) >= 2);
  const NpyArray face = read_npy(dir + "/b_source_face.npy");
  CHECK(face.type == NpyType::Int32);
  CHECK(face.size() == b.V.rows());
  CHECK(read_npy(dir + "/b_source_barycentric.npy").size() == 3 * b.V.rows());
  CHECK(read_npy(dir + "/b_noise_offset.npy").size() == b.V.rows());
  CHECK(run("scan --help") == 0);
  CHECK(run("scan " + dir + "/t.ply") == 2);                                    // no --out
  CHECK(run("scan " + dir + "/missing.ply --out " + dir + "/d.ply") == 2);      // no such file
  CHECK(run("scan " + dir + "/t.ply --out " + dir + "/d.ply --voxel 0") == 2);  // bad voxel
  CHECK(run("scan " + dir + "/t.ply --out " + dir + "/d.ply --noise -1") == 2);
  CHECK(run("scan " + dir + "/t.ply --out " + dir + "/d.xyz") == 2);            // bad format
  CHECK(run("scan " + dir + "/t.ply --out " + dir + "/d.ply --voxel 0.000001") == 2);  // grid too big
  CHECK(!std::filesystem::exists(dir + "/d.ply"));
  std::filesystem::remove_all(dir);
}
