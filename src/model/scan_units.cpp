#include <baresa/core/error.hpp>
#include <baresa/model/scan_units.hpp>
#include <cmath>
#include <cstdio>

namespace baresa {

namespace {

double box_diagonal(const Vertices& V) {
  if (V.rows() == 0) return 0.0;
  return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

// The unit a factor suggests (the nearest of the usual ones, within a factor of 2).
const char* likely_unit(double ratio) {
  struct Unit {
    double factor;
    const char* name;
  };
  for (const Unit u : {Unit{1000.0, "millimetres"}, Unit{100.0, "centimetres"}, Unit{1000.0 / 25.4, "inches"},
                       Unit{0.001, "kilometres"}})
    if (ratio > u.factor / 2 && ratio < u.factor * 2) return u.name;
  return nullptr;
}

}  // namespace

double scan_scale_ratio(const Mesh& scan, const LatentModel& model) {
  const double t = box_diagonal(model.template_mesh().V);
  return t > 0 ? box_diagonal(scan.V) / t : 0.0;
}

void check_scan_units(const Mesh& scan, const LatentModel& model, PreAlignment alignment, const std::string& name) {
  if (alignment == PreAlignment::Similarity) return;
  const double ratio = scan_scale_ratio(scan, model);
  if (ratio >= kScanScaleMin && ratio <= kScanScaleMax) return;
  char factor[32], text[320];
  std::snprintf(factor, sizeof factor, ratio >= 10 ? "%.0f" : "%.2g", ratio);
  const char* unit = likely_unit(ratio);
  std::snprintf(text, sizeof text,
                ": scale ≈ %s× the model's (bounding-box diagonal %.4g vs %.4g m)%s%s%s; convert the scan to "
                "metres, or align with a similarity (which fits the scale)",
                factor, box_diagonal(scan.V), box_diagonal(model.template_mesh().V), unit ? ": " : "",
                unit ? unit : "", unit ? "?" : "");
  throw InputError(name + text);
}

}  // namespace baresa
