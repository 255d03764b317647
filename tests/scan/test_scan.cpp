#include <doctest/doctest.h>

#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/error.hpp>
#include <baresa/scan/marching_tetrahedra.hpp>
#include <baresa/scan/mesh_cleanup.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/mesh_report.hpp>
#include <baresa/scan/remesh.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/scan/surface_bvh.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "test_shapes.hpp"
#include "test_support.hpp"

using namespace baresa;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Closed, edge- and vertex-manifold, no degenerate or duplicated faces, outward.
void check_closed_manifold(const Mesh& m, const std::string& what) {
  INFO(what);
  const MeshReport r = report(m);
  CHECK(r.boundary_edges == 0);
  CHECK(r.non_manifold_edges == 0);
  CHECK(r.zero_area_faces == 0);
  CHECK(r.unreferenced_vertices == 0);
  CHECK(r.signed_volume > 0);
  const auto fans = manifold_vertex_faces(m);
  CHECK(std::count(fans.begin(), fans.end(), false) == 0);
  std::set<std::array<int, 3>> seen;
  Eigen::Index duplicates = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    std::array<int, 3> t{m.F(f, 0), m.F(f, 1), m.F(f, 2)};
    std::sort(t.begin(), t.end());
    if (t[0] == t[1] || t[1] == t[2] || !seen.insert(t).second) ++duplicates;
  }
  CHECK(duplicates == 0);
}

// Largest distance from a's vertices to surface b.
double max_distance(const Mesh& a, const Mesh& b) {
  const SurfaceBVH bvh(b);
  double worst = 0;
  for (Eigen::Index i = 0; i < a.V.rows(); ++i)
    worst = std::max(worst, std::sqrt(bvh.closest(a.V.row(i).transpose()).distance2));
  return worst;
}

double mean_distance(const Mesh& a, const Mesh& b) {
  const SurfaceBVH bvh(b);
  double sum = 0;
  for (Eigen::Index i = 0; i < a.V.rows(); ++i)
    sum += std::sqrt(bvh.closest(a.V.row(i).transpose()).distance2);
  return sum / static_cast<double>(a.V.rows());
}

// Fraction of a's vertices farther than d from surface b.
double fraction_beyond(const Mesh& a, const Mesh& b, double d) {
  const SurfaceBVH bvh(b);
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < a.V.rows(); ++i)
    if (bvh.closest(a.V.row(i).transpose()).distance2 > d * d) ++n;
  return static_cast<double>(n) / static_cast<double>(a.V.rows());
}

double brute_distance2(const Mesh& m, const Eigen::Vector3d& p) {
  double best = 1e300;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    Eigen::Vector3d b;
    const Eigen::Vector3d q = closest_point_on_triangle(p, m.V.row(m.F(f, 0)).transpose(),
                                                        m.V.row(m.F(f, 1)).transpose(),
                                                        m.V.row(m.F(f, 2)).transpose(), b);
    best = std::min(best, (q - p).squaredNorm());
  }
  return best;
}

// Options that use every step of a scan (partial view, holes, noise) on a 10 cm torus.
ScanOptions every_step_options(std::uint64_t seed) {
  ScanOptions o;
  o.voxel = 0.008;
  o.noise = 0.0005;
  o.holes = 2;
  o.hole_radius = 0.015;
  o.partial = true;
  o.cameras = 3;
  o.seed = seed;
  return o;
}

std::string read_all(const std::string& path) { return baresa::test::read_file(path); }

}  // namespace

TEST_CASE("closest points: triangle regions and the BVH against brute force") {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  Eigen::Vector3d w;
  CHECK((closest_point_on_triangle({-1, -1, 0.5}, a, b, c, w) - a).norm() < 1e-15);
  CHECK(w.isApprox(Eigen::Vector3d(1, 0, 0)));
  CHECK((closest_point_on_triangle({0.5, -2, 1}, a, b, c, w) - Eigen::Vector3d(0.5, 0, 0)).norm() < 1e-15);
  CHECK((closest_point_on_triangle({1, 1, 0}, a, b, c, w) - Eigen::Vector3d(0.5, 0.5, 0)).norm() < 1e-15);
  CHECK((closest_point_on_triangle({0.2, 0.3, -4}, a, b, c, w) - Eigen::Vector3d(0.2, 0.3, 0)).norm() < 1e-15);
  CHECK(w.isApprox(Eigen::Vector3d(0.5, 0.2, 0.3)));

  const Mesh t = test::torus(0.1, 0.03, 40, 16);
  const SurfaceBVH bvh(t);
  DeterministicRandom rng(3);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d p(0.3 * rng.uniform() - 0.15, 0.1 * rng.uniform() - 0.05, 0.3 * rng.uniform() - 0.15);
    const ClosestPoint cp = bvh.closest(p);
    CHECK(cp.distance2 == doctest::Approx(brute_distance2(t, p)).epsilon(1e-12));
    const Eigen::Vector3d q = cp.barycentric[0] * t.V.row(t.F(cp.face, 0)).transpose() +
                              cp.barycentric[1] * t.V.row(t.F(cp.face, 1)).transpose() +
                              cp.barycentric[2] * t.V.row(t.F(cp.face, 2)).transpose();
    CHECK((q - cp.point).norm() < 1e-12);
  }
  CHECK_THROWS_AS(SurfaceBVH{Mesh()}, InputError);
}

TEST_CASE("inside test: analytic shapes, rays through edges and vertices, overlaps") {
  // Unit cube with grid points on its faces' diagonals and edges in projection: exact hits
  // are resolved consistently, so every point strictly inside or outside is classified right.
  const Mesh cube = test::box({0, 0, 0}, {1, 1, 1});
  const Eigen::Vector3i n(9, 9, 9);
  const Eigen::Vector3d origin(-0.5, -0.5, -0.5);
  const auto in = inside_grid(cube, origin, 0.25, n);
  int checked = 0;
  for (int k = 0; k < 9; ++k)
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 9; ++i) {
        const Eigen::Vector3d p = origin + 0.25 * Eigen::Vector3d(i, j, k);
        bool on_surface = false, inside = true;
        for (int a = 0; a < 3; ++a) {
          if (p[a] == 0 || p[a] == 1) on_surface = true;
          if (p[a] <= 0 || p[a] >= 1) inside = false;
        }
        if (on_surface) continue;
        ++checked;
        CHECK(in[i + 9 * (j + 9 * k)] == (inside ? 1 : 0));
      }
  CHECK(checked == 7 * 7 * 7);

  // Torus: inside iff the distance to the core circle is below r.
  const Mesh t = test::torus(0.1, 0.04, 64, 32);
  const Eigen::Vector3i m(30, 14, 30);
  const Eigen::Vector3d o(-0.1503, -0.0703, -0.1497);
  const auto tin = inside_grid(t, o, 0.0103, m);
  int wrong = 0, near = 0;
  for (int k = 0; k < m.z(); ++k)
    for (int j = 0; j < m.y(); ++j)
      for (int i = 0; i < m.x(); ++i) {
        const Eigen::Vector3d p = o + 0.0103 * Eigen::Vector3d(i, j, k);
        const double d = std::hypot(std::hypot(p.x(), p.z()) - 0.1, p.y()) - 0.04;
        if (std::abs(d) < 0.002) {  // within the polygon's faceting error
          ++near;
          continue;
        }
        if (tin[i + m.x() * (j + m.y() * k)] != (d < 0 ? 1 : 0)) ++wrong;
      }
  CHECK(wrong == 0);

  // Two overlapping spheres in one mesh: the overlap is inside (winding 2), not outside.
  const Mesh both = test::concatenate({test::icosphere(3, 1.0), test::icosphere(3, 1.0, {1, 0, 0})});
  const auto bin = inside_grid(both, {0.5, 0, 0}, 1.0, {1, 1, 1});
  CHECK(bin[0] == 1);
}

TEST_CASE("iso-surface re-meshing of a sphere, a torus, a cube and overlapping spheres") {
  const double voxel = 0.01;
  struct Case {
    const char* name;
    Mesh mesh;
    int euler;
  };
  const std::vector<Case> cases = {
      {"sphere", test::icosphere(4, 0.1), 2},
      {"torus", test::torus(0.1, 0.04, 64, 32), 0},
      {"cube", test::box({-0.08, -0.05, -0.06}, {0.08, 0.05, 0.06}), 2},
      {"two spheres", test::concatenate({test::icosphere(4, 0.08), test::icosphere(4, 0.08, {0.09, 0.02, 0})}), 2}};
  for (const auto& c : cases) {
    INFO(std::string(c.name));
    for (bool project : {false, true}) {
      RemeshOptions o;
      o.voxel = voxel;
      o.project = project;
      const RemeshResult r = remesh_isosurface_detailed(c.mesh, o);
      check_closed_manifold(r.mesh, std::string(c.name) + (project ? " projected" : " raw"));
      const MeshReport rep = report(r.mesh);
      CHECK(rep.components == 1);
      CHECK(rep.euler_characteristic == c.euler);
      CHECK(r.mesh.V.rows() != c.mesh.V.rows());
      // Close to the original both ways (vertices to surface, surface vertices to the scan).
      const double out_err = max_distance(r.mesh, c.mesh);
      const double back_err = max_distance(c.mesh, r.mesh);
      if (std::string(c.name) == "two spheres") {
        // Internal parts of the input (inside the union) are not reproduced.
        CHECK(rep.signed_volume < report(c.mesh).signed_volume);
      } else {
        CHECK(rep.signed_volume == doctest::Approx(report(c.mesh).signed_volume).epsilon(0.03));
        CHECK(back_err < 0.6 * voxel);
      }
      const bool sharp = std::string(c.name) == "cube" || std::string(c.name) == "two spheres";
      if (project && !sharp) {
        CHECK(out_err < 0.05 * voxel);
      } else if (project) {
        // Near sharp edges (the cube, the spheres' crease) full projection would fold faces, so some vertices
        // stop part-way; on average they are on the surface.
        CHECK(out_err < 0.3 * voxel);
        CHECK(mean_distance(r.mesh, c.mesh) < 0.02 * voxel);
      } else {
        CHECK(out_err < 0.5 * voxel);
      }
      // Ground-truth correspondence: the source face and weights give the closest point.
      double corr = 0;
      for (Eigen::Index i = 0; i < r.mesh.V.rows(); ++i) {
        const int f = r.source_face[i];
        Eigen::Vector3d q = Eigen::Vector3d::Zero();
        for (int j = 0; j < 3; ++j) q += r.source_barycentric(i, j) * c.mesh.V.row(c.mesh.F(f, j)).transpose();
        corr = std::max(corr, (q - r.mesh.V.row(i).transpose()).norm());
      }
      CHECK(corr <= out_err + 1e-12);
    }
  }
  // Finer voxels give more vertices.
  const Mesh s = test::icosphere(4, 0.1);
  CHECK(remesh_isosurface(s, 0.005).V.rows() > 3 * remesh_isosurface(s, 0.01).V.rows());
}

TEST_CASE("re-meshing tolerates small holes in the input") {
  // A sphere with a hole of about two voxels across (faces near (0.06, 0.05, 0.058)): rays
  // through it miss a crossing along one axis, which the other two axes outvote.
  const Mesh s = test::icosphere(4, 0.1);
  const Eigen::Vector3d at = Eigen::Vector3d(0.6, 0.5, 0.6).normalized() * 0.1;
  std::vector<bool> keep(s.F.rows());
  for (Eigen::Index f = 0; f < s.F.rows(); ++f)
    keep[f] = ((s.V.row(s.F(f, 0)) + s.V.row(s.F(f, 1)) + s.V.row(s.F(f, 2))).transpose() / 3 - at).norm() > 0.012;
  const Mesh holed = keep_faces(s, keep);
  REQUIRE(boundary_loops(holed) == 1);
  const Mesh r = remesh_isosurface(holed, 0.01);
  check_closed_manifold(r, "re-meshed holed sphere");
  CHECK(report(r).components == 1);
  CHECK(report(r).euler_characteristic == 2);
  CHECK(report(r).signed_volume == doctest::Approx(report(s).signed_volume).epsilon(0.03));
}

TEST_CASE("closing fills enclosed voids and narrow slits") {
  // A hollow ball: outer sphere outward, inner sphere inward (a sealed void inside).
  Mesh inner = test::icosphere(4, 0.05);
  inner.F.col(1).swap(inner.F.col(2));
  const Mesh hollow = test::concatenate({test::icosphere(4, 0.1), inner});
  RemeshOptions o;
  o.voxel = 0.01;
  const RemeshResult open = remesh_isosurface_detailed(hollow, o);
  CHECK(report(open.mesh).components == 2);
  CHECK(report(open.mesh).signed_volume == doctest::Approx(report(hollow).signed_volume).epsilon(0.05));
  CHECK(open.closing_vertices == 0);
  o.close_radius = 1;
  const RemeshResult closed = remesh_isosurface_detailed(hollow, o);
  check_closed_manifold(closed.mesh, "closed hollow ball");
  CHECK(report(closed.mesh).components == 1);
  CHECK(report(closed.mesh).euler_characteristic == 2);
  CHECK(report(closed.mesh).signed_volume == doctest::Approx(report(test::icosphere(4, 0.1)).signed_volume).epsilon(0.03));

  // Two slabs 15 mm apart: separate without closing, bridged with a 1-voxel closing.
  const Mesh slabs = test::concatenate({test::box({-0.1, -0.1, -0.0575}, {0.1, 0.1, -0.0075}),
                                        test::box({-0.1, -0.1, 0.0075}, {0.1, 0.1, 0.0575})});
  o.close_radius = 0;
  CHECK(report(remesh_isosurface(slabs, 0.01)).components == 2);
  o.close_radius = 1;
  const RemeshResult bridged = remesh_isosurface_detailed(slabs, o);
  check_closed_manifold(bridged.mesh, "bridged slabs");
  CHECK(report(bridged.mesh).components == 1);
  CHECK(bridged.closing_vertices > 0);
  // Far from the slit the surface is untouched: vertices on the outer faces stay projected.
  double outer = 0;
  const SurfaceBVH bvh(slabs);
  for (Eigen::Index i = 0; i < bridged.mesh.V.rows(); ++i)
    if (std::abs(bridged.mesh.V(i, 2)) > 0.04)
      outer = std::max(outer, std::sqrt(bvh.closest(bridged.mesh.V.row(i).transpose()).distance2));
  CHECK(outer < 0.3 * o.voxel);
  o.close_radius = -1;
  CHECK_THROWS_AS(remesh_isosurface_detailed(slabs, o), InputError);
}

TEST_CASE("re-meshing rejects bad input") {
  const Mesh s = test::icosphere(2, 0.1);
  CHECK_THROWS_AS(remesh_isosurface(s, 0.0), InputError);
  CHECK_THROWS_AS(remesh_isosurface(s, -1.0), InputError);
  CHECK_THROWS_AS(remesh_isosurface(s, 1e-6), InputError);  // grid far too large
  CHECK_THROWS_AS(remesh_isosurface(Mesh(), 0.01), InputError);
  // Inside-out surface: nothing is inside.
  Mesh flipped = s;
  flipped.F.col(1).swap(flipped.F.col(2));
  CHECK_THROWS_AS(remesh_isosurface(flipped, 0.01), InputError);
}

TEST_CASE("noise along normals has the requested standard deviation") {
  const Mesh s = test::icosphere(4, 0.1);
  ScanOptions o;
  o.voxel = 0.005;
  const Mesh clean = simulate_scan(s, o);
  o.noise = 0.001;
  o.seed = 11;
  const ScanResult noisy = simulate_scan_detailed(s, o);
  REQUIRE(noisy.mesh.V.rows() == clean.V.rows());
  const Eigen::Index n = clean.V.rows();
  CHECK(n > 4000);
  double s2 = 0, radial2 = 0, tangential = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    s2 += noisy.noise_offset[i] * noisy.noise_offset[i];
    const Eigen::Vector3d d = (noisy.mesh.V.row(i) - clean.V.row(i)).transpose();
    CHECK(d.norm() == doctest::Approx(std::abs(noisy.noise_offset[i])).epsilon(1e-9));
    const double r = noisy.mesh.V.row(i).norm() - clean.V.row(i).norm();
    radial2 += r * r;
    // Along the normal, which on a sphere is radial.
    tangential = std::max(tangential, (d - d.dot(clean.V.row(i).normalized()) * clean.V.row(i).normalized().transpose()).norm());
  }
  CHECK(std::sqrt(s2 / n) == doctest::Approx(0.001).epsilon(0.06));
  CHECK(std::sqrt(radial2 / n) == doctest::Approx(0.001).epsilon(0.06));
  CHECK(tangential < 1e-4);
  CHECK(std::abs(noisy.noise_offset.mean()) < 1e-4);
}

TEST_CASE("holes leave one boundary loop each and a manifold surface") {
  const Mesh s = test::icosphere(4, 0.1);
  for (int holes : {1, 3, 5}) {
    ScanOptions o;
    o.voxel = 0.008;
    o.holes = holes;
    o.hole_radius = 0.02;
    o.seed = 100 + holes;
    const ScanResult r = simulate_scan_detailed(s, o);
    const MeshReport rep = report(r.mesh);
    INFO("holes " << holes);
    CHECK(r.holes_cut == holes);
    CHECK(boundary_loops(r.mesh) == holes);
    CHECK(rep.non_manifold_edges == 0);
    CHECK(rep.components == 1);
    CHECK(rep.unreferenced_vertices == 0);
    const auto fans = manifold_vertex_faces(r.mesh);
    CHECK(std::count(fans.begin(), fans.end(), false) == 0);
    CHECK(r.mesh.V.rows() < r.remeshed_vertices);
    // Area removed: between the smallest and the largest possible patches (caps of radius
    // 0.5 .. 1.5 x 0.02 on a sphere of 0.1), up to the faces' size.
    const double removed = 4 * kPi * 0.01 - rep.area;
    CHECK(removed > holes * kPi * 0.01 * 0.01 * 0.5);
    CHECK(removed < holes * kPi * 0.03 * 0.03 * 1.3);
  }
  // The hole patches follow the seed.
  const Mesh m = remesh_isosurface(s, 0.01);
  std::vector<Eigen::Vector3d> c1, c2, c3;
  CHECK(hole_faces(m, 2, 0.02, 5, &c1) == hole_faces(m, 2, 0.02, 5, &c2));
  hole_faces(m, 2, 0.02, 6, &c3);
  CHECK((c1[0] - c3[0]).norm() > 0);
  for (const auto& c : c1) CHECK(c.norm() == doctest::Approx(0.1).epsilon(0.01));  // on the surface
}

TEST_CASE("partial scans keep only faces the cameras see") {
  // A big sphere in front of a small one: one frontal camera sees neither the back of the
  // big sphere nor the small sphere hidden behind it.
  const Mesh big = test::icosphere(4, 0.1), small = test::icosphere(3, 0.03, {0, 0, -0.2});
  const Mesh scene = test::concatenate({big, small});
  const Mesh m = remesh_isosurface(scene, 0.008);
  const std::vector<bool> one = visible_faces(m, 1, 0.0, 80.0, 0.002);
  Eigen::Index kept_hidden = 0, kept_back = 0, missed_front = 0, front = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const Eigen::Vector3d nrm = (b - a).cross(c - a).normalized();
    const Eigen::Vector3d ctr = (a + b + c) / 3;
    if (one[f] && ctr.z() < -0.12) ++kept_hidden;
    if (one[f] && nrm.z() <= 0) ++kept_back;
    if (ctr.z() > -0.12 && nrm.z() > 0.3) {
      ++front;
      if (!one[f]) ++missed_front;
    }
  }
  CHECK(kept_hidden == 0);
  CHECK(kept_back == 0);
  CHECK(front > 500);
  CHECK(missed_front == 0);
  // Four cameras around: the small sphere shows from behind.
  const std::vector<bool> four = visible_faces(m, 4, 0.0, 80.0, 0.002);
  Eigen::Index small_seen = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    if (four[f] && m.V(m.F(f, 0), 2) < -0.15) ++small_seen;
  CHECK(small_seen > 50);

  // Through simulate_scan: the underside (never faced by cameras looking down 20 degrees)
  // is gone, so the scan is open, with less area.
  ScanOptions o;
  o.voxel = 0.008;
  o.partial = true;
  const ScanResult r = simulate_scan_detailed(big, o);
  const MeshReport rep = report(r.mesh);
  CHECK(rep.boundary_edges > 0);
  CHECK(rep.non_manifold_edges == 0);
  CHECK(rep.area < 0.95 * 4 * kPi * 0.01);
  CHECK(rep.area > 0.5 * 4 * kPi * 0.01);
  for (Eigen::Index i = 0; i < r.mesh.V.rows(); ++i) CHECK_MESSAGE(r.mesh.V(i, 1) > -0.1 * std::cos(0.35), "bottom cap kept");
}

TEST_CASE("a fixed seed reproduces a scan bitwise; another seed does not") {
  const Mesh s = test::torus(0.1, 0.04, 48, 24);
  ScanOptions o = every_step_options(2024);
  const ScanResult a = simulate_scan_detailed(s, o), b = simulate_scan_detailed(s, o);
  REQUIRE(a.mesh.V.rows() == b.mesh.V.rows());
  REQUIRE(a.mesh.F.rows() == b.mesh.F.rows());
  CHECK(std::memcmp(a.mesh.V.data(), b.mesh.V.data(), sizeof(double) * a.mesh.V.size()) == 0);
  CHECK(a.mesh.F == b.mesh.F);
  CHECK(a.source_face == b.source_face);
  const std::string dir = test::scratch_dir("scan-seed");
  write_mesh(dir + "/a.ply", a.mesh);
  write_mesh(dir + "/b.ply", b.mesh);
  CHECK(read_all(dir + "/a.ply") == read_all(dir + "/b.ply"));
  std::filesystem::remove_all(dir);
#ifdef _OPENMP
  // The number of threads does not change a bit.
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const ScanResult single = simulate_scan_detailed(s, o);
  omp_set_num_threads(3);
  const ScanResult three = simulate_scan_detailed(s, o);
  omp_set_num_threads(threads);
  REQUIRE(single.mesh.V.rows() == a.mesh.V.rows());
  REQUIRE(three.mesh.V.rows() == a.mesh.V.rows());
  CHECK(std::memcmp(single.mesh.V.data(), a.mesh.V.data(), sizeof(double) * a.mesh.V.size()) == 0);
  CHECK(std::memcmp(three.mesh.V.data(), a.mesh.V.data(), sizeof(double) * a.mesh.V.size()) == 0);
  CHECK(single.mesh.F == a.mesh.F);
#endif
  o.seed = 2025;
  const ScanResult c = simulate_scan_detailed(s, o);
  CHECK((c.mesh.V.rows() != a.mesh.V.rows() || c.mesh.V != a.mesh.V));
}

TEST_CASE("simulate_scan rejects bad options") {
  const Mesh s = test::icosphere(2, 0.1);
  ScanOptions o;
  o.noise = -1;
  CHECK_THROWS_AS(simulate_scan(s, o), InputError);
  o = ScanOptions();
  o.holes = 2;
  o.hole_radius = 0;
  CHECK_THROWS_AS(simulate_scan(s, o), InputError);
  o = ScanOptions();
  o.partial = true;
  o.cameras = 0;
  CHECK_THROWS_AS(simulate_scan(s, o), InputError);
  o = ScanOptions();
  o.voxel = 0;
  CHECK_THROWS_AS(simulate_scan(s, o), InputError);
  o = ScanOptions();
  o.grazing_deg = 0;
  CHECK_THROWS_AS(simulate_scan(s, o), InputError);
}

TEST_CASE("marching tetrahedra: a sampled sphere, dense or as a narrow band, is closed, welded and outward") {
  IsoGrid grid;
  grid.origin = Eigen::Vector3d(-0.2, -0.21, -0.19);
  grid.spacing = 0.02;
  grid.size = Eigen::Vector3i(21, 22, 20);
  const Eigen::Vector3d centre(0.003, -0.004, 0.002);
  const double radius = 0.15;
  std::vector<double> value(static_cast<size_t>(grid.nodes()));
  for (std::int64_t p = 0; p < grid.nodes(); ++p) value[p] = (grid.position(p) - centre).norm() - radius;
  const MarchedSurface dense = marching_tetrahedra(grid, value, 1e-3);
  check_closed_manifold(dense.mesh, "dense sphere");
  REQUIRE(dense.vertex_edge.size() == static_cast<size_t>(dense.mesh.V.rows()));
  for (Eigen::Index v = 0; v < dense.mesh.V.rows(); ++v) {
    const auto [a, b] = dense.vertex_edge[v];
    CHECK((value[a] < 0) != (value[b] < 0));  // on a sign-changing edge...
    const Eigen::Vector3d pa = grid.position(a), pb = grid.position(b), x = dense.mesh.V.row(v);
    CHECK((x - pa).norm() + (x - pb).norm() == doctest::Approx((pb - pa).norm()).epsilon(1e-12));  // ...on it
    CHECK(std::abs((x - centre).norm() - radius) < 0.2 * grid.spacing);
  }
  // Each grid edge carries at most one vertex (welded).
  std::set<std::pair<std::int64_t, std::int64_t>> edges;
  for (const auto& e : dense.vertex_edge) CHECK(edges.insert({std::min(e[0], e[1]), std::max(e[0], e[1])}).second);
  // Inside flags plus values only where asked (the band): the same surface, and only
  // sign-changing edges are asked about.
  std::vector<unsigned char> inside(value.size());
  for (size_t p = 0; p < value.size(); ++p) inside[p] = value[p] < 0;
  long asked = 0, wrong = 0;
  const MarchedSurface band = marching_tetrahedra(grid, inside, [&](std::int64_t a, std::int64_t b) {
    ++asked;
    if (inside[a] == inside[b]) ++wrong;
    return std::clamp(value[a] / (value[a] - value[b]), 1e-3, 1 - 1e-3);
  });
  CHECK(wrong == 0);
  CHECK(asked == dense.mesh.V.rows());
  CHECK(band.mesh.V == dense.mesh.V);
  CHECK(band.mesh.F == dense.mesh.F);
  CHECK_THROWS_AS(marching_tetrahedra(grid, std::vector<double>(5, 1.0)), InputError);
  IsoGrid flat = grid;
  flat.size.z() = 1;
  CHECK_THROWS_AS(marching_tetrahedra(flat, std::vector<unsigned char>(static_cast<size_t>(flat.nodes()), 0),
                                      [](std::int64_t, std::int64_t) { return 0.5; }),
                  InputError);
}

TEST_CASE("scan_meshed_surface: the steps after meshing, as simulate_scan applies them") {
  const Mesh s = test::torus(0.1, 0.04, 48, 24);
  ScanOptions o = every_step_options(99);
  RemeshOptions ro;
  ro.voxel = o.voxel;
  ro.close_radius = o.close_radius;
  const RemeshResult r = remesh_isosurface_detailed(s, ro);
  const ScanResult direct = simulate_scan_detailed(s, o);
  const ScanResult steps = scan_meshed_surface(r.mesh, r.source_face, r.source_barycentric, o);
  REQUIRE(steps.mesh.V.rows() == direct.mesh.V.rows());
  CHECK(std::memcmp(steps.mesh.V.data(), direct.mesh.V.data(), sizeof(double) * direct.mesh.V.size()) == 0);
  CHECK(steps.mesh.F == direct.mesh.F);
  CHECK(steps.source_face == direct.source_face);
  CHECK(steps.holes_cut == 2);
  CHECK(steps.remeshed_vertices == r.mesh.V.rows());
  // On a surface meshed some other way (the input itself, every vertex its own ground truth:
  // a face using it and the one-hot barycentric), the ground truth follows the vertices.
  Eigen::VectorXi face(s.V.rows());
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> bary = decltype(bary)::Zero(s.V.rows(), 3);
  for (Eigen::Index f = 0; f < s.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      face[s.F(f, c)] = static_cast<int>(f);
      bary.row(s.F(f, c)).setZero();
      bary(s.F(f, c), c) = 1.0;
    }
  o.noise = 0;
  const ScanResult own = scan_meshed_surface(s, face, bary, o);
  CHECK(own.mesh.V.rows() < s.V.rows());
  CHECK(own.mesh.V.rows() > s.V.rows() / 4);
  for (Eigen::Index i = 0; i < own.mesh.V.rows(); ++i) {
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c) x += own.source_barycentric(i, c) * s.V.row(s.F(own.source_face[i], c)).transpose();
    CHECK((x - own.mesh.V.row(i).transpose()).norm() < 1e-12);
  }
  CHECK_THROWS_AS(scan_meshed_surface(s, face.head(3), bary, o), InputError);
  o.partial = false;
  o.holes = 0;
  o.noise = -1;
  CHECK_THROWS_AS(scan_meshed_surface(s, face, bary, o), InputError);
}

TEST_CASE("scans of the MakeHuman low-resolution body") {
  if (!test::have_makehuman()) return;
  const Mesh body = read_mesh(test::makehuman_dir() + "/template_low.obj");
  ScanOptions o;
  o.voxel = 0.01;
  o.close_radius = 0;  // pure re-meshing first: every vertex on the input surface
  const auto t0 = std::chrono::steady_clock::now();
  const ScanResult r = simulate_scan_detailed(body, o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  MESSAGE("template_low scan at 10 mm: " << r.mesh.V.rows() << " vertices, " << r.mesh.F.rows()
                                         << " faces, " << seconds << " s");
  const MeshReport rep = report(r.mesh);
  CHECK(rep.boundary_edges == 0);
  CHECK(rep.non_manifold_edges == 0);
  CHECK(rep.zero_area_faces == 0);
  CHECK(rep.signed_volume == doctest::Approx(report(body).signed_volume).epsilon(0.02));
  CHECK(r.mesh.V.rows() != body.V.rows());
  CHECK(max_distance(r.mesh, body) < 0.5 * o.voxel);
  CHECK(mean_distance(r.mesh, body) < 0.01 * o.voxel);
  // Parts thinner than a voxel are thinned or lost: fingers (the hands of the A-pose are at
  // |x| > 0.4 m), toe tips and ear rims; all else is covered to within half a voxel.
  CHECK(fraction_beyond(body, r.mesh, 0.6 * o.voxel) < 0.1);
  {
    const SurfaceBVH scan_bvh(r.mesh);
    double worst = 0;
    for (Eigen::Index i = 0; i < body.V.rows(); ++i)
      if (std::abs(body.V(i, 0)) < 0.4)
        worst = std::max(worst, std::sqrt(scan_bvh.closest(body.V.row(i).transpose()).distance2));
    CHECK(worst < 2.0 * o.voxel);
  }

  // With the default closing (armpits, crotch, between toes and fingers are bridged):
  // still closed and manifold, only more volume, nearly everywhere on the input.
  o.close_radius = 1;
  const ScanResult c = simulate_scan_detailed(body, o);
  const MeshReport crep = report(c.mesh);
  CHECK(crep.boundary_edges == 0);
  CHECK(crep.non_manifold_edges == 0);
  CHECK(crep.zero_area_faces == 0);
  CHECK(crep.signed_volume >= rep.signed_volume);
  CHECK(crep.signed_volume < 1.01 * rep.signed_volume);
  CHECK(mean_distance(c.mesh, body) < 0.05 * o.voxel);

  o.noise = 0.002;
  o.holes = 4;
  o.partial = true;
  o.seed = 9;
  const ScanResult p = simulate_scan_detailed(body, o);
  CHECK(boundary_loops(p.mesh) >= 1);
  CHECK(report(p.mesh).non_manifold_edges == 0);
  CHECK(p.mesh.V.rows() < r.mesh.V.rows());
}
