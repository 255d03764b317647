// Mesh and array I/O: round trips for every format and every rejection of malformed input.
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/mesh_report.hpp>
#include <baresa/core/npy.hpp>
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_support.hpp"

using namespace baresa;
using baresa::test::asset;
using baresa::test::input_error;

namespace {
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

Mesh random_mesh(int nv, int nf, unsigned seed) {
  std::srand(seed);
  Mesh m;
  m.V = Vertices::Random(nv, 3) * 3.0;
  m.F.resize(nf, 3);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) m.F(f, k) = (f * 7 + k * 13 + static_cast<int>(seed)) % nv;
  return m;
}

std::string slurp(const std::string& path) { return baresa::test::read_file(path); }

}  // namespace

TEST_CASE("OBJ quads are triangulated and the cube is closed and outward") {
  const Mesh m = read_mesh(asset("cube_quads.obj"));
  CHECK(m.V.rows() == 8);
  CHECK(m.F.rows() == 12);
  const MeshReport r = report(m);
  CHECK(r.boundary_edges == 0);
  CHECK(r.non_manifold_edges == 0);
  CHECK(r.components == 1);
  CHECK(r.euler_characteristic == 2);
  CHECK(r.area == doctest::Approx(6.0));
  CHECK(r.signed_volume == doctest::Approx(1.0));
}

TEST_CASE("OBJ relative indices and v/vt/vn forms") {
  const Mesh m = read_mesh(asset("tetra_relative.obj"));
  CHECK(m.V.rows() == 4);
  CHECK(m.F.rows() == 4);
  CHECK(m.F(0, 0) == 0);
  CHECK(m.F(0, 1) == 2);
  CHECK(report(m).boundary_edges == 0);
}

TEST_CASE("PLY ascii, binary little and big endian read the same cube") {
  const Mesh a = read_mesh(asset("cube_ascii.ply"));
  const Mesh le = read_mesh(asset("cube_binary_le.ply"));
  const Mesh be = read_mesh(asset("cube_binary_be.ply"));
  const Mesh obj = read_mesh(asset("cube_quads.obj"));
  for (const Mesh* m : {&a, &le, &be}) {
    CHECK(m->V.rows() == 8);
    CHECK(m->F.rows() == 12);
    CHECK((m->V - obj.V).cwiseAbs().maxCoeff() == 0.0);
    CHECK(report(*m).signed_volume == doctest::Approx(1.0));
  }
}

TEST_CASE("round trips: OBJ and PLY keep every bit of double coordinates, NPY keeps types") {
  const Mesh m = random_mesh(50, 80, 3);
  const std::string dir = test::scratch_dir("io");
  for (const char* ext : {".obj", ".ply"}) {
    const std::string path = dir + "/m" + ext;
    write_mesh(path, m);
    const Mesh back = read_mesh(path);
    CHECK(back.V == m.V);
    CHECK(back.F == m.F);
  }
  write_mesh(dir + "/v.npy", m);
  CHECK(read_npy_vertices(dir + "/v.npy") == m.V);
  for (NpyType t : {NpyType::Float32, NpyType::Float64, NpyType::Int32, NpyType::Int64}) {
    NpyArray a;
    a.type = t;
    a.shape = {2, 3, 2};
    for (int i = 0; i < 12; ++i) a.data.push_back(i - 5);
    write_npy(dir + "/a.npy", a);
    const NpyArray b = read_npy(dir + "/a.npy");
    CHECK(b.type == t);
    CHECK(b.shape == a.shape);
    CHECK(b.data == a.data);
  }
  // 1-D shape is written as "(n,)".
  NpyArray one;
  one.shape = {3};
  one.data = {1, 2, 3};
  write_npy(dir + "/one.npy", one);
  CHECK(contains(slurp(dir + "/one.npy"), "'shape': (3,)"));
  CHECK(read_npy(dir + "/one.npy").shape == std::vector<std::int64_t>{3});
  // Header is padded so that the data starts on a 64-byte boundary.
  CHECK((slurp(dir + "/one.npy").size() - 3 * 8) % 64 == 0);
  // Nothing temporary is left behind.
  for (const auto& e : std::filesystem::directory_iterator(dir))
    CHECK(!contains(e.path().filename().string(), ".tmp."));
  std::filesystem::remove_all(dir);
}

TEST_CASE("NPY fixtures of every supported dtype and version") {
  const NpyArray f32 = read_npy(asset("v_f32.npy"));
  CHECK(f32.type == NpyType::Float32);
  CHECK(f32.shape == std::vector<std::int64_t>{4, 3});
  CHECK(f32.data[11] == 11.0);
  const NpyArray f64 = read_npy(asset("v_f64_v2.npy"));
  CHECK(f64.type == NpyType::Float64);
  CHECK(f64.data[3] == 1.5);
  const NpyArray i32 = read_npy(asset("i_i32.npy"));
  CHECK(i32.data == std::vector<double>{-2, -1, 0, 1, 2});
  const NpyArray i64 = read_npy(asset("i_i64.npy"));
  CHECK(i64.data[2] == 1099511627776.0);
  CHECK(read_npy_vertices(asset("v_f32.npy")).rows() == 4);
}

TEST_CASE("malformed OBJ files are rejected with the file and line") {
  const std::string nan = input_error([] { read_mesh(asset("bad_nan.obj")); });
  CHECK(contains(nan, "bad_nan.obj:2"));
  CHECK(contains(nan, "non-finite"));
  CHECK(contains(input_error([] { read_mesh(asset("bad_inf.obj")); }), "bad_inf.obj:3"));
  const std::string idx = input_error([] { read_mesh(asset("bad_index.obj")); });
  CHECK(contains(idx, "bad_index.obj:4"));
  CHECK(contains(idx, "out of range"));
  CHECK(contains(input_error([] { read_mesh(asset("bad_relative.obj")); }), "out of range"));
  CHECK(contains(input_error([] { read_mesh(asset("bad_zero_index.obj")); }), "out of range"));
  CHECK(contains(input_error([] { read_mesh(asset("empty.obj")); }), "empty.obj: no vertices"));
  CHECK(contains(input_error([] { read_mesh(asset("no_faces.obj")); }), "no faces"));
  CHECK(contains(input_error([] { read_mesh(asset("bad_vertex.obj")); }), "three coordinates"));
  // A file cut off inside its last face line (no newline after it) is refused at that line;
  // the same faces ending with the newline load.
  const std::string cut = input_error([] { read_mesh(asset("bad_truncated.obj")); });
  CHECK(contains(cut, "bad_truncated.obj:8"));
  CHECK(contains(cut, "cut off"));
  std::istringstream whole(baresa::test::read_file(asset("bad_truncated.obj")) + "\n");
  CHECK(read_obj(whole, "whole.obj").F.rows() == 4);
  std::istringstream slash("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/\n");
  CHECK_THROWS_WITH_AS(read_obj(slash, "slash.obj"), doctest::Contains("slash.obj:4"), InputError);
  CHECK(contains(input_error([] { read_mesh(asset("does_not_exist.obj")); }), "cannot open"));
  CHECK(contains(input_error([] { read_mesh(asset("mesh.stl")); }), "unknown mesh format"));
}

TEST_CASE("malformed PLY files are rejected with the file and element") {
  const std::string tr = input_error([] { read_mesh(asset("bad_truncated.ply")); });
  CHECK(contains(tr, "bad_truncated.ply"));
  CHECK(contains(tr, "truncated binary data in element 'face' 5"));
  const std::string idx = input_error([] { read_mesh(asset("bad_index.ply")); });
  CHECK(contains(idx, "element 'face' 2 references vertex 8"));
  const std::string nan = input_error([] { read_mesh(asset("bad_nan.ply")); });
  CHECK(contains(nan, "vertex 5 has a non-finite coordinate"));
  CHECK(contains(input_error([] { read_mesh(asset("bad_header.ply")); }), "no faces"));
  CHECK(contains(input_error([] { read_mesh(asset("not_a.ply")); }), "not a PLY file"));
}

TEST_CASE("malformed NPY files are rejected") {
  CHECK(contains(input_error([] { read_npy(asset("bad_truncated.npy")); }), "truncated NPY data"));
  CHECK(contains(input_error([] { read_npy(asset("bad_bigendian.npy")); }), "unsupported NPY dtype"));
  CHECK(contains(input_error([] { read_npy(asset("bad_fortran.npy")); }), "Fortran"));
  CHECK(contains(input_error([] { read_npy(asset("bad_magic.npy")); }), "bad magic"));
  CHECK(contains(input_error([] { read_npy_vertices(asset("bad_nan.npy")); }), "non-finite"));
  CHECK(contains(input_error([] { read_npy_vertices(asset("i_i32.npy")); }), "(n, 3)"));
}

TEST_CASE("zero-area faces, boundaries and non-manifold edges are reported, not rejected") {
  const MeshReport fan = report(read_mesh(asset("open_fan.obj")));
  CHECK(fan.boundary_edges == 5);
  CHECK(fan.components == 1);
  const MeshReport nm = report(read_mesh(asset("nonmanifold_edge.obj")));
  CHECK(nm.non_manifold_edges == 1);
  const MeshReport deg = report(read_mesh(asset("degenerate.obj")));
  CHECK(deg.zero_area_faces == 1);
}

TEST_CASE("validate rejects out-of-range indices and empty meshes built in code") {
  Mesh m;
  m.V = Vertices::Zero(3, 3);
  m.F = Faces(1, 3);
  m.F << 0, 1, 3;
  CHECK(contains(input_error([&] { validate(m, "code"); }), "code: face 0 references vertex 3"));
  m.F = Faces(0, 3);
  CHECK(contains(input_error([&] { validate(m, "code"); }), "no faces"));
}

TEST_CASE("mean_edge_length counts each face's three edges (a shared edge twice)") {
  // The unit square as two triangles: edges 1, 1, √2 per face.
  Mesh m;
  m.V = Vertices(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  m.F = Faces(2, 3);
  m.F << 0, 1, 2, 0, 2, 3;
  CHECK(mean_edge_length(m) == doctest::Approx((2.0 + std::sqrt(2.0)) / 3.0).epsilon(1e-14));
  m.V *= 0.01;  // scales with the mesh
  CHECK(mean_edge_length(m) == doctest::Approx(0.01 * (2.0 + std::sqrt(2.0)) / 3.0).epsilon(1e-14));
  m.F = Faces(0, 3);
  CHECK(mean_edge_length(m) == 0.0);
}
