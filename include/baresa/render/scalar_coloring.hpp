#pragma once
// Meshes coloured by per-vertex scalars (error maps: `baresa render --scalars`): one colour
// range over every mesh, and the colour bar that says what the colours show. The scalars are
// lengths in metres; the bar shows them in its unit.
#include <array>
#include <baresa/core/mesh.hpp>
#include <baresa/render/render.hpp>
#include <optional>
#include <string>
#include <vector>

namespace baresa {

// The factor from metres to UNIT: "m" 1, "cm" 100, "mm" 1000; anything else is an InputError
// "WHAT: expected m, cm or mm (the scalars are lengths in metres), got 'UNIT'".
double length_unit_factor(const std::string& unit, const std::string& what = "unit");

struct ScalarColoringOptions {
  std::vector<std::string> files;  // one per mesh: read_vertex_scalars; "" for a mesh without
  std::string colormap = "viridis";
  // The colour range in metres, lo < hi; default: the values' range (scalar_range), centred
  // on zero for a diverging colormap ([-m, m], m = max |value|).
  std::optional<std::array<double, 2>> range;
  std::string unit = "m";  // the bar's (length_unit_factor)
  std::string label;       // the bar's; "": the first scalar file's name and the unit
  bool colorbar = false;   // whether the picture shows the bar
};

struct ScalarColoring {
  std::vector<VertexColors> colors;  // one per mesh (no rows: the base colour)
  std::array<double, 2> range{0, 1};  // in metres
};

// Reads the scalars, colours the meshes and sets `picture`'s colour bar (its range in the
// unit, colormap, label, shown or not). InputError when the files are not one per mesh, a
// file does not fit its mesh, or the range or unit is bad.
ScalarColoring color_by_scalars(const std::vector<Mesh>& meshes, const ScalarColoringOptions& options,
                                RenderOptions& picture);

}  // namespace baresa
