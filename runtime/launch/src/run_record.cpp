#include "run_record.hpp"

#include <unistd.h>

#include <climits>
#include <string>

#include "tasknet/analysis/file_io.hpp"

namespace tasknet::runtime {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr const char* kPlacementKeys[] = {"domain", "team", "netns"};

std::string host_name() {
  char name[HOST_NAME_MAX + 1] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "";
  return name;
}
}  // namespace

json placement_free(json config) {
  if (config.is_object())
    for (const char* key : kPlacementKeys) config.erase(key);
  return config;
}

void write_run_record(const fs::path& dir, const json& config, double seconds) {
  json record = {{"format", "tasknet-run/1"}, {"host", host_name()}, {"seconds", seconds}};
  for (const char* key : kPlacementKeys)
    if (config.contains(key)) record[key] = config[key];
  analysis::write_file_atomically((dir / "run.json").string(), record.dump(2) + "\n");
}

std::optional<double> recorded_seconds(const fs::path& dir) {
  try {
    const json record = json::parse(analysis::read_text_file((dir / "run.json").string()));
    if (record.is_object() && record.contains("seconds") && record["seconds"].is_number())
      return record["seconds"].get<double>();
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

}  // namespace tasknet::runtime
