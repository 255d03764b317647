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
    char label[64];
    if (f.scan) {
      const Eigen::VectorXd mm = 1e3 * distances_to_surface(f.registered.V, *f.scan);
      std::snprintf(label, sizeof label, "%d  %.1f mm", f.index, mm.size() ? mm.mean() : 0.0);
      meshes.push_back(*f.scan);
      colors.push_back(VertexColors());
      ro.cell_labels.push_back(label);
      meshes.push_back(f.registered);
      colors.push_back(colormap(mm, 0.0, range_mm));
      ro.cell_labels.push_back("");
    } else {
      std::snprintf(label, sizeof label, "%d  --", f.index);
      meshes.push_back(f.registered);
      colors.push_back(VertexColors());
      ro.cell_labels.push_back(label);
      meshes.push_back(f.registered);
      colors.push_back(VertexColors());
      ro.cell_labels.push_back("");
    }
  }
  const int pairs = static_cast<int>(frames.size());
  const int per_row = std::min(pairs_per_row, pairs);
  const int rows = (pairs + per_row - 1) / per_row;
  ro.columns = 2 * per_row;
  ro.width = std::min(16000, 2 * per_row * 220 + 120);
  ro.height = std::min(16000, rows * 360);
  ro.colorbar = true;
  ro.colorbar_range = {0.0, range_mm};
  ro.colorbar_unit = "mm";
  return render(meshes, ro, colors);
}

}  // namespace baresa
