#include <algorithm>
#include <baresa/eval/line_chart.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace baresa::eval {

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo)) {  // empty or degenerate range: one unit around it
    const double c = std::isfinite(lo) ? lo : 0.0;
    const double h = c == 0.0 ? 1.0 : std::abs(c) * 0.5;
    lo = c - h;
    hi = c + h;
  }
  const double raw = (hi - lo) / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * mag;
  for (double m : {1.0, 2.0, 5.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> t;
  const double first = std::floor(lo / step + 1e-9) * step;
  for (int k = 0;; ++k) {
    const double v = first + k * step;
    t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
    if (v >= hi - 1e-9 * step) break;
  }
  return t;
}

namespace {
void data_range(const LineChart& c, double& xlo, double& xhi, double& ylo, double& yhi) {
  xlo = ylo = std::numeric_limits<double>::infinity();
  xhi = yhi = -xlo;
  for (const auto& s : c.series)
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xlo = std::min(xlo, s.x[i]);
      xhi = std::max(xhi, s.x[i]);
      ylo = std::min(ylo, s.y[i]);
      yhi = std::max(yhi, s.y[i]);
    }
  if (!std::isfinite(xlo)) xlo = 0, xhi = 1, ylo = 0, yhi = 1;
  if (c.y_from_zero) ylo = std::min(ylo, 0.0);
}

std::string escape(const std::string& s) {
  std::string o;
  for (char ch : s) {
    if (ch == '<') o += "&lt;";
    else if (ch == '>') o += "&gt;";
    else if (ch == '&') o += "&amp;";
    else if (ch == '"') o += "&quot;";
    else o += ch;
  }
  return o;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                         "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
}  // namespace

ChartFrame chart_frame(const LineChart& c) {
  double xlo, xhi, ylo, yhi;
  data_range(c, xlo, xhi, ylo, yhi);
  const auto xt = nice_ticks(xlo, xhi), yt = nice_ticks(ylo, yhi);
  ChartFrame f;
  f.left = 70;
  f.right = c.width - 170;  // legend on the right
  f.top = 40;
  f.bottom = c.height - 50;
  f.x0 = xt.front();
  f.x1 = xt.back();
  f.y0 = yt.front();
  f.y1 = yt.back();
  return f;
}

std::string line_chart_svg(const LineChart& c) {
  double xlo, xhi, ylo, yhi;
  data_range(c, xlo, xhi, ylo, yhi);
  const auto xt = nice_ticks(xlo, xhi), yt = nice_ticks(ylo, yhi);
  const ChartFrame f = chart_frame(c);
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << c.width << "\" height=\""
    << c.height << "\" viewBox=\"0 0 " << c.width << " " << c.height
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << c.width / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">"
    << escape(c.title) << "</text>\n";
  for (double t : yt)
    o << "<line x1=\"" << f.left << "\" x2=\"" << f.right << "\" y1=\"" << f.py(t) << "\" y2=\""
      << f.py(t) << "\" stroke=\"#ddd\"/>\n<text x=\"" << f.left - 6 << "\" y=\"" << f.py(t) + 4
      << "\" text-anchor=\"end\">" << number(t) << "</text>\n";
  for (double t : xt)
    o << "<line x1=\"" << f.px(t) << "\" x2=\"" << f.px(t) << "\" y1=\"" << f.bottom
      << "\" y2=\"" << f.bottom + 5 << "\" stroke=\"black\"/>\n<text x=\"" << f.px(t) << "\" y=\""
      << f.bottom + 18 << "\" text-anchor=\"middle\">" << number(t) << "</text>\n";
  o << "<rect x=\"" << f.left << "\" y=\"" << f.top << "\" width=\"" << f.right - f.left
    << "\" height=\"" << f.bottom - f.top << "\" fill=\"none\" stroke=\"black\"/>\n"
    << "<text x=\"" << (f.left + f.right) / 2 << "\" y=\"" << c.height - 12
    << "\" text-anchor=\"middle\">" << escape(c.x_label) << "</text>\n"
    << "<text transform=\"translate(16," << (f.top + f.bottom) / 2
    << ") rotate(-90)\" text-anchor=\"middle\">" << escape(c.y_label) << "</text>\n";
  for (size_t s = 0; s < c.series.size(); ++s) {
    const auto& ser = c.series[s];
    const char* col = kColors[s % 10];
    std::ostringstream pts;
    int count = 0;
    for (size_t i = 0; i < std::min(ser.x.size(), ser.y.size()); ++i) {
      if (!std::isfinite(ser.x[i]) || !std::isfinite(ser.y[i])) continue;
      pts << (count++ ? " " : "") << f.px(ser.x[i]) << "," << f.py(ser.y[i]);
      o << "<circle cx=\"" << f.px(ser.x[i]) << "\" cy=\"" << f.py(ser.y[i])
        << "\" r=\"3\" fill=\"" << col << "\"/>\n";
    }
    o << "<polyline class=\"series\" fill=\"none\" stroke=\"" << col
      << "\" stroke-width=\"2\" points=\"" << pts.str() << "\"/>\n";
    const double ly = f.top + 10 + 18 * static_cast<double>(s);
    o << "<line x1=\"" << f.right + 12 << "\" x2=\"" << f.right + 32 << "\" y1=\"" << ly
      << "\" y2=\"" << ly << "\" stroke=\"" << col << "\" stroke-width=\"2\"/>\n<text x=\""
      << f.right + 38 << "\" y=\"" << ly + 4 << "\">" << escape(ser.name) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace baresa::eval
