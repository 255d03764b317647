// Latent code retrieval benchmark: held-out scans registered with a latent model by the
// library's defaults (the model's own schedule), and in the same run the references a reader
// needs to judge the result:
//   * the projection floor: the least-squares code of the ground truth, decoded (the best any
//     retrieval can do with this model);
//   * vertex-space `match` of the template onto the same scan (--match);
//   * the time of one dense σ = 0.025 m distance + gradient of the template against the scan
//     (the unit of the "time per scan / dense distance" ratio, which holds on any machine).
// Scans: fresh identities (shape seed 9001; training uses seeds up to a few dozen), frames
// spread over every test-split motion, 2 mm noise along normals, 3 holes; on MakeHuman the
// posed body is carried to one of the four other topologies of the shared data (alt/*, 13–14k
// vertices, 26–28k faces) through its binding, so no scan shares the template's connectivity.
//
//   build/bench/register_bench [--body mannequin|makehuman] [--model DIR] [--scans K]
//       [--schedule S] [--match] [--dense] [--first I] [--json]
//   --body makehuman needs --model (e.g. trained by `baresa train --body ../shared/data/makehuman
//   --identities 24 --motions train --pose-dims 130 --shape-dims 40 --seed 11`);
//   default: the built-in mannequin at 1500 vertices with a small model trained here.
//   --dense: every stage with dense sums (the baseline of the cost-follows-σ comparison).
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/training.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/makehuman.hpp>
#include <baresa/varifold/varifold.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include <baresa/model/train_split_recipe.hpp>

#include "bench_main.hpp"
#include "dense_time_unit.hpp"

using namespace baresa;
using baresa::bench::cpu_name;
using Clock = std::chrono::steady_clock;

static double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }


static int run(int argc, char** argv) {
  std::string body_name = "mannequin", model_dir, schedule;
  int scans = 12, first = 0, starts = -1;
  std::string align;
  bool as_json = false, run_match = false, dense = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return bench::option_value(argc, argv, i); };
    if (a == "--body") body_name = next();
    else if (a == "--model") model_dir = next();
    else if (a == "--scans") scans = std::atoi(next().c_str());
    else if (a == "--first") first = std::atoi(next().c_str());
    else if (a == "--schedule") schedule = next();
    else if (a == "--match") run_match = true;
    else if (a == "--starts") starts = std::atoi(next().c_str());
    else if (a == "--align") align = next();
    else if (a == "--dense") dense = true;
    else if (a == "--json") as_json = true;
    else {
      std::fprintf(stderr, "usage: register_bench [--body mannequin|makehuman] [--model DIR] [--scans K] "
                           "[--first I] [--schedule S] [--starts K] [--align none|rigid] [--match] [--dense] [--json]\n");
      return 2;
    }
  }
  if (body_name != "mannequin" && body_name != "makehuman") {
    std::fprintf(stderr, "register_bench: --body must be mannequin or makehuman\n");
    return 2;
  }
  if (body_name == "makehuman" && model_dir.empty()) {
    std::fprintf(stderr, "register_bench: --body makehuman needs --model DIR (a model trained on the shared data)\n");
    return 2;
  }
  const std::string mh = bench::makehuman_dir();
  set_progress_enabled(std::getenv("BENCH_PROGRESS") != nullptr);
  const synth::BodySource source =
      body_name == "mannequin" ? synth::open_body("mannequin", false, 1500) : synth::open_body(mh, false);
  LatentModel model;
  std::string model_note;
  const auto t_train = Clock::now();
  if (!model_dir.empty()) {
    model = LatentModel::load(model_dir);
    model_note = "loaded";
  } else {
    TrainSplitRecipe recipe;
    recipe.shape_identities = 16;
    recipe.pose_dims = 40;
    recipe.shape_dims = 12;
    model = train_latent_model(source, recipe.data(), recipe.options());
    model_note = "trained here (" + recipe.description() + ")";
  }
  const double train_seconds = since(t_train);

  RegistrationOptions ro = default_registration_options(model);
  if (!schedule.empty()) ro.schedule = load_latent_schedule(schedule);
  if (dense) ro.sum_method = SumMethod::Dense;
  if (starts >= 0) ro.starts = starts;
  if (!align.empty()) ro.alignment = pre_alignment_from_string(align);
  ro.progress = std::getenv("BENCH_PROGRESS") != nullptr;
  const LatentContext context = make_latent_context(model, ro.h2_compute);
  MatchOptions mo;
  mo.schedule = load_schedule("body");
  mo.parameters = model.metric();
  mo.truncate = true;
  mo.progress = false;

  const std::vector<std::string> motions = source.motion_selection("test");
  const std::vector<std::string> topologies = {"alt/male_generic", "alt/female_generic", "alt/male_muscle_13290",
                                               "alt/female_muscle_13442"};
  DeterministicRandom rng(9001);  // fresh identities
  struct Sum {
    double err = 0, max_err = 0, chamfer = 0, sqrt_d = 0, seconds = 0, worst = 0;
  };
  Sum lat, mat, proj;
  double dense_seconds_sum = 0;
  std::map<int, double> stage_seconds;
  double align_seconds = 0;
  int above_20mm = 0;
  nlohmann::json rows = nlohmann::json::array();
  std::vector<Eigen::VectorXd> shapes;
  for (int s = 0; s < first + scans; ++s) shapes.push_back(synth::sample_shape(rng, source.model.num_shapes()));
  for (int s = first; s < first + scans; ++s) {
    const Eigen::VectorXd& shape = shapes[s];
    const std::string motion = motions[s % motions.size()];
    const synth::Motion m = source.motion(motion, 60.0);
    // Frames spread over the motion, a different part of it for each round of motions.
    const int round = s / static_cast<int>(motions.size());
    const int frame = (m.num_frames() * (2 * round + 1) / 6 + 7 * round) % m.num_frames();
    const Mesh truth = synth::pose_body(source.model, shape, m.frames[frame]).mesh;
    ScanOptions so;
    so.voxel = 0.015;
    so.noise = 0.002;
    so.holes = 3;
    so.seed = 100 + s;
    std::string topology = "iso-surface";
    Mesh scan;
    if (body_name == "makehuman") {
      topology = topologies[(s + round) % topologies.size()];
      const synth::SurfaceBinding binding = synth::load_makehuman_binding(mh, topology, truth.F.rows());
      const Mesh surface{binding.apply(truth.V, truth.F), binding.output_faces};
      scan = scan_meshed_surface(surface, binding.faces, binding.bary, so).mesh;
    } else {
      scan = simulate_scan(truth, so);
    }

    if (const char* dump = std::getenv("BENCH_DUMP")) {  // the scans and truths, to look at
      write_mesh(std::string(dump) + "/scan_" + std::to_string(s) + ".ply", scan);
      write_mesh(std::string(dump) + "/truth_" + std::to_string(s) + ".ply", truth);
    }
    // The unit of time (dense_time_unit.hpp).
    const double dense_seconds = bench::dense_unit_seconds(model.template_mesh(), scan);
    dense_seconds_sum += dense_seconds;

    auto t = Clock::now();
    const RegistrationResult r = register_scan(model, scan, ro, &context);
    const double seconds = since(t);
    const Mesh reg = r.registered_in_scan_frame();
    const Eigen::VectorXd verr = (reg.V - truth.V).rowwise().norm();
    const FitMetrics lf = fit_metrics(reg, scan);
    const Vertices floor_v = model.decode(model.encode(truth.V));
    const Eigen::VectorXd ferr = (floor_v - truth.V).rowwise().norm();
    lat.err += verr.mean(), lat.max_err += verr.maxCoeff(), lat.chamfer += lf.chamfer,
        lat.sqrt_d += lf.sqrt_varifold, lat.seconds += seconds, lat.worst = std::max(lat.worst, verr.mean());
    proj.err += ferr.mean(), proj.max_err += ferr.maxCoeff();
    if (verr.mean() > 0.020) ++above_20mm;
    nlohmann::json stages = nlohmann::json::array();
    for (std::size_t j = 0; j < r.stages.size(); ++j) {
      stage_seconds[static_cast<int>(j)] += r.stages[j].seconds;
      stages.push_back({{"sigma", r.stages[j].sigma}, {"lambda", r.stages[j].stage.lambda},
                        {"kernel", to_string(r.stages[j].stage.kernel)}, {"sum_method", to_string(r.stages[j].sum_method)},
                        {"data", r.stages[j].end_data}, {"energy", r.stages[j].energy},
                        {"iterations", r.stages[j].iterations}, {"evaluations", r.stages[j].evaluations},
                        {"seconds", r.stages[j].seconds}});
    }
    align_seconds += r.alignment_seconds;
    nlohmann::json row = {{"scan", s}, {"motion", motion}, {"frame", frame}, {"topology", topology},
                          {"scan_vertices", scan.V.rows()}, {"scan_faces", scan.F.rows()},
                          {"dense_distance_seconds", dense_seconds},
                          {"latent", {{"mean_vertex_error", verr.mean()}, {"max_vertex_error", verr.maxCoeff()},
                                      {"chamfer", lf.chamfer}, {"sqrt_varifold", lf.sqrt_varifold},
                                      {"seconds", seconds}, {"alignment_seconds", r.alignment_seconds},
                                      {"start", r.start_label}, {"stages", stages}}},
                          {"projection", {{"mean_vertex_error", ferr.mean()}, {"max_vertex_error", ferr.maxCoeff()}}}};
    std::string match_text;
    if (run_match) {
      t = Clock::now();
      const MatchResult mr = match(model.template_mesh(), scan, mo);
      const double ms = since(t);
      const Mesh mm{mr.path.back(), mr.faces};
      const Eigen::VectorXd merr = (mm.V - truth.V).rowwise().norm();
      const FitMetrics mf = fit_metrics(mm, scan);
      mat.err += merr.mean(), mat.max_err += merr.maxCoeff(), mat.chamfer += mf.chamfer,
          mat.sqrt_d += mf.sqrt_varifold, mat.seconds += ms;
      row["match"] = {{"mean_vertex_error", merr.mean()}, {"max_vertex_error", merr.maxCoeff()},
                      {"chamfer", mf.chamfer}, {"sqrt_varifold", mf.sqrt_varifold}, {"seconds", ms}};
      char buf[96];
      std::snprintf(buf, sizeof buf, ", match %.1f mm %.0f s", 1e3 * merr.mean(), ms);
      match_text = buf;
    }
    std::fprintf(stderr, "scan %2d %-14s frame %3d %-24s %6lld faces: latent %6.1f mm (max %5.0f, floor %4.1f) "
                         "Chamfer %5.1f mm, %5.1f s = %4.1f x dense%s\n",
                 s, motion.c_str(), frame, topology.c_str(), static_cast<long long>(scan.F.rows()), 1e3 * verr.mean(),
                 1e3 * verr.maxCoeff(), 1e3 * ferr.mean(), 1e3 * lf.chamfer, seconds, seconds / dense_seconds,
                 match_text.c_str());
    rows.push_back(row);
  }
  const double k = scans;
  nlohmann::json stage_json = nlohmann::json::object();
  for (const auto& [i, sec] : stage_seconds) stage_json[std::to_string(i)] = sec / k;
  nlohmann::json doc = {{"body", body_name}, {"vertices", model.num_vertices()}, {"pose_dims", model.pose_dims()},
                        {"shape_dims", model.shape_dims()}, {"model", model_note}, {"schedule", ro.schedule.name},
                        {"dense", dense}, {"device", context.device}, {"cpu", cpu_name()}, {"scans", rows},
                        {"mean_vertex_error", lat.err / k}, {"worst_mean_vertex_error", lat.worst},
                        {"scans_above_20mm", above_20mm}, {"seconds_per_scan", lat.seconds / k},
                        {"dense_distance_seconds", dense_seconds_sum / k},
                        {"alignment_seconds_per_scan", align_seconds / k}, {"stage_seconds_per_scan", stage_json}};
  if (as_json) {
    std::cout << doc.dump(2) << "\n";
    return 0;
  }
  std::printf("register_bench: %s, template %lld vertices, model %d + %d dims (%s, %.0f s), schedule %s%s\n",
              body_name.c_str(), static_cast<long long>(model.num_vertices()), model.pose_dims(), model.shape_dims(),
              model_note.c_str(), train_seconds, ro.schedule.name.c_str(), dense ? ", dense sums everywhere" : "");
  std::printf("  %d scans (test motions, fresh identities, other topologies, 2 mm noise, 3 holes); device %s; CPU %s\n",
              scans, context.device.c_str(), cpu_name().c_str());
  std::printf("  %-24s %-12s %-12s %-11s %-14s %-8s\n", "method", "vertex mm", "max vx mm", "Chamfer mm",
              "sqrt(D) 2.5cm", "s/scan");
  std::printf("  %-24s %-12.2f %-12.1f %-11.2f %-14.4g %-8.1f\n", "latent retrieval", 1e3 * lat.err / k,
              1e3 * lat.max_err / k, 1e3 * lat.chamfer / k, lat.sqrt_d / k, lat.seconds / k);
  if (run_match)
    std::printf("  %-24s %-12.2f %-12.1f %-11.2f %-14.4g %-8.1f\n", "match (body)", 1e3 * mat.err / k,
                1e3 * mat.max_err / k, 1e3 * mat.chamfer / k, mat.sqrt_d / k, mat.seconds / k);
  std::printf("  %-24s %-12.2f %-12.1f %-11s %-14s %-8s\n", "projection floor", 1e3 * proj.err / k,
              1e3 * proj.max_err / k, "-", "-", "-");
  std::printf("  worst scan %.1f mm; %d of %d scans above 20 mm\n", 1e3 * lat.worst, above_20mm, scans);
  std::printf("  time per scan %.1f s = %.1f x one dense sigma 0.025 distance + gradient (%.3f s)\n", lat.seconds / k,
              lat.seconds / dense_seconds_sum, dense_seconds_sum / k);
  std::printf("  seconds per scan: alignment %.1f", align_seconds / k);
  for (const auto& [i, sec] : stage_seconds) std::printf(", stage %d %.1f", i + 1, sec / k);
  std::printf("\n");
  return 0;
}

int main(int argc, char** argv) { return baresa::bench::guarded_main("register_bench", run, argc, argv); }
