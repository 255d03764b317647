#include <baresa/render/scalar_coloring.hpp>

#include <algorithm>
#include <baresa/core/error.hpp>
#include <baresa/core/mesh_io.hpp>
#include <cmath>
#include <filesystem>

namespace baresa {

double length_unit_factor(const std::string& unit, const std::string& what) {
  if (unit == "m") return 1.0;
  if (unit == "cm") return 100.0;
  if (unit == "mm") return 1000.0;
  throw InputError(what + ": expected m, cm or mm (the scalars are lengths in metres), got '" + unit + "'");
}

ScalarColoring color_by_scalars(const std::vector<Mesh>& meshes, const ScalarColoringOptions& o,
                                RenderOptions& picture) {
  const double unit_factor = length_unit_factor(o.unit);
  if (o.files.size() != meshes.size())
    throw InputError(std::to_string(o.files.size()) + " scalar files for " + std::to_string(meshes.size()) +
                     " meshes (give one per mesh, comma-separated; an empty entry for none)");
  if (o.range && !((*o.range)[1] > (*o.range)[0])) throw InputError("the colour range's HI must exceed its LO");
  std::vector<Eigen::VectorXd> values(meshes.size());
  for (size_t k = 0; k < meshes.size(); ++k)
    if (!o.files[k].empty()) values[k] = read_vertex_scalars(o.files[k], meshes[k].V.rows());
  ScalarColoring c;
  c.range = scalar_range(values);
  if (is_diverging(o.colormap)) {  // centred on zero: [-m, m], m = max |value|
    const double m = std::max(std::abs(c.range[0]), std::abs(c.range[1]));
    c.range = {-m, m};
  }
  if (o.range) c.range = *o.range;
  c.colors.resize(meshes.size());
  for (size_t k = 0; k < meshes.size(); ++k)
    if (!o.files[k].empty()) c.colors[k] = colormap(values[k], c.range[0], c.range[1], o.colormap);
  picture.colorbar = o.colorbar;
  picture.colorbar_range = {c.range[0] * unit_factor, c.range[1] * unit_factor};
  picture.colorbar_colormap = o.colormap;
  // The bar says what it shows: the given label, or the scalar file's name and the unit.
  const auto named = std::find_if(o.files.begin(), o.files.end(), [](const std::string& f) { return !f.empty(); });
  picture.colorbar_label =
      !o.label.empty() ? o.label
                       : (named == o.files.end() ? std::string("scalars")
                                                 : std::filesystem::path(*named).filename().string()) +
                             ", " + o.unit;
  return c;
}

}  // namespace baresa
