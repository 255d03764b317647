// Path benchmark: the latent geodesic against the straight line on held-out motions.
//
// For every selected motion of a MakeHuman-format body, on a fresh identity (shape coefficients
// from DeterministicRandom(--identity-seed), one per motion in the order of the selection) and at
// each frame rate, windows of W + 1 consecutive frames (W = --window, default 6) are posed and
// encoded into the model by least squares (the strict protocol: both methods get the same end
// codes). Then, in the same run:
//   interpolation  the latent boundary value problem between the codes of frames 0 and W (W + 1
//                  points, ends fixed) against the straight line; frames 1..W-1 against the truth;
//   extrapolation  geodesic shooting and the linear model from the codes of frames 0 and 1;
//                  frames 2..W against the truth;
//   energies       the path energy of the truth (its projection on the bases), of the line and of
//                  the geodesic, term by term (a0 a1 b1 c1 d1 a2).
// Errors: mean vertex error per frame (the floor is the least-squares projection of the truth),
// and a time-free error: each true frame against the nearest point of the path (the path's codes
// joined piecewise linearly, 16 samples per segment), which tells the shape of a path apart from
// its timing (a geodesic has constant speed, the motion accelerates). --surface adds Hausdorff,
// Chamfer and sqrt varifold (eval/metrics.hpp) per frame.
//
// --params a0,a1,b1,c1,d1,a2 evaluates the model's bases under another metric (what the model
// was trained under is printed beside it).
//
//   build/bench/path_bench --model DIR [--body DIR] [--fps 15,60] [--motions test|a,b]
//                          [--window W] [--windows K] [--identity-seed S] [--params P]
//                          [--no-extrapolation] [--no-interpolation] [--surface] [--json FILE]
#include <baresa/core/deterministic_random.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/eval/metrics.hpp>
#include <baresa/match/path_problem.hpp>
#include <baresa/match/path_resample.hpp>
#include <baresa/model/interpolation.hpp>
#include <baresa/model/latent_shooting.hpp>
#include <baresa/synth/body_source.hpp>
#include <baresa/synth/makehuman.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "bench_main.hpp"
#include "motion_bench_options.hpp"

using namespace baresa;
using baresa::bench::cpu_name;
using baresa::bench::load_average;

namespace {



double mean_vertex_error(const Vertices& a, const Vertices& b) { return (a - b).rowwise().norm().mean(); }

// The nearest point of the piecewise-linear code path to `truth` (mean vertex error).
double time_free_error(const LatentModel& model, const PathCodes& path, const Vertices& truth) {
  double best = std::numeric_limits<double>::infinity();
  constexpr int samples = 16;
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    for (int s = 0; s <= samples; ++s) {
      const double t = double(s) / samples;
      best = std::min(best, mean_vertex_error(model.decode((1 - t) * path[i] + t * path[i + 1]), truth));
    }
  return best;
}

nlohmann::json terms_json(const H2Terms& t) {
  return {{"a0", t.a0}, {"a1", t.a1}, {"b1", t.b1}, {"c1", t.c1}, {"d1", t.d1}, {"a2", t.a2}, {"total", t.total()}};
}

struct Accumulator {
  double sum = 0;
  int count = 0;
  void add(double v) { sum += v, ++count; }
  double mean() const { return count ? sum / count : 0.0; }
};

struct MethodScores {
  Accumulator vertex, time_free, hausdorff, chamfer, sqrt_varifold;
  nlohmann::json json() const {
    nlohmann::json j{{"mean_vertex_error", vertex.mean()}, {"time_free_error", time_free.mean()}};
    if (hausdorff.count)
      j.update({{"hausdorff", hausdorff.mean()}, {"chamfer", chamfer.mean()}, {"sqrt_varifold", sqrt_varifold.mean()}});
    return j;
  }
};

struct Row {
  std::string motion, task;
  double fps = 0;
  int window_start = 0;
  MethodScores geodesic, linear;
  Accumulator floor;
  H2Terms truth_terms, line_terms, geodesic_terms;
  double seconds = 0;
  std::string status = "ok";
};

void score(const LatentModel& model, const Mesh& decoded, const Vertices& truth, const PathCodes& path,
           const Faces& faces, bool surface, const CompareOptions& co, MethodScores& s) {
  s.vertex.add(mean_vertex_error(decoded.V, truth));
  s.time_free.add(time_free_error(model, path, truth));
  if (surface) {
    const Comparison c = compare_meshes(decoded, Mesh{truth, faces}, co);
    s.hausdorff.add(c.surface.hausdorff);
    s.chamfer.add(c.surface.chamfer);
    s.sqrt_varifold.add(c.sqrt_varifold);
  }
}

}  // namespace

int run(int argc, char** argv) {
  bench::MotionBenchOptions opt;
  std::string params_arg;
  int window = 6, windows = 1;
  bool extrapolation = true, surface = false;
  for (int i = 1; i < argc; ++i) {
    auto next = [&] { return bench::option_value(argc, argv, i); };
    const std::string a = argv[i];
    if (opt.read(a, next)) continue;
    if (a == "--window") window = static_cast<int>(bench::parse_int(next(), a, 2));
    else if (a == "--windows") windows = static_cast<int>(bench::parse_int(next(), a, 1));
    else if (a == "--params") params_arg = next();
    else if (a == "--no-extrapolation") extrapolation = false;
    else if (a == "--surface") surface = true;
    else {
      std::fprintf(stderr,
                   "usage: path_bench --model DIR [--body DIR] [--fps 15,60] [--motions test|a,b] [--window W]\n"
                   "                  [--windows K] [--identity-seed S] [--params a0,a1,b1,c1,d1,a2]\n"
                   "                  [--no-extrapolation] [--no-interpolation] [--surface] [--json FILE]\n");
      return 2;
    }
  }
  if (opt.model_dir.empty() || window < 2 || windows < 1) {
    std::fprintf(stderr, "path_bench: --model DIR is required; --window >= 2, --windows >= 1\n");
    return 2;
  }
  set_progress_enabled(false);
  if (!synth::is_makehuman_dir(opt.body_dir)) {
    std::fprintf(stderr, "SKIP: %s is not a MakeHuman-format body directory\n", opt.body_dir.c_str());
    return 77;
  }
  LatentModel model = LatentModel::load(opt.model_dir);
  const H2Parameters trained = model.metric();
  if (!params_arg.empty()) {
    LatentModel m(model.template_mesh(), model.pose_basis(), model.shape_basis(), parse_h2_parameters(params_arg));
    model = std::move(m);
  }
  synth::BodySource src = synth::open_body(opt.body_dir, false);
  if (src.model.output_faces().maxCoeff() + 1 != model.num_vertices()) src = synth::open_body(opt.body_dir, true);
  if (src.model.output_faces().maxCoeff() + 1 != model.num_vertices()) {
    std::fprintf(stderr, "path_bench: the model has %ld vertices, the body %s neither resolution\n",
                 static_cast<long>(model.num_vertices()), opt.body_dir.c_str());
    return 2;
  }
  const ComputeOptions h2{Backend::OpenCL, Precision::Float64, ""};
  const auto metric = latent_metric(model, h2);
  const LatentContext context = make_latent_context(model, h2);
  const auto param = model.parametrization();
  const std::vector<std::string> motions = src.motion_selection(opt.motions);
  DeterministicRandom rng(opt.identity_seed);
  std::vector<Eigen::VectorXd> shapes;
  for (std::size_t i = 0; i < motions.size(); ++i) shapes.push_back(synth::sample_shape(rng, src.model.num_shapes()));
  CompareOptions co;
  co.surface.samples = 10000;
  const H2Parameters& p = model.metric();
  std::printf("model %s (%d + %d dims, %ld vertices), trained under (%g, %g, %g, %g, %g, %g), evaluated under "
              "(%g, %g, %g, %g, %g, %g); H2 on %s; CPU %s (%u threads); load %s\n",
              opt.model_dir.c_str(), model.pose_dims(), model.shape_dims(), static_cast<long>(model.num_vertices()),
              trained.a0, trained.a1, trained.b1, trained.c1, trained.d1, trained.a2, p.a0, p.a1, p.b1, p.c1, p.d1, p.a2,
              metric->device_description().c_str(), cpu_name().c_str(), std::thread::hardware_concurrency(),
              load_average().c_str());
  std::fflush(stdout);

  std::vector<Row> rows;
  for (std::size_t mi = 0; mi < motions.size(); ++mi)
    for (double fps : opt.fps) {
      const synth::Motion whole = src.motion(motions[mi], fps);
      const int span = whole.num_frames() - window - 1;
      for (int w = 0; w < windows; ++w) {
        const int start = windows == 1 ? 0 : std::max(0, span) * w / (windows - 1);
        if (start + window >= whole.num_frames()) continue;
        std::vector<Vertices> truth;
        PathCodes codes;
        for (int k = 0; k <= window; ++k) {
          truth.push_back(pose_body(src.model, shapes[mi], whole.frames[start + k]).mesh.V);
          codes.push_back(model.encode(truth.back()));
        }
        const PathCodes line = resample_path(PathCodes{codes.front(), codes.back()}, window + 1);
        if (opt.interpolation) {
          Row row;
          row.motion = motions[mi], row.task = "interpolation", row.fps = fps, row.window_start = start;
          InterpolationOptions io;
          io.points = window + 1;
          io.progress = false;
          io.iterations = 200;
          const auto t0 = std::chrono::steady_clock::now();
          const InterpolationResult r = interpolate(model, {codes.front(), std::nullopt}, {codes.back(), std::nullopt},
                                                    io, &context);
          row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          row.status = r.stop_reason;
          for (int k = 1; k < window; ++k) {
            score(model, model.decode_mesh(r.codes[k]), truth[k], r.codes, model.faces(), surface, co, row.geodesic);
            score(model, model.decode_mesh(line[k]), truth[k], line, model.faces(), surface, co, row.linear);
            row.floor.add(mean_vertex_error(model.decode(codes[k]), truth[k]));
          }
          metric->path_energy(decode_path(*param, codes), nullptr, &row.truth_terms);
          metric->path_energy(decode_path(*param, line), nullptr, &row.line_terms);
          row.geodesic_terms = r.terms;
          std::fprintf(stderr, "%s %g fps [%d..%d] interpolation: geodesic %.1f mm (time-free %.1f), line %.1f (%.1f), floor %.1f; E truth %.3g line %.3g geodesic %.3g; %.1f s\n",
                       row.motion.c_str(), fps, start, start + window, 1e3 * row.geodesic.vertex.mean(),
                       1e3 * row.geodesic.time_free.mean(), 1e3 * row.linear.vertex.mean(),
                       1e3 * row.linear.time_free.mean(), 1e3 * row.floor.mean(), row.truth_terms.total(),
                       row.line_terms.total(), row.geodesic_terms.total(), row.seconds);
          rows.push_back(row);
        }
        if (extrapolation) {
          Row row;
          row.motion = motions[mi], row.task = "extrapolation", row.fps = fps, row.window_start = start;
          const PathCodes lin = linear_extrapolation(codes[0], codes[1], window);
          ShootingOptions so;
          so.progress = false;
          so.label = motions[mi];
          try {
            const auto t0 = std::chrono::steady_clock::now();
            const ShootingResult r = shoot(model, codes[0], codes[1], window, so, metric);
            row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            int max_substeps = r.start_substeps, round_off = 0;
            double max_relative = 0.0;
            for (const auto& st : r.steps) {
              max_substeps = std::max(max_substeps, st.substeps);
              round_off += st.round_off;
              max_relative = std::max(max_relative, st.relative_residual);
            }
            std::fprintf(stderr, "%s %g fps [%d..]: shot with at most %d sub-steps, largest |Phi|/s %.2e, %d fine steps "
                                 "accepted at the round-off floor\n",
                         motions[mi].c_str(), fps, start, max_substeps, max_relative, round_off);
            for (int k = 2; k <= window; ++k) {
              score(model, model.decode_mesh(r.codes[k]), truth[k], r.codes, model.faces(), surface, co, row.geodesic);
              score(model, model.decode_mesh(lin[k]), truth[k], lin, model.faces(), surface, co, row.linear);
              row.floor.add(mean_vertex_error(model.decode(codes[k]), truth[k]));
            }
            metric->path_energy(decode_path(*param, r.codes), nullptr, &row.geodesic_terms);
          } catch (const ShootingError& e) {
            row.status = e.what();
          }
          metric->path_energy(decode_path(*param, codes), nullptr, &row.truth_terms);
          metric->path_energy(decode_path(*param, lin), nullptr, &row.line_terms);
          std::fprintf(stderr, "%s %g fps [%d..%d] extrapolation: geodesic %.1f mm (time-free %.1f), line %.1f (%.1f), floor %.1f; %.1f s %s\n",
                       row.motion.c_str(), fps, start, start + window, 1e3 * row.geodesic.vertex.mean(),
                       1e3 * row.geodesic.time_free.mean(), 1e3 * row.linear.vertex.mean(),
                       1e3 * row.linear.time_free.mean(), 1e3 * row.floor.mean(), row.seconds,
                       row.status == "ok" ? "" : row.status.c_str());
          rows.push_back(row);
        }
      }
    }

  std::printf("fresh identities: seed %llu; windows of %d frames; errors in mm (per frame; tf: time-free, the "
              "nearest point of the path); energies: truth (projected) / line / geodesic, and the a2 share of each\n",
              static_cast<unsigned long long>(opt.identity_seed), window + 1);
  std::printf("%-14s %4s %5s %-13s | %8s %8s | %8s %8s | %6s %6s | %6s | %10s %10s %10s | %5s %5s %5s\n", "motion",
              "fps", "start", "task", "geo", "geo tf", "line", "line tf", "ratio", "tf rat", "floor", "E truth", "E line",
              "E geo", "a2 T", "a2 L", "a2 G");
  int wins[2] = {0, 0}, total[2] = {0, 0}, tf_wins[2] = {0, 0};
  double ratio_sum[2] = {0, 0};
  for (const auto& r : rows) {
    const int t = r.task == "interpolation" ? 0 : 1;
    ++total[t];
    if (r.task == "extrapolation" && r.status != "ok") {
      std::printf("%-14s %4g %5d %-13s | FAILED: %s\n", r.motion.c_str(), r.fps, r.window_start, r.task.c_str(),
                  r.status.c_str());
      ratio_sum[t] += 10.0;
      continue;
    }
    const double g = r.geodesic.vertex.mean(), l = r.linear.vertex.mean();
    const double gt = r.geodesic.time_free.mean(), lt = r.linear.time_free.mean();
    wins[t] += g < l;
    tf_wins[t] += gt < lt;
    ratio_sum[t] += g / std::max(l, 1e-300);
    auto share = [](const H2Terms& x) { return x.total() > 0 ? x.a2 / x.total() : 0.0; };
    std::printf("%-14s %4g %5d %-13s | %8.2f %8.2f | %8.2f %8.2f | %6.3f %6.3f | %6.2f | %10.4g %10.4g %10.4g | %5.3f %5.3f %5.3f\n",
                r.motion.c_str(), r.fps, r.window_start, r.task.c_str(), 1e3 * g, 1e3 * gt, 1e3 * l, 1e3 * lt,
                g / std::max(l, 1e-300), gt / std::max(lt, 1e-300), 1e3 * r.floor.mean(), r.truth_terms.total(),
                r.line_terms.total(), r.geodesic_terms.total(), share(r.truth_terms), share(r.line_terms),
                share(r.geodesic_terms));
  }
  for (int t = 0; t < 2; ++t)
    if (total[t])
      std::printf("%s: geodesic below the line in %d of %d windows (time-free: %d), mean ratio %.3f\n",
                  t == 0 ? "interpolation" : "extrapolation", wins[t], total[t], tf_wins[t], ratio_sum[t] / total[t]);
  if (!opt.json_path.empty()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& r : rows)
      j.push_back({{"motion", r.motion}, {"fps", r.fps}, {"task", r.task}, {"window_start", r.window_start},
                   {"geodesic", r.geodesic.json()}, {"linear", r.linear.json()}, {"floor", r.floor.mean()},
                   {"energy", {{"truth", terms_json(r.truth_terms)}, {"line", terms_json(r.line_terms)},
                               {"geodesic", terms_json(r.geodesic_terms)}}},
                   {"seconds", r.seconds}, {"status", r.status}});
    std::ofstream(opt.json_path) << j.dump(2) << "\n";
  }
  return 0;
}

int main(int argc, char** argv) { return bench::guarded_main("path_bench", run, argc, argv); }
