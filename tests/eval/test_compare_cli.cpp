// `baresa compare`: JSON against the library, the error-map PLY (read back, rendered), usage
// errors.
#include <baresa/core/mesh_io.hpp>
#include <baresa/eval/metrics.hpp>
#include <doctest/doctest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_shapes.hpp"
#include "test_support.hpp"

using namespace baresa;

TEST_CASE("baresa compare: JSON agrees with compare_meshes; --errors-ply renders") {
  const std::string dir = test::scratch_dir("compare");
  const Mesh A = test::icosphere(2, 0.3);
  Mesh B = A;
  for (Eigen::Index v = 0; v < B.V.rows(); ++v) B.V.row(v) *= 1.0 + 0.1 * (B.V(v, 1) > 0);
  write_mesh(dir + "/a.ply", A);
  write_mesh(dir + "/b.obj", B);
  const auto r = test::run_cli("compare " + dir + "/a.ply " + dir + "/b.obj --samples 3000 --json "
                               "--quiet --errors-ply " + dir + "/err.ply");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CompareOptions o;
  o.surface.samples = 3000;
  const Comparison c = compare_meshes(read_mesh(dir + "/a.ply"), read_mesh(dir + "/b.obj"), o);
  CHECK(j["hausdorff"].get<double>() == c.surface.hausdorff);
  CHECK(j["chamfer"].get<double>() == c.surface.chamfer);
  CHECK(j["chamfer_squared"].get<double>() == c.surface.chamfer_squared);
  CHECK(j["varifold"].get<double>() == doctest::Approx(c.varifold).epsilon(1e-12));
  CHECK(j["sqrt_varifold"].get<double>() == doctest::Approx(c.sqrt_varifold).epsilon(1e-12));
  REQUIRE(c.vertex);
  CHECK(j["mse"].get<double>() == doctest::Approx(c.vertex->mse).epsilon(1e-12));
  CHECK(j["mean_vertex_error"].get<double>() == doctest::Approx(c.vertex->mean).epsilon(1e-12));
  CHECK(j["samples"].get<long long>() == 3000);
  CHECK(j["seconds"].get<double>() >= 0);
  CHECK(!j["device"].get<std::string>().empty());

  // The error map: one value per vertex of A, its distance to B's surface.
  const Eigen::VectorXd err = read_ply_vertex_scalar(dir + "/err.ply");
  const Eigen::VectorXd expected = vertex_distances_to_surface(A, B);
  REQUIRE(err.size() == A.V.rows());
  CHECK((err - expected).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(err.maxCoeff() > 0.01);
  CHECK(read_mesh(dir + "/err.ply").V == A.V);
  const auto rr = test::run_cli("render " + dir + "/err.ply --scalars " + dir +
                                "/err.ply --out " + dir + "/err.png --size 64 --quiet");
  CHECK(rr.code == 0);
  CHECK(std::filesystem::file_size(dir + "/err.png") > 100);

  // Other connectivity: mse and mean_vertex_error are null.
  write_mesh(dir + "/t.obj", test::torus(0.3, 0.1, 16, 8));
  const auto r2 = test::run_cli("compare " + dir + "/a.ply " + dir + "/t.obj --samples 500 --json --quiet");
  REQUIRE(r2.code == 0);
  const auto j2 = nlohmann::json::parse(r2.out);
  CHECK(j2["mse"].is_null());
  CHECK(j2["mean_vertex_error"].is_null());

  // Human output and usage errors.
  const auto h = test::run_cli("compare " + dir + "/a.ply " + dir + "/b.obj --samples 200 --quiet");
  CHECK(h.code == 0);
  CHECK(h.out.find("Hausdorff") != std::string::npos);
  CHECK(test::run_cli("compare " + dir + "/a.ply --quiet").code == 2);
  CHECK(test::run_cli("compare " + dir + "/a.ply " + dir + "/b.obj --samples 0 --quiet").code == 2);
  CHECK(test::run_cli("compare " + dir + "/a.ply " + dir + "/b.obj --sigma -1 --quiet").code == 2);
  const auto missing = test::run_cli("compare " + dir + "/nope.obj " + dir + "/b.obj --quiet");
  CHECK(missing.code == 2);
  CHECK(missing.err.find("nope.obj") != std::string::npos);
  const auto help = test::run_cli("compare --help");
  CHECK(help.code == 0);
  CHECK(help.out.find("area-uniform") != std::string::npos);
  std::filesystem::remove_all(dir);
}
