// baresa energy: the H2 path energy (docs/theory.md §3) of a path of meshes and its six terms.
#include <baresa/core/mesh_checks.hpp>
#include <baresa/cl/compute_choice.hpp>
#include <baresa/h2/h2_metric.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/npy.hpp>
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
  const H2Parameters params = parse_h2_parameters(args.option("--params", "1,1000,100,1,1,1"));
  const Backend backend = backend_from_string(args.option("--backend", "opencl"), "--backend");
  const std::string precision = args.option("--precision", "auto");
  const auto files = args.positionals();
  args.finish();
  if (files.size() < 2) throw UsageError("expected at least two meshes MESH0 MESH1 (see --help)");
  if (precision != "auto" && precision != "fp32" && precision != "fp64")
    throw UsageError("--precision: expected auto, fp32 or fp64, got '" + precision + "'");

  // The first mesh with faces gives the connectivity; NPY vertex arrays (n x 3) borrow it.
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
  size_t first = 0;
  while (first < meshes.size() && meshes[first].F.rows() == 0) ++first;
  if (first == meshes.size())
    throw InputError(files[0] + ": no point of the path is an OBJ/PLY mesh (NPY vertex arrays take the faces of one)");
  const Mesh& ref = meshes[first];
  std::vector<Vertices> path;
  for (size_t i = 0; i < meshes.size(); ++i) {
    const Mesh& m = meshes[i];
    if (m.V.rows() != ref.V.rows())
      throw InputError(files[i] + ": has " + std::to_string(m.V.rows()) + " vertices, " +
                       files[first] + " has " + std::to_string(ref.V.rows()) +
                       " (all meshes of a path need one connectivity)");
    if (m.F.rows() != 0 && m.F != ref.F)
      throw InputError(files[i] + ": its faces differ from those of " + files[first] +
                       " (all meshes of a path need one connectivity)");
    if (m.F.rows() == 0) validate(Mesh{m.V, ref.F}, files[i]);
    path.push_back(m.V);
  }

  ComputeOptions compute;
  compute.device = common.device;
  if (backend == Backend::Reference) {
    compute.backend = Backend::Reference;
    compute.precision = Precision::Float64;
  } else {
    compute.backend = Backend::OpenCL;
    compute.precision = precision == "fp32" ? Precision::Float32 : Precision::Float64;
    compute = choose_compute(compute, precision == "auto" ? Fp64Fallback::Float32 : Fp64Fallback::None).compute;
  }
  if (compute.backend == Backend::OpenCL)  // fp32 kernels: coordinates within range
    for (size_t i = 0; i < path.size(); ++i) validate_precision(path[i], compute.precision, files[i]);
  const H2Metric metric(ref.F, ref.V.rows(), params, compute);
  progress("energy of a " + std::to_string(path.size()) + "-point path on " +
           metric.device_description());
  const auto t0 = std::chrono::steady_clock::now();
  H2Terms t;
  const double energy = metric.path_energy(path, nullptr, &t);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (common.json) {
    nlohmann::json j = {{"energy", energy},
                        {"terms", terms_json(t)},
                        {"N", path.size()},
                        {"meshes", files},
                        {"parameters", parameters_json(params)}};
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
