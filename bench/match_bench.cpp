// Matching benchmark: the MakeHuman template matched to a re-meshed, re-posed body (the
// alt/female_generic topology carried on an LBS re-pose of the template: 13868 vertices,
// 27732 faces, max displacement 15 cm), per stage: time, iterations, final data term
// D/<T,T>, E. Baseline in the same run: the same schedule with plain L-BFGS (no H2
// preconditioner). Ground truth (the re-posed template_low through its binding) gives the
// mean vertex error.
//
//   build/bench/match_bench [--full | --mannequin] [--schedule NAME|FILE] [--json]
//     default:     source template_low (1558 vertices), schedule body-coarse
//     --full:      source template.obj (13380 vertices), schedule body, truncated sums
//     --mannequin: the built-in mannequin at 2000 vertices matched to itself at 8000
//                  vertices posed by frame 20 of its "knees" motion (knee at 85 degrees, an
//                  arm swung across the body: max displacement 0.81 m), schedule body-coarse
#include "bench_main.hpp"
#include <baresa/match/matching.hpp>
#include <baresa/core/progress.hpp>
#include <baresa/varifold/varifold.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include <baresa/synth/mannequin.hpp>

#include "../tests/match/match_fixtures.hpp"

using namespace baresa;

static int run(int argc, char** argv) {
  bool full = false, as_json = false, mannequin = false;
  std::string schedule_arg;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--full")) full = true;
    else if (!std::strcmp(argv[i], "--mannequin")) mannequin = true;
    else if (!std::strcmp(argv[i], "--json")) as_json = true;
    else if (!std::strcmp(argv[i], "--schedule") && i + 1 < argc) schedule_arg = argv[++i];
    else {
      std::fprintf(stderr, "usage: match_bench [--full | --mannequin] [--schedule S] [--json]\n");
      return 2;
    }
  }
  const std::string dir = bench::makehuman_dir();
  set_progress_enabled(false);
  Mesh source, target;
  Vertices truth;
  if (mannequin) {
    const synth::BodyModel ms = synth::make_mannequin({2000});
    const synth::BodyModel mt = synth::make_mannequin({8000});
    const Eigen::VectorXd c = Eigen::VectorXd::Zero(ms.num_shapes());
    source = ms.rest;
    truth = synth::pose_body(ms, c, synth::mannequin_motion(ms, "knees").frames[20]).mesh.V;
    target = synth::pose_body(mt, c, synth::mannequin_motion(mt, "knees").frames[20]).mesh;
  } else {
    const match_test::MakeHumanPoser poser(dir);
    const Vertices posed = poser.example_pose(0.5);
    target = poser.bind("alt/female_generic", posed);
    source = full ? poser.rest() : poser.bind("template_low", poser.rest().V);
    truth = full ? posed : poser.bind("template_low", posed).V;
  }
  const std::string schedule = !schedule_arg.empty() ? schedule_arg : full ? "body" : "body-coarse";

  nlohmann::json out;
  out["source_vertices"] = source.V.rows();
  out["target_faces"] = target.F.rows();
  out["schedule"] = schedule;
  {
    VarifoldOptions vo;
    vo.sigma = 0.1;
    out["device"] = VarifoldKernel(vo).device_name();
  }
  double baseline_total = 0, preconditioned_total = 0;
  for (bool precondition : {true, false}) {
    MatchOptions mo;
    mo.schedule = load_schedule(schedule);
    mo.precondition = precondition;
    mo.truncate = full;
    mo.progress = false;
    const MatchResult r = match(source, target, mo);
    const double err = (r.path.back() - truth).rowwise().norm().mean();
    (precondition ? preconditioned_total : baseline_total) = r.seconds;
    nlohmann::json run;
    run["preconditioned"] = precondition;
    run["seconds"] = r.seconds;
    run["energy"] = r.energy;
    run["mean_vertex_error_m"] = err;
    if (!as_json)
      std::printf("%s (source %lld vertices, target %lld faces, schedule %s, %s):\n",
                  precondition ? "preconditioned L-BFGS" : "baseline: plain L-BFGS",
                  static_cast<long long>(source.V.rows()), static_cast<long long>(target.F.rows()),
                  schedule.c_str(), out["device"].get<std::string>().c_str());
    if (!as_json)
      std::printf("  %-5s %-7s %-8s %-8s %-3s %-5s %-6s %-9s %-11s %-9s\n", "stage", "sigma", "lambda",
                  "kernel", "N", "iter", "evals", "seconds", "D/<T,T>", "E");
    for (const auto& s : r.stages) {
      run["stages"].push_back({{"sigma", s.sigma}, {"lambda", s.stage.lambda},
                               {"kernel", to_string(s.stage.kernel)}, {"points", s.points},
                               {"iterations", s.iterations}, {"evaluations", s.evaluations},
                               {"seconds", s.seconds}, {"data", s.end_data}, {"energy", s.energy}});
      if (!as_json)
        std::printf("  %-5d %-7.3g %-8.3g %-8s %-3d %-5d %-6d %-9.2f %-11.4e %-9.4g\n", s.index + 1,
                    s.sigma, s.stage.lambda, to_string(s.stage.kernel), s.points, s.iterations,
                    s.evaluations, s.seconds, s.end_data, s.energy);
    }
    if (!as_json)
      std::printf("  total %.1f s, E %.4g, mean vertex error to ground truth %.2f mm\n\n", r.seconds,
                  r.energy, 1000 * err);
    out["runs"].push_back(run);
  }
  if (as_json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("time ratio preconditioned / plain: %.2f (same iteration budget; compare the D and\n"
                "error columns for what the time buys)\n",
                preconditioned_total / baseline_total);
  }
  return 0;
}

int main(int argc, char** argv) { return baresa::bench::guarded_main("match_bench", run, argc, argv); }
