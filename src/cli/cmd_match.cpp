// baresa match: unparametrised H2 matching of SOURCE onto TARGET through a schedule.
#include <baresa/cl/context.hpp>
#include <baresa/match/match_report.hpp>
#include <baresa/model/latent_context.hpp>
#include <baresa/core/mesh_checks.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/render/render.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/varifold/varifold.hpp>
#include <baresa/core/atomic_file.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/cli_json.hpp"
#include "cli/command.hpp"
#include "cli/strip_labels.hpp"
#include "cli/output_folder.hpp"

namespace baresa::cli {
namespace {

using nlohmann::json;

int run_match(Args& args) {
  const CommonOptions common = common_options(args);
  args.retired("--steps", "--points (path points)");
  args.retired("--reference", "--backend reference");
  args.exclusive({"--align", "--align-scale"});
  args.exclusive({"--print-schedule", "--out"});
  args.exclusive({"--print-schedule", "--schedule"});
  const auto print_schedule = args.option("--print-schedule");
  const auto out_dir = args.option("--out");
  const long long steps = args.integer_in("--points", 0, 2, 1000);
  const bool overwrite = args.flag("--overwrite");
  const long long max_iterations = args.integer_positive("--max-iterations", 0);
  const auto params = args.option("--params");
  const std::string schedule_name = args.option("--schedule", builtin_schedule_names().front());
  const bool symmetric = args.flag("--symmetric");
  const bool align = args.flag("--align");
  const bool align_scale = args.flag("--align-scale");
  const bool truncate = args.truncation(false);
  const SumMethod method = sum_method_from_string(args.option("--method", "auto"));
  const std::string backend = args.option("--backend", "opencl");
  if (backend != "opencl" && backend != "reference")
    throw UsageError("--backend: expected 'opencl' or 'reference', got '" + backend + "'");
  const bool reference = backend == "reference";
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
  OutputFolder folder(*out_dir, overwrite);  // checked before any work

  MatchOptions mo;
  if (params) mo.parameters = parse_h2_parameters(*params, "--params");
  mo.schedule = load_schedule(schedule_name);
  if (max_iterations > 0)
    for (auto& stage : mo.schedule.stages)
      stage.iterations = static_cast<int>(std::min<long long>(stage.iterations, max_iterations));
  mo.symmetric = symmetric;
  mo.steps = static_cast<int>(steps);
  mo.align = align || align_scale;
  mo.alignment.scale = align_scale;
  mo.truncate = truncate;
  mo.method = method;
  mo.progress = !common.quiet;
  mo.varifold_compute.device = common.device;
  mo.h2_compute.device = common.device;
  if (reference) {
    mo.varifold_compute.backend = Backend::Reference;
    mo.h2_compute.backend = Backend::Reference;
  }

  const Mesh source = read_mesh(files[0]);
  const Mesh target = read_mesh(files[1]);
  validate_nondegenerate(source, files[0]);  // the H2 metric lives on the source's faces
  validate(target, files[1]);
  if (!reference) {
    validate_precision(source.V, mo.varifold_compute.precision, files[0]);
    validate_precision(target.V, mo.varifold_compute.precision, files[1]);
  }
  const MatchResult r = match(source, target, mo);

  json doc = json::parse(match_report_json(r, mo, files[0], files[1]));

  json written = json::array();
  const std::filesystem::path dir(folder.staging());
  const std::filesystem::path shown(*out_dir);  // the names the report gives
  for (std::size_t i = 0; i < r.path.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "path_%02zu.%s", i, format.c_str());
    write_mesh((dir / name).string(), r.mesh(i));
    written.push_back((shown / name).string());
  }
  if (r.alignment) {
    const std::string p = (dir / ("target_aligned." + format)).string();
    write_mesh(p, r.target);
    written.push_back((shown / ("target_aligned." + format)).string());
  }
  if (!no_png) {
    std::vector<Mesh> strip;
    for (std::size_t i = 0; i < r.path.size(); ++i) strip.push_back(r.mesh(i));
    strip.push_back(r.target);
    RenderOptions ro;
    ro.height = 480;
    ro.width = 240 * static_cast<int>(strip.size());
    ro.view = "front";
    ro.title = "path from the source to the target, " + std::to_string(r.path.size()) + " points, then the target";
    ro.column_labels = frame_labels(numbers_upto(static_cast<int>(r.path.size())), "source", "");
    ro.column_labels.push_back("target");
    const std::string p = (dir / "path.png").string();
    write_png(p, render(strip, ro));
    written.push_back((shown / "path.png").string());
  }
  const std::string json_path = (dir / "match.json").string();
  written.push_back((shown / "match.json").string());
  doc["files"] = written;
  write_file_atomically(json_path, doc.dump(2) + "\n");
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
                s.sigma, s.stage.lambda, to_string(s.stage.kernel), s.num_points, s.energy,
                s.end_data, s.gradient_norm, s.iterations, s.seconds);
  std::printf("  wrote %zu files to %s\n", written.size(), out_dir->c_str());
  return 0;
}

const CommandRegistration reg(
    {"match", "H2 matching of a source mesh onto a target of any connectivity",
     "usage: baresa match SOURCE TARGET --out DIR [--points N] [--params a0,a1,b1,c1,d1,a2]\n"
     "                    [--schedule FILE|NAME] [--max-iterations K] [--symmetric]\n"
     "                    [--align | --align-scale] [--truncate|--dense] [--format obj|ply] [--no-png]\n"
     "                    [--backend opencl|reference] [--overwrite] [--device SPEC] [--quiet] [--json]\n"
     "       baresa match --print-schedule NAME|FILE\n\n"
     "Finds a path q_0 = SOURCE, ..., q_{N-1} of SOURCE's connectivity minimising the H2 path\n"
     "energy E plus lambda * D_sigma(q_{N-1}, TARGET) / <TARGET,TARGET>, through the stages of a\n"
     "schedule (sigma, lambda, kernel, iterations, N), each starting from the last.\n\n"
     "  --out DIR          output directory: path_00.obj ... path_{N-1}.obj, match.json (per-stage\n"
     "                     energies, data terms, timings), path.png (the path and the target)\n"
     "  --points N         number of path points of the last stage, 2..1000 (earlier stages\n"
     "                     capped at N; default: the schedule's)\n"
     "  --params LIST      H2 weights a0,a1,b1,c1,d1,a2 (default 1,1000,100,1,1,1)\n"
     "  --schedule S       built-in name (body [default], body-coarse, generic) or a JSON file;\n"
     "                     --print-schedule S shows one as JSON (also the latent schedules of\n"
     "                     `register`: latent, latent-tight, latent-coarse)\n"
     "  --max-iterations K at most K L-BFGS iterations per stage (K >= 1; caps the schedule's)\n"
     "  --symmetric        q_0 is free too, with lambda * D_sigma(q_0, SOURCE) / <SOURCE,SOURCE>\n"
     "  --align            first align TARGET rigidly to SOURCE (4 initial rotations);\n"
     "                     --align-scale also fits a uniform scale (the two exclude each\n"
     "                     other); writes target_aligned.obj\n"
     "  --truncate | --dense  truncated varifold sums (faster at small sigma) | every pair (default)\n"
     "  --method M         kernel sums for every stage: auto (default; the schedule's\n"
     "                     \"method\" per stage), dense, truncated, clustered, clustered+truncated\n"
     "  --format F         path mesh format, obj (default) or ply\n"
     "  --no-png           do not render path.png (saves the picture's time)\n"
     "  --backend B        opencl (default) or reference (plain C++ double precision)\n"
     "  --overwrite        replace the contents of a non-empty --out folder (default: refuse it)\n"
     "  --device SPEC      OpenCL device index or name substring (see `baresa devices`)\n"
     "  --quiet, -q        no progress lines\n"
     "  --json             print match.json on stdout\n"
     "Progress per stage and iteration (F, E, data, |g|) goes to stderr. data is\n"
     "D_sigma(q_{N-1}, TARGET) / <TARGET,TARGET>, the same quantity in the progress lines, the\n"
     "table and match.json.\n",
     run_match});

}  // namespace
}  // namespace baresa::cli
