#include <baresa/model/path_folder.hpp>

#include <baresa/core/atomic_file.hpp>
#include <baresa/core/mesh_io.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/registration_folder.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace baresa {

namespace fs = std::filesystem;
using nlohmann::json;

json write_path_folder(const std::string& dir, const PathFolderContents& c, const json& report) {
  const fs::path d(dir);
  json written = json::array();
  for (std::size_t k = 0; k < c.meshes.size(); ++k) {
    const std::string name = numbered_file_name(static_cast<int>(k), c.prefix.c_str(), "obj");
    write_mesh((d / name).string(), c.meshes[k]);
    written.push_back(name);
  }
  for (const auto& [name, codes] : c.code_files) {
    write_codes((d / name).string(), codes);
    written.push_back(name);
  }
  if (c.picture) {
    std::vector<Mesh> shown;
    if (c.picture->shown.empty()) shown = c.meshes;
    for (int k : c.picture->shown) shown.push_back(c.meshes.at(static_cast<std::size_t>(k)));
    write_png((d / c.picture->file).string(), render(shown, c.picture->options));
    written.push_back(c.picture->file);
  }
  written.push_back("result.json");
  json doc = report;
  doc["files"] = written;
  if (c.start) doc["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - *c.start).count();
  write_file_atomically((d / "result.json").string(), doc.dump(2) + "\n");
  return doc;
}

std::vector<std::string> frame_labels(const std::vector<int>& numbers, const std::string& first,
                                      const std::string& last) {
  std::vector<std::string> labels;
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    std::string l = "frame " + std::to_string(numbers[i]);
    if (i == 0 && !first.empty()) l += " (" + first + ")";
    else if (i + 1 == numbers.size() && !last.empty()) l += " (" + last + ")";
    labels.push_back(l);
  }
  return labels;
}

std::vector<int> numbers_upto(int n) {
  std::vector<int> v;
  for (int i = 0; i < n; ++i) v.push_back(i);
  return v;
}

}  // namespace baresa
