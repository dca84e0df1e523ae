#include "tasknet/runs/episodes.hpp"

#include <fstream>

#include "tasknet/analysis/file_io.hpp"

namespace tasknet::runtime {

std::vector<nlohmann::json> read_json_lines(const std::string& file) {
  std::vector<nlohmann::json> out;
  analysis::require_regular_file(file);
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

bool is_aborted(const nlohmann::json& episode) {
  return episode.value("end", "") == "aborted";
}

std::string aborted_reasons_text(const nlohmann::json& point) {
  std::string out;
  if (!point.contains("aborted_reasons") || !point["aborted_reasons"].is_object()) return out;
  for (const auto& [why, n] : point["aborted_reasons"].items())
    out += (out.empty() ? "" : ", ") + why + " " + n.dump();
  return out;
}

std::vector<nlohmann::json> finished_episodes(const std::filesystem::path& world_out) {
  std::vector<nlohmann::json> out;
  for (nlohmann::json& e : read_json_lines(world_out.string()))
    if (!is_aborted(e)) out.push_back(std::move(e));
  return out;
}

std::string robot_process_stem(const std::string& robot, int restart) {
  return restart == 0 ? robot : robot + ".restart-" + std::to_string(restart);
}

std::vector<std::filesystem::path> robot_trace_files(const std::filesystem::path& traces,
                                                     const std::string& robot) {
  std::vector<std::filesystem::path> files;
  if (std::filesystem::exists(traces / (robot + ".jsonl")))
    files.push_back(traces / (robot + ".jsonl"));
  // Restarts are numbered from 1 without gaps: the launcher names them as it starts them.
  for (int k = 1;; ++k) {
    const auto file = traces / (robot_process_stem(robot, k) + ".jsonl");
    if (!std::filesystem::exists(file)) break;
    files.push_back(file);
  }
  return files;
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
