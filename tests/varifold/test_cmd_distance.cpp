// `baresa distance`: JSON output against the library, human output, usage errors.
#include <baresa/core/mesh_io.hpp>
#include <baresa/varifold/varifold.hpp>
#include <doctest/doctest.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>

#include "test_support.hpp"
#include "varifold/varifold_test_meshes.hpp"

using namespace baresa;

namespace {

struct Run {
  int status = -1;
  std::string out;
};

Run run(const std::string& args) {
  Run r;
  const std::string cmd = test::cli() + " distance " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace

TEST_CASE("baresa distance: JSON matches the library; usage errors exit 2") {
  const std::string dir = test::scratch_dir("distance");
  const Mesh A = test::bumpy(test::icosphere(2), 1.0);
  const Mesh B = test::jitter(test::bumpy(test::icosphere(3), 1.0, 0.3), 0.01, 4);
  write_mesh(dir + "/a.obj", A);
  write_mesh(dir + "/b.ply", B);
  const std::string files = dir + "/a.obj " + dir + "/b.ply";

  for (const char* kernel : {"varifold", "current"}) {
    const Run r = run(files + " --sigma 0.2 --kernel " + kernel + " --json");
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.out);
    for (const char* key : {"aa", "ab", "bb", "distance", "sqrt_distance", "sigma", "kernel",
                            "device", "seconds"})
      CHECK(j.contains(key));
    VarifoldOptions o;
    o.sigma = 0.2;
    o.kernel = orientation_kernel_from_string(kernel);
    // Through files: OBJ/PLY keep doubles to ~1e-12 relative.
    const Mesh a = read_mesh(dir + "/a.obj"), b = read_mesh(dir + "/b.ply");
    const VarifoldBreakdown ref = VarifoldKernel(o).breakdown(a, b);
    CHECK(j["aa"].get<double>() == doctest::Approx(ref.ss).epsilon(1e-12));
    CHECK(j["ab"].get<double>() == doctest::Approx(ref.st).epsilon(1e-12));
    CHECK(j["bb"].get<double>() == doctest::Approx(ref.tt).epsilon(1e-12));
    CHECK(j["distance"].get<double>() == doctest::Approx(ref.distance()).epsilon(1e-10));
    CHECK(j["sqrt_distance"].get<double>() ==
          doctest::Approx(std::sqrt(ref.distance())).epsilon(1e-10));
    CHECK(j["kernel"] == kernel);
    CHECK(j["sigma"].get<double>() == 0.2);
    CHECK(j["device"] == VarifoldKernel(o).device_name());
    CHECK(j["seconds"].get<double>() >= 0.0);
  }
  // --precision fp64: the fp64 kernels, matching the library's fp64 path.
  {
    const Run r = run(files + " --sigma 0.2 --precision fp64 --json");
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["precision"] == "fp64");
    VarifoldOptions o;
    o.sigma = 0.2;
    o.compute.precision = Precision::Float64;
    const Mesh a = read_mesh(dir + "/a.obj"), b = read_mesh(dir + "/b.ply");
    const VarifoldBreakdown ref = VarifoldKernel(o).breakdown(a, b);
    CHECK(j["distance"].get<double>() == doctest::Approx(ref.distance()).epsilon(1e-12));
    CHECK(run(files + " --sigma 0.2 --precision fp16").status == 2);
  }
  // --sum-method grid: the grid's D, its bound and the grid's order and ratio, as the library's.
  {
    const Run r = run(files + " --sigma 0.3 --kernel current --sum-method grid --grid-ratio 5 --grid-order 6 --json");
    REQUIRE(r.status == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["sum_method"] == "grid");
    CHECK(j["grid_ratio"].get<double>() == 5.0);
    CHECK(j["grid_order"].get<int>() == 6);
    VarifoldOptions o;
    o.sigma = 0.3;
    o.kernel = OrientationKernel::Current;
    o.sum_method = SumMethod::Grid;
    o.grid_ratio = 5;
    o.grid_order = 6;
    const Mesh a = read_mesh(dir + "/a.obj"), b = read_mesh(dir + "/b.ply");
    VarifoldKernel k(o);
    const VarifoldBreakdown ref = k.breakdown(a, *k.prepare_target(b));
    CHECK(j["distance"].get<double>() == doctest::Approx(ref.distance()).epsilon(1e-12));
    CHECK(j["bound"].get<double>() == doctest::Approx(ref.error_bound).epsilon(1e-12));
    CHECK(j["bound"].get<double>() > 0.0);
    CHECK(j["bound_relative"].get<double>() == doctest::Approx(ref.error_bound / ref.distance()).epsilon(1e-9));
    CHECK(run(files + " --sigma 0.3 --sum-method grid --grid-order 5").status == 2);
    // Dense: bound 0.
    const auto jd = nlohmann::json::parse(run(files + " --sigma 0.3 --sum-method dense --json").out);
    CHECK(jd["bound"].get<double>() == 0.0);
  }
  // Human-readable output names every quantity.
  const Run h = run(files + " --sigma 0.2 --truncate --quiet");
  CHECK(h.status == 0);
  for (const char* word : {"<A,A>", "<A,B>", "<B,B>", "D ", "sqrt(D)", "truncated"})
    CHECK(h.out.find(word) != std::string::npos);

  CHECK(run(files).status == 2);                                  // no --sigma
  CHECK(run(files + " --sigma -1").status == 2);                  // bad sigma
  CHECK(run(files + " --sigma 0.1 --kernel oriented").status == 2);
  CHECK(run(dir + "/a.obj --sigma 0.1").status == 2);             // one mesh
  CHECK(run(dir + "/missing.obj " + dir + "/a.obj --sigma 0.1").status == 2);
  CHECK(run(files + " --sigma 0.1 --bogus").status == 2);
  CHECK(run("--help").status == 0);
}
