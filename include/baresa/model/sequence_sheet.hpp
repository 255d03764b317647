#pragma once
// The contact sheet of a registered sequence: for every shown frame the scan beside its
// registration (scan frame), the registration coloured by each vertex's distance to the scan
// surface (mm, 0 .. `range_mm`), each pair labelled with the frame number and the mean of that
// distance (mm). A bridged frame (no scan) shows its registration uncoloured in both cells,
// labelled with the frame number and "--".
#include <baresa/core/mesh.hpp>
#include <baresa/render/image.hpp>
#include <optional>
#include <vector>

namespace baresa {

struct SheetFrame {
  int index = 0;
  std::optional<Mesh> scan;  // none: bridged
  Mesh registered;           // scan frame
};

// Mean distance of the registration's vertices to the scan surface (metres); 0 without a scan.
double mean_distance_to_scan(const SheetFrame& frame);

// Pairs in rows of `pairs_per_row`; throws InputError for no frames.
Image sequence_contact_sheet(const std::vector<SheetFrame>& frames, int pairs_per_row = 4, double range_mm = 20.0);

}  // namespace baresa
