// Latent code retrieval benchmark (issue "BaRe-ESA problems"): held-out scans (fresh
// identities, test-split motions, 2 mm noise, 3 holes, iso-surface re-meshing) registered
// with a latent model, and in the same run vertex-space `match` of the template onto the same
// scans. Per method: mean vertex error to the ground truth, Chamfer, sqrt varifold
// (σ 0.025 m), seconds per scan; per retrieval stage: seconds.
//
//   build/bench/register_bench [--body mannequin|makehuman-low|makehuman] [--resolution V]
//       [--model DIR] [--scans K] [--schedule S] [--match-schedule S] [--no-match]
//       [--voxel M] [--json]
//   default: the built-in mannequin at 1500 vertices, a model trained with the model
//   component's recipe (train_latent_model on the body's train motions), 3 scans.
#include <baresa/core/progress.hpp>
#include <baresa/match/matching.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/registration.hpp>
#include <baresa/model/training.hpp>
#include <baresa/core/deterministic_random.hpp>
#include <baresa/scan/scan.hpp>
#include <baresa/synth/body_source.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

using namespace baresa;
using Clock = std::chrono::steady_clock;

static double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

int main(int argc, char** argv) {
  std::string body_name = "mannequin", model_dir, schedule = "latent", match_schedule = "body-coarse";
  int resolution = 1500, scans = 3;
  double voxel = 0.015;
  bool as_json = false, run_match = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "register_bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--body") body_name = next();
    else if (a == "--resolution") resolution = std::atoi(next().c_str());
    else if (a == "--model") model_dir = next();
    else if (a == "--scans") scans = std::atoi(next().c_str());
    else if (a == "--schedule") schedule = next();
    else if (a == "--match-schedule") match_schedule = next();
    else if (a == "--voxel") voxel = std::atof(next().c_str());
    else if (a == "--no-match") run_match = false;
    else if (a == "--json") as_json = true;
    else {
      std::fprintf(stderr, "usage: register_bench [--body mannequin|makehuman-low|makehuman] [--resolution V] "
                           "[--model DIR] [--scans K] [--schedule S] [--match-schedule S] [--no-match] [--voxel M] [--json]\n");
      return 2;
    }
  }
  const char* shared = std::getenv("BARESA_SHARED_DIR");
  const std::string mh = std::string(shared ? shared : "../shared") + "/data/makehuman";
  set_progress_enabled(std::getenv("BENCH_PROGRESS") != nullptr);
  const auto t_train = Clock::now();
  const synth::BodySource source = body_name == "mannequin" ? synth::open_body("mannequin", false, resolution)
                                                            : synth::open_body(mh, body_name == "makehuman-low");
  LatentModel model;
  std::string model_note;
  if (!model_dir.empty()) {
    model = LatentModel::load(model_dir);
    model_note = "loaded " + model_dir;
  } else {
    BodyTrainingData data;
    data.identities = 3;
    data.motions = "train";
    data.fps = 8.0;
    data.shape_identities = 16;
    TrainingOptions to;
    to.pose_dims = 40;
    to.shape_dims = 12;
    to.progress = false;
    model = train_latent_model(source, data, to);
    model_note = "trained here: 3 identities x train motions at 8 fps (pose), 16 identities (shape)";
  }
  const double train_seconds = since(t_train);
  std::fprintf(stderr, "model: %lld vertices, %d pose + %d shape dims (%s, %.1f s)\n",
               static_cast<long long>(model.num_vertices()), model.pose_dims(), model.shape_dims(), model_note.c_str(),
               train_seconds);

  RegistrationOptions ro;
  ro.schedule = load_latent_schedule(schedule);
  ro.progress = false;
  const LatentContext context = make_latent_context(model, ro.h2_compute);
  MatchOptions mo;
  mo.schedule = load_schedule(match_schedule);
  mo.parameters = model.metric();
  mo.truncate = true;
  mo.progress = false;

  const std::vector<std::string> test_motions = source.motion_selection("test");
  DeterministicRandom rng(9001);  // fresh identities (training draws from seeds 1 and 2)
  struct Row {
    double err = 0, chamfer = 0, sqrt_d = 0, seconds = 0;
  };
  Row latent_sum, match_sum, truth_sum;
  std::map<int, double> stage_seconds;
  double align_seconds = 0;
  nlohmann::json rows = nlohmann::json::array();
  for (int s = 0; s < scans; ++s) {
    const Eigen::VectorXd shape = synth::sample_shape(rng, source.model.num_shapes());
    const std::string motion = test_motions[s % test_motions.size()];
    const synth::Motion m = source.motion(motion, 10.0);
    const int frame = (m.num_frames() * (s + 1)) / (scans + 1) % m.num_frames();
    const Mesh truth = synth::pose_body(source.model, shape, m.frames[frame]).mesh;
    ScanOptions so;
    so.voxel = voxel;
    so.noise = 0.002;
    so.holes = 3;
    so.seed = 100 + s;
    const Mesh scan = simulate_scan(truth, so);

    auto t = Clock::now();
    const RegistrationResult r = register_scan(model, scan, ro, &context);
    Row lr;
    lr.seconds = since(t);
    const Mesh reg = r.registered_in_scan_frame();
    lr.err = (reg.V - truth.V).rowwise().norm().mean();
    const FitMetrics lf = fit_metrics(reg, scan);
    lr.chamfer = lf.chamfer;
    lr.sqrt_d = lf.sqrt_varifold;
    for (std::size_t j = 0; j < r.stages.size(); ++j) stage_seconds[static_cast<int>(j)] += r.stages[j].seconds;
    align_seconds += r.alignment_seconds;
    const FitMetrics tf = fit_metrics(truth, scan);
    nlohmann::json row = {{"scan", s}, {"motion", motion}, {"frame", frame}, {"scan_vertices", scan.V.rows()},
                          {"scan_faces", scan.F.rows()}, {"latent", {{"mean_vertex_error", lr.err},
                          {"chamfer", lr.chamfer}, {"sqrt_varifold", lr.sqrt_d}, {"seconds", lr.seconds}}},
                          {"truth", {{"chamfer", tf.chamfer}, {"sqrt_varifold", tf.sqrt_varifold}}}};
    latent_sum.err += lr.err, latent_sum.chamfer += lr.chamfer, latent_sum.sqrt_d += lr.sqrt_d,
        latent_sum.seconds += lr.seconds;
    truth_sum.chamfer += tf.chamfer, truth_sum.sqrt_d += tf.sqrt_varifold;
    if (run_match) {
      t = Clock::now();
      const MatchResult mr = match(model.template_mesh(), scan, mo);
      Row mrow;
      mrow.seconds = since(t);
      const Mesh mm{mr.path.back(), mr.faces};
      mrow.err = (mm.V - truth.V).rowwise().norm().mean();
      const FitMetrics mf = fit_metrics(mm, scan);
      mrow.chamfer = mf.chamfer;
      mrow.sqrt_d = mf.sqrt_varifold;
      row["match"] = {{"mean_vertex_error", mrow.err}, {"chamfer", mrow.chamfer}, {"sqrt_varifold", mrow.sqrt_d},
                      {"seconds", mrow.seconds}};
      match_sum.err += mrow.err, match_sum.chamfer += mrow.chamfer, match_sum.sqrt_d += mrow.sqrt_d,
          match_sum.seconds += mrow.seconds;
    }
    std::fprintf(stderr, "scan %d (%s frame %d, %lld faces): latent %.2f mm %.1f s%s\n", s, motion.c_str(), frame,
                 static_cast<long long>(scan.F.rows()), 1e3 * lr.err, lr.seconds,
                 run_match ? (", match " + std::to_string(1e3 * row["match"]["mean_vertex_error"].get<double>()) +
                              " mm " + std::to_string(row["match"]["seconds"].get<double>()) + " s").c_str()
                           : "");
    rows.push_back(row);
  }
  const double k = scans;
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [i, sec] : stage_seconds) stages[std::to_string(i)] = sec / k;
  nlohmann::json doc = {{"body", body_name}, {"vertices", model.num_vertices()}, {"pose_dims", model.pose_dims()},
                        {"shape_dims", model.shape_dims()}, {"model", model_note}, {"schedule", schedule},
                        {"match_schedule", match_schedule}, {"device", context.device}, {"scans", rows},
                        {"alignment_seconds_per_scan", align_seconds / k}, {"stage_seconds_per_scan", stages}};
  if (as_json) {
    std::cout << doc.dump(2) << "\n";
    return 0;
  }
  std::printf("register_bench: %s, template %lld vertices, model %d + %d dims (%s), %d scans (voxel %.3g m, "
              "2 mm noise, 3 holes), device %s\n",
              body_name.c_str(), static_cast<long long>(model.num_vertices()), model.pose_dims(), model.shape_dims(),
              model_note.c_str(), scans, voxel, context.device.c_str());
  std::printf("  %-22s %-16s %-12s %-14s %-8s\n", "method", "vertex err (mm)", "Chamfer mm", "sqrt(D) 2.5cm", "s/scan");
  std::printf("  %-22s %-16.2f %-12.2f %-14.4g %-8.1f\n", ("latent (" + schedule + ")").c_str(), 1e3 * latent_sum.err / k,
              1e3 * latent_sum.chamfer / k, latent_sum.sqrt_d / k, latent_sum.seconds / k);
  if (run_match)
    std::printf("  %-22s %-16.2f %-12.2f %-14.4g %-8.1f\n", ("match (" + match_schedule + ")").c_str(),
                1e3 * match_sum.err / k, 1e3 * match_sum.chamfer / k, match_sum.sqrt_d / k, match_sum.seconds / k);
  std::printf("  %-22s %-16s %-12.2f %-14.4g %-8s\n", "ground truth vs scan", "0", 1e3 * truth_sum.chamfer / k,
              truth_sum.sqrt_d / k, "-");
  std::printf("  latent seconds per scan: alignment %.1f", align_seconds / k);
  for (const auto& [i, sec] : stage_seconds) std::printf(", stage %d %.1f", i + 1, sec / k);
  std::printf(" (the last stage is the repeat after the alignment refinement)\n");
  return 0;
}
