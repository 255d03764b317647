#pragma once
// The JSON report of a match, as `baresa match` writes it to match.json and the Python
// module returns it as a dict: source, target, schedule, parameters, symmetric, compute, N,
// energy, terms, seconds, stages [...] and, with alignment, alignment {...}. The CLI adds
// "files" (what it wrote). Reports are JSON values, built once here; the front-ends print or
// convert them (<nlohmann/json.hpp> to read one).
#include <baresa/match/matching.hpp>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace baresa {

// `source` and `target` name the meshes (file names in the CLI). Returns the JSON object.
nlohmann::json match_report_json(const MatchResult& result, const MatchOptions& options,
                                 const std::string& source, const std::string& target);

// One stage's report as a JSON object (match.json's and result.json's "stages" entries).
nlohmann::json stage_report_json(const StageReport& stage);

// "opencl fp64" and the like: the backend and precision of a ComputeOptions.
std::string compute_name(const ComputeOptions& compute);

}  // namespace baresa
