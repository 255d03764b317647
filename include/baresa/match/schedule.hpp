#pragma once
// A matching schedule: stages of (σ, λ, kernel, iterations, N), each starting from the path
// the previous stage ended with (coarse-to-fine in σ, increasing λ, refining N).
//
// λ weighs the NORMALISED data term D_σ(q, T) / <T,T>_σ, a dimensionless number (0 for a
// perfect match, about 2 for disjoint shapes of equal mass), so one schedule transfers between
// meshes of different resolution and, at a given σ, between surfaces of different area:
//   F = E(q_0..q_{N-1}) + λ D_σ(q_{N-1}, T) / <T,T>_σ  [+ λ D_σ(q_0, S) / <S,S>_σ if symmetric]
// σ is in metres, or a fraction of the target's bounding-box diagonal when sigma_unit is
// "diagonal" (for shapes of any size).
//
// JSON form (what load/parse accept and to_json writes):
//   {"name": "body", "description": "...", "sigma_unit": "metres",
//    "stages": [{"sigma": 0.2, "lambda": 1e3, "kernel": "current", "iterations": 60,
//                "points": 3, "tolerance": 1e-5}, ...]}
// "kernel" defaults to "current", "sum_method" (auto|dense|truncated|clustered|clustered+truncated)
// to "auto", "points" (N) to the previous stage's (2 for the first),
// "iterations" to 100, "tolerance" (L-BFGS gradient norm relative to the stage's start) to 1e-5.
#include <baresa/varifold/varifold.hpp>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace baresa {

enum class SigmaUnit { Metres, Diagonal };

struct ScheduleStage {
  double sigma = 0.1;  // kernel width (see SigmaUnit)
  double lambda = 1e3;  // weight of D/<T,T>
  OrientationKernel kernel = OrientationKernel::Current;
  SumMethod sum_method = SumMethod::Auto;  // how the kernel sums run (varifold.hpp)
  int iterations = 100;  // L-BFGS iterations at most
  int points = 2;        // N, number of path points (>= 2)
  double tolerance = 1e-5;  // relative gradient tolerance
};

struct Schedule {
  std::string name;
  std::string description;
  SigmaUnit sigma_unit = SigmaUnit::Metres;
  std::vector<ScheduleStage> stages;

  // σ of a stage in metres for a target whose bounding-box diagonal is `diagonal`.
  double sigma_metres(const ScheduleStage& stage, double diagonal) const {
    return sigma_unit == SigmaUnit::Diagonal ? stage.sigma * diagonal : stage.sigma;
  }
};

// Parses the JSON form; `source` names the text in error messages (a file name). Throws
// InputError with a one-line message for malformed JSON, unknown keys or invalid values.
Schedule parse_schedule(const std::string& json_text, const std::string& source);
// A built-in name (see builtin_schedule_names) or a JSON file path.
Schedule load_schedule(const std::string& name_or_path);
// The JSON form: the object, and its text as a schedule file holds it (pretty-printed).
nlohmann::json schedule_json(const Schedule& schedule);
std::string to_json(const Schedule& schedule);
// A schedule object (JSON text) with its stages' renamed keys under their current names
// ("steps" -> "points", "method" -> "sum_method"), for schedules stored before the rename (a
// model folder's); a key already present under its new name is kept. parse_schedule refuses
// the old names, so hand-written files say what to change.
std::string with_current_stage_keys(const std::string& json_text);

// The schedules compiled into the library come in two families: those for vertex matching
// (match: body, body-coarse, generic) and those for latent code retrieval (register and the
// latent commands, see load_latent_schedule in model/latent_context.hpp).
enum class ScheduleFamily { Matching, Latent };
// Names of the family's built-in schedules; the first is the default.
const std::vector<std::string>& builtin_schedule_names(ScheduleFamily family = ScheduleFamily::Matching);
// Throws InputError for a name that is not one of the family's.
Schedule builtin_schedule(const std::string& name, ScheduleFamily family = ScheduleFamily::Matching);

}  // namespace baresa
