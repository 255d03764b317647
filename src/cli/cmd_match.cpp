// baresa match: unparametrised H2 matching of SOURCE onto TARGET through a schedule.
#include <baresa/cl/context.hpp>
#include <baresa/match/match_folder.hpp>
#include <baresa/match/match_report.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/core/mesh_checks.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/render/render.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/varifold/varifold.hpp>
#include <baresa/core/atomic_file.hpp>
#include <baresa/core/output_folder.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/cli_json.hpp"
#include "cli/command.hpp"
#include "cli/latent_options.hpp"

namespace baresa::cli {
namespace {

using nlohmann::json;

// Above 80 lines: the option list into MatchOptions, one library call (match), the folder
// (write_match_folder) and the text table of its stages.
int run_match(Args& args) {
  const CommonOptions common = common_options(args);
  args.retired("--steps", "--points (path points)");
  args.retired("--reference", "--backend reference");
  args.retired("--align-scale", "--align similarity");
  args.retired("--method", "--sum-method");
  args.exclusive({"--print-schedule", "--out"});
  args.exclusive({"--print-schedule", "--schedule"});
  const auto print_schedule = args.option("--print-schedule");
  const auto out_dir = args.option("--out");
  const int points = args.int_value("--points", 0);  // 0: the schedule's
  const bool overwrite = args.flag("--overwrite");
  const long long max_iterations = args.integer_positive("--max-iterations", 0);
  const auto params = args.option("--params");
  const std::string schedule_name = args.option("--schedule", builtin_schedule_names().front());
  const bool symmetric = args.flag("--symmetric");
  const PreAlignment align = alignment_option(args, "none");
  const bool truncate = args.truncation(false);
  const SumMethod method = sum_method_from_string(args.option("--sum-method", "auto"));
  const bool reference = backend_from_string(args.option("--backend", "opencl"), "--backend") == Backend::Reference;
  const std::string format = args.option("--format", "obj");
  const bool no_png = args.flag("--no-png");
  const auto files = args.positionals();
  args.finish();

  if (print_schedule) {
    if (!files.empty()) throw UsageError("--print-schedule takes no meshes");
    std::cout << to_json(load_latent_schedule(*print_schedule));  // every built-in name
    return 0;
  }
  if (files.size() != 2) throw UsageError("expected SOURCE and TARGET meshes (see --help)");
  if (!out_dir) throw UsageError("--out DIR is required");
  if (format != "obj" && format != "ply") throw UsageError("--format must be obj or ply");
  MatchOptions mo;
  if (params) mo.parameters = parse_h2_parameters(*params, "--params");
  mo.schedule = load_schedule(schedule_name);
  if (max_iterations > 0)
    for (auto& stage : mo.schedule.stages)
      stage.iterations = static_cast<int>(std::min<long long>(stage.iterations, max_iterations));
  mo.symmetric = symmetric;
  mo.points = points;
  mo.align = align != PreAlignment::None;
  mo.alignment.scale = align == PreAlignment::Similarity;
  mo.truncate = truncate;
  mo.sum_method = method;
  mo.progress = !common.quiet;
  mo.varifold_compute.device = common.device;
  mo.h2_compute.device = common.device;
  if (reference) {
    mo.varifold_compute.backend = Backend::Reference;
    mo.h2_compute.backend = Backend::Reference;
  }
  check_match_options(mo);  // the library's ranges, before any file is read
  OutputFolder folder(*out_dir, overwrite, "--overwrite");  // checked before any work

  const Mesh source = read_mesh(files[0]);
  const Mesh target = read_mesh(files[1]);
  validate_nondegenerate(source, files[0]);  // the H2 metric lives on the source's faces
  validate(target, files[1]);
  if (!reference) {
    validate_precision(source.V, mo.varifold_compute.precision, files[0], "");
    validate_precision(target.V, mo.varifold_compute.precision, files[1], "");
  }
  const MatchResult r = match(source, target, mo);

  const json doc = write_match_folder(folder.staging(), *out_dir, r, mo, files[0], files[1], format, !no_png);
  folder.commit();

  if (common.json) {
    std::cout << doc.dump(2) << "\n";
    return 0;
  }
  std::printf("matched %s -> %s: N = %zu, E = %.6g, %.1f s\n", files[0].c_str(), files[1].c_str(),
              r.path.size(), r.energy, r.seconds);
  if (r.alignment)
    std::printf("  alignment: data %.4g -> %.4g (scale %.4g)\n", r.alignment->distance_before,
                r.alignment->distance_after, r.alignment->target_to_source.scale);
  std::printf("  (sigma in m; data = D/<T,T> at the stage's sigma, no unit)\n");
  std::printf("  %-5s %-8s %-9s %-8s %-3s %-12s %-12s %-10s %-5s %-8s\n", "stage", "sigma", "lambda",
              "kernel", "N", "E", "data", "|g|", "iter", "seconds");
  for (const auto& s : r.stages)
    std::printf("  %-5d %-8.4g %-9.3g %-8s %-3d %-12.6g %-12.6g %-10.3g %-5d %-8.2f\n", s.index + 1,
                s.sigma, s.stage.lambda, to_string(s.stage.kernel), s.points, s.energy,
                s.end_data, s.gradient_norm, s.iterations, s.seconds);
  std::printf("  wrote %zu files to %s\n", doc["files"].size(), out_dir->c_str());
  return 0;
}

// --help: the "### baresa match" section of docs/commands.md.
const CommandRegistration reg({"match", "H2 matching of a source mesh onto a target of any connectivity", "", run_match});

}  // namespace
}  // namespace baresa::cli
