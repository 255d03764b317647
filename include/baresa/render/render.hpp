#pragma once
// Software rasteriser for looking at meshes without other software: orthographic views,
// Lambert shading with ambient light, a depth buffer, supersampling, several meshes side by
// side in a grid at one common scale, optional per-vertex colours (e.g. an error map).
//
// Views follow the shared data's axes (+Y up, the body faces +Z, its left is +X):
//   front          camera on +Z looking at -Z (image right = +X, the body's left)
//   back           camera on -Z              (image right = -X)
//   side           camera on +X (the body's left side; image right = -Z)
//   three-quarter  camera on (+X +Z)/sqrt 2, between front and side
#include <Eigen/Core>
#include <array>
#include <baresa/render/image.hpp>
#include <baresa/core/mesh.hpp>
#include <string>
#include <vector>

namespace baresa {

// Per-vertex colours, one RGB row per vertex.
using VertexColors = Eigen::Matrix<unsigned char, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct RenderOptions {
  int width = 800;          // output image size in pixels
  int height = 800;
  std::string view = "front";  // front | side | three-quarter | back
  int columns = 0;          // grid columns; 0 = all meshes in one row
  int supersample = 2;      // s x s samples per pixel, averaged (anti-aliasing); 1 = off
  double margin = 0.05;     // empty border of each cell, as a fraction of the cell size
  // Meshes share one scale (the largest extent over all meshes fills its cell), so sizes
  // compare. Each mesh is centred horizontally in its cell; vertically all meshes stand on
  // the same floor line (the lowest point of each at the same height) when align_bottom,
  // otherwise each is centred.
  bool align_bottom = true;
  // Keep world positions: every cell shows the same window (the union of all meshes'
  // extents), so translations between meshes (a jump, a walk) stay visible.
  bool shared_frame = false;
  std::array<unsigned char, 3> background{255, 255, 255};
  std::array<unsigned char, 3> base_color{200, 196, 188};  // surface colour without colours
  double ambient = 0.25;    // intensity = ambient + diffuse * max(0, n . l)
  double diffuse = 0.75;
  double back_face_dim = 0.55;  // back faces (seen through holes) are shaded darker by this
  bool smooth = true;       // interpolate area-weighted vertex normals (false: flat faces)
  // A colour bar for scalar colours: a strip on the right of the image (the grid gets the
  // rest) with the colormap from colorbar_range[0] (bottom) to [1] (top), its two ends and
  // its middle written beside it and colorbar_label (what the colours measure, with the
  // unit: "distance to the scan, mm") along it.
  bool colorbar = false;
  std::array<double, 2> colorbar_range{0.0, 1.0};
  std::string colorbar_colormap = "viridis";
  std::string colorbar_label;  // quantity and unit, e.g. "error to the truth, mm"
  std::string colorbar_unit;   // appended to the three numbers ("" when the label says it)
  // Words, drawn with the DejaVu Sans font (Cairo); an empty text takes no room.
  std::string title;                       // a band at the top, centred
  std::vector<std::string> column_labels;  // a band under the title, one text per grid column
  std::vector<std::string> row_labels;     // a band on the left, one text per grid row (vertical)
  // Text at the top-left corner of each cell (one entry per mesh, or empty: none), shrunk to
  // fit the cell's width.
  std::vector<std::string> cell_labels;
  double text_size = 0;  // font size in pixels; 0: height / 40, within 11..24
};

// Upper bound on width x height x supersample^2 (each sample holds a colour and a depth,
// 20 bytes: 64 Mi samples are 1.3 GB), checked before anything is allocated.
constexpr long long max_render_samples = 1LL << 26;

// Renders meshes (at least one; each validated) into one image: the title band, the
// column-label band and the row-label band take their room first, then the colour bar's
// strip; the grid of cells fills the rest. `colors`, when not empty,
// has one entry per mesh; an entry with zero rows means "base colour", otherwise it needs
// one row per vertex. Throws InputError for bad meshes, sizes or views.
Image render(const std::vector<Mesh>& meshes, const RenderOptions& opts,
             const std::vector<VertexColors>& colors = {});

// The camera rotation of a view: rows are the image right, up and towards-the-camera axes
// in world coordinates. Throws InputError for an unknown view name.
Eigen::Matrix3d view_rotation(const std::string& view);

// Maps values to colours through a colormap: "viridis" (sequential) or "coolwarm"
// (diverging, blue-white-red). Values are clamped to [lo, hi]; NaN maps to grey. A diverging
// map is centred on zero: when lo < 0 < hi, 0 is white, [lo, 0] takes the blue half and
// [0, hi] the red half (colormap_position).
VertexColors colormap(const Eigen::VectorXd& values, double lo, double hi,
                      const std::string& name = "viridis");
// Where v falls along the colormap, in [0, 1] (see colormap for diverging maps).
double colormap_position(double v, double lo, double hi, const std::string& name);
bool is_diverging(const std::string& name);

// Scalar range of several arrays (finite values only); {0, 1} when none is finite and
// {v - 0.5, v + 0.5} when all are equal to v.
std::array<double, 2> scalar_range(const std::vector<Eigen::VectorXd>& values);

}  // namespace baresa
