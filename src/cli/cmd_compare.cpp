// baresa compare A B: the evaluation metrics of docs/theory.md §6 between two meshes.
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/eval/metrics.hpp>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"

namespace baresa::cli {
namespace {

nlohmann::json optional_number(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

int run_compare(Args& args) {
  const CommonOptions common = common_options(args);
  CompareOptions o;
  o.surface.samples = args.integer("--samples", kDefaultSurfaceSamples);  // ranges: compare_meshes checks
  o.surface.seed = static_cast<std::uint64_t>(args.integer_nonnegative("--seed", kDefaultSampleSeed));
  o.sigma = args.number("--sigma", kEvaluationSigma);
  o.dense = !args.truncation(true);
  o.compute.backend = backend_from_string(args.option("--backend", "opencl"), "--backend");
  o.compute.device = common.device;
  const auto errors_ply = args.option("--errors-ply");
  const auto files = args.positionals();
  args.finish();
  if (files.size() != 2) throw UsageError("expected two meshes A and B (see --help)");
  if (errors_ply) {
    if (lower_extension(*errors_ply) != "ply") throw UsageError("--errors-ply writes PLY: expected a .ply file name, got '" + *errors_ply + "'");
    check_output_file(*errors_ply);  // before any work
  }

  const Mesh A = read_mesh(files[0]);
  const Mesh B = read_mesh(files[1]);
  validate(A, files[0]);
  validate(B, files[1]);
  progress("compare: " + std::to_string(A.num_faces()) + " x " + std::to_string(B.num_faces()) +
           " faces, " + std::to_string(o.surface.samples) + " samples per mesh");
  const Comparison c = compare_meshes(A, B, o);
  if (errors_ply)
    write_ply_with_scalar(*errors_ply, A, "error", vertex_distances_to_surface(A, B));

  const std::optional<double> mse =
      c.vertex ? std::optional<double>(c.vertex->mse) : std::nullopt;
  const std::optional<double> mean_vertex =
      c.vertex ? std::optional<double>(c.vertex->mean) : std::nullopt;
  if (common.json) {
    nlohmann::json j = {{"a", files[0]},
                        {"b", files[1]},
                        {"hausdorff", c.surface.hausdorff},
                        {"chamfer", c.surface.chamfer},
                        {"chamfer_squared", c.surface.chamfer_squared},
                        {"a_to_b", {{"max", c.surface.a_to_b.max},
                                    {"mean", c.surface.a_to_b.mean},
                                    {"mean_squared", c.surface.a_to_b.mean_squared}}},
                        {"b_to_a", {{"max", c.surface.b_to_a.max},
                                    {"mean", c.surface.b_to_a.mean},
                                    {"mean_squared", c.surface.b_to_a.mean_squared}}},
                        {"varifold", c.varifold},
                        {"sqrt_varifold", c.sqrt_varifold},
                        {"mse", optional_number(mse)},
                        {"mean_vertex_error", optional_number(mean_vertex)},
                        {"samples", c.surface.samples},
                        {"seed", o.surface.seed},
                        {"sigma", c.sigma},
                        {"backend", to_string(o.compute.backend)},
                        {"precision", c.precision},
                        {"device", c.device},
                        {"seconds", c.seconds}};
    if (errors_ply) j["errors_ply"] = *errors_ply;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("Hausdorff          %.9g m  (A->B %.9g, B->A %.9g)\n", c.surface.hausdorff,
              c.surface.a_to_b.max, c.surface.b_to_a.max);
  std::printf("Chamfer            %.9g m  (A->B %.9g + B->A %.9g)\n", c.surface.chamfer,
              c.surface.a_to_b.mean, c.surface.b_to_a.mean);
  std::printf("Chamfer squared    %.9g m^2\n", c.surface.chamfer_squared);
  std::printf("varifold D         %.9g\n", c.varifold);
  std::printf("sqrt(D)            %.9g\n", c.sqrt_varifold);
  if (c.vertex) {
    std::printf("vertex MSE         %.9g m^2\n", c.vertex->mse);
    std::printf("mean vertex error  %.9g m\n", c.vertex->mean);
  } else {
    std::printf("vertex MSE         n/a (different connectivity)\n");
  }
  std::printf("(%lld samples per mesh, seed %llu, sigma %g m, %s on %s, %.3f s)\n",
              static_cast<long long>(c.surface.samples),
              static_cast<unsigned long long>(o.surface.seed), c.sigma, c.precision.c_str(),
              c.device.c_str(), c.seconds);
  if (errors_ply) std::printf("error map: %s\n", errors_ply->c_str());
  return 0;
}

// --help: the "### baresa compare" section of docs/commands.md.
const CommandRegistration reg({"compare", "evaluation metrics between two meshes (Hausdorff, Chamfer, varifold, MSE)", "", run_compare});

}  // namespace
}  // namespace baresa::cli
