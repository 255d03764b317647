#pragma once
// The schedules compiled into the library: builtin_schedules.json beside this file, embedded at
// build time (cmake/EmbedDocument.cmake) and read by schedule.cpp with the reader of schedule
// files. It holds one array of schedule objects per ScheduleFamily, "matching" and "latent",
// the first of each the family's default.
//
// The matching schedules ("matching": body, body-coarse, generic; docs/schedules.md, "Why
// these values", for the measurements behind each value). In short, measured on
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
//
// The latent schedules ("latent": latent, latent-tight, latent-coarse) are chosen on data
// (README "Registration, interpolation, transfer", bench/register_bench.cpp): on a held-out mannequin scan (shake_arms, 36k faces, 2 mm noise, 3 holes) with the demo's
// trained model, λ = 1e3 / 1e4 / 1e5 in the two varifold stages gave mean vertex errors to
// the ground truth of 20.0 / 32.6 / 30.4 mm at nearly the same Chamfer (16.1 / 16.6 / 16.9 mm):
// a larger λ fits the noise with the few latent directions and bends the rest of the body.

namespace baresa::detail {

const char* builtin_schedules_json();  // the text of builtin_schedules.json

}  // namespace baresa::detail
