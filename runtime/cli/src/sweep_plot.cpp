#include "sweep_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "tasknet/core/text.hpp"

namespace tasknet::runtime::cli {
namespace {

constexpr int kWidth = 680, kPanelHeight = 230;
constexpr int kLeft = 80, kRight = 24, kTop = 34, kBottom = 46;

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else if (c == '\'')
      o += "&#39;";
    else
      o += c;
  }
  return o;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", std::fabs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

// Round ticks covering [lo, hi]: a step of 1, 2 or 5 times a power of ten, about five of them.
struct Axis {
  double lo = 0, hi = 1, step = 0.25;
};
Axis nice_axis(double lo, double hi) {
  if (!(hi > lo)) {
    const double pad = lo == 0 ? 0.5 : std::fabs(lo) * 0.1;
    lo -= pad;
    hi += pad;
  }
  const double raw = (hi - lo) / 5;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * power;
  for (double m : {1.0, 2.0, 5.0})
    if (raw <= m * power) {
      step = m * power;
      break;
    }
  return {std::floor(lo / step + 1e-9) * step, std::ceil(hi / step - 1e-9) * step, step};
}

// Where each swept value sits across: to scale when every value is a number, else evenly.
struct Across {
  std::vector<double> position;  // in [0, 1]
  std::vector<std::pair<double, std::string>> ticks;
};
Across across(const std::vector<std::string>& values) {
  Across a;
  std::vector<double> numbers;
  for (const std::string& v : values)
    if (const auto d = tasknet::parse_double(v)) numbers.push_back(*d);
  if (numbers.size() == values.size() && values.size() > 1) {
    const auto [lo, hi] = std::minmax_element(numbers.begin(), numbers.end());
    const Axis axis = nice_axis(*lo, *hi);
    for (double v : numbers) a.position.push_back((v - axis.lo) / (axis.hi - axis.lo));
    for (double t = axis.lo; t <= axis.hi + axis.step / 2; t += axis.step)
      a.ticks.push_back({(t - axis.lo) / (axis.hi - axis.lo), number(t)});
    return a;
  }
  const std::size_t n = values.size();
  const std::size_t every = std::max<std::size_t>(1, (n + 11) / 12);  // at most 12 labels
  for (std::size_t i = 0; i < n; ++i) {
    a.position.push_back(n == 1 ? 0.5 : (i + 0.5) / n);
    if (i % every == 0) a.ticks.push_back({a.position.back(), values[i]});
  }
  return a;
}

void panel(std::ostringstream& s, const SweepPlot& plot, const Across& x, std::size_t column,
           int top) {
  const double pw = kWidth - kLeft - kRight, ph = kPanelHeight - kTop - kBottom;
  const int y0 = top + kTop;
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (const auto& row : plot.cells)
    if (row[column]) lo = std::min(lo, *row[column]), hi = std::max(hi, *row[column]);
  s << "<g class='panel' data-column='" << esc(plot.columns[column]) << "'>";
  s << "<text class='title' x='" << kLeft << "' y='" << top + 20 << "' font-size='13'>"
    << esc(plot.columns[column]) << "</text>";
  s << "<rect x='" << kLeft << "' y='" << y0 << "' width='" << pw << "' height='" << ph
    << "' fill='#fafafa' stroke='#ccc'/>";
  auto X = [&](double p) { return kLeft + pw * p; };
  for (const auto& [p, label] : x.ticks)
    s << "<line x1='" << X(p) << "' x2='" << X(p) << "' y1='" << y0 + ph << "' y2='" << y0 + ph + 4
      << "' stroke='#888'/><text class='tick' x='" << X(p) << "' y='" << y0 + ph + 16
      << "' font-size='10' text-anchor='middle'>" << esc(label) << "</text>";
  s << "<text class='axis' x='" << kLeft + pw << "' y='" << y0 + ph + 32
    << "' font-size='11' text-anchor='end'>" << esc(plot.key) << "</text>";
  if (lo > hi) {
    s << "<text class='empty' x='" << kLeft + pw / 2 << "' y='" << y0 + ph / 2
      << "' font-size='12' text-anchor='middle'>no finite value</text></g>";
    return;
  }
  const Axis y = nice_axis(lo, hi);
  auto Y = [&](double v) { return y0 + ph * (1 - (v - y.lo) / (y.hi - y.lo)); };
  for (double t = y.lo; t <= y.hi + y.step / 2; t += y.step)
    s << "<text class='tick' x='" << kLeft - 6 << "' y='" << Y(t) + 4
      << "' font-size='10' text-anchor='end'>" << number(t) << "</text>";
  // A line through consecutive finite values; a missing value breaks it.
  std::string points;
  auto flush = [&] {
    if (!points.empty())
      s << "<polyline fill='none' stroke='#1f77b4' stroke-width='2' points='" << points << "'/>";
    points.clear();
  };
  for (std::size_t i = 0; i < plot.cells.size(); ++i) {
    if (!plot.cells[i][column]) {
      flush();
      continue;
    }
    points += number(X(x.position[i])) + "," + number(Y(*plot.cells[i][column])) + " ";
  }
  flush();
  for (std::size_t i = 0; i < plot.cells.size(); ++i)
    if (const auto& v = plot.cells[i][column])
      s << "<circle class='point' cx='" << number(X(x.position[i])) << "' cy='" << number(Y(*v))
        << "' r='3' fill='#1f77b4' data-value='" << number(*v) << "'><title>"
        << esc(plot.key + "=" + plot.values[i]) << ": " << number(*v) << "</title></circle>";
  s << "</g>";
}

}  // namespace

std::string sweep_svg(const SweepPlot& plot) {
  const Across x = across(plot.values);
  const int height = static_cast<int>(plot.columns.size()) * kPanelHeight + 10;
  std::ostringstream s;
  s << "<?xml version='1.0' encoding='UTF-8'?>\n<svg xmlns='http://www.w3.org/2000/svg' width='"
    << kWidth << "' height='" << height << "' font-family='sans-serif' role='img' aria-label='"
    << esc("analysis over " + plot.key) << "'>\n";
  for (std::size_t c = 0; c < plot.columns.size(); ++c) {
    panel(s, plot, x, c, static_cast<int>(c) * kPanelHeight);
    s << "\n";
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace tasknet::runtime::cli
