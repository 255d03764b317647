#pragma once
// The folder of a vertex-space match (`baresa match --out DIR`, the Python module): the path
// path_00.EXT .. (source connectivity), target_aligned.EXT (with an alignment), path.png (the
// path then the target, unless png is false) and match.json (match_report_json plus "files",
// written last).
#include <baresa/match/matching.hpp>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace baresa {

// Writes into the existing folder `dir`; "files" names each file under `shown_dir` (the
// folder the caller puts `dir` in place of). `format`: "obj" or "ply". Returns match.json's
// object (the file holds its dump(2) and a line break).
nlohmann::json write_match_folder(const std::string& dir, const std::string& shown_dir, const MatchResult& result,
                                  const MatchOptions& options, const std::string& source_name,
                                  const std::string& target_name, const std::string& format, bool png);

}  // namespace baresa
