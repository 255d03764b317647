#pragma once
// The contact sheet of a registered sequence: for every shown frame the scan beside its
// registration (scan frame), the registration coloured by each vertex's distance to the scan
// surface (mm, 0 .. `range_mm`), the scan's cell labelled with the frame number, the
// registration's with the mean of that distance (mm); a title and the colour bar's quantity
// say what is shown. A bridged frame (no scan) shows its registration uncoloured in both
// cells, labelled "no scan" and "bridged".
#include <baresa/core/mesh.hpp>
#include <baresa/render/image.hpp>
#include <optional>
#include <vector>

namespace baresa {

struct SheetFrame {
  int index = 0;
  std::optional<Mesh> scan;  // none: bridged
  Mesh registered;           // scan frame
  double metres_per_unit = 1.0;  // the scan's unit in metres (result.json's metres_per_scan_unit)
};

// Mean distance of the registration's vertices to the scan surface (metres); 0 without a scan.
double mean_distance_to_scan(const SheetFrame& frame);

// Pairs in rows of `pairs_per_row`; throws InputError for no frames.
Image sequence_contact_sheet(const std::vector<SheetFrame>& frames, int pairs_per_row = 4, double range_mm = 20.0);

}  // namespace baresa
