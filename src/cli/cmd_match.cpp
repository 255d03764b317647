// baresa match: unparametrised H2 matching of SOURCE onto TARGET through a schedule.
#include <baresa/core/mesh_checks.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/render/render.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/varifold/varifold.hpp>
#include <baresa/core/atomic_file.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"

namespace baresa::cli {
namespace {

using nlohmann::json;

json terms_json(const H2Terms& t) {
  return {{"a0", t.a0}, {"a1", t.a1}, {"b1", t.b1}, {"c1", t.c1}, {"d1", t.d1}, {"a2", t.a2}};
}

std::string compute_name(const ComputeOptions& c) {
  return std::string(to_string(c.backend)) + " " + to_string(c.precision);
}

int run_match(Args& args) {
  const CommonOptions common = common_options(args);
  const auto print_schedule = args.option("--print-schedule");
  const auto out_dir = args.option("--out");
  const long long steps = args.integer("--steps", 0);
  const auto params = args.option("--params");
  const std::string schedule_name = args.option("--schedule", builtin_schedule_names().front());
  const bool symmetric = args.flag("--symmetric");
  const bool align = args.flag("--align");
  const bool align_scale = args.flag("--align-scale");
  const bool truncate = args.flag("--truncate");
  const bool reference = args.flag("--reference");
  const std::string format = args.option("--format", "obj");
  const bool no_png = args.flag("--no-png");
  const auto files = args.positionals();
  args.finish();

  if (print_schedule) {
    std::cout << to_json(load_schedule(*print_schedule));
    return 0;
  }
  if (files.size() != 2) throw UsageError("expected SOURCE and TARGET meshes (see --help)");
  if (!out_dir) throw UsageError("--out DIR is required");
  if (steps != 0 && (steps < 2 || steps > 1000)) throw UsageError("--steps must be in 2..1000");
  if (format != "obj" && format != "ply") throw UsageError("--format must be obj or ply");

  MatchOptions mo;
  if (params) mo.parameters = parse_h2_parameters(*params, "--params");
  mo.schedule = load_schedule(schedule_name);
  mo.symmetric = symmetric;
  mo.steps = static_cast<int>(steps);
  mo.align = align || align_scale;
  mo.alignment.scale = align_scale;
  mo.truncate = truncate;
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
  std::error_code ec;
  std::filesystem::create_directories(*out_dir, ec);
  if (ec || !std::filesystem::is_directory(*out_dir))
    throw InputError(*out_dir + ": cannot create output directory");

  const MatchResult r = match(source, target, mo);

  json doc;
  doc["source"] = files[0];
  doc["target"] = files[1];
  doc["schedule"] = json::parse(to_json(mo.schedule));
  doc["parameters"] = {{"a0", mo.parameters.a0}, {"a1", mo.parameters.a1}, {"b1", mo.parameters.b1},
                       {"c1", mo.parameters.c1}, {"d1", mo.parameters.d1}, {"a2", mo.parameters.a2}};
  doc["symmetric"] = symmetric;
  doc["compute"] = {{"varifold", compute_name(mo.varifold_compute)},
                    {"h2", compute_name(mo.h2_compute)}};
  doc["N"] = r.path.size();
  doc["energy"] = r.energy;
  doc["terms"] = terms_json(r.terms);
  doc["seconds"] = r.seconds;
  doc["stages"] = json::array();
  for (const auto& s : r.stages)
    doc["stages"].push_back({{"index", s.index},
                             {"sigma", s.sigma},
                             {"lambda", s.stage.lambda},
                             {"kernel", to_string(s.stage.kernel)},
                             {"N", s.num_points},
                             {"energy", s.energy},
                             {"data", s.end_data},
                             {"data_start", s.start_data},
                             {"distance", s.end_distance},
                             {"objective", s.objective},
                             {"gradient_norm", s.gradient_norm},
                             {"iterations", s.iterations},
                             {"evaluations", s.evaluations},
                             {"stop", s.stop_reason},
                             {"seconds", s.seconds}});
  if (r.alignment) {
    const auto& a = *r.alignment;
    const auto& g = a.target_to_source;
    json R = json::array();
    for (int i = 0; i < 3; ++i) R.push_back({g.rotation(i, 0), g.rotation(i, 1), g.rotation(i, 2)});
    doc["alignment"] = {{"rotation", R},
                        {"translation", {g.translation.x(), g.translation.y(), g.translation.z()}},
                        {"scale", g.scale},
                        {"sigma", a.sigma},
                        {"data_before", a.distance_before},
                        {"data_after", a.distance_after},
                        {"best_start", a.best_start},
                        {"seconds", a.seconds}};
  }

  // Output files: path_00.obj ... , the aligned target, the picture, the JSON.
  json written = json::array();
  const std::filesystem::path dir(*out_dir);
  for (std::size_t i = 0; i < r.path.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "path_%02zu.%s", i, format.c_str());
    write_mesh((dir / name).string(), r.mesh(i));
    written.push_back((dir / name).string());
  }
  if (r.alignment) {
    const std::string p = (dir / ("target_aligned." + format)).string();
    write_mesh(p, r.target);
    written.push_back(p);
  }
  if (!no_png) {
    std::vector<Mesh> strip;
    for (std::size_t i = 0; i < r.path.size(); ++i) strip.push_back(r.mesh(i));
    strip.push_back(r.target);
    RenderOptions ro;
    ro.height = 480;
    ro.width = 240 * static_cast<int>(strip.size());
    ro.view = "front";
    const std::string p = (dir / "path.png").string();
    write_png(p, render(strip, ro));
    written.push_back(p);
  }
  const std::string json_path = (dir / "match.json").string();
  written.push_back(json_path);
  doc["files"] = written;
  write_file_atomically(json_path, doc.dump(2) + "\n");

  if (common.json) {
    std::cout << doc.dump(2) << "\n";
    return 0;
  }
  std::printf("matched %s -> %s: N = %zu, E = %.6g, %.1f s\n", files[0].c_str(), files[1].c_str(),
              r.path.size(), r.energy, r.seconds);
  if (r.alignment)
    std::printf("  alignment: D/<T,T> %.4g -> %.4g (scale %.4g)\n", r.alignment->distance_before,
                r.alignment->distance_after, r.alignment->target_to_source.scale);
  std::printf("  %-5s %-8s %-9s %-8s %-3s %-12s %-12s %-10s %-5s %-8s\n", "stage", "sigma", "lambda",
              "kernel", "N", "E", "D/<T,T>", "|g|", "iter", "seconds");
  for (const auto& s : r.stages)
    std::printf("  %-5d %-8.4g %-9.3g %-8s %-3d %-12.6g %-12.6g %-10.3g %-5d %-8.2f\n", s.index + 1,
                s.sigma, s.stage.lambda, to_string(s.stage.kernel), s.num_points, s.energy,
                s.end_data, s.gradient_norm, s.iterations, s.seconds);
  std::printf("  wrote %zu files to %s\n", written.size(), out_dir->c_str());
  return 0;
}

const CommandRegistration reg(
    {"match", "H2 matching of a source mesh onto a target of any connectivity",
     "usage: baresa match SOURCE TARGET --out DIR [--steps N] [--params a0,a1,b1,c1,d1,a2]\n"
     "                    [--schedule FILE|NAME] [--symmetric] [--align | --align-scale]\n"
     "                    [--truncate] [--format obj|ply] [--no-png] [--reference] [--json]\n"
     "       baresa match --print-schedule NAME|FILE\n\n"
     "Finds a path q_0 = SOURCE, ..., q_{N-1} of SOURCE's connectivity minimising the H2 path\n"
     "energy E plus lambda * D_sigma(q_{N-1}, TARGET) / <TARGET,TARGET>, through the stages of a\n"
     "schedule (sigma, lambda, kernel, iterations, N), each starting from the last.\n\n"
     "  --out DIR          output directory: path_00.obj ... path_{N-1}.obj, match.json (per-stage\n"
     "                     energies, data terms, timings), path.png (the path and the target)\n"
     "  --steps N          number of path points of the last stage (earlier stages capped at N)\n"
     "  --params LIST      H2 weights a0,a1,b1,c1,d1,a2 (default 1,1000,100,1,1,1)\n"
     "  --schedule S       built-in name (body [default], body-coarse, generic) or a JSON file;\n"
     "                     --print-schedule S shows one as JSON\n"
     "  --symmetric        q_0 is free too, with lambda * D_sigma(q_0, SOURCE) / <SOURCE,SOURCE>\n"
     "  --align            first align TARGET rigidly to SOURCE (4 initial rotations);\n"
     "                     --align-scale also fits a uniform scale; writes target_aligned.obj\n"
     "  --truncate         truncated varifold sums (faster at small sigma)\n"
     "  --format F         path mesh format, obj (default) or ply\n"
     "  --reference        plain C++ double precision instead of OpenCL\n"
     "  --json             print match.json on stdout\n"
     "Progress per stage and iteration (F, E, D, |g|) goes to stderr (--quiet silences it).\n",
     run_match});

}  // namespace
}  // namespace baresa::cli
