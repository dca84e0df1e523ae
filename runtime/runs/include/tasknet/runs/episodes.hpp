#pragma once
// What a launch leaves behind, read back: JSON Lines files (traces, the world's one line per
// episode) and the measured share of episodes that reached their end condition by each time.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace tasknet::runtime {

// The JSON object lines of a file; a line still being written or not an object is skipped.
std::vector<nlohmann::json> read_json_lines(const std::string& file);

// Whether a world episode line is an aborted episode (a robot was lost in it): it has no outcome.
bool is_aborted(const nlohmann::json& episode);

// A point's `aborted_reasons` as one phrase, "R1 lost 3, R2 lost 2" (empty without any).
std::string aborted_reasons_text(const nlohmann::json& point);

// The world's episode lines of the episodes that finished (aborted ones left out).
std::vector<nlohmann::json> finished_episodes(const std::filesystem::path& world_out);

// The name of the trace (and log) of a robot's process: ROBOT for the first, ROBOT.restart-K for
// the one started at its K-th restart.
std::string robot_process_stem(const std::string& robot, int restart);

// A robot's traces in a run's traces/ directory: ROBOT.jsonl, then the trace of each restart
// (ROBOT.restart-K.jsonl) in the order of K. Only the files that exist.
std::vector<std::filesystem::path> robot_trace_files(const std::filesystem::path& traces,
                                                     const std::string& robot);

// For each time, the share of the world's episode lines that ended by their end condition
// (`"end": "end"`) at or before it.
std::vector<double> measured_curve(const std::vector<nlohmann::json>& episodes,
                                   const std::vector<double>& times);

}  // namespace tasknet::runtime
