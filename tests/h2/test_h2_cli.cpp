// `baresa energy` end to end: JSON keys, agreement with the library, connectivity errors.
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <baresa/cl/context.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/core/mesh_io.hpp>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "h2/h2_test_meshes.hpp"

using namespace baresa;
using namespace h2test;

namespace {

using Result = baresa::test::CliResult;

Result run(const std::string& args) { return baresa::test::run_cli(args); }

}  // namespace

TEST_CASE("h2 cli: baresa energy --json matches the library; bad paths exit 2") {
  const std::string dir = baresa::test::scratch_dir("h2cli-meshes");
  const Mesh m = lumpy_sphere(2);
  std::mt19937 rng(31);
  std::vector<Vertices> path = {m.V};
  for (int i = 0; i < 2; ++i) path.push_back(path.back() + smooth_field(m.V, rng, 0.05));
  std::string files;
  for (size_t i = 0; i < path.size(); ++i) {
    const std::string f = dir + "/q" + std::to_string(i) + (i == 1 ? ".obj" : ".ply");
    write_mesh(f, Mesh{path[i], m.F});
    files += " '" + f + "'";
  }
  const H2Parameters p{1, 10, 5, 1, 2, 0.5};
  H2Terms t;
  const double e = H2Metric(m.F, m.V.rows(), p, {Backend::Reference, Precision::Float64, ""})
                       .path_energy(path, nullptr, &t);

  for (const char* backend : {"reference", "opencl"}) {
    const Result r =
        run("energy" + files + " --params 1,10,5,1,2,0.5 --json --quiet --backend " + backend);
    REQUIRE(r.code == 0);
    CHECK(r.err.empty());
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["points"] == 3);
    CHECK(j["energy"].get<double>() == doctest::Approx(e).epsilon(1e-6));
    CHECK(j["terms"]["a1"].get<double>() == doctest::Approx(t.a1).epsilon(1e-6));
    CHECK(j["terms"]["a2"].get<double>() == doctest::Approx(t.a2).epsilon(1e-6));
    double sum = 0;
    for (const char* k : {"a0", "a1", "b1", "c1", "d1", "a2"}) sum += j["terms"][k].get<double>();
    CHECK(sum == doctest::Approx(e).epsilon(1e-6));
    // The device that ran it: the reference, or the OpenCL device in its auto precision.
    const std::string want_device =
        std::string(backend) == "reference"
            ? "reference (C++ fp64)"
            : H2Metric(m.F, m.V.rows(), p,
                       {Backend::OpenCL,
                        cl::Context::get().device().fp64 ? Precision::Float64 : Precision::Float32, ""})
                  .device_description();
    CHECK(j["device"] == want_device);
    CHECK(j["seconds"].get<double>() >= 0);
  }
  // Default parameters are the paper's, written out (not H2Parameters{}, which would compare
  // the default with itself).
  const Result d = run("energy" + files + " --json --quiet --backend reference");
  REQUIRE(d.code == 0);
  CHECK(nlohmann::json::parse(d.out)["energy"].get<double>() ==
        doctest::Approx(H2Metric(m.F, m.V.rows(), H2Parameters{1, 1000, 100, 1, 1, 1},
                                 {Backend::Reference, Precision::Float64, ""})
                            .path_energy(path))
            .epsilon(1e-9));

  // Another connectivity: exit 2 with a one-line message naming the file.
  const std::string other = dir + "/other.obj";
  write_mesh(other, lumpy_sphere(1));
  const Result bad = run("energy '" + dir + "/q0.ply' '" + other + "'");
  CHECK(bad.code == 2);
  CHECK(bad.err.find("other.obj") != std::string::npos);
  CHECK(std::count(bad.err.begin(), bad.err.end(), '\n') == 1);
  // Same vertex count, other faces.
  Mesh flipped{path[1], m.F};
  flipped.F.col(1).swap(flipped.F.col(2));
  write_mesh(dir + "/flipped.obj", flipped);
  CHECK(run("energy '" + dir + "/q0.ply' '" + dir + "/flipped.obj'").code == 2);
  CHECK(run("energy '" + dir + "/q0.ply'").code == 2);
  CHECK(run("energy" + files + " --params 1,2,3").code == 2);
  CHECK(run("energy --help").code == 0);
}
