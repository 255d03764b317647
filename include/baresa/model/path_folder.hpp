#pragma once
// The folder of a latent path or a set of bodies (interpolate, extrapolate, transfer, generate):
// numbered meshes PREFIX_000.obj .., code files (.npy, one row per code), one picture of the
// meshes and result.json, written last with "files" (every file, result.json last) and, when
// `start` is given, "seconds" (from `start` to the moment result.json is written).
#include <baresa/core/mesh.hpp>
#include <baresa/render/render.hpp>
#include <chrono>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace baresa {

struct PathPicture {
  std::string file = "strip.png";
  RenderOptions options;
  std::vector<int> shown;  // the meshes drawn, by index (empty: every mesh)
};

struct PathFolderContents {
  std::string prefix = "frame";  // mesh file names: prefix_000.obj ..
  std::vector<Mesh> meshes;
  std::vector<std::pair<std::string, std::vector<Eigen::VectorXd>>> code_files;  // file name, codes
  std::optional<PathPicture> picture;
  std::optional<std::chrono::steady_clock::time_point> start;
};

// Writes the contents into the existing folder `dir` (an OutputFolder's staging folder);
// `report` (a JSON object) is result.json's other keys. Returns result.json's object (the file
// holds its dump(2) and a line break).
nlohmann::json write_path_folder(const std::string& dir, const PathFolderContents& contents,
                                 const nlohmann::json& report);

// The words on a strip of frames: "frame 0 (first)", "frame 1", ..., "frame n-1 (last)" for
// numbers[i]; `first` and `last` ("" for none) are appended in brackets to the first and last
// column.
std::vector<std::string> frame_labels(const std::vector<int>& numbers, const std::string& first = "",
                                      const std::string& last = "");
std::vector<int> numbers_upto(int n);  // 0, 1, .., n-1

}  // namespace baresa
