// A team launch file (format tasknet-launch/1, docs/results-format.md): one YAML file describing
// the team's run — scenario, world, per-robot parameters, faults per link, hosts — read strictly
// into LaunchOptions.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "tasknet/analysis/yaml_input.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/framework/scenario.hpp"
#include "tasknet/launch/launch.hpp"

namespace tasknet::runtime {

namespace fs = std::filesystem;
using tasknet::InputError;
using tasknet::SourceLocation;

namespace {

constexpr const char* kFormat = "tasknet-launch/1";

const std::vector<std::string> kKeys = {"delay",   "episodes",  "faults",    "field",    "format",
                                        "hosts",   "log_level", "loss",      "max_time", "mode",
                                        "monitor", "out",       "restart",   "robots",   "scenario",
                                        "seed",    "set",       "transport", "until",    "world"};

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// One robot's parameters: rates and weights of its models, with or without the robot's name in
// front of the model's ("PassBallToR2.s1" or "R1PassBallToR2.s1"), as scenario overrides.
void read_robot(const std::string& file, const std::string& robot, const YAML::Node& node,
                LaunchFile& out) {
  if (!node.IsMap())
    throw InputError(analysis::location_of(file, node),
                     "robot '" + robot + "' maps 'rates' and 'weights' to MODEL.TRANSITION: value");
  for (const auto& kv : node) {
    const std::string kind = analysis::scalar_string(file, kv.first, "a key");
    const SourceLocation where = analysis::location_of(file, kv.first);
    if (kind != "rates" && kind != "weights")
      throw InputError(where, "unknown key '" + kind + "' for robot '" + robot +
                                  "'; expected one of: rates, weights");
    if (!kv.second.IsMap())
      throw InputError(where,
                       "'" + kind + "' of robot '" + robot + "' maps MODEL.TRANSITION to a number");
    for (const auto& entry : kv.second) {
      std::string key = analysis::scalar_string(file, entry.first, "a key");
      if (key.rfind(robot, 0) != 0) key = robot + key;
      const std::string value =
          analysis::scalar_string(file, entry.second, "the " + kind + " value of '" + key + "'");
      if (!tasknet::parse_double(value))
        throw InputError(
            analysis::location_of(file, entry.second),
            "the " + kind + " value of '" + key + "' must be a number, not '" + value + "'");
      out.options.sets.push_back(kind + "." + key + "=" + value);
      out.robot_sets.emplace_back(out.options.sets.back(),
                                  analysis::location_of(file, entry.first));
    }
  }
}

// faults: {loss, delay, burst, links: {R1-R2: {cut: START:DURATION}}}.
void read_faults(const std::string& file, const YAML::Node& node, LaunchFile& out) {
  if (!node.IsMap())
    throw InputError(analysis::location_of(file, node),
                     "'faults' maps loss, delay, burst and links to their values");
  for (const auto& kv : node) {
    const std::string key = analysis::scalar_string(file, kv.first, "a key");
    const SourceLocation where = analysis::location_of(file, kv.first);
    const std::string what = "'faults." + key + "'";
    out.lines["faults." + key] = where;
    if (key == "loss") {
      const std::string text = analysis::scalar_string(file, kv.second, what);
      const auto p = tasknet::parse_double(text);
      if (!p || !(*p >= 0 && *p <= 1))
        throw InputError(where, what + " must be a probability in [0, 1], not '" + text + "'");
      out.options.faults.loss = *p;
    } else if (key == "delay") {
      out.options.faults.delay = analysis::scalar_string(file, kv.second, what);
    } else if (key == "burst") {
      out.options.faults.burst = analysis::scalar_string(file, kv.second, what);
    } else if (key == "links") {
      if (!kv.second.IsMap())
        throw InputError(where, "'faults.links' maps a link ROBOT-ROBOT to {cut: START:DURATION}");
      for (const auto& link : kv.second) {
        const std::string name = analysis::scalar_string(file, link.first, "a link");
        const SourceLocation at = analysis::location_of(file, link.first);
        if (!link.second.IsMap() || link.second.size() != 1 || !link.second["cut"])
          throw InputError(at, "link '" + name + "' takes {cut: START:DURATION}");
        out.options.faults.partitions.push_back(
            name + "@" + analysis::scalar_string(file, link.second["cut"], "the cut of " + name));
        out.partition_lines.push_back(at);
      }
    } else {
      throw InputError(where, "unknown key '" + key +
                                  "' in 'faults'; expected one of: burst, delay, links, loss");
    }
  }
}

void read_key(const std::string& file, const fs::path& base, const std::string& key,
              const YAML::Node& v, LaunchFile& out) {
  LaunchOptions& o = out.options;
  const SourceLocation where = analysis::location_of(file, v);
  auto scalar = [&] { return analysis::scalar_string(file, v, "'" + key + "'"); };
  auto relative = [&](const std::string& p) {
    return fs::path(p).is_absolute() ? p : (base / p).lexically_normal().string();
  };
  auto number = [&](double low, double high, const char* what) {
    const auto n = tasknet::parse_double(scalar());
    if (!n || !(*n >= low && *n <= high))
      throw InputError(where, "'" + key + "' must be " + what + ", not '" + scalar() + "'");
    return *n;
  };
  if (key == "format") {
    if (scalar() != kFormat)
      throw InputError(where, std::string("expected 'format: ") + kFormat + "'");
  } else if (key == "scenario") {
    o.scenario = relative(scalar());
  } else if (key == "world") {
    o.episode.world = team_options::parse_world(scalar(), where);
  } else if (key == "field") {
    o.episode.field = relative(scalar());
  } else if (key == "episodes") {
    o.episode.episodes = static_cast<int>(number(1, 1000000, "a whole number in 1..1000000"));
    if (o.episode.episodes != number(1, 1000000, ""))
      throw InputError(where, "'episodes' must be whole");
  } else if (key == "seed") {
    const auto seed = tasknet::parse_unsigned(scalar());
    if (!seed)
      throw InputError(where, "'seed' must be a whole number from 0 to 18446744073709551615");
    o.episode.seed = *seed;
  } else if (key == "until") {
    o.episode.until = scalar();
  } else if (key == "max_time") {
    o.episode.max_time = number(1e-9, 1e9, "> 0 simulated seconds");
  } else if (key == "mode") {
    o.episode.mode = team_options::parse_pace(scalar(), where);
  } else if (key == "loss" || key == "delay") {
    throw InputError(where, "'" + key + "' goes under 'faults:' (faults: {" + key + ": ...})");
  } else if (key == "faults") {
    read_faults(file, v, out);
  } else if (key == "hosts") {
    const std::string h = scalar();
    if (h != "local" && h != "namespaces")
      throw InputError(where,
                       "'hosts' must be local (one machine, the default) or namespaces (a "
                       "network namespace per process, needs root)");
    o.netns = h == "namespaces";
  } else if (key == "transport") {
    o.dds.transport = scalar();
  } else if (key == "restart") {
    o.restart = team_options::parse_restart(scalar(), where);
  } else if (key == "set") {
    if (!v.IsSequence()) throw InputError(where, "'set' is a list of KEY=VALUE overrides");
    for (const auto& s : v) o.sets.push_back(analysis::scalar_string(file, s, "a 'set' entry"));
  } else if (key == "robots") {
    if (!v.IsMap()) throw InputError(where, "'robots' maps a robot (R1) to its parameters");
    for (const auto& r : v) {
      const std::string robot = analysis::scalar_string(file, r.first, "a robot");
      out.robots.emplace_back(robot, analysis::location_of(file, r.first));
      read_robot(file, robot, r.second, out);
    }
  } else if (key == "out") {
    o.out = relative(scalar());
  } else if (key == "log_level") {
    out.log_level = scalar();
  } else if (key == "monitor") {
    o.monitor_port = static_cast<int>(number(1, 65535, "a TCP port in 1..65535"));
  } else {
    throw InputError(
        where, "unknown key '" + key + "' in the launch file; expected one of: " + joined(kKeys));
  }
}

}  // namespace

bool is_launch_file(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  return (ext == ".yaml" || ext == ".yml") && analysis::yaml_format_line(path) == kFormat;
}

LaunchFile read_launch_file(const std::string& path) {
  const analysis::YamlDocument doc = analysis::load_yaml_file(path);
  if (!doc.root.IsMap())
    throw InputError({path, 1}, "a launch file is a mapping (docs/results-format.md)");
  LaunchFile out;
  out.file = path;
  const fs::path base = fs::path(path).parent_path();
  std::set<std::string> seen;
  for (const auto& kv : doc.root) {
    const std::string key = analysis::scalar_string(doc.file, kv.first, "a key");
    seen.insert(key);
    out.given.insert(key);
    out.lines[key] = analysis::location_of(doc.file, kv.first);
    read_key(doc.file, base, key, kv.second, out);
  }
  if (!seen.count("format"))
    throw InputError({path, 1}, std::string("the launch file needs 'format: ") + kFormat + "'");
  if (out.options.scenario.empty()) throw InputError({path, 1}, "the launch file needs 'scenario'");
  // Robots must be the scenario's: a misspelt one would otherwise change nothing. A robot's
  // parameter the scenario refuses is said at its line of this file.
  if (!out.robots.empty()) {
    std::vector<std::string> shared;  // the overrides that are no robot's
    for (const std::string& set : out.options.sets)
      if (std::none_of(out.robot_sets.begin(), out.robot_sets.end(),
                       [&](const auto& r) { return r.first == set; }))
        shared.push_back(set);
    const analysis::Scenario s = analysis::load_scenario(out.options.scenario, shared);
    for (const auto& [robot, where] : out.robots)
      if (std::find(s.robots.begin(), s.robots.end(), robot) == s.robots.end())
        throw InputError(
            where, "robot '" + robot + "' is not one of the scenario's (" + joined(s.robots) + ")");
    try {
      analysis::load_scenario(out.options.scenario, out.options.sets);
    } catch (const InputError& e) {
      if (e.where().file != "--set") throw;
      for (const auto& [set, where] : out.robot_sets)
        if (e.message().find(set.substr(0, set.find('='))) != std::string::npos)
          throw InputError(where, e.message());
      throw;
    }
  }
  // The launch's own checks, said at the file's line of the value they refuse.
  try {
    LaunchOptions probe = out.options;
    if (probe.out.empty()) probe.out = "OUT";  // --out may come with the command line
    check_launch(probe);
  } catch (const InputError& e) {
    static const std::map<std::string, std::string> kKeyOf = {
        {"--delay", "faults.delay"}, {"--burst", "faults.burst"}, {"--partition", "faults.links"},
        {"--loss", "faults.loss"},   {"--world", "world"},        {"--field", "field"},
        {"--mode", "mode"},          {"--until", "until"},        {"--restart", "restart"},
        {"--transport", "transport"}};
    const auto key = kKeyOf.find(e.where().file);
    if (key == kKeyOf.end() || !out.lines.count(key->second)) throw;
    throw InputError(out.lines.at(key->second), e.message());
  }
  return out;
}

}  // namespace tasknet::runtime
