#include <baresa/match/match_folder.hpp>

#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/match/match_report.hpp>
#include <baresa/render/render.hpp>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace baresa {

using nlohmann::json;

json write_match_folder(const std::string& dir_name, const std::string& shown_dir, const MatchResult& r,
                        const MatchOptions& options, const std::string& source_name, const std::string& target_name,
                        const std::string& format, bool png) {
  json doc = match_report_json(r, options, source_name, target_name);
  json written = json::array();
  const std::filesystem::path dir(dir_name);
  const std::filesystem::path shown(shown_dir);  // the names the report gives
  for (std::size_t i = 0; i < r.path.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "path_%02zu.%s", i, format.c_str());
    write_mesh((dir / name).string(), r.mesh(i));
    written.push_back((shown / name).string());
  }
  if (r.alignment) {
    write_mesh((dir / ("target_aligned." + format)).string(), r.target);
    written.push_back((shown / ("target_aligned." + format)).string());
  }
  if (png) {
    std::vector<Mesh> strip;
    for (std::size_t i = 0; i < r.path.size(); ++i) strip.push_back(r.mesh(i));
    strip.push_back(r.target);
    RenderOptions ro;
    ro.height = 480;
    ro.width = 240 * static_cast<int>(strip.size());
    ro.view = "front";
    ro.title = "path from the source to the target, " + std::to_string(r.path.size()) + " points, then the target";
    // "frame 0 (source)", "frame 1", ..., then "target".
    for (std::size_t i = 0; i < r.path.size(); ++i)
      ro.column_labels.push_back("frame " + std::to_string(i) + (i == 0 ? " (source)" : ""));
    ro.column_labels.push_back("target");
    write_png((dir / "path.png").string(), render(strip, ro));
    written.push_back((shown / "path.png").string());
  }
  written.push_back((shown / "match.json").string());
  doc["files"] = written;
  write_file_atomically((dir / "match.json").string(), doc.dump(2) + "\n");
  return doc;
}

}  // namespace baresa
