// Built-in matching schedules (see schedule.hpp for the format; docs/schedules.md, "Why these
// values", for the measurements behind each value). In short, measured on
// template_low (1558 vertices) matched to the MakeHuman body re-posed (max displacement
// 15 cm) and re-meshed as alt/female_generic (13868 vertices), 40 iterations per stage:
//  * λ (weight of D/<T,T>) = 1e2 / 1e3 / 1e4 / 1e5 gave mean vertex errors to the ground
//    truth of 9.6 / 9.8 / 10.1 / 10.4 mm and final D/<T,T> (σ 0.05) of 0.068 / 0.064 /
//    0.064 / 0.064: beyond 1e3 the data term does not improve and E grows, below it the fit
//    loosens (D rises); 1e3 keeps D below that of the ground-truth registration itself
//    (0.074) at the lowest E. With 120 iterations per stage: 8.9 mm, D 0.058.
//  * σ stops at 0.05 m for a coarse source: a face of template_low is about 3.6 cm across,
//    and at σ = 0.025 m the ground-truth registration itself has D/<T,T> = 0.47, i.e. the
//    kernel sees the faceting, not the shape. Fine meshes (~1 cm edges) go down to 0.025 m,
//    the paper's evaluation width.
//  * current (oriented) for the coarse stages: it tells front from back faces, so thin
//    parts (arms against the torso) do not snap to the wrong side; varifold last, because
//    it is the evaluation metric and insensitive to local orientation flips of scans.
//  * a first stage at σ = 0.4 m (the paper's first width): on the built-in mannequin
//    (2000 vertices) matched to itself at 8000 vertices in a large pose (frame 20 of
//    "knees": knee at 85°, max displacement 0.81 m) it cut the mean vertex error from 91 mm
//    (stages from 0.2 m) to 34 mm; on the MakeHuman case above it costs 0.6 mm (7.98 ->
//    8.57 mm). Large motions need it, so both body schedules start there.
//  * N = 2 -> 3 -> 5: the first stages find the end point, the later ones bend the path.
#include "match/schedule_defaults.hpp"

namespace baresa::detail {

const std::vector<BuiltinSchedule>& builtin_schedules() {
  static const std::vector<BuiltinSchedule> all = {
      {"body", R"({
  "name": "body",
  "description": "human bodies in metres with ~1 cm edges (MakeHuman template, mannequin >= 10k vertices): current 0.4 -> 0.2 -> 0.1 -> 0.05 m, varifold 0.025 m, lambda 1e3 on D/<T,T>, N 2 -> 3 -> 5",
  "sigma_unit": "metres",
  "stages": [
    {"sigma": 0.4,   "lambda": 1e3, "kernel": "current",  "iterations": 60, "points": 2},
    {"sigma": 0.2,   "lambda": 1e3, "kernel": "current",  "iterations": 60, "points": 2},
    {"sigma": 0.1,   "lambda": 1e3, "kernel": "current",  "iterations": 60, "points": 3},
    {"sigma": 0.05,  "lambda": 1e3, "kernel": "current",  "iterations": 60, "points": 5},
    {"sigma": 0.025, "lambda": 1e3, "kernel": "varifold", "iterations": 60, "points": 5}
  ]
})"},
      {"body-coarse", R"({
  "name": "body-coarse",
  "description": "coarse human bodies in metres (~3-4 cm edges, e.g. template_low, mannequin ~2k vertices): current 0.4 -> 0.2 -> 0.1 m, varifold 0.05 m, lambda 1e3 on D/<T,T>, N 2 -> 3 -> 5",
  "sigma_unit": "metres",
  "stages": [
    {"sigma": 0.4,  "lambda": 1e3, "kernel": "current",  "iterations": 60, "points": 2},
    {"sigma": 0.2,  "lambda": 1e3, "kernel": "current",  "iterations": 60, "points": 2},
    {"sigma": 0.1,  "lambda": 1e3, "kernel": "current",  "iterations": 60, "points": 3},
    {"sigma": 0.05, "lambda": 1e3, "kernel": "varifold", "iterations": 80, "points": 5}
  ]
})"},
      {"generic", R"({
  "name": "generic",
  "description": "any shape: sigma as a fraction of the target's bounding-box diagonal (the coarse body schedule's 0.4/0.2/0.1/0.05 m on a 1.9 m diagonal), lambda 1e3 on D/<T,T>",
  "sigma_unit": "diagonal",
  "stages": [
    {"sigma": 0.2,   "lambda": 1e3, "kernel": "current",  "iterations": 60, "points": 2},
    {"sigma": 0.1,   "lambda": 1e3, "kernel": "current",  "iterations": 60, "points": 2},
    {"sigma": 0.05,  "lambda": 1e3, "kernel": "current",  "iterations": 60, "points": 3},
    {"sigma": 0.025, "lambda": 1e3, "kernel": "varifold", "iterations": 80, "points": 5}
  ]
})"},
  };
  return all;
}

}  // namespace baresa::detail
