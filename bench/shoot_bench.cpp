// Extrapolation and interpolation benchmark (the paper's Table 4 protocol on synthetic truth).
// For every test-split motion of a MakeHuman-format body, on a fresh identity (shape
// coefficients drawn from DeterministicRandom(--identity-seed), one identity per motion in
// the order of the split, as `baresa synth sequences --body DIR --motions test --seed S
// --count N` draws them), frames 0..6 at each frame rate are posed and encoded into the model
// exactly by least squares. Then, in the same run:
//   extrapolation: BaRe-ESA shooting and the linear model from the codes of frames 0 and 1,
//                  frames 2..5 against the truth;
//   interpolation: the latent boundary value problem between the codes of frames 0 and 6
//                  (7 points, ends fixed) and the straight line, frames 1..5 against the truth.
// Metrics per frame (eval/metrics.hpp, compare_meshes): mean vertex error, Hausdorff and
// Chamfer on --samples surface points, sqrt of the varifold distance at sigma 0.025 m; the
// table gives their means over the frames. Seconds per extrapolation step: wall and CPU
// (getrusage, user + sys) of the shooting alone, with the load average.
//
// Without --model the model is built like the tests (tests/match/shooting_fixtures.hpp: 12
// pose + 6 shape dimensions on the low-resolution body), a quick check of the machinery.
//
//   build/bench/shoot_bench [--model DIR] [--body DIR] [--fps 15,60] [--identity-seed S]
//                           [--samples N] [--substeps N] [--motions test|a,b] [--no-interpolation]
//                           [--translations] [--json FILE]
// --translations: the model's pose basis extended by the three rigid translations
// (with_translations, model/latent_shooting.hpp) for both methods and the encoding.
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/eval/metrics.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/makehuman.hpp>
#include <sys/resource.h>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "../tests/match/shooting_fixtures.hpp"

#include "bench_main.hpp"
#include "motion_bench_options.hpp"

using namespace baresa;
using baresa::bench::cpu_name;
using baresa::bench::load_average;

namespace {

double cpu_seconds() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}



struct Scores {
  double vertex = 0, hausdorff = 0, chamfer = 0, sqrt_varifold = 0;
  int frames = 0;
  void add(const Comparison& c) {
    vertex += c.vertex ? c.vertex->mean : 0.0;
    hausdorff += c.surface.hausdorff;
    chamfer += c.surface.chamfer;
    sqrt_varifold += c.sqrt_varifold;
    ++frames;
  }
  Scores mean() const {
    Scores s = *this;
    const double n = std::max(frames, 1);
    s.vertex /= n, s.hausdorff /= n, s.chamfer /= n, s.sqrt_varifold /= n;
    return s;
  }
};

nlohmann::json to_json(const Scores& s) {
  return {{"mean_vertex_error", s.vertex}, {"hausdorff", s.hausdorff}, {"chamfer", s.chamfer},
          {"sqrt_varifold", s.sqrt_varifold}, {"frames", s.frames}};
}

struct Row {
  std::string motion, task;  // task: "extrapolation" | "interpolation"
  double fps = 0;
  Scores bare, linear, floor;
  double seconds_per_step = 0, cpu_per_step = 0;
  std::string substeps;  // per step, e.g. "1 1 2 2"
  std::string status = "ok";
};

}  // namespace

static int run(int argc, char** argv) {
  bench::MotionBenchOptions opt;
  Eigen::Index samples = 20000;
  int substeps = 0;
  bool translations = false;
  for (int i = 1; i < argc; ++i) {
    auto next = [&] { return bench::option_value(argc, argv, i); };
    const std::string a = argv[i];
    if (opt.read(a, next)) continue;
    if (a == "--samples") samples = std::atol(next().c_str());
    else if (a == "--substeps") substeps = std::atoi(next().c_str());
    else if (a == "--translations") translations = true;
    else {
      std::fprintf(stderr,
                   "usage: shoot_bench [--model DIR] [--body DIR] [--fps 15,60] [--identity-seed S] [--samples N]\n"
                   "                   [--substeps N] [--motions test|a,b] [--no-interpolation] [--translations] [--json FILE]\n");
      return 2;
    }
  }
  set_progress_enabled(false);
  if (!synth::is_makehuman_dir(opt.body_dir)) {
    std::fprintf(stderr, "SKIP: %s is not a MakeHuman-format body directory\n", opt.body_dir.c_str());
    return 77;
  }
  LatentModel model;
  synth::BodySource src;
  std::string model_name;
  if (!opt.model_dir.empty()) {
    model = LatentModel::load(opt.model_dir);
    // The body at the model's resolution (full template or template_low).
    src = synth::open_body(opt.body_dir, false);
    if (src.model.output_faces().maxCoeff() + 1 != model.num_vertices()) src = synth::open_body(opt.body_dir, true);
    model_name = opt.model_dir;
  } else {
    src = synth::open_body(opt.body_dir, true);
    std::vector<synth::Motion> train;
    for (const auto& n : src.motion_selection("train")) train.push_back(src.motion(n, 15.0));
    model = shoot_test::body_latent_model(src.model, train, 12, 6, 1);
    model_name = "test fixture (12 pose + 6 shape, low resolution)";
  }
  if (src.model.output_faces().maxCoeff() + 1 != model.num_vertices()) {
    std::fprintf(stderr, "the model has %ld vertices, the body %s neither resolution\n",
                 static_cast<long>(model.num_vertices()), opt.body_dir.c_str());
    return 2;
  }
  {
    // How well the basis spans rigid translations, and what the metric charges for the part
    // it spans (the cause of shooting's drift on travelling motions without --translations).
    const Eigen::MatrixXd B = model.basis();
    const Eigen::Index nV = model.num_vertices();
    const H2Metric g(model.faces(), nV, model.metric(), {Backend::OpenCL, Precision::Float64, ""});
    const Eigen::MatrixXd gram = B.transpose() * B;
    for (int c = 0; c < 3; ++c) {
      Eigen::VectorXd t = Eigen::VectorXd::Zero(3 * nV);
      for (Eigen::Index i = 0; i < nV; ++i) t[3 * i + c] = 1.0 / std::sqrt(double(nV));
      const Eigen::VectorXd inside = B * gram.ldlt().solve(B.transpose() * t);
      const Vertices tv = unflatten(t), iv = unflatten(inside);
      std::printf("unit %c translation: %.4f of it outside the basis span; G(t, t) %.3e, G of its projection on the span %.3e\n",
                  "xyz"[c], (t - inside).norm(), g.inner(model.template_mesh().V, tv, tv),
                  g.inner(model.template_mesh().V, iv, iv));
    }
  }
  if (translations) {
    model = with_translations(model);
    model_name += " + exact translations";
  }
  const auto metric = latent_metric(model, {Backend::OpenCL, Precision::Float64, ""});
  const LatentContext context = make_latent_context(model);
  const std::vector<std::string> motions = src.motion_selection(opt.motions);
  DeterministicRandom rng(opt.identity_seed);
  std::vector<Eigen::VectorXd> shapes;
  for (std::size_t i = 0; i < motions.size(); ++i) shapes.push_back(synth::sample_shape(rng, src.model.num_shapes()));
  CompareOptions co;
  co.surface.samples = samples;
  std::fprintf(stderr, "model %s: %d + %d dims, %ld vertices; %s; %s; load %s\n", model_name.c_str(),
               model.pose_dims(), model.shape_dims(), static_cast<long>(model.num_vertices()),
               metric->device_description().c_str(), cpu_name().c_str(), load_average().c_str());

  std::vector<Row> rows;
  for (std::size_t mi = 0; mi < motions.size(); ++mi) {
    for (double fps : opt.fps) {
      const synth::Motion m = src.motion(motions[mi], fps, 7);
      std::vector<Mesh> truth;
      PathCodes codes;
      for (const auto& pose : m.frames) {
        truth.push_back(Mesh{pose_body(src.model, shapes[mi], pose).mesh.V, model.faces()});
        codes.push_back(model.encode(truth.back().V));
      }
      // Extrapolation from frames 0 and 1, frames 2..5.
      {
        Row row;
        row.motion = motions[mi];
        row.task = "extrapolation";
        row.fps = fps;
        const int K = 5;
        const PathCodes lin = linear_extrapolation(codes[0], codes[1], K);
        ShootingOptions so;
        so.progress = false;
        so.substeps = substeps;
        so.label = motions[mi];
        try {
          const double c0 = cpu_seconds();
          const auto t0 = std::chrono::steady_clock::now();
          const ShootingResult r = shoot(model, codes[0], codes[1], K, so, metric);
          row.seconds_per_step = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / (K - 1);
          row.cpu_per_step = (cpu_seconds() - c0) / (K - 1);
          for (const auto& s : r.steps) row.substeps += (row.substeps.empty() ? "" : " ") + std::to_string(s.substeps);
          for (int k = 2; k <= K; ++k) {
            row.bare.add(compare_meshes(model.decode_mesh(r.codes[k]), truth[k], co));
            row.linear.add(compare_meshes(model.decode_mesh(lin[k]), truth[k], co));
            row.floor.add(compare_meshes(model.decode_mesh(codes[k]), truth[k], co));
          }
        } catch (const ShootingError& e) {
          row.status = e.what();
        }
        rows.push_back(row);
        const Scores b = row.bare.mean(), l = row.linear.mean();
        std::fprintf(stderr, "%s %g fps extrapolation: BaRe-ESA %.1f mm, linear %.1f mm, %.3f s/step (%.3f CPU s), substeps %s %s\n",
                     row.motion.c_str(), fps, 1e3 * b.vertex, 1e3 * l.vertex, row.seconds_per_step, row.cpu_per_step,
                     row.substeps.c_str(), row.status == "ok" ? "" : row.status.c_str());
      }
      if (opt.interpolation) {
        Row row;
        row.motion = motions[mi];
        row.task = "interpolation";
        row.fps = fps;
        InterpolationOptions io;
        io.points = 7;
        io.progress = false;
        const auto t0 = std::chrono::steady_clock::now();
        const InterpolationResult r = interpolate(model, {codes[0], std::nullopt}, {codes[6], std::nullopt}, io, &context);
        row.seconds_per_step = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const PathCodes straight = linear_extrapolation(codes[0], codes[0] + (codes[6] - codes[0]) / 6.0, 6);
        for (int k = 1; k <= 5; ++k) {
          row.bare.add(compare_meshes(model.decode_mesh(r.codes[k]), truth[k], co));
          row.linear.add(compare_meshes(model.decode_mesh(straight[k]), truth[k], co));
          row.floor.add(compare_meshes(model.decode_mesh(codes[k]), truth[k], co));
        }
        row.status = r.stop_reason;
        rows.push_back(row);
        std::fprintf(stderr, "%s %g fps interpolation: BaRe-ESA %.1f mm, linear %.1f mm, %.1f s (%s, %d it)\n",
                     row.motion.c_str(), fps, 1e3 * row.bare.mean().vertex, 1e3 * row.linear.mean().vertex,
                     row.seconds_per_step, r.stop_reason.c_str(), r.iterations);
      }
    }
  }

  std::printf("model %s (%d + %d dims, %ld vertices); H2 on %s; CPU %s (%u threads); load %s\n",
              model_name.c_str(), model.pose_dims(), model.shape_dims(), static_cast<long>(model.num_vertices()),
              metric->device_description().c_str(), cpu_name().c_str(), std::thread::hardware_concurrency(),
              load_average().c_str());
  std::printf("fresh identities: seed %llu; metrics on %ld surface samples per mesh; means over frames 2-5 "
              "(extrapolation) and 1-5 (interpolation); lengths in mm\n",
              static_cast<unsigned long long>(opt.identity_seed), static_cast<long>(samples));
  std::printf("%-14s %4s %-13s | %8s %8s %8s %8s | %8s %8s %8s %8s | %6s %6s | %7s %7s %s\n", "motion", "fps", "task",
              "vert", "Haus", "Chamf", "sqrtVar", "vert", "Haus", "Chamf", "sqrtVar", "ratio", "floor", "s/step",
              "CPU s", "substeps");
  std::printf("%-14s %4s %-13s | %35s | %35s |\n", "", "", "", "BaRe-ESA", "linear");
  int wins = 0, total = 0;
  for (const auto& r : rows) {
    const bool ok = r.task == "interpolation" || r.status == "ok";
    if (!ok) {
      std::printf("%-14s %4g %-13s | FAILED: %s\n", r.motion.c_str(), r.fps, r.task.c_str(), r.status.c_str());
      ++total;
      continue;
    }
    const Scores b = r.bare.mean(), l = r.linear.mean(), f = r.floor.mean();
    ++total;
    wins += b.vertex < l.vertex;
    std::printf("%-14s %4g %-13s | %8.2f %8.2f %8.2f %8.4f | %8.2f %8.2f %8.2f %8.4f | %6.3f %6.2f | %7.3f %7.3f %s\n",
                r.motion.c_str(), r.fps, r.task.c_str(), 1e3 * b.vertex, 1e3 * b.hausdorff, 1e3 * b.chamfer,
                b.sqrt_varifold, 1e3 * l.vertex, 1e3 * l.hausdorff, 1e3 * l.chamfer, l.sqrt_varifold,
                b.vertex / std::max(l.vertex, 1e-300), 1e3 * f.vertex,
                r.task == "extrapolation" ? r.seconds_per_step : r.seconds_per_step,
                r.task == "extrapolation" ? r.cpu_per_step : 0.0, r.substeps.c_str());
  }
  std::printf("BaRe-ESA below linear (mean vertex error) in %d of %d rows; ratio = BaRe-ESA / linear; floor = the "
              "least-squares encoding of the truth; s/step: extrapolation seconds per step, interpolation seconds per "
              "problem\n",
              wins, total);
  if (!opt.json_path.empty()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& r : rows)
      j.push_back({{"motion", r.motion}, {"fps", r.fps}, {"task", r.task}, {"bare_esa", to_json(r.bare.mean())},
                   {"linear", to_json(r.linear.mean())}, {"encoding_floor", to_json(r.floor.mean())},
                   {"seconds_per_step", r.seconds_per_step}, {"cpu_seconds_per_step", r.cpu_per_step},
                   {"substeps", r.substeps}, {"status", r.status}});
    std::ofstream(opt.json_path) << j.dump(2) << "\n";
  }
  return 0;
}

int main(int argc, char** argv) { return baresa::bench::guarded_main("shoot_bench", run, argc, argv); }
