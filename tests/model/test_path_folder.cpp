// write_path_folder: the folder of interpolate, extrapolate, transfer and generate.
#include <doctest/doctest.h>

#include <baresa/core/mesh_io.hpp>
#include <baresa/model/code_io.hpp>
#include <baresa/model/path_folder.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_shapes.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

TEST_CASE("write_path_folder: numbered meshes, code files, picture, result.json last with files and seconds") {
  const std::string dir = baresa::test::scratch_dir("path-folder");
  baresa::PathFolderContents c;
  c.prefix = "body";
  const baresa::Mesh m = baresa::test::icosphere(1, 0.2);
  c.meshes = {m, baresa::Mesh{m.V * 1.5, m.F}, baresa::Mesh{m.V * 2.0, m.F}};
  c.code_files = {{"codes.npy", {Eigen::Vector2d(1, 2), Eigen::Vector2d(3, 4), Eigen::Vector2d(5, 6)}}};
  baresa::PathPicture pic;
  pic.file = "sheet.png";
  pic.options.width = 96;
  pic.options.height = 48;
  pic.shown = {0, 2};
  c.picture = pic;
  c.start = std::chrono::steady_clock::now();
  const nlohmann::json doc = baresa::write_path_folder(dir, c, nlohmann::json::object({{"kind", "test"}}));
  CHECK(doc["kind"] == "test");
  CHECK(doc["seconds"].get<double>() >= 0.0);
  const std::vector<std::string> files = doc["files"];
  CHECK(files == std::vector<std::string>{"body_000.obj", "body_001.obj", "body_002.obj", "codes.npy", "sheet.png",
                                          "result.json"});
  for (const auto& f : files) CHECK_MESSAGE(fs::exists(fs::path(dir) / f), f);
  CHECK(baresa::read_mesh(dir + "/body_001.obj").V.isApprox(m.V * 1.5, 1e-6));
  CHECK(nlohmann::json::parse(baresa::test::read_file(dir + "/result.json")) == doc);
  CHECK(baresa::frame_labels({0, 4, 8}, "A", "B") ==
        std::vector<std::string>{"frame 0 (A)", "frame 4", "frame 8 (B)"});
  fs::remove_all(dir);
}
