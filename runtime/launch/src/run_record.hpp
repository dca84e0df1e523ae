#pragma once
// Where and how long a run ran, kept apart from what it found: results.json and episodes.csv
// depend only on the configuration and the seed (two runs of one configuration, on one machine
// or on a cluster's nodes, give the same bytes), run.json says which DDS domain and team id the
// run had, on which host, and its wall time.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

namespace tasknet::runtime {

// A launch's config.json without what depends on where it ran (domain, team, simulated hosts):
// the configuration results.json repeats.
nlohmann::json placement_free(nlohmann::json config);

// Writes DIR/run.json: the config's domain and team (and simulated hosts), this host, seconds.
void write_run_record(const std::filesystem::path& dir, const nlohmann::json& config,
                      double seconds);

// The wall time DIR/run.json records, if it can be read.
std::optional<double> recorded_seconds(const std::filesystem::path& dir);

}  // namespace tasknet::runtime
