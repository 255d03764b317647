// Extrapolation benchmark: for each test-split motion on a fresh identity, encode the
// ground-truth frames into a latent model (least squares), shoot from the first two codes and
// compare every later frame with the ground truth; BaRe-ESA shooting against the linear model
// in the same run, seconds per step.
//
// Model: built like the tests (tests/match/shooting_fixtures.hpp: orthonormalised body shape
// basis plus an SVD of train-split frame differences), not trained by the model helper's
// train_latent_model. Metrics: vertex error only (mean and max per-vertex distance to the
// ground-truth frame, metres); Hausdorff/Chamfer are not computed here.
//
//   build/bench/shoot_bench [--frames K] [--fps F] [--pose P] [--shape S] [--resolution V]
//                           [--mannequin-only] [--json]
#include <baresa/core/progress.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/makehuman.hpp>
#include <baresa/synth/mannequin.hpp>
#include <baresa/core/deterministic_random.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>

#include "../tests/match/shooting_fixtures.hpp"

using namespace baresa;

namespace {

std::string g_device;

struct Row {
  std::string body, motion;
  int frames = 0;
  double shoot_mean = 0, shoot_max = 0, linear_mean = 0, linear_max = 0, encode_mean = 0;
  double seconds_per_step = 0;
  std::string status = "ok";
};

double mean_vertex_error(const Vertices& a, const Vertices& b) { return (a - b).rowwise().norm().mean(); }
double max_vertex_error(const Vertices& a, const Vertices& b) { return (a - b).rowwise().norm().maxCoeff(); }

std::vector<Row> run_body(const std::string& label, const synth::BodySource& src,
                          const std::vector<std::string>& train, const std::vector<std::string>& test,
                          int K, double fps, int pose_dims, int shape_dims) {
  std::vector<synth::Motion> motions;
  for (const auto& name : train) motions.push_back(src.motion(name, 15.0));
  const LatentModel model = shoot_test::body_latent_model(src.model, motions, pose_dims, shape_dims, 1);
  const auto metric = latent_metric(model, {Backend::OpenCL, Precision::Float64, ""});
  g_device = metric->device_description();
  DeterministicRandom rng(2026);
  const Eigen::VectorXd shape = synth::sample_shape(rng, src.model.num_shapes(), 2.0);  // fresh identity
  std::vector<Row> rows;
  for (const auto& name : test) {
    Row row;
    row.body = label;
    row.motion = name;
    row.frames = K + 1;
    const synth::Motion m = src.motion(name, fps, K + 1);
    std::vector<Vertices> truth;
    PathCodes codes;
    for (const auto& pose : m.frames) {
      truth.push_back(pose_body(src.model, shape, pose).mesh.V);
      codes.push_back(model.encode(truth.back()));
    }
    const PathCodes lin = linear_extrapolation(codes[0], codes[1], K);
    ShootingOptions so;
    so.progress = false;
    so.label = label + " " + name;
    try {
      const ShootingResult r = shoot(model, codes[0], codes[1], K, so, metric);
      double secs = 0;
      for (const auto& s : r.steps) secs += s.seconds;
      row.seconds_per_step = secs / r.steps.size();
      for (int k = 2; k <= K; ++k) {
        const Vertices qs = model.decode(r.codes[k]), ql = model.decode(lin[k]);
        row.shoot_mean += mean_vertex_error(qs, truth[k]) / (K - 1);
        row.linear_mean += mean_vertex_error(ql, truth[k]) / (K - 1);
        row.encode_mean += mean_vertex_error(model.decode(codes[k]), truth[k]) / (K - 1);
        row.shoot_max = std::max(row.shoot_max, max_vertex_error(qs, truth[k]));
        row.linear_max = std::max(row.linear_max, max_vertex_error(ql, truth[k]));
      }
    } catch (const ShootingError& e) {
      row.status = e.what();
    }
    std::fprintf(stderr, "%s %s: shoot %.4f m (max %.4f), linear %.4f m (max %.4f), encoding floor %.4f m, %.3f s/step %s\n",
                 label.c_str(), name.c_str(), row.shoot_mean, row.shoot_max, row.linear_mean,
                 row.linear_max, row.encode_mean, row.seconds_per_step, row.status.c_str());
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  int K = 10, pose = 12, shape = 6, resolution = 1500;
  double fps = 60;
  bool json_out = false, mannequin_only = false;
  for (int i = 1; i < argc; ++i) {
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) { std::fprintf(stderr, "missing value for %s\n", argv[i]); std::exit(2); }
      return argv[++i];
    };
    if (!std::strcmp(argv[i], "--frames")) K = std::atoi(next());
    else if (!std::strcmp(argv[i], "--fps")) fps = std::atof(next());
    else if (!std::strcmp(argv[i], "--pose")) pose = std::atoi(next());
    else if (!std::strcmp(argv[i], "--shape")) shape = std::atoi(next());
    else if (!std::strcmp(argv[i], "--resolution")) resolution = std::atoi(next());
    else if (!std::strcmp(argv[i], "--mannequin-only")) mannequin_only = true;
    else if (!std::strcmp(argv[i], "--json")) json_out = true;
    else {
      std::fprintf(stderr, "usage: shoot_bench [--frames K] [--fps F] [--pose P] [--shape S] [--resolution V] [--mannequin-only] [--json]\n");
      return 2;
    }
  }
  set_progress_enabled(false);
  std::vector<Row> rows;
  {
    const synth::BodySource src = synth::open_body("mannequin", false, resolution);
    // The mannequin's motions: the same train/test division as the MakeHuman procedural ones.
    rows = run_body("mannequin", src, {"jumping_jacks", "punching", "knees", "running_on_spot", "hips"},
                    {"shake_arms", "chicken_wings", "one_leg_jump"}, K, fps, pose, shape);
  }
  const char* shared = std::getenv("BARESA_SHARED_DIR");
  const std::string dir = std::string(shared ? shared : "../shared") + "/data/makehuman";
  if (!mannequin_only && synth::is_makehuman_dir(dir)) {
    const synth::BodySource src = synth::open_body(dir, true);
    const std::vector<std::string> train = {"cmu_01_01_a", "jumping_jacks", "punching", "knees",
                                            "running_on_spot", "hips", "light_hopping"};
    const std::vector<std::string> test = {"cmu_01_01_d", "shake_arms", "chicken_wings", "one_leg_jump"};
    auto more = run_body("makehuman-low", src, train, test, K, fps, pose, shape);
    rows.insert(rows.end(), more.begin(), more.end());
  } else if (!mannequin_only) {
    std::fprintf(stderr, "SKIP: %s not found; MakeHuman rows skipped\n", dir.c_str());
  }
  int wins = 0, total = 0;
  std::printf("%-14s %-16s %8s %10s %10s %10s %10s %9s\n", "body", "motion", "frames", "shoot m",
              "linear m", "ratio", "floor m", "s/step");
  for (const auto& r : rows) {
    if (r.status == "ok") {
      ++total;
      wins += r.shoot_mean < r.linear_mean;
    }
    std::printf("%-14s %-16s %8d %10.5f %10.5f %10.3f %10.5f %9.3f%s\n", r.body.c_str(), r.motion.c_str(),
                r.frames, r.shoot_mean, r.linear_mean, r.shoot_mean / std::max(r.linear_mean, 1e-300),
                r.encode_mean, r.seconds_per_step, r.status == "ok" ? "" : ("  " + r.status).c_str());
  }
  std::printf("BaRe-ESA below linear on %d of %d motions (device: %s)\n", wins, total, g_device.c_str());
  if (json_out) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& r : rows)
      j.push_back({{"body", r.body}, {"motion", r.motion}, {"frames", r.frames}, {"shoot_mean", r.shoot_mean},
                   {"shoot_max", r.shoot_max}, {"linear_mean", r.linear_mean}, {"linear_max", r.linear_max},
                   {"encoding_floor", r.encode_mean}, {"seconds_per_step", r.seconds_per_step}, {"status", r.status}});
    std::cout << j.dump(2) << "\n";
  }
  return 0;
}
