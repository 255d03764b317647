#pragma once
// Text on an Image, drawn by Cairo with the DejaVu Sans font (fontconfig finds it; Debian
// fonts-dejavu-core): anti-aliased, any Unicode text the font covers. Internal to the renderer.
#include <baresa/render/image.hpp>
#include <cstdint>
#include <memory>
#include <string>

namespace baresa::render_detail {

enum class Anchor { Start, Middle, End };  // where (x, y) sits along the text's direction

struct TextStyle {
  double size = 14;    // font size in pixels (the em square)
  bool bold = false;
  bool vertical = false;  // rotated a quarter turn anticlockwise (reads bottom to top)
};

// The advance width of `text` in pixels (0 for "").
double text_width(const std::string& text, const TextStyle& style);

// Draws on an image: the image's pixels are copied into a Cairo surface when constructed and
// back by finish() (or the destructor), so everything drawn in between lands on the image.
class TextCanvas {
 public:
  explicit TextCanvas(Image& img);
  ~TextCanvas();
  TextCanvas(const TextCanvas&) = delete;
  TextCanvas& operator=(const TextCanvas&) = delete;

  // Black text whose baseline passes through (x, y) (for vertical text: whose baseline is the
  // vertical line x), anchored along its direction by `anchor` at x (vertical: at y).
  void text(const std::string& text, double x, double y, const TextStyle& style, Anchor anchor);
  // A text centred (both ways) on (x, y).
  void centred(const std::string& text, double x, double y, const TextStyle& style);
  void finish();

 private:
  struct State;
  Image& img_;
  std::unique_ptr<State> state_;
};

}  // namespace baresa::render_detail
