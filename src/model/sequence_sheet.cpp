#include <baresa/core/error.hpp>
#include <baresa/model/fit_metrics.hpp>
#include <baresa/model/sequence_sheet.hpp>
#include <baresa/render/render.hpp>
#include <algorithm>
#include <cstdio>

namespace baresa {

double mean_distance_to_scan(const SheetFrame& frame) {
  if (!frame.scan) return 0.0;
  const Eigen::VectorXd d = distances_to_surface(frame.registered.V, *frame.scan);
  return d.size() ? d.mean() : 0.0;
}

Image sequence_contact_sheet(const std::vector<SheetFrame>& frames, int pairs_per_row, double range_mm) {
  if (frames.empty()) throw InputError("contact sheet: no frames");
  if (pairs_per_row < 1) throw InputError("contact sheet: at least one pair per row");
  std::vector<Mesh> meshes;
  std::vector<VertexColors> colors;
  RenderOptions ro;
  // Two cells per frame (a bridged frame: an empty cell left of its registration, a
  // degenerate mesh would have no area to show).
  for (const SheetFrame& f : frames) {
    char label[96];
    if (f.scan) {
      // Distances in millimetres whatever the scan's units (metres_per_unit).
      const Eigen::VectorXd mm = 1e3 * f.metres_per_unit * distances_to_surface(f.registered.V, *f.scan);
      std::snprintf(label, sizeof label, "frame %d: scan", f.index);
      meshes.push_back(*f.scan);
      colors.push_back(VertexColors());
      ro.cell_labels.push_back(label);
      std::snprintf(label, sizeof label, "registered, mean %.1f mm", mm.size() ? mm.mean() : 0.0);
      meshes.push_back(f.registered);
      colors.push_back(colormap(mm, 0.0, range_mm));
      ro.cell_labels.push_back(label);
    } else {
      std::snprintf(label, sizeof label, "frame %d: no scan", f.index);
      meshes.push_back(f.registered);
      colors.push_back(VertexColors());
      ro.cell_labels.push_back(label);
      meshes.push_back(f.registered);
      colors.push_back(VertexColors());
      ro.cell_labels.push_back("bridged");
    }
  }
  const int pairs = static_cast<int>(frames.size());
  const int per_row = std::min(pairs_per_row, pairs);
  const int rows = (pairs + per_row - 1) / per_row;
  ro.columns = 2 * per_row;
  ro.width = std::min(16000, 2 * per_row * 220 + 150);
  ro.height = std::min(16000, rows * 360 + 40);
  ro.text_size = 15;
  ro.title = "registered sequence: each frame's scan and its registration, coloured by the distance to the scan";
  ro.colorbar = true;
  ro.colorbar_range = {0.0, range_mm};
  ro.colorbar_label = "distance to the scan, mm";
  return render(meshes, ro, colors);
}

}  // namespace baresa
