#pragma once
// Unparametrised H2 matching in vertex space (the framework of the paper's reference [57]).
// Source S (whose connectivity the path carries) and target T of any connectivity:
//
//   minimise  E(q_0..q_{N-1}) + λ D_σ(q_{N-1}, T) / <T,T>_σ              q_0 = S fixed
//   symmetric: + λ D_σ(q_0, S) / <S,S>_σ                                  q_0 free
//
// through the stages of a Schedule, each starting from the path the previous one ended with
// (resampled linearly in time when N changes). Optionally T is first rigidly aligned to S.
// Progress (stage, iteration, F, E, D, |g|) goes to baresa::progress.
#include <baresa/h2/h2_metric.hpp>
#include <baresa/core/mesh.hpp>
#include <baresa/match/path_solver.hpp>
#include <baresa/match/rigid_alignment.hpp>
#include <baresa/match/schedule.hpp>
#include <baresa/match/stage.hpp>
#include <optional>
#include <string>
#include <vector>

namespace baresa {

struct MatchOptions {
  H2Parameters parameters;
  Schedule schedule = builtin_schedule(builtin_schedule_names().front());
  bool symmetric = false;
  // > 0: the number of path points of the last stage; earlier stages are capped at it.
  int points = 0;
  bool align = false;
  RigidAlignmentOptions alignment;
  // The varifold sums run in fp32 with compensated accumulation (varifold.hpp); the path
  // energy in fp64, because the line searches near convergence compare energies that differ
  // in the 7th digit (measured: fp32 stalls at |g| ~ 3e-3 |g_0| on a body geodesic, fp64 goes
  // below 1e-4).
  ComputeOptions varifold_compute;
  ComputeOptions h2_compute{Backend::OpenCL, Precision::Float64, ""};
  bool truncate = false;  // truncated varifold sums (faster at small σ)
  // Overrides every stage's sum method when not Auto (varifold.hpp: SumMethod).
  SumMethod sum_method = SumMethod::Auto;
  bool precondition = true;  // h2_vertex_preconditioner at the source
  bool progress = true;
};

using MatchStageReport = StageReport;  // match/stage.hpp

struct MatchResult {
  std::vector<Vertices> path;  // q_0..q_{N-1}, connectivity `faces`
  Faces faces;                 // the source's
  Mesh target;                 // as matched (aligned when align was set)
  std::optional<RigidAlignmentResult> alignment;
  std::vector<MatchStageReport> stages;
  double energy = 0.0;  // E of the final path
  H2Terms terms;        // its six terms
  double seconds = 0.0;

  Mesh mesh(std::size_t i) const { return Mesh{path.at(i), faces}; }
};

// The option ranges match refuses before any work, as an InputError "match: NAME must be ...,
// got V" (core/option_range.hpp): points 0 (the schedule's) or 2..1000, a schedule with stages.
void check_match_options(const MatchOptions& options);

// Throws InputError for invalid meshes or options (check_match_options).
MatchResult match(const Mesh& source, const Mesh& target, const MatchOptions& options = {});

}  // namespace baresa
