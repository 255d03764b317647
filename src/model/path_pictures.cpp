#include <baresa/model/path_pictures.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace baresa {

namespace {

std::string file_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }

}  // namespace

PathPicture interpolation_picture(const std::string& a, const std::string& b, int points, bool linear) {
  PathPicture pic;
  pic.options.height = 400;
  pic.options.width = std::min(200 * points, 4000);
  pic.options.view = "front";
  pic.options.title = std::string(linear ? "straight line" : "geodesic") + " interpolation from " + file_name(a) +
                      " to " + file_name(b) + ", " + std::to_string(points) + " points";
  pic.options.column_labels = frame_labels(numbers_upto(points), "A", "B");
  return pic;
}

PathPicture extrapolation_picture(const std::string& a, const std::string& b, int frames, int steps) {
  PathPicture pic;
  pic.options.height = 400;
  pic.options.width = std::min(200 * frames, 4000);
  pic.options.shared_frame = true;
  pic.options.title = "extrapolation: the geodesic shot from " + file_name(a) + " (frame 0) through " + file_name(b) +
                      " (frame 1), " + std::to_string(steps) + " steps";
  pic.options.column_labels = frame_labels(numbers_upto(frames), "A", "");
  if (pic.options.column_labels.size() > 1) pic.options.column_labels[1] += " (B)";
  return pic;
}

PathPicture transfer_picture(const std::string& target, int frames) {
  PathPicture pic;
  const int step = std::max(1, frames / 8);
  for (int k = 0; k < frames; k += step) pic.shown.push_back(k);
  pic.options.height = 400;
  pic.options.width = std::max(480, 200 * static_cast<int>(pic.shown.size()));
  pic.options.shared_frame = true;
  pic.options.title = "motion transfer onto " + file_name(target) + ": " + std::to_string(frames) + " frames" +
                      (step > 1 ? ", one in " + std::to_string(step) + " shown" : std::string());
  pic.options.column_labels = frame_labels(pic.shown);
  return pic;
}

PathPicture generation_picture(int count) {
  PathPicture pic;
  pic.file = "contact_sheet.png";
  RenderOptions& r = pic.options;
  r.columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count))));
  const int rows = (count + r.columns - 1) / r.columns;
  r.width = std::min(200 * r.columns, 4000);
  r.height = std::min(320 * rows + 40, 6000);
  r.title = std::to_string(count) + " bodies sampled from the model (body_NNN.obj)";
  for (int k = 0; k < count; ++k) r.cell_labels.push_back("body " + std::to_string(k));
  return pic;
}

}  // namespace baresa
