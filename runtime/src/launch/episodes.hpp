#pragma once
// What a launch leaves behind, read back: JSON Lines files (traces, the world's one line per
// episode) and the measured share of episodes that reached their end condition by each time.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace tasknet::runtime {

// The JSON object lines of a file; a line still being written or not an object is skipped.
std::vector<nlohmann::json> read_json_lines(const std::string& file);

// For each time, the share of the world's episode lines that ended by their end condition
// (`"end": "end"`) at or before it.
std::vector<double> measured_curve(const std::vector<nlohmann::json>& episodes,
                                   const std::vector<double>& times);

}  // namespace tasknet::runtime
