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

}  // namespace

Image render(const std::vector<Mesh>& meshes, const RenderOptions& opts,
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
  // Bands for the words (each only when it has text), then the colour bar's strip: bar, the
  // longest number, the bar's label; the grid of cells gets the rest.
  const double fs = opts.text_size > 0 ? opts.text_size : std::clamp(opts.height / 40.0, 11.0, 24.0);
  const TextStyle title_style{1.2 * fs, true, false};
  const TextStyle band_style{fs, false, false};
  const TextStyle row_style{fs, false, true};
  const int title_band = opts.title.empty() ? 0 : static_cast<int>(std::ceil(1.8 * title_style.size));
  const int column_band = any_text(opts.column_labels) ? static_cast<int>(std::ceil(1.6 * fs)) : 0;
  const int row_band = any_text(opts.row_labels) ? static_cast<int>(std::ceil(1.6 * fs)) : 0;
  const double bar_lo = opts.colorbar_range[0], bar_hi = opts.colorbar_range[1];
  // The middle of the bar is the middle of the map: 0 for a diverging map over a range
  // that contains it (colormap_position), the mean of the ends otherwise.
  const bool centred = is_diverging(opts.colorbar_colormap) && bar_lo < 0 && bar_hi > 0;
  const double middle = centred ? 0.0 : 0.5 * (bar_lo + bar_hi);
  const std::string labels[3] = {label(bar_hi, opts.colorbar_unit),
                                 label(middle, opts.colorbar_unit),
                                 label(bar_lo, opts.colorbar_unit)};
  const int pad = static_cast<int>(std::ceil(0.5 * fs));
  const int bar_w = static_cast<int>(std::ceil(1.2 * fs));
  int strip = 0, numbers_w = 0;
  if (opts.colorbar) {
    if (!(opts.colorbar_range[1] > opts.colorbar_range[0]))
      throw InputError("render: colour bar range is empty");
    colormap(Eigen::VectorXd(), 0, 1, opts.colorbar_colormap);  // validates the name
    double longest = 0;
    for (const auto& l : labels) longest = std::max(longest, render_detail::text_width(l, band_style));
    numbers_w = static_cast<int>(std::ceil(longest));
    strip = pad + bar_w + pad + numbers_w + pad + (opts.colorbar_label.empty() ? 0 : static_cast<int>(std::ceil(1.6 * fs)));
    if (strip > opts.width / 2) throw InputError("render: image too narrow for a colour bar");
  }
  const int grid_x0 = row_band, grid_y0 = title_band + column_band;
  const int grid_width = opts.width - strip - row_band;
  const int grid_height = opts.height - grid_y0;
  if (grid_width < 1 || grid_height < 1) throw InputError("render: image too small for its labels");
  const int ss = opts.supersample;
  Frame frame{grid_width * ss, grid_height * ss, {}, {}};
  frame.color.assign(static_cast<size_t>(frame.width) * frame.height * 3, 0.0f);
  frame.depth.assign(static_cast<size_t>(frame.width) * frame.height,
                     -std::numeric_limits<double>::infinity());

  // Camera-space vertices and their extents; one common scale for every cell.
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>> cam(n);
  std::vector<Eigen::Vector3d> lo(n), hi(n);
  double max_w = 0, max_h = 0;
  for (int k = 0; k < n; ++k) {
    cam[k] = meshes[k].V * R.transpose();
    lo[k] = cam[k].colwise().minCoeff().transpose();
    hi[k] = cam[k].colwise().maxCoeff().transpose();
    max_w = std::max(max_w, hi[k].x() - lo[k].x());
    max_h = std::max(max_h, hi[k].y() - lo[k].y());
  }
  if (opts.shared_frame) {
    Eigen::Vector3d all_lo = lo[0], all_hi = hi[0];
    for (int k = 1; k < n; ++k) {
      all_lo = all_lo.cwiseMin(lo[k]);
      all_hi = all_hi.cwiseMax(hi[k]);
    }
    for (int k = 0; k < n; ++k) lo[k] = all_lo, hi[k] = all_hi;
    max_w = all_hi.x() - all_lo.x();
    max_h = all_hi.y() - all_lo.y();
  }
  const double cell_w = static_cast<double>(frame.width) / cols;
  const double cell_h = static_cast<double>(frame.height) / rows;
  const double fill = 1.0 - 2.0 * opts.margin;
  double scale = std::numeric_limits<double>::infinity();
  if (max_w > 0) scale = std::min(scale, fill * cell_w / max_w);
  if (max_h > 0) scale = std::min(scale, fill * cell_h / max_h);
  if (!std::isfinite(scale)) scale = 1.0;  // every mesh is a single point

  const Eigen::Vector3d light = Eigen::Vector3d(-0.35, 0.45, 1.0).normalized();

#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 0; k < n; ++k) {
    const Mesh& mesh = meshes[k];
    const int cx = k % cols, cy = k / cols;
    const double left = cx * cell_w, top = cy * cell_h;
    const double mid_x = left + 0.5 * cell_w;
    Placed p;
    p.S.resize(mesh.V.rows(), 3);
    const double xc = 0.5 * (lo[k].x() + hi[k].x());
    const double floor_y = top + 0.5 * cell_h + 0.5 * max_h * scale;
    const double yc = 0.5 * (lo[k].y() + hi[k].y());
    for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
      p.S(i, 0) = mid_x + (cam[k](i, 0) - xc) * scale;
      p.S(i, 1) = opts.align_bottom ? floor_y - (cam[k](i, 1) - lo[k].y()) * scale
                                    : top + 0.5 * cell_h - (cam[k](i, 1) - yc) * scale;
      p.S(i, 2) = cam[k](i, 2);
    }
    // Area-weighted normals in camera space (cross products are twice the face areas).
    p.FN.resize(mesh.F.rows(), 3);
    p.N = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>::Zero(mesh.V.rows(), 3);
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      const Eigen::Vector3d a = cam[k].row(mesh.F(f, 0)), b = cam[k].row(mesh.F(f, 1)),
                            c = cam[k].row(mesh.F(f, 2));
      const Eigen::Vector3d w = (b - a).cross(c - a);
      for (int j = 0; j < 3; ++j) p.N.row(mesh.F(f, j)) += w.transpose();
      const double len = w.norm();
      p.FN.row(f) = len > 0 ? Eigen::Vector3d(w / len).transpose() : Eigen::RowVector3d(0, 0, 1);
    }
    for (Eigen::Index i = 0; i < p.N.rows(); ++i) {
      const double len = p.N.row(i).norm();
      if (len > 0) p.N.row(i) /= len;
    }
    const VertexColors* vc = (!colors.empty() && colors[k].rows() > 0) ? &colors[k] : nullptr;
    // Clip to the cell so cells never overlap (and parallel meshes write disjoint samples).
    const int x0 = static_cast<int>(std::lround(left));
    const int x1 = static_cast<int>(std::lround(left + cell_w));
    const int y0 = static_cast<int>(std::lround(top));
    const int y1 = static_cast<int>(std::lround(top + cell_h));
    rasterise(mesh, p, vc, opts, light, x0, y0, x1, y1, frame);
  }

  // Box-filter the s x s samples of each pixel; empty samples show the background.
  Image img(opts.width, opts.height, opts.background[0], opts.background[1], opts.background[2]);
  const double inv = 1.0 / (ss * ss);
  for (int y = 0; y < grid_height; ++y)
    for (int x = 0; x < grid_width; ++x) {
      double acc[3] = {0, 0, 0};
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i) {
          const size_t s = static_cast<size_t>(y * ss + j) * frame.width + (x * ss + i);
          const bool hit = frame.depth[s] > -std::numeric_limits<double>::infinity();
          for (int c = 0; c < 3; ++c)
            acc[c] += hit ? static_cast<double>(frame.color[3 * s + c]) : opts.background[c];
        }
      unsigned char* px = img.pixel(grid_x0 + x, grid_y0 + y);
      for (int c = 0; c < 3; ++c)
        px[c] = static_cast<unsigned char>(std::clamp(std::lround(acc[c] * inv), 0L, 255L));
    }
  // The bar from 10 % to 90 % of the grid's height, top = high end.
  const int bar_x = grid_x0 + grid_width + pad;
  const int bar_top = grid_y0 + grid_height / 10, bar_bottom = grid_y0 + grid_height - grid_height / 10;
  if (opts.colorbar) {
    const int bar_rows = std::max(1, bar_bottom - bar_top);
    Eigen::VectorXd t(bar_rows);
    for (int r = 0; r < bar_rows; ++r) {
      const double u = static_cast<double>(r) / std::max(1, bar_rows - 1);  // 0 top .. 1 bottom
      t[r] = u < 0.5 ? bar_hi + (middle - bar_hi) * 2 * u : middle + (bar_lo - middle) * (2 * u - 1);
    }
    const VertexColors bar =
        colormap(t, opts.colorbar_range[0], opts.colorbar_range[1], opts.colorbar_colormap);
    for (int r = 0; r < bar_rows; ++r)
      for (int x = bar_x; x < bar_x + bar_w && x < opts.width; ++x) {
        unsigned char* p = img.pixel(x, bar_top + r);
        for (int c = 0; c < 3; ++c) p[c] = bar(r, c);
      }
  }
  const bool words = !opts.title.empty() || any_text(opts.column_labels) || any_text(opts.row_labels) ||
                     any_text(opts.cell_labels) || opts.colorbar;
  if (!words) return img;
  TextCanvas canvas(img);
  const double cw = static_cast<double>(grid_width) / cols, ch = static_cast<double>(grid_height) / rows;
  if (!opts.title.empty()) {
    TextStyle style = title_style;  // shrunk to the image's width
    const double w = render_detail::text_width(opts.title, style);
    if (w > 0.98 * opts.width) style.size *= 0.98 * opts.width / w;
    canvas.centred(opts.title, 0.5 * opts.width, 0.5 * title_band, style);
  }
  for (size_t c = 0; c < opts.column_labels.size(); ++c) {
    TextStyle style = band_style;  // shrunk to the column's width
    const double w = render_detail::text_width(opts.column_labels[c], style);
    if (w > 0.95 * cw) style.size *= 0.95 * cw / w;
    canvas.centred(opts.column_labels[c], grid_x0 + (c + 0.5) * cw, title_band + 0.5 * column_band, style);
  }

  for (size_t r = 0; r < opts.row_labels.size(); ++r) {
    TextStyle style = row_style;  // shrunk to the row's height
    const double w = render_detail::text_width(opts.row_labels[r], style);
    if (w > 0.95 * ch) style.size *= 0.95 * ch / w;
    canvas.centred(opts.row_labels[r], 0.5 * row_band, grid_y0 + (r + 0.5) * ch, style);
  }
  for (size_t k = 0; k < opts.cell_labels.size() && k < meshes.size(); ++k) {
    if (opts.cell_labels[k].empty()) continue;
    const int cx = static_cast<int>(k) % cols, cy = static_cast<int>(k) / cols;
    // At most 0.8 fs tall and as wide as the cell less its margins.
    TextStyle cell{std::min(0.8 * fs, ch / 8), false, false};
    const double w = render_detail::text_width(opts.cell_labels[k], cell);
    if (w > 0.94 * cw) cell.size *= 0.94 * cw / w;
    canvas.text(opts.cell_labels[k], grid_x0 + cx * cw + 0.03 * cw, grid_y0 + cy * ch + 1.1 * cell.size, cell,
                Anchor::Start);
  }
  if (opts.colorbar) {
    const double text_x = bar_x + bar_w + pad;
    const double drop = 0.35 * fs;  // half a digit's height: numbers centred on their level
    canvas.text(labels[0], text_x, bar_top + drop, band_style, Anchor::Start);
    canvas.text(labels[1], text_x, 0.5 * (bar_top + bar_bottom) + drop, band_style, Anchor::Start);
    canvas.text(labels[2], text_x, bar_bottom - 1 + drop, band_style, Anchor::Start);
    if (!opts.colorbar_label.empty()) {
      TextStyle along{fs, false, true};
      const double room = 0.98 * (opts.height - grid_y0);
      const double w = render_detail::text_width(opts.colorbar_label, along);
      if (w > room) along.size *= room / w;
      canvas.centred(opts.colorbar_label, text_x + numbers_w + pad + 0.8 * fs, 0.5 * (bar_top + bar_bottom), along);
    }
  }
  canvas.finish();
  return img;
}

}  // namespace baresa
