#include "render/text_canvas.hpp"

#include <cairo.h>

#include <algorithm>
#include <baresa/core/error.hpp>
#include <cmath>

namespace baresa::render_detail {

namespace {

constexpr const char* kFamily = "DejaVu Sans";

void set_font(cairo_t* cr, const TextStyle& style) {
  cairo_select_font_face(cr, kFamily, CAIRO_FONT_SLANT_NORMAL,
                         style.bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, style.size);
}

// Owns a Cairo context and its surface.
struct Context {
  cairo_surface_t* surface = nullptr;
  cairo_t* cr = nullptr;
  Context(cairo_format_t format, int w, int h) {
    surface = cairo_image_surface_create(format, w, h);
    cr = cairo_create(surface);
    if (cairo_status(cr) != CAIRO_STATUS_SUCCESS)
      throw Error(std::string("render: Cairo cannot create a surface: ") + cairo_status_to_string(cairo_status(cr)));
  }
  ~Context() {
    cairo_destroy(cr);
    cairo_surface_destroy(surface);
  }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
};

}  // namespace

double text_width(const std::string& text, const TextStyle& style) {
  if (text.empty()) return 0.0;
  Context c(CAIRO_FORMAT_A8, 1, 1);
  set_font(c.cr, style);
  cairo_text_extents_t e;
  cairo_text_extents(c.cr, text.c_str(), &e);
  return e.x_advance;
}

struct TextCanvas::State {
  Context context;
  bool finished = false;
  State(int w, int h) : context(CAIRO_FORMAT_RGB24, w, h) {}
};

TextCanvas::TextCanvas(Image& img) : img_(img), state_(std::make_unique<State>(img.width, img.height)) {
  cairo_surface_t* s = state_->context.surface;
  cairo_surface_flush(s);
  unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  for (int y = 0; y < img.height; ++y) {
    auto* row = reinterpret_cast<uint32_t*>(data + static_cast<size_t>(y) * stride);
    for (int x = 0; x < img.width; ++x) {
      const unsigned char* p = img.pixel(x, y);
      row[x] = (uint32_t(p[0]) << 16) | (uint32_t(p[1]) << 8) | uint32_t(p[2]);  // xRGB, native order
    }
  }
  cairo_surface_mark_dirty(s);
  cairo_set_source_rgb(state_->context.cr, 0, 0, 0);
}

TextCanvas::~TextCanvas() { finish(); }

void TextCanvas::text(const std::string& text, double x, double y, const TextStyle& style, Anchor anchor) {
  if (text.empty()) return;
  cairo_t* cr = state_->context.cr;
  set_font(cr, style);
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  const double shift = anchor == Anchor::Start ? 0.0 : anchor == Anchor::Middle ? 0.5 * e.x_advance : e.x_advance;
  cairo_save(cr);
  cairo_translate(cr, x, y);
  if (style.vertical) cairo_rotate(cr, -M_PI / 2);
  cairo_move_to(cr, -shift, 0);
  cairo_show_text(cr, text.c_str());
  cairo_restore(cr);
}

void TextCanvas::centred(const std::string& text, double x, double y, const TextStyle& style) {
  if (text.empty()) return;
  cairo_t* cr = state_->context.cr;
  set_font(cr, style);
  cairo_font_extents_t f;
  cairo_font_extents(cr, &f);
  // The baseline sits half the ascent-minus-descent below the centre, so capitals and
  // lower-case letters look centred.
  const double drop = 0.5 * (f.ascent - f.descent);
  if (style.vertical)
    this->text(text, x + drop, y, style, Anchor::Middle);
  else
    this->text(text, x, y + drop, style, Anchor::Middle);
}

void TextCanvas::finish() {
  if (state_->finished) return;
  state_->finished = true;
  cairo_surface_t* s = state_->context.surface;
  cairo_surface_flush(s);
  const unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  for (int y = 0; y < img_.height; ++y) {
    const auto* row = reinterpret_cast<const uint32_t*>(data + static_cast<size_t>(y) * stride);
    for (int x = 0; x < img_.width; ++x) {
      unsigned char* p = img_.pixel(x, y);
      p[0] = static_cast<unsigned char>((row[x] >> 16) & 255);
      p[1] = static_cast<unsigned char>((row[x] >> 8) & 255);
      p[2] = static_cast<unsigned char>(row[x] & 255);
    }
  }
}

}  // namespace baresa::render_detail
