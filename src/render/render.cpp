#include <algorithm>
#include <array>
#include <utility>
#include <baresa/core/error.hpp>
#include <baresa/render/render.hpp>
#include "render/text_canvas.hpp"
#include <cmath>
#include <cstdio>
#include <limits>

namespace baresa {

Eigen::Matrix3d view_rotation(const std::string& view) {
  // Rows: image right, image up, towards the camera (orthographic, so only directions matter).
  const Eigen::Vector3d up(0, 1, 0);
  Eigen::Vector3d toward;
  if (view == "front")
    toward = Eigen::Vector3d(0, 0, 1);
  else if (view == "back")
    toward = Eigen::Vector3d(0, 0, -1);
  else if (view == "side")
    toward = Eigen::Vector3d(1, 0, 0);
  else if (view == "three-quarter")
    toward = Eigen::Vector3d(1, 0, 1).normalized();
  else
    throw InputError("unknown view '" + view + "' (expected front, side, three-quarter or back)");
  Eigen::Matrix3d R;
  R.row(0) = up.cross(toward).transpose();
  R.row(1) = up.transpose();
  R.row(2) = toward.transpose();
  return R;
}

namespace {

struct Rgb {
  double r, g, b;
};

// Piecewise-linear colormaps through evenly spaced control colours.
const std::vector<Rgb>& colormap_points(const std::string& name) {
  // matplotlib's viridis sampled at 0, 1/8, ..., 1.
  static const std::vector<Rgb> viridis = {{68, 1, 84},    {71, 44, 122},  {59, 81, 139},
                                           {44, 113, 142}, {33, 144, 141}, {39, 173, 129},
                                           {92, 200, 99},  {170, 220, 50}, {253, 231, 37}};
  // Moreland's cool-warm diverging map sampled at 0, 1/4, ..., 1.
  static const std::vector<Rgb> coolwarm = {
      {59, 76, 192}, {141, 176, 254}, {221, 221, 221}, {244, 154, 123}, {180, 4, 38}};
  if (name == "viridis") return viridis;
  if (name == "coolwarm") return coolwarm;
  throw InputError("unknown colormap '" + name + "' (expected viridis or coolwarm)");
}

}  // namespace

bool is_diverging(const std::string& name) { return name == "coolwarm"; }

double colormap_position(double v, double lo, double hi, const std::string& name) {
  // Diverging maps put their neutral middle at 0 whenever the range contains it: [lo, 0] and
  // [0, hi] each take half of the map, so equal colours mean equal signed values only on a
  // symmetric range (the CLI's default), but white is always 0.
  if (is_diverging(name) && lo < 0 && hi > 0)
    return v < 0 ? std::clamp(0.5 * (v - lo) / -lo, 0.0, 0.5) : std::clamp(0.5 + 0.5 * v / hi, 0.5, 1.0);
  return std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
}

VertexColors colormap(const Eigen::VectorXd& values, double lo, double hi, const std::string& name) {
  const auto& pts = colormap_points(name);
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo))
    throw InputError("colormap: scalar range [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "] is empty or not finite");
  VertexColors out(values.size(), 3);
  const int segments = static_cast<int>(pts.size()) - 1;
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    const double v = values[i];
    if (std::isnan(v)) {
      out.row(i).setConstant(128);
      continue;
    }
    const double t = colormap_position(v, lo, hi, name) * segments;
    const int k = std::min(static_cast<int>(t), segments - 1);
    const double f = t - k;
    const Rgb& a = pts[k];
    const Rgb& b = pts[k + 1];
    out(i, 0) = static_cast<unsigned char>(std::lround(a.r + f * (b.r - a.r)));
    out(i, 1) = static_cast<unsigned char>(std::lround(a.g + f * (b.g - a.g)));
    out(i, 2) = static_cast<unsigned char>(std::lround(a.b + f * (b.b - a.b)));
  }
  return out;
}

std::array<double, 2> scalar_range(const std::vector<Eigen::VectorXd>& values) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const auto& v : values)
    for (Eigen::Index i = 0; i < v.size(); ++i)
      if (std::isfinite(v[i])) {
        lo = std::min(lo, v[i]);
        hi = std::max(hi, v[i]);
      }
  if (!(lo <= hi)) return {0.0, 1.0};
  if (lo == hi) return {lo - 0.5, hi + 0.5};
  return {lo, hi};
}

namespace {

// One mesh placed in the supersampled frame: screen coordinates (x right, y down, in
// samples), camera depth (larger = nearer) and camera-space normals.
struct Placed {
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> S;  // sx, sy, depth
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> N;  // vertex normals (camera)
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> FN;  // face normals (camera)
};

struct Frame {
  int width, height;          // samples
  std::vector<float> color;   // 3 per sample
  std::vector<double> depth;  // per sample, -inf = empty
};

void rasterise(const Mesh& mesh, const Placed& p, const VertexColors* colors,
               const RenderOptions& opts, const Eigen::Vector3d& light, int x0, int y0, int x1,
               int y1, Frame& frame) {
  const Eigen::Vector3d base(opts.base_color[0], opts.base_color[1], opts.base_color[2]);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const int ia = mesh.F(f, 0), ib = mesh.F(f, 1), ic = mesh.F(f, 2);
    const double ax = p.S(ia, 0), ay = p.S(ia, 1), bx = p.S(ib, 0), by = p.S(ib, 1);
    const double cx = p.S(ic, 0), cy = p.S(ic, 1);
    // Twice the signed area in screen space (y down): edge functions are normalised by it.
    const double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    if (!(std::abs(area) > 1e-12)) continue;
    const bool back = p.FN(f, 2) < 0;  // face normal points away from the camera
    const int px0 = std::max(x0, static_cast<int>(std::floor(std::min({ax, bx, cx}))));
    const int px1 = std::min(x1 - 1, static_cast<int>(std::ceil(std::max({ax, bx, cx}))));
    const int py0 = std::max(y0, static_cast<int>(std::floor(std::min({ay, by, cy}))));
    const int py1 = std::min(y1 - 1, static_cast<int>(std::ceil(std::max({ay, by, cy}))));
    const double inv = 1.0 / area;
    for (int py = py0; py <= py1; ++py) {
      const double sy = py + 0.5;
      for (int px = px0; px <= px1; ++px) {
        const double sx = px + 0.5;
        // Barycentric weights of a, b, c at the sample (edge functions / area).
        const double wa = ((bx - sx) * (cy - sy) - (by - sy) * (cx - sx)) * inv;
        const double wb = ((cx - sx) * (ay - sy) - (cy - sy) * (ax - sx)) * inv;
        const double wc = 1.0 - wa - wb;
        if (wa < 0 || wb < 0 || wc < 0) continue;
        const double z = wa * p.S(ia, 2) + wb * p.S(ib, 2) + wc * p.S(ic, 2);
        const size_t s = static_cast<size_t>(py) * frame.width + px;
        if (!(z > frame.depth[s])) continue;
        frame.depth[s] = z;
        Eigen::Vector3d n = opts.smooth ? Eigen::Vector3d(wa * p.N.row(ia) + wb * p.N.row(ib) +
                                                          wc * p.N.row(ic))
                                        : Eigen::Vector3d(p.FN.row(f));
        const double len = n.norm();
        n = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d(p.FN.row(f));
        if (back) n = -n;
        double intensity = opts.ambient + opts.diffuse * std::max(0.0, n.dot(light));
        if (back) intensity *= opts.back_face_dim;
        Eigen::Vector3d c = base;
        if (colors)
          c = wa * colors->row(ia).cast<double>() + wb * colors->row(ib).cast<double>() +
              wc * colors->row(ic).cast<double>();
        c *= intensity;
        frame.color[3 * s] = static_cast<float>(c[0]);
        frame.color[3 * s + 1] = static_cast<float>(c[1]);
        frame.color[3 * s + 2] = static_cast<float>(c[2]);
      }
    }
  }
}

}  // namespace

namespace {

using render_detail::Anchor;
using render_detail::TextCanvas;
using render_detail::TextStyle;

std::string label(double v, const std::string& unit) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return unit.empty() ? std::string(buf) : std::string(buf) + " " + unit;
}

bool any_text(const std::vector<std::string>& texts) {
  return std::any_of(texts.begin(), texts.end(), [](const std::string& t) { return !t.empty(); });
}

// The inputs of render that need no layout: sizes, limits and counts.
void check_render_inputs(const std::vector<Mesh>& meshes, const RenderOptions& opts,
                         const std::vector<VertexColors>& colors) {
  if (meshes.empty()) throw InputError("render: no mesh given");
  if (opts.width < 1 || opts.height < 1 || opts.width > 16384 || opts.height > 16384)
    throw InputError("render: image size " + std::to_string(opts.width) + "x" +
                     std::to_string(opts.height) + " is outside 1..16384");
  if (static_cast<long long>(opts.width) * opts.height * opts.supersample * opts.supersample >
      max_render_samples)
    throw InputError("render: " + std::to_string(opts.width) + "x" + std::to_string(opts.height) +
                     " pixels at supersample " + std::to_string(opts.supersample) +
                     " exceed the limit of " + std::to_string(max_render_samples) +
                     " samples (width x height x supersample^2)");
  if (opts.supersample < 1 || opts.supersample > 8)
    throw InputError("render: supersample " + std::to_string(opts.supersample) +
                     " is outside 1..8");
  if (opts.columns < 0) throw InputError("render: negative number of grid columns");
  if (!(opts.margin >= 0 && opts.margin < 0.5))
    throw InputError("render: margin must lie in [0, 0.5)");
  if (!opts.cell_labels.empty() && opts.cell_labels.size() != meshes.size())
    throw InputError("render: " + std::to_string(opts.cell_labels.size()) + " cell labels for " +
                     std::to_string(meshes.size()) + " meshes");
  if (!colors.empty() && colors.size() != meshes.size())
    throw InputError("render: " + std::to_string(colors.size()) + " colour arrays for " +
                     std::to_string(meshes.size()) + " meshes");
  for (size_t k = 0; k < meshes.size(); ++k) {
    validate(meshes[k], "render: mesh " + std::to_string(k));
    if (!colors.empty() && colors[k].rows() != 0 && colors[k].rows() != meshes[k].V.rows())
      throw InputError("render: mesh " + std::to_string(k) + " has " +
                       std::to_string(meshes[k].V.rows()) + " vertices but " +
                       std::to_string(colors[k].rows()) + " colours");
  }
}

// Where the words, the colour bar and the grid of cells go in the image (pixels).
struct ImageLayout {
  double fs = 0;  // the text size
  TextStyle title_style, band_style, row_style;
  int title_band = 0, column_band = 0, row_band = 0;
  double bar_lo = 0, bar_hi = 0, middle = 0;
  std::string labels[3];  // the colour bar's numbers: high end, middle, low end
  int pad = 0, bar_w = 0, strip = 0, numbers_w = 0;
  int grid_x0 = 0, grid_y0 = 0, grid_width = 0, grid_height = 0;
  int bar_x = 0, bar_top = 0, bar_bottom = 0;
};

// Bands for the words (each only when it has text), then the colour bar's strip: bar, the
// longest number, the bar's label; the grid of cells gets the rest.
ImageLayout image_layout(const RenderOptions& opts) {
  ImageLayout l;
  l.fs = opts.text_size > 0 ? opts.text_size : std::clamp(opts.height / 40.0, 11.0, 24.0);
  const double fs = l.fs;
  l.title_style = TextStyle{1.2 * fs, true, false};
  l.band_style = TextStyle{fs, false, false};
  l.row_style = TextStyle{fs, false, true};
  l.title_band = opts.title.empty() ? 0 : static_cast<int>(std::ceil(1.8 * l.title_style.size));
  l.column_band = any_text(opts.column_labels) ? static_cast<int>(std::ceil(1.6 * fs)) : 0;
  l.row_band = any_text(opts.row_labels) ? static_cast<int>(std::ceil(1.6 * fs)) : 0;
  l.bar_lo = opts.colorbar_range[0], l.bar_hi = opts.colorbar_range[1];
  // The middle of the bar is the middle of the map: 0 for a diverging map over a range
  // that contains it (colormap_position), the mean of the ends otherwise.
  const bool centred = is_diverging(opts.colorbar_colormap) && l.bar_lo < 0 && l.bar_hi > 0;
  l.middle = centred ? 0.0 : 0.5 * (l.bar_lo + l.bar_hi);
  l.labels[0] = label(l.bar_hi, opts.colorbar_unit);
  l.labels[1] = label(l.middle, opts.colorbar_unit);
  l.labels[2] = label(l.bar_lo, opts.colorbar_unit);
  l.pad = static_cast<int>(std::ceil(0.5 * fs));
  l.bar_w = static_cast<int>(std::ceil(1.2 * fs));
  if (opts.colorbar) {
    if (!(opts.colorbar_range[1] > opts.colorbar_range[0]))
      throw InputError("render: colour bar range is empty");
    colormap(Eigen::VectorXd(), 0, 1, opts.colorbar_colormap);  // validates the name
    double longest = 0;
    for (const auto& t : l.labels) longest = std::max(longest, render_detail::text_width(t, l.band_style));
    l.numbers_w = static_cast<int>(std::ceil(longest));
    l.strip = l.pad + l.bar_w + l.pad + l.numbers_w + l.pad +
              (opts.colorbar_label.empty() ? 0 : static_cast<int>(std::ceil(1.6 * fs)));
    if (l.strip > opts.width / 2) throw InputError("render: image too narrow for a colour bar");
  }
  l.grid_x0 = l.row_band, l.grid_y0 = l.title_band + l.column_band;
  l.grid_width = opts.width - l.strip - l.row_band;
  l.grid_height = opts.height - l.grid_y0;
  if (l.grid_width < 1 || l.grid_height < 1) throw InputError("render: image too small for its labels");
  // The bar from 10 % to 90 % of the grid's height, top = high end.
  l.bar_x = l.grid_x0 + l.grid_width + l.pad;
  l.bar_top = l.grid_y0 + l.grid_height / 10, l.bar_bottom = l.grid_y0 + l.grid_height - l.grid_height / 10;
  return l;
}

// The meshes in camera space, each cell's extents and the one common scale of every cell
// (samples per metre).
struct CameraCells {
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>> cam;
  std::vector<Eigen::Vector3d> lo, hi;
  double max_h = 0, scale = 1.0, cell_w = 0, cell_h = 0;
};

CameraCells camera_cells(const std::vector<Mesh>& meshes, const Eigen::Matrix3d& R, const RenderOptions& opts,
                         const Frame& frame, int cols, int rows) {
  const int n = static_cast<int>(meshes.size());
  CameraCells c;
  c.cam.resize(n);
  c.lo.resize(n), c.hi.resize(n);
  double max_w = 0, max_h = 0;
  for (int k = 0; k < n; ++k) {
    c.cam[k] = meshes[k].V * R.transpose();
    c.lo[k] = c.cam[k].colwise().minCoeff().transpose();
    c.hi[k] = c.cam[k].colwise().maxCoeff().transpose();
    max_w = std::max(max_w, c.hi[k].x() - c.lo[k].x());
    max_h = std::max(max_h, c.hi[k].y() - c.lo[k].y());
  }
  if (opts.shared_frame) {
    Eigen::Vector3d all_lo = c.lo[0], all_hi = c.hi[0];
    for (int k = 1; k < n; ++k) {
      all_lo = all_lo.cwiseMin(c.lo[k]);
      all_hi = all_hi.cwiseMax(c.hi[k]);
    }
    for (int k = 0; k < n; ++k) c.lo[k] = all_lo, c.hi[k] = all_hi;
    max_w = all_hi.x() - all_lo.x();
    max_h = all_hi.y() - all_lo.y();
  }
  c.cell_w = static_cast<double>(frame.width) / cols;
  c.cell_h = static_cast<double>(frame.height) / rows;
  const double fill = 1.0 - 2.0 * opts.margin;
  double scale = std::numeric_limits<double>::infinity();
  if (max_w > 0) scale = std::min(scale, fill * c.cell_w / max_w);
  if (max_h > 0) scale = std::min(scale, fill * c.cell_h / max_h);
  if (!std::isfinite(scale)) scale = 1.0;  // every mesh is a single point
  c.max_h = max_h;
  c.scale = scale;
  return c;
}

// Mesh k placed in its cell (left, top: the cell's corner in samples), with area-weighted
// normals in camera space (cross products are twice the face areas).
Placed place_in_cell(const Mesh& mesh, const CameraCells& c, int k, double left, double top,
                     const RenderOptions& opts) {
  const auto& cam = c.cam[k];
  const double mid_x = left + 0.5 * c.cell_w;
  Placed p;
  p.S.resize(mesh.V.rows(), 3);
  const double xc = 0.5 * (c.lo[k].x() + c.hi[k].x());
  const double floor_y = top + 0.5 * c.cell_h + 0.5 * c.max_h * c.scale;
  const double yc = 0.5 * (c.lo[k].y() + c.hi[k].y());
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    p.S(i, 0) = mid_x + (cam(i, 0) - xc) * c.scale;
    p.S(i, 1) = opts.align_bottom ? floor_y - (cam(i, 1) - c.lo[k].y()) * c.scale
                                  : top + 0.5 * c.cell_h - (cam(i, 1) - yc) * c.scale;
    p.S(i, 2) = cam(i, 2);
  }
  p.FN.resize(mesh.F.rows(), 3);
  p.N = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>::Zero(mesh.V.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = cam.row(mesh.F(f, 0)), b = cam.row(mesh.F(f, 1)), d = cam.row(mesh.F(f, 2));
    const Eigen::Vector3d w = (b - a).cross(d - a);
    for (int j = 0; j < 3; ++j) p.N.row(mesh.F(f, j)) += w.transpose();
    const double len = w.norm();
    p.FN.row(f) = len > 0 ? Eigen::Vector3d(w / len).transpose() : Eigen::RowVector3d(0, 0, 1);
  }
  for (Eigen::Index i = 0; i < p.N.rows(); ++i) {
    const double len = p.N.row(i).norm();
    if (len > 0) p.N.row(i) /= len;
  }
  return p;
}

// Box-filter the s x s samples of each pixel into the grid's part of img; empty samples show
// the background.
void resolve_samples(const Frame& frame, const RenderOptions& opts, const ImageLayout& l, Image& img) {
  const int ss = opts.supersample;
  const double inv = 1.0 / (ss * ss);
  for (int y = 0; y < l.grid_height; ++y)
    for (int x = 0; x < l.grid_width; ++x) {
      double acc[3] = {0, 0, 0};
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i) {
          const size_t s = static_cast<size_t>(y * ss + j) * frame.width + (x * ss + i);
          const bool hit = frame.depth[s] > -std::numeric_limits<double>::infinity();
          for (int c = 0; c < 3; ++c)
            acc[c] += hit ? static_cast<double>(frame.color[3 * s + c]) : opts.background[c];
        }
      unsigned char* px = img.pixel(l.grid_x0 + x, l.grid_y0 + y);
      for (int c = 0; c < 3; ++c)
        px[c] = static_cast<unsigned char>(std::clamp(std::lround(acc[c] * inv), 0L, 255L));
    }
}

// The colour bar's colours, from the high end at the top through the middle to the low end.
void draw_colorbar(const RenderOptions& opts, const ImageLayout& l, Image& img) {
  const int bar_rows = std::max(1, l.bar_bottom - l.bar_top);
  Eigen::VectorXd t(bar_rows);
  for (int r = 0; r < bar_rows; ++r) {
    const double u = static_cast<double>(r) / std::max(1, bar_rows - 1);  // 0 top .. 1 bottom
    t[r] = u < 0.5 ? l.bar_hi + (l.middle - l.bar_hi) * 2 * u : l.middle + (l.bar_lo - l.middle) * (2 * u - 1);
  }
  const VertexColors bar = colormap(t, opts.colorbar_range[0], opts.colorbar_range[1], opts.colorbar_colormap);
  for (int r = 0; r < bar_rows; ++r)
    for (int x = l.bar_x; x < l.bar_x + l.bar_w && x < opts.width; ++x) {
      unsigned char* p = img.pixel(x, l.bar_top + r);
      for (int c = 0; c < 3; ++c) p[c] = bar(r, c);
    }
}

// The title, the column and row labels, each shrunk to its room.
void draw_bands(TextCanvas& canvas, const RenderOptions& opts, const ImageLayout& l, double cw, double ch) {
  if (!opts.title.empty()) {
    TextStyle style = l.title_style;  // shrunk to the image's width
    const double w = render_detail::text_width(opts.title, style);
    if (w > 0.98 * opts.width) style.size *= 0.98 * opts.width / w;
    canvas.centred(opts.title, 0.5 * opts.width, 0.5 * l.title_band, style);
  }
  for (size_t c = 0; c < opts.column_labels.size(); ++c) {
    TextStyle style = l.band_style;  // shrunk to the column's width
    const double w = render_detail::text_width(opts.column_labels[c], style);
    if (w > 0.95 * cw) style.size *= 0.95 * cw / w;
    canvas.centred(opts.column_labels[c], l.grid_x0 + (c + 0.5) * cw, l.title_band + 0.5 * l.column_band, style);
  }

  for (size_t r = 0; r < opts.row_labels.size(); ++r) {
    TextStyle style = l.row_style;  // shrunk to the row's height
    const double w = render_detail::text_width(opts.row_labels[r], style);
    if (w > 0.95 * ch) style.size *= 0.95 * ch / w;
    canvas.centred(opts.row_labels[r], 0.5 * l.row_band, l.grid_y0 + (r + 0.5) * ch, style);
  }
}

// The colour bar's numbers and its label along it.
void draw_colorbar_text(TextCanvas& canvas, const RenderOptions& opts, const ImageLayout& l) {
  const double fs = l.fs;
  const double text_x = l.bar_x + l.bar_w + l.pad;
  const double drop = 0.35 * fs;  // half a digit's height: numbers centred on their level
  canvas.text(l.labels[0], text_x, l.bar_top + drop, l.band_style, Anchor::Start);
  canvas.text(l.labels[1], text_x, 0.5 * (l.bar_top + l.bar_bottom) + drop, l.band_style, Anchor::Start);
  canvas.text(l.labels[2], text_x, l.bar_bottom - 1 + drop, l.band_style, Anchor::Start);
  if (!opts.colorbar_label.empty()) {
    TextStyle along{fs, false, true};
    const double room = 0.98 * (opts.height - l.grid_y0);
    const double w = render_detail::text_width(opts.colorbar_label, along);
    if (w > room) along.size *= room / w;
    canvas.centred(opts.colorbar_label, text_x + l.numbers_w + l.pad + 0.8 * fs, 0.5 * (l.bar_top + l.bar_bottom),
                   along);
  }
}

// Every word of the image: bands, cell labels and the colour bar's text.
void draw_words(const RenderOptions& opts, const ImageLayout& l, size_t meshes, int cols, int rows, Image& img) {
  TextCanvas canvas(img);
  const double cw = static_cast<double>(l.grid_width) / cols, ch = static_cast<double>(l.grid_height) / rows;
  draw_bands(canvas, opts, l, cw, ch);
  for (size_t k = 0; k < opts.cell_labels.size() && k < meshes; ++k) {
    if (opts.cell_labels[k].empty()) continue;
    const int cx = static_cast<int>(k) % cols, cy = static_cast<int>(k) / cols;
    // At most 0.8 fs tall and as wide as the cell less its margins.
    TextStyle cell{std::min(0.8 * l.fs, ch / 8), false, false};
    const double w = render_detail::text_width(opts.cell_labels[k], cell);
    if (w > 0.94 * cw) cell.size *= 0.94 * cw / w;
    canvas.text(opts.cell_labels[k], l.grid_x0 + cx * cw + 0.03 * cw, l.grid_y0 + cy * ch + 1.1 * cell.size, cell,
                Anchor::Start);
  }
  if (opts.colorbar) draw_colorbar_text(canvas, opts, l);
  canvas.finish();
}

}  // namespace

Image render(const std::vector<Mesh>& meshes, const RenderOptions& opts,
             const std::vector<VertexColors>& colors) {
  check_render_inputs(meshes, opts, colors);
  const Eigen::Matrix3d R = view_rotation(opts.view);
  const int n = static_cast<int>(meshes.size());
  const int cols = opts.columns > 0 ? std::min(opts.columns, n) : n;
  const int rows = (n + cols - 1) / cols;
  if (!opts.column_labels.empty() && static_cast<int>(opts.column_labels.size()) != cols)
    throw InputError("render: " + std::to_string(opts.column_labels.size()) + " column labels for " +
                     std::to_string(cols) + " columns");
  if (!opts.row_labels.empty() && static_cast<int>(opts.row_labels.size()) != rows)
    throw InputError("render: " + std::to_string(opts.row_labels.size()) + " row labels for " +
                     std::to_string(rows) + " rows");
  if (opts.text_size < 0 || opts.text_size > 512) throw InputError("render: text size must lie in 0..512 pixels");
  const ImageLayout l = image_layout(opts);
  const int ss = opts.supersample;
  Frame frame{l.grid_width * ss, l.grid_height * ss, {}, {}};
  frame.color.assign(static_cast<size_t>(frame.width) * frame.height * 3, 0.0f);
  frame.depth.assign(static_cast<size_t>(frame.width) * frame.height,
                     -std::numeric_limits<double>::infinity());

  // Camera-space vertices and their extents; one common scale for every cell.
  const CameraCells cells = camera_cells(meshes, R, opts, frame, cols, rows);
  const Eigen::Vector3d light = Eigen::Vector3d(-0.35, 0.45, 1.0).normalized();

#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < n; ++k) {
    const Mesh& mesh = meshes[k];
    const int cx = k % cols, cy = k / cols;
    const double left = cx * cells.cell_w, top = cy * cells.cell_h;
    const Placed p = place_in_cell(mesh, cells, k, left, top, opts);
    const VertexColors* vc = (!colors.empty() && colors[k].rows() > 0) ? &colors[k] : nullptr;
    // Clip to the cell so cells never overlap (and parallel meshes write disjoint samples).
    const int x0 = static_cast<int>(std::lround(left));
    const int x1 = static_cast<int>(std::lround(left + cells.cell_w));
    const int y0 = static_cast<int>(std::lround(top));
    const int y1 = static_cast<int>(std::lround(top + cells.cell_h));
    rasterise(mesh, p, vc, opts, light, x0, y0, x1, y1, frame);
  }

  Image img(opts.width, opts.height, opts.background[0], opts.background[1], opts.background[2]);
  resolve_samples(frame, opts, l, img);
  if (opts.colorbar) draw_colorbar(opts, l, img);
  const bool words = !opts.title.empty() || any_text(opts.column_labels) || any_text(opts.row_labels) ||
                     any_text(opts.cell_labels) || opts.colorbar;
  if (words) draw_words(opts, l, meshes.size(), cols, rows, img);
  return img;
}

}  // namespace baresa
