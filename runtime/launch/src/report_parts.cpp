// Pieces of the report page shared by its sections (report.cpp, report_identification.cpp).
#include "report_parts.hpp"

#include <cstdio>
#include <sstream>

namespace tasknet::runtime {

using nlohmann::json;

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string fmt(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// Probabilities over time: one polyline per curve on [0, times[shown − 1]], ticks on both axes,
// a legend below.
std::string curves_svg(const json& times, std::size_t shown, const std::vector<Curve>& curves,
                       const std::string& aria, int w, int h) {
  if (shown < 2 || times.size() < shown) return "";
  const int left = 50, right = 15, top = 15, bottom = 46;
  const double pw = w - left - right, ph = h - top - bottom;
  const double tmax = std::max(1e-9, times[shown - 1].get<double>());
  auto X = [&](double v) { return left + pw * v / tmax; };
  auto Y = [&](double v) { return top + ph * (1 - v); };
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h
    << "' role='img' aria-label='" << esc(aria) << "'>";
  s << "<rect x='" << left << "' y='" << top << "' width='" << pw << "' height='" << ph
    << "' fill='#fafafa' stroke='#ccc'/>";
  for (int i = 0; i <= 4; ++i)
    s << "<text class='tick' x='" << left - 6 << "' y='" << Y(i / 4.0) + 4
      << "' font-size='10' text-anchor='end'>" << fmt(i / 4.0, 2) << "</text>";
  // Time ticks at a round step.
  double step = 1;
  for (double c : {0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0})
    if (tmax / c <= 8) {
      step = c;
      break;
    }
  for (double t = 0; t <= tmax + 1e-9; t += step)
    s << "<line x1='" << X(t) << "' x2='" << X(t) << "' y1='" << top + ph << "' y2='"
      << top + ph + 4 << "' stroke='#888'/><text class='tick' x='" << X(t) << "' y='"
      << top + ph + 15 << "' font-size='10' text-anchor='middle'>" << fmt(t, step < 1 ? 1 : 0)
      << "</text>";
  s << "<text x='" << left + pw << "' y='" << top + ph + 28
    << "' font-size='10' text-anchor='end'>simulated seconds</text>";
  int legend_x = left + 6;
  for (const Curve& c : curves) {
    if (!c.values || c.values->empty()) continue;
    const json& v = *c.values;
    s << "<polyline class='" << c.css_class << "' fill='none' stroke='" << c.colour
      << "' stroke-width='2' points='";
    for (std::size_t i = 0; i < shown && i < v.size(); ++i) {
      if (c.step && i > 0) s << X(times[i]) << "," << Y(v[i - 1]) << " ";
      s << X(times[i]) << "," << Y(v[i]) << " ";
    }
    s << "'/><text x='" << legend_x << "' y='" << h - 6 << "' font-size='11' fill='" << c.colour
      << "'>" << esc(c.label) << "</text>";
    legend_x += 7 * static_cast<int>(c.label.size()) + 16;
  }
  s << "</svg>";
  return s.str();
}

}  // namespace tasknet::runtime
