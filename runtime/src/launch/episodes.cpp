#include "launch/episodes.hpp"

#include <fstream>

namespace tasknet::runtime {

std::vector<nlohmann::json> read_json_lines(const std::string& file) {
  std::vector<nlohmann::json> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] != '{') continue;
    try {
      out.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception&) {
      // a line still being written
    }
  }
  return out;
}

std::vector<double> measured_curve(const std::vector<nlohmann::json>& episodes,
                                   const std::vector<double>& times) {
  std::vector<double> ends;
  for (const nlohmann::json& e : episodes)
    if (e.value("end", "") == "end") ends.push_back(e.value("time", 0.0));
  std::vector<double> curve;
  curve.reserve(times.size());
  for (double t : times) {
    std::size_t k = 0;
    for (double v : ends) k += v <= t;
    curve.push_back(
        episodes.empty() ? 0 : static_cast<double>(k) / static_cast<double>(episodes.size()));
  }
  return curve;
}

}  // namespace tasknet::runtime
