#pragma once
// Pieces of the report page shared by its sections: HTML escaping, number formatting, the
// curve plot, and the identification section (report_identification.cpp).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace tasknet::runtime {

std::string esc(const std::string& s);
std::string fmt(double v, int digits = 3);

// Probabilities over time: one polyline per curve on [0, times[shown − 1]], ticks on both axes,
// a legend below.
struct Curve {
  const nlohmann::json* values;
  const char* css_class;
  const char* colour;
  std::string label;
  bool step = false;  // a measured share: flat between the grid's times
};
std::string curves_svg(const nlohmann::json& times, std::size_t shown,
                       const std::vector<Curve>& curves, const std::string& aria, int w, int h);

// An experiment of two points: per measure, the measured difference of the second from the first
// with a 99 % interval, against the predicted difference (empty for any other number of points).
std::string differences_markdown(const nlohmann::json& results);
std::string differences_html(const nlohmann::json& results);

// The identification section of a results file written by tasknet identify.
std::string identification_section(const nlohmann::json& identification);

}  // namespace tasknet::runtime
