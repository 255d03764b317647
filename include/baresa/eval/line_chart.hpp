#pragma once
// Line charts as standalone SVG (no dependencies): axes with "nice" ticks (1, 2, 5 x 10^k),
// one polyline with point markers per series, a legend. Used for the evaluation figures
// (error against time along interpolated and extrapolated paths).
#include <string>
#include <vector>

namespace baresa::eval {

struct ChartSeries {
  std::string name;
  std::vector<double> x, y;  // same length; non-finite points are skipped
};

struct LineChart {
  std::string title, x_label, y_label;
  std::vector<ChartSeries> series;
  int width = 640, height = 400;
  bool y_from_zero = true;  // the y axis starts at 0 (errors), else at the data minimum
};

// Tick positions covering [lo, hi] with about `target` steps of 1, 2 or 5 x 10^k.
std::vector<double> nice_ticks(double lo, double hi, int target = 5);

// The chart's plot area and data window, exposed so tests can map data to pixels.
struct ChartFrame {
  double left, right, top, bottom;  // plot area in pixels
  double x0, x1, y0, y1;            // data window (the first and last ticks)
  double px(double x) const { return left + (x - x0) / (x1 - x0) * (right - left); }
  double py(double y) const { return bottom - (y - y0) / (y1 - y0) * (bottom - top); }
};
ChartFrame chart_frame(const LineChart& chart);

std::string line_chart_svg(const LineChart& chart);

}  // namespace baresa::eval
