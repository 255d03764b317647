// baresa energy: the H2 path energy (docs/theory.md §3) of a path of meshes and its six terms.
#include <baresa/core/mesh_checks.hpp>
#include <baresa/cl/compute_choice.hpp>
#include <baresa/h2/h2_json.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/core/mesh_path_io.hpp>
#include <baresa/core/progress.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/cli_json.hpp"
#include "cli/command.hpp"

namespace baresa::cli {
namespace {

int run_energy(Args& args) {
  const CommonOptions common = common_options(args);
  const H2Parameters params = parse_h2_parameters(args.option("--params", "1,1000,100,1,1,1"), "--params");
  const auto backend = args.option("--backend", "opencl");
  const auto precision = args.option("--precision", "auto");
  const auto files = args.positionals();
  args.finish();
  if (files.size() < 2) throw UsageError("expected at least two meshes MESH0 MESH1 (see --help)");
  const ComputeRequest request = compute_request(backend, precision, common.device, "--backend", "--precision");

  const MeshPath mesh_path = read_mesh_path(files);
  const std::vector<Vertices>& path = mesh_path.points;
  const ComputeOptions compute = request.choose();
  if (compute.backend == Backend::OpenCL)  // fp32 kernels: coordinates within range
    for (size_t i = 0; i < path.size(); ++i) validate_precision(path[i], compute.precision, files[i], "--precision");
  const H2Metric metric(mesh_path.F, path[0].rows(), params, compute);
  progress("energy of a " + std::to_string(path.size()) + "-point path on " +
           metric.device_description());
  const auto t0 = std::chrono::steady_clock::now();
  H2Terms t;
  const double energy = metric.path_energy(path, nullptr, &t);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (common.json) {
    nlohmann::json j = {{"energy", energy},
                        {"terms", h2_terms_json(t)},
                        {"points", path.size()},
                        {"meshes", files},
                        {"parameters", h2_parameters_json(params)}};
    add_compute_fields(j, seconds, metric.device_description(), to_string(compute.precision),
                       to_string(compute.backend));
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("path energy        %.10g   (N = %zu, %s, %.3f s)\n", energy, path.size(),
              metric.device_description().c_str(), seconds);
  std::printf("parameters         a0 %g  a1 %g  b1 %g  c1 %g  d1 %g  a2 %g\n", params.a0,
              params.a1, params.b1, params.c1, params.d1, params.a2);
  std::printf("  a0 (L2)          %.6g\n", t.a0);
  std::printf("  a1 (shear)       %.6g\n", t.a1);
  std::printf("  b1 (stretch)     %.6g\n", t.b1);
  std::printf("  c1 (bending)     %.6g\n", t.c1);
  std::printf("  d1 (rotation)    %.6g\n", t.d1);
  std::printf("  a2 (Laplacian)   %.6g\n", t.a2);
  return 0;
}

// --help: the "### baresa energy" section of docs/commands.md.
const CommandRegistration reg({"energy", "H2 path energy of a path of meshes and its six terms", "", run_energy});

}  // namespace
}  // namespace baresa::cli
