// tasknet experiment: a sweep of points, each a launch; resumable (docs/results-format.md).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "out_lock.hpp"
#include "run_record.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/analysis/yaml_input.hpp"
#include "tasknet/comm/dds.hpp"
#include "tasknet/comm/faults.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/field_config/field_config.hpp"
#include "tasknet/launch/launch.hpp"

namespace tasknet::runtime {

namespace fs = std::filesystem;
using nlohmann::json;
using tasknet::InputError;

namespace {

struct Experiment {
  std::string file;
  std::map<std::string, int> lines;  // key → its line
  LaunchOptions base;
  std::vector<std::pair<std::string, std::vector<std::string>>> sweep;  // key → values
  std::map<std::string, int> sweep_lines;                               // key → its line
  int sweep_line = 0;
  std::string out;
};

constexpr int kMaxPoints = 10000;

// `sweep:` — each parameter to its list of values.
void read_sweep(const std::string& path, const YAML::Node& v, int line, Experiment& x) {
  if (!v.IsMap()) throw InputError({path, line}, "'sweep' maps a parameter to its list of values");
  x.sweep_line = line;
  for (const auto& p : v) {
    const std::string parameter = analysis::scalar_string(path, p.first, "a sweep parameter");
    if (!p.second.IsSequence() || p.second.size() == 0)
      throw InputError({path, p.first.Mark().line + 1},
                       "sweep '" + parameter + "' needs a list of values");
    std::vector<std::string> values;
    for (const auto& value : p.second)
      values.push_back(analysis::scalar_string(path, value, "a sweep value"));
    x.sweep.emplace_back(parameter, values);
    x.sweep_lines[parameter] = p.first.Mark().line + 1;
  }
}

// The options of the point every sweep starts from: the launch's keys of the file.
// Returns false for a key that is not one of them.
bool read_launch_key(const std::string& path, const std::string& key, const YAML::Node& v, int line,
                     const fs::path& base, LaunchOptions& o) {
  auto relative = [&](const std::string& p) {
    return fs::path(p).is_absolute() ? p : (base / p).lexically_normal().string();
  };
  auto scalar = [&]() { return analysis::scalar_string(path, v, "'" + key + "'"); };
  auto integer = [&]() { return analysis::scalar_integer(path, v, "'" + key + "'"); };
  if (key == "scenario") {
    o.scenario = relative(scalar());
  } else if (key == "world") {
    o.episode.world = team_options::parse_world(scalar(), {path, line}, "'world': ");
  } else if (key == "field") {
    o.episode.field = relative(scalar());
  } else if (key == "episodes") {
    const long long n = integer();
    if (n < 1 || n > 1000000) throw InputError({path, line}, "'episodes' must be in 1..1000000");
    o.episode.episodes = static_cast<int>(n);
  } else if (key == "seed") {
    const std::optional<std::uint64_t> seed = tasknet::parse_unsigned(scalar());
    if (!seed)
      throw InputError({path, line},
                       "'seed' must be a whole number from 0 to "
                       "18446744073709551615");
    o.episode.seed = *seed;
  } else if (key == "until") {
    o.episode.until = scalar();
  } else if (key == "mode") {
    o.episode.mode = team_options::parse_pace(scalar(), {path, line}, "'mode': ");
  } else if (key == "max_time") {
    o.episode.max_time = analysis::scalar_double(path, v, "'max_time'");
    if (!(o.episode.max_time > 0))
      throw InputError({path, line}, "'max_time' must be > 0 simulated seconds");
  } else if (key == "delay") {
    o.faults.delay = scalar();
  } else if (key == "domain") {
    const long long d = integer();
    if (d < 0 || d > 232)
      throw InputError({path, line}, "'domain' must be a DDS domain id in 0..232");
    o.dds.domain = static_cast<int>(d);
  } else if (key == "identified") {
    o.identified = relative(scalar());
  } else if (key == "burst") {
    o.faults.burst = scalar();
    try {
      comm::parse_burst(o.faults.burst);
    } catch (const InputError& e) {  // it names the option: say where the value is instead
      throw InputError({path, line}, "'burst': " + e.message());
    }
  } else if (key == "restart") {
    o.restart = team_options::parse_restart(scalar(), {path, line}, "'restart': ");
  } else if (key == "stall_time") {
    o.stall_time = analysis::scalar_double(path, v, "'stall_time'");
    if (!(*o.stall_time > 0))
      throw InputError({path, line}, "'stall_time' must be > 0 simulated seconds");
  } else if (key == "set") {
    if (!v.IsSequence()) throw InputError({path, line}, "'set' is a list of KEY=VALUE overrides");
    for (const auto& s : v) o.sets.push_back(analysis::scalar_string(path, s, "a 'set' entry"));
  } else {
    return false;
  }
  return true;
}

// What only the whole file can say: the format, the scenario, the size of the sweep.
void check_experiment(const std::string& path, bool have_format, Experiment& x) {
  if (!have_format)
    throw InputError({path, 1}, "the experiment needs 'format: tasknet-experiment/1'");
  // The points are built in memory before any runs: a sweep of billions would never start.
  double points = 1;
  for (const auto& [key, values] : x.sweep) points *= static_cast<double>(values.size());
  if (points > kMaxPoints)
    throw InputError({path, x.sweep_line}, "the sweep has " + tasknet::format_double(points) +
                                               " points; at most " + std::to_string(kMaxPoints) +
                                               " (split it into several experiments)");
  if (x.base.scenario.empty()) throw InputError({path, 1}, "the experiment needs 'scenario'");
  const bool sweeps_loss = x.sweep_lines.count("loss") > 0;
  if (sweeps_loss && (!x.base.faults.burst.empty() || x.sweep_lines.count("burst")))
    throw InputError({path, x.sweep_lines.at("loss")},
                     "a burst gives the mean loss itself: sweep 'burst' or 'loss', not both");
}

Experiment read_experiment(const std::string& path) {
  const YAML::Node root = analysis::load_yaml_file(path).root;
  if (!root.IsMap())
    throw InputError({path, 1}, "an experiment file is a mapping (docs/results-format.md)");
  Experiment x;
  x.file = path;
  const fs::path base = fs::path(path).parent_path();
  bool have_format = false;
  for (const auto& kv : root) {
    const std::string key = analysis::scalar_string(path, kv.first, "a key");
    const int line = kv.first.Mark().line + 1;
    x.lines[key] = line;
    const YAML::Node& v = kv.second;
    if (key == "format") {
      if (analysis::scalar_string(path, v, "'format'") != "tasknet-experiment/1")
        throw InputError({path, line}, "expected 'format: tasknet-experiment/1'");
      have_format = true;
    } else if (key == "out") {
      const std::string out = analysis::scalar_string(path, v, "'out'");
      x.out = fs::path(out).is_absolute() ? out : (base / out).lexically_normal().string();
    } else if (key == "sweep") {
      read_sweep(path, v, line, x);
    } else if (!read_launch_key(path, key, v, line, base, x.base)) {
      throw InputError({path, line}, "unknown key '" + key +
                                         "' in the experiment; expected one of: burst, delay, "
                                         "domain, episodes, field, format, identified, max_time, "
                                         "mode, out, restart, scenario, seed, set, stall_time, "
                                         "sweep, until, world");
    }
  }
  check_experiment(path, have_format, x);
  if (x.out.empty()) x.out = (base / (fs::path(path).stem().string() + ".results")).string();
  return x;
}

// Applies one sweep value: loss and delay are launch options, everything else a scenario override
// (checked when the point's scenario loads). Throws std::invalid_argument saying what was expected.
void apply(LaunchOptions& o, const std::string& key, const std::string& value) {
  if (key == "loss") {
    const auto p = tasknet::parse_double(value);
    if (!p || !(*p >= 0 && *p <= 1)) throw std::invalid_argument("a loss probability in [0, 1]");
    o.faults.loss = *p;
  } else if (key == "delay") {
    o.faults.delay = value;
  } else if (key == "burst") {
    try {
      comm::parse_burst(value);
    } catch (const InputError&) {
      throw std::invalid_argument("MEAN_LOSS:MEAN_BURST_LENGTH, a loss in (0, 1) and a length ≥ 1");
    }
    o.faults.burst = value;
  } else if (key == "episodes") {
    const auto n = tasknet::parse_integer(value);
    if (!n || *n < 1 || *n > 1000000)
      throw std::invalid_argument("a whole number of episodes in 1..1000000");
    o.episode.episodes = static_cast<int>(*n);
  } else if (key == "seed") {  // the same point, other episodes: a large point spread over tasks
    const auto n = tasknet::parse_integer(value);
    if (!n || *n < 0) throw std::invalid_argument("a seed, a whole number >= 0");
    o.episode.seed = static_cast<std::uint64_t>(*n);
  } else {
    o.sets.push_back(key + "=" + value);
  }
}

std::string format_seconds(double s) {
  char buf[32];
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  else
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return buf;
}

using Point = std::vector<std::pair<std::string, std::string>>;

// The cartesian product of the sweep, in file order.
std::vector<Point> sweep_points(const Experiment& x) {
  std::vector<Point> points = {{}};
  for (const auto& [key, values] : x.sweep) {
    std::vector<Point> next;
    for (const auto& p : points)
      for (const auto& v : values) {
        auto q = p;
        q.emplace_back(key, v);
        next.push_back(q);
      }
    points = next;
  }
  return points;
}

std::string point_label(const Point& point) {
  std::string label;
  for (const auto& [k, v] : point) label += (label.empty() ? "" : ", ") + k + "=" + v;
  return label;
}

// The experiment's key that a launch option comes from.
std::string key_of_option(const std::string& option) {
  std::string key = option.substr(2);
  std::replace(key.begin(), key.end(), '-', '_');
  return key;
}

// Whether `message` holds `word` as a word of its own, not as part of a longer name.
bool names_word(const std::string& message, const std::string& word) {
  for (std::size_t at = message.find(word); at != std::string::npos;
       at = message.find(word, at + 1)) {
    const bool starts = at == 0 || !(std::isalnum(static_cast<unsigned char>(message[at - 1])) ||
                                     message[at - 1] == '_' || message[at - 1] == '.');
    const std::size_t end = at + word.size();
    const bool ends =
        end == message.size() ||
        !(std::isalnum(static_cast<unsigned char>(message[end])) || message[end] == '_');
    if (starts && ends) return true;
  }
  return false;
}

// Whether a message is about `key`: it names it whole, or its last part as a word.
bool names_key(const std::string& message, const std::string& key) {
  return names_word(message, key) || names_word(message, key.substr(key.rfind('.') + 1));
}

// The swept key a message is about: the one it names whole (comm.delay_rate), else the one whose
// last part it names as a word (delay_rate), else the last one swept.
std::string swept_key_named(const std::string& message, const Point& point) {
  for (const auto& [k, value] : point)
    if (names_word(message, k)) return k;
  for (const auto& [k, value] : point)
    if (names_key(message, k)) return k;
  return point.back().first;
}

// An error about a file the experiment names (a field or identified file that is not there) or
// about the scenario at one of the point's overrides (a swept measure that does not parse) is
// given at the experiment's line that names it, with the file's own message.
void blame_named_file(const InputError& e, const LaunchOptions& o, const Experiment& x,
                      const Point& point) {
  const std::string& file = e.where().file;
  const std::string text = e.where().line > 0 ? file + ":" + std::to_string(e.where().line) : file;
  for (const auto& [key, path] :
       {std::pair{"field", o.episode.field}, std::pair{"identified", o.identified}})
    if (!path.empty() && file == path && x.lines.count(key))
      throw InputError({x.file, x.lines.at(key)},
                       "'" + std::string(key) + "' " + text + ": " + e.message());
  // Overrides have no line of their own in the scenario: a swept one is the cause — the one the
  // message names, or else the last one swept.
  if (file != o.scenario || e.where().line > 1 || point.empty()) return;
  const std::string key = swept_key_named(e.message(), point);
  if (!x.sweep_lines.count(key)) return;
  throw InputError({x.file, x.sweep_lines.at(key)}, "'" + key + "' (point " + point_label(point) +
                                                        "): " + text + ": " + e.message());
}

// A point's launch checked as the launch will check it, before anything is written: an error
// that names an option (--world, --set, ...) names the experiment file's line of that setting
// instead — the sweep's when the point's value comes from it.
void check_point(const LaunchOptions& o, const Experiment& x, const Point& point) {
  try {
    check_launch(o);
  } catch (const InputError& e) {
    const std::string& where = e.where().file;
    blame_named_file(e, o, x, point);
    if (where.rfind("--", 0) != 0 || e.where().line != 0) throw;
    std::string key = key_of_option(where);
    int line = x.lines.count(key) ? x.lines.at(key) : 1;
    std::string swept;
    for (const auto& [k, v] : point) {
      const bool names_it =
          k == key || (key == "set" && x.sweep_lines.count(k) && names_key(e.message(), k));
      if (!names_it) continue;
      line = x.sweep_lines.at(k);
      swept = " (point " + point_label(point) + ")";
      key = k;
    }
    throw InputError({x.file, line}, "'" + key + "'" + swept + ": " + e.message());
  }
}

// Every point's launch, checked before any runs.
std::vector<LaunchOptions> point_launches(const ExperimentOptions& options, const Experiment& x,
                                          const std::vector<Point>& points) {
  std::vector<LaunchOptions> launches;
  for (std::size_t i = 0; i < points.size(); ++i) {
    LaunchOptions o = x.base;
    for (const auto& [k, v] : points[i]) {
      try {
        apply(o, k, v);
      } catch (const std::invalid_argument& e) {
        throw InputError({options.file, x.sweep_lines.at(k)},
                         "sweep value '" + v + "' of '" + k + "': expected " + e.what());
      }
    }
    o.out = (fs::path(x.out) / ("point-" + std::to_string(i))).string();
    o.progress = options.progress;
    o.prediction = options.prediction;
    o.observer = options.observer;
    check_point(o, x, points[i]);
    launches.push_back(o);
  }
  return launches;
}

// The point's earlier result when it finished with the same configuration; otherwise null,
// saying why it runs again (quiet: a point not asked for, which does not run).
json finished_before(const LaunchOptions& o, const std::string& which, bool quiet = false) {
  const fs::path done = fs::path(o.out) / "results.json";
  if (!fs::exists(done)) return nullptr;
  json previous;
  try {
    previous = json::parse(analysis::read_text_file(done.string()));
  } catch (const std::exception&) {
    previous = nullptr;
  }
  const json points_before =
      previous.is_object() ? previous.value("points", json::array()) : json::array();
  const json before =
      points_before.is_array() && !points_before.empty() ? points_before[0] : json();
  const json config =
      previous.is_object() ? previous.value("config", json::object()) : json::object();
  if (!before.is_object() || !before.contains("measures") || !before["measures"].is_object()) {
    if (!quiet)
      o.observer->message(which + ": " + done.string() + " is unreadable: running it again");
    return nullptr;
  }
  if (!config.is_object() || config.value("identity", json()) != launch_identity(o)) {
    if (!quiet)
      o.observer->message(which + ": its configuration changed since it ran; running it again");
    return nullptr;
  }
  if (!before.value("complete", false)) return nullptr;
  if (!quiet) o.observer->message(which + ": done before, kept");
  return before;
}

// --points: "0,2", "1-3" or a mix, by the N of point-N; every point when empty.
std::vector<char> selected_points(const std::string& text, std::size_t count) {
  std::vector<char> selected(count, text.empty() ? 1 : 0);
  if (text.empty()) return selected;
  std::stringstream list(text);
  const std::string range_text = " (the points are 0.." + std::to_string(count - 1) + ")";
  for (std::string item; std::getline(list, item, ',');) {
    const std::size_t dash = item.find('-');
    const auto first = tasknet::parse_integer(item.substr(0, dash));
    const auto last =
        dash == std::string::npos ? first : tasknet::parse_integer(item.substr(dash + 1));
    if (!first || !last || *first < 0 || *last < *first)
      throw InputError({"--points", 0}, "'" + item +
                                            "': expected point numbers N of point-N, as 0,2 or "
                                            "1-3" +
                                            range_text);
    if (static_cast<std::size_t>(*last) >= count)
      throw InputError({"--points", 0}, "no point " + std::to_string(*last) + range_text);
    for (long long i = *first; i <= *last; ++i) selected[static_cast<std::size_t>(i)] = 1;
  }
  return selected;
}

// --episodes, --seed and --set over the file's: a swept key cannot also be fixed.
void apply_command_line(const ExperimentOptions& options, Experiment& x) {
  auto swept_line = [&](const std::string& key) {
    const auto it = x.sweep_lines.find(key);
    return it == x.sweep_lines.end() ? 0 : it->second;
  };
  if (options.episodes) {
    if (*options.episodes < 1 || *options.episodes > 1000000)
      throw InputError({"--episodes", 0}, "must be in 1..1000000");
    if (const int line = swept_line("episodes"))
      throw InputError({"--episodes", 0}, "the experiment sweeps 'episodes' (" + options.file +
                                              ":" + std::to_string(line) + ")");
    x.base.episode.episodes = *options.episodes;
  }
  if (options.seed) {
    if (const int line = swept_line("seed"))
      throw InputError({"--seed", 0}, "the experiment sweeps 'seed' (" + options.file + ":" +
                                          std::to_string(line) + ")");
    x.base.episode.seed = *options.seed;
  }
  for (const std::string& set : options.sets) {
    const std::size_t eq = set.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError({"--set", 0}, "'" + set + "': expected KEY=VALUE");
    const std::string key = set.substr(0, eq);
    if (const int line = swept_line(key))
      throw InputError({"--set", 0}, "'" + key + "' is swept by the experiment (" + options.file +
                                         ":" + std::to_string(line) + "); --set cannot fix it");
    try {
      apply(x.base, key, set.substr(eq + 1));
    } catch (const std::invalid_argument& e) {
      throw InputError({"--set", 0}, "'" + set + "': expected " + e.what());
    }
  }
}

json read_json_if_there(const fs::path& file) {
  if (!fs::exists(file)) return json::object();
  return json::parse(analysis::read_text_file(file.string()));
}

// results.json and results.csv of the sweep: every point so far (a stopped sweep resumes where
// it stopped); the description comes from the first point.
void write_sweep_results(const ExperimentOptions& options, const Experiment& x,
                         const std::vector<LaunchOptions>& launches, const json& all) {
  json first_config = json::object(), first = json::object();
  if (!launches.empty()) {
    first_config = read_json_if_there(fs::path(launches[0].out) / "config.json");
    first = read_json_if_there(fs::path(launches[0].out) / "results.json");
  }
  const json results = {{"format", "tasknet-results/1"},
                        {"experiment", fs::absolute(options.file).lexically_normal().string()},
                        {"scenario", fs::absolute(x.base.scenario).lexically_normal().string()},
                        {"name", first_config.value("name", "")},
                        {"source", first.value("source", "")},
                        {"description", first.value("description", "")},
                        {"config", placement_free(first_config)},
                        {"versions",
                         {{"tasknet", TASKNET_VERSION},
                          {"fastdds", comm::fastdds_version()},
                          {"ode", sim_ode::ode_version()}}},
                        {"points", all}};
  analysis::write_file_atomically((fs::path(x.out) / "results.json").string(),
                                  results.dump(2) + "\n");
  std::ostringstream csv;
  csv << "point,parameters,measure,prediction,count,n,proportion,low,high,inside\n";
  for (const json& p : all)
    for (const auto& [name, m] : object_at(p, "measures").items())
      csv << p.value("id", "") << ",\"" << p.value("label", "") << "\"," << name << ","
          << (m.contains("prediction") ? m["prediction"].dump() : "") << "," << m.value("count", 0)
          << "," << m.value("n", 0) << "," << m.value("proportion", 0.0) << "," << m["interval"][0]
          << "," << m["interval"][1] << ","
          << (m.contains("inside") ? (m["inside"].get<bool>() ? "yes" : "no") : "") << "\n";
  analysis::write_file_atomically((fs::path(x.out) / "results.csv").string(), csv.str());
}

// One point of a sweep as it ends: its entry of results.json (null: it never ran).
struct PointOutcome {
  json point;
  int status = 0;
  std::exception_ptr error;  // bad input found when the point started
};

// Runs the points `jobs` at a time, each team on its own DDS domain (a fixed domain D gives the
// jobs D, D + 1, …), and stops starting points once one fails or Ctrl-C comes.
class SweepRunner {
 public:
  SweepRunner(const ExperimentOptions& options, const std::vector<Point>& points,
              std::vector<LaunchOptions> launches, std::vector<char> selected,
              const std::atomic<bool>& interrupted)
      : options_(options),
        points_(points),
        launches_(std::move(launches)),
        selected_(std::move(selected)),
        interrupted_(interrupted),
        outcomes_(launches_.size()),
        start_(std::chrono::steady_clock::now()) {}

  std::vector<PointOutcome> run() {
    const int jobs = std::min<int>(options_.jobs, static_cast<int>(launches_.size()));
    if (jobs <= 1) {
      work(0);
    } else {
      std::vector<std::thread> workers;
      for (int slot = 0; slot < jobs; ++slot) workers.emplace_back([this, slot] { work(slot); });
      for (std::thread& w : workers) w.join();
    }
    return std::move(outcomes_);
  }

 private:
  void work(int slot) {
    while (!stop_.load() && !interrupted_.load()) {
      const std::size_t i = next_.fetch_add(1);
      if (i >= launches_.size()) return;
      run_point(i, slot);
    }
  }

  void run_point(std::size_t i, int slot) {
    LaunchOptions o = launches_[i];
    const std::string label = point_label(points_[i]);
    const std::string which = "point " + std::to_string(i + 1) + "/" +
                              std::to_string(launches_.size()) + " (" + label + ")";
    PointOutcome& out = outcomes_[i];
    if (!selected_[i]) {  // not asked for: its finished result, if any, stays in the results
      const std::lock_guard<std::mutex> lock(output_);
      out.point = finished_before(o, which, /*quiet=*/true);
      if (!out.point.is_null()) {
        out.point["id"] = "point-" + std::to_string(i);
        out.point["label"] = label;
      }
      return;
    }
    try {
      {
        const std::lock_guard<std::mutex> lock(output_);
        out.point = finished_before(o, which);
      }
      if (out.point.is_null()) {
        announce(which, i);
        if (options_.jobs > 1) {
          o.progress = false;  // one progress line per team would interleave
          if (o.dds.domain >= 0) o.dds.domain += slot;
        } else if (options_.slurm_task && o.dds.domain >= 0) {
          o.dds.domain += static_cast<int>(i);  // tasks on one node never share a domain
        }
        const LaunchReport r = launch_point(o, interrupted_);
        out.point = r.point;
        out.status = r.status;
        const std::lock_guard<std::mutex> lock(output_);
        ++ran_;
        if (r.status != 0)
          o.observer->message("point " + std::to_string(i + 1) + " stopped: " + r.message);
        else if (options_.jobs > 1 && options_.progress)
          o.observer->message(which + ": done, " + elapsed_text());
      }
    } catch (...) {
      out.error = std::current_exception();
    }
    if (out.status != 0 || out.error) stop_.store(true);
    if (!out.point.is_null()) {
      out.point["id"] = "point-" + std::to_string(i);
      out.point["label"] = label;
    }
  }

  void announce(const std::string& which, std::size_t i) {
    if (!options_.progress) return;
    const std::lock_guard<std::mutex> lock(output_);
    const double elapsed = seconds();
    const double left = static_cast<double>(launches_.size() - i) / options_.jobs;
    const std::string eta = ran_ > 0 ? ", ETA " + format_seconds(elapsed / ran_ * left) : "";
    options_.observer->message(which + eta);
  }

  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  std::string elapsed_text() const { return format_seconds(seconds()) + " since the start"; }

  const ExperimentOptions& options_;
  const std::vector<Point>& points_;
  const std::vector<LaunchOptions> launches_;
  const std::vector<char> selected_;
  const std::atomic<bool>& interrupted_;
  std::vector<PointOutcome> outcomes_;
  const std::chrono::steady_clock::time_point start_;
  std::atomic<std::size_t> next_{0};
  std::atomic<bool> stop_{false};
  std::mutex output_;
  int ran_ = 0;
};

}  // namespace

namespace {

// The summary line of a sweep and its results files, from the points that have results.
int finish_sweep(const ExperimentOptions& options, const Experiment& x,
                 const std::vector<LaunchOptions>& launches, const json& all) {
  write_sweep_results(options, x, launches, all);
  // Finished points only: a point stopped by a failure has results too, but no verdicts.
  std::size_t finished = 0;
  for (const json& p : all) finished += p.value("complete", false) ? 1 : 0;
  const std::size_t stopped = all.size() - finished;
  options.observer->message(
      "results: " + x.out + "/results.json (" + std::to_string(finished) + " of " +
      std::to_string(launches.size()) + " points finished" +
      (stopped ? "; " + std::to_string(stopped) +
                     (stopped == 1 ? " stopped before its end" : " stopped before their end")
               : std::string()) +
      ")");
  return finished == launches.size() ? exit_status::kOk : exit_status::kRunFailed;
}

// The points run here, `options.jobs` at a time; the results merged.
int run_here(const ExperimentOptions& options, const Experiment& x,
             const std::vector<Point>& points, const std::vector<LaunchOptions>& launches,
             const std::vector<char>& selected, const std::atomic<bool>& interrupted) {
  std::vector<PointOutcome> outcomes =
      SweepRunner(options, points, launches, selected, interrupted).run();
  json all = json::array();
  int status = 0;
  std::exception_ptr error;
  for (PointOutcome& o : outcomes) {
    if (!o.point.is_null()) all.push_back(std::move(o.point));
    if (status == 0) status = o.status;
    if (!error) error = o.error;
  }
  // Ctrl-C between two points stops the sweep as well as Ctrl-C within one.
  std::size_t wanted_done = 0, wanted = 0;
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    if (selected[i]) ++wanted, wanted_done += !outcomes[i].point.is_null();
  if (status == 0 && interrupted.load() && wanted_done < wanted) status = exit_status::kInterrupted;
  if (options.slurm_task) {  // one task of a Slurm job: the submitter merges
    if (error) std::rethrow_exception(error);
    return status;
  }
  finish_sweep(options, x, launches, all);
  if (error) std::rethrow_exception(error);
  return status;
}

// ------------------------------------------------------------------------------ on Slurm

fs::path slurm_dir(const Experiment& x) {
  return fs::path(x.out) / "slurm";
}

// The job an earlier --slurm run submitted for this output directory (slurm/job.json).
std::optional<cluster::ArrayJob> submitted_job(const Experiment& x) {
  const fs::path file = slurm_dir(x) / "job.json";
  if (!fs::exists(file)) return std::nullopt;
  try {
    const json j = json::parse(analysis::read_text_file(file.string()));
    return cluster::ArrayJob{j.at("job").get<std::string>(), j.at("tasks").get<std::vector<int>>(),
                             j.value("script", "")};
  } catch (const std::exception& e) {
    throw InputError({file.string(), 1}, std::string("not a Slurm job record: ") + e.what());
  }
}

void record_job(const Experiment& x, const cluster::ArrayJob& job) {
  const json j = {{"format", "tasknet-slurm-job/1"},
                  {"job", job.id},
                  {"tasks", job.tasks},
                  {"script", job.script.string()}};
  analysis::write_file_atomically((slurm_dir(x) / "job.json").string(), j.dump(2) + "\n");
}

// What a submission asked each task to run (slurm/submission.json, written before sbatch): a
// task, and --collect, refuse an experiment file or options changed since.
void record_submission(const Experiment& x, const std::vector<LaunchOptions>& launches,
                       const std::vector<int>& todo) {
  json points = json::object();
  for (int t : todo)
    points[std::to_string(t)] = launch_identity(launches[static_cast<std::size_t>(t)]);
  const json j = {{"format", "tasknet-slurm-submission/1"}, {"points", points}};
  analysis::write_file_atomically((slurm_dir(x) / "submission.json").string(), j.dump(2) + "\n");
}

void check_submitted(const Experiment& x, const std::vector<LaunchOptions>& launches,
                     const std::vector<int>& points, const std::string& who) {
  const fs::path file = slurm_dir(x) / "submission.json";
  json recorded;
  try {
    recorded = json::parse(analysis::read_text_file(file.string())).at("points");
  } catch (const std::exception& e) {
    throw InputError({file.string(), 1}, "not the record of a Slurm submission (" +
                                             std::string(e.what()) + "): " + who +
                                             " cannot tell what the job was to run");
  }
  for (int t : points) {
    const std::string key = std::to_string(t);
    if (t >= 0 && static_cast<std::size_t>(t) < launches.size() && recorded.contains(key) &&
        recorded[key] == launch_identity(launches[static_cast<std::size_t>(t)]))
      continue;
    throw InputError({file.string(), 1},
                     "point-" + key +
                         " is not what the job was submitted to run: the experiment file, its "
                         "scenario or the options (--episodes, --seed, --set, --identified) "
                         "changed since; " +
                         who);
  }
}

// The points a submission runs: those asked for that have not finished with this configuration.
std::vector<int> unfinished_points(const std::vector<Point>& points,
                                   const std::vector<LaunchOptions>& launches,
                                   const std::vector<char>& selected) {
  std::vector<int> todo;
  for (std::size_t i = 0; i < launches.size(); ++i) {
    if (!selected[i]) continue;
    const std::string which = "point " + std::to_string(i + 1) + "/" +
                              std::to_string(launches.size()) + " (" + point_label(points[i]) + ")";
    if (finished_before(launches[i], which).is_null()) todo.push_back(static_cast<int>(i));
  }
  return todo;
}

bool point_finished(const LaunchOptions& o) {
  return !finished_before(o, "", true).is_null();
}

// Waits for the job, showing how many points have finished; Ctrl-C cancels it (or, for
// --collect, only stops waiting). False when interrupted.
bool wait_for_points(const ExperimentOptions& options, const cluster::Slurm& slurm,
                     const cluster::ArrayJob& job, const std::vector<LaunchOptions>& launches,
                     const std::atomic<bool>& interrupted) {
  cluster::JobWatch watch;
  watch.finished = [&](int t) { return point_finished(launches[static_cast<std::size_t>(t)]); };
  watch.unit = "points";
  if (options.progress)
    watch.progress = [&](const std::string& l) { options.observer->progress(l); };
  watch.redraw = options.observer->live();
  watch.cancel_on_interrupt = !options.collect;
  const bool ended = cluster::wait_for_job(slurm, job, watch, interrupted);
  options.observer->end_progress();
  if (ended) return true;
  if (options.collect)
    options.observer->message("stopped waiting; job " + job.id +
                              " goes on (--collect again merges it, scancel " + job.id +
                              " stops it)");
  else
    options.observer->message("cancelled Slurm job " + job.id);
  return false;
}

// Says how each task that did not finish its point ended, and where its log is.
std::size_t report_unfinished(const ExperimentOptions& options, const cluster::Slurm& slurm,
                              const cluster::ArrayJob& job, const Experiment& x,
                              const std::vector<Point>& points,
                              const std::vector<LaunchOptions>& launches) {
  std::size_t unfinished = 0;
  for (int t : job.tasks) {
    if (point_finished(launches[t])) continue;
    ++unfinished;
    options.observer->message(
        "point " + std::to_string(t + 1) + "/" + std::to_string(launches.size()) + " (" +
        point_label(points[t]) + "): task " + job.id + "_" + std::to_string(t) + " ended " +
        slurm.end_state(job, t) +
        " without finishing it; its log: " + cluster::task_log(slurm_dir(x), job.id, t).string());
  }
  if (unfinished > 0)
    options.observer->message(std::to_string(unfinished) +
                              " point(s) did not finish: the same command submits them again, "
                              "alone; the finished ones are kept");
  return unfinished;
}

// Every point's recorded results, finished or stopped, when made with this configuration.
json recorded_points(const std::vector<Point>& points, const std::vector<LaunchOptions>& launches) {
  json all = json::array();
  for (std::size_t i = 0; i < launches.size(); ++i) {
    const fs::path file = fs::path(launches[i].out) / "results.json";
    json point = finished_before(launches[i], "", true);
    if (point.is_null() && fs::exists(file)) {
      try {
        const json r = json::parse(analysis::read_text_file(file.string()));
        if (r.value("config", json::object()).value("identity", json()) ==
            launch_identity(launches[i]))
          point = r["points"][0];
      } catch (const std::exception&) {
        point = nullptr;
      }
    }
    if (point.is_null()) continue;
    point["id"] = "point-" + std::to_string(i);
    point["label"] = point_label(points[i]);
    all.push_back(std::move(point));
  }
  return all;
}

// The job to wait for: the one --collect names, or a new one for the unfinished points (none
// when every point has finished).
std::optional<cluster::ArrayJob> slurm_job(const ExperimentOptions& options, const Experiment& x,
                                           const cluster::Slurm& slurm,
                                           const std::vector<Point>& points,
                                           const std::vector<LaunchOptions>& launches,
                                           const std::vector<char>& selected,
                                           const std::atomic<bool>& interrupted) {
  const std::optional<cluster::ArrayJob> before = submitted_job(x);
  if (options.collect) {
    if (!before)
      throw InputError({"--collect", 0}, "no Slurm job was submitted for '" + x.out + "' (" +
                                             (slurm_dir(x) / "job.json").string() +
                                             " does not exist)");
    check_submitted(x, launches, before->tasks,
                    "--collect merges what job " + before->id +
                        " ran only with the experiment and options it was submitted with");
    return before;
  }
  if (before && !slurm.queued(*before).empty())
    throw cluster::SlurmError("job " + before->id + ", submitted before for '" + x.out +
                              "', is still on the cluster: --collect waits for it and merges "
                              "it, scancel " +
                              before->id + " stops it");
  const std::vector<int> todo = unfinished_points(points, launches, selected);
  if (todo.empty()) return std::nullopt;
  options.observer->message("checking that a job on the cluster can write " +
                            slurm_dir(x).string() + " (a probe job)");
  fs::create_directories(slurm_dir(x));
  slurm.check_writable(slurm_dir(x), interrupted);
  std::vector<std::string> command = options.task_command;
  record_submission(x, launches, todo);
  const cluster::ArrayJob job = slurm.submit(
      {"tasknet-" + fs::path(options.file).stem().string(), slurm_dir(x), todo, command});
  record_job(x, job);
  options.observer->message("submitted Slurm job " + job.id + ": " + std::to_string(todo.size()) +
                            " task(s), task N running point-N/ for N in " +
                            cluster::array_text(todo) +
                            "; logs: " + cluster::task_logs(slurm_dir(x), job.id));
  return job;
}

// A run here while a job of an earlier --slurm run still writes the same points would race it.
void refuse_while_on_slurm(const Experiment& x) {
  const std::optional<cluster::ArrayJob> job = submitted_job(x);
  if (!job) return;
  try {
    const cluster::Slurm slurm(cluster::SlurmOptions{});
    if (slurm.queued(*job).empty()) return;
  } catch (const cluster::SlurmError&) {
    return;  // no Slurm here: no job of it can be running for this machine to wait for
  }
  throw InputError({(slurm_dir(x) / "job.json").string(), 1},
                   "Slurm job " + job->id + " is still running points of '" + x.out +
                       "': --collect waits for it, scancel " + job->id + " stops it");
}

int run_on_slurm(const ExperimentOptions& options, const cluster::Slurm& slurm, const Experiment& x,
                 const std::vector<Point>& points, const std::vector<LaunchOptions>& launches,
                 const std::vector<char>& selected, const std::atomic<bool>& interrupted) {
  int status = exit_status::kOk;
  try {
    const auto job = slurm_job(options, x, slurm, points, launches, selected, interrupted);
    if (job && options.detach && !options.collect) {
      options.observer->message(
          "not waiting (--detach): the same command with --collect instead of --detach waits "
          "for the job and merges its points");
      return exit_status::kOk;
    }
    if (job && !wait_for_points(options, slurm, *job, launches, interrupted)) {
      // --collect stopped waiting: the job goes on, and its running points are not stopped ones.
      if (options.collect) return exit_status::kInterrupted;
      status = exit_status::kInterrupted;
    } else if (job && report_unfinished(options, slurm, *job, x, points, launches) > 0)
      status = exit_status::kRunFailed;
  } catch (const cluster::SlurmError& e) {
    options.observer->message("--slurm: " + std::string(e.what()));
    return exit_status::kRunFailed;
  }
  const int merged = finish_sweep(options, x, launches, recorded_points(points, launches));
  return status != exit_status::kOk ? status : merged;
}

}  // namespace

int run_experiment(const ExperimentOptions& options, const std::atomic<bool>& interrupted) {
  if (options.jobs < 1 || options.jobs > 64)
    throw InputError({"--jobs", 0}, "must be a number of points to run at once in 1..64, not " +
                                        std::to_string(options.jobs));
  Experiment x = read_experiment(options.file);
  if (!options.out.empty()) x.out = options.out;
  if (!options.identified.empty()) x.base.identified = options.identified;
  apply_command_line(options, x);
  if (x.base.dds.domain >= 0 && x.base.dds.domain + options.jobs - 1 > 232)
    throw InputError({"--jobs", 0}, "the jobs run on domains " + std::to_string(x.base.dds.domain) +
                                        ".." +
                                        std::to_string(x.base.dds.domain + options.jobs - 1) +
                                        "; DDS domain ids end at 232");
  const std::vector<Point> points = sweep_points(x);
  if ((options.slurm || options.slurm_task) && x.base.dds.domain >= 0 &&
      x.base.dds.domain + static_cast<long long>(points.size()) - 1 > 232)
    throw InputError({"--slurm", 0}, "the points run on domains " +
                                         std::to_string(x.base.dds.domain) + ".." +
                                         std::to_string(x.base.dds.domain + points.size() - 1) +
                                         " (point-N on D + N); DDS domain ids end at 232");
  const std::vector<LaunchOptions> launches = point_launches(options, x, points);
  const std::vector<char> selected = selected_points(options.points, points.size());
  // A task of a Slurm job runs its point under the submitter's lock on the directory.
  if (options.slurm_task) {
    std::vector<int> mine;
    for (std::size_t i = 0; i < selected.size(); ++i)
      if (selected[i]) mine.push_back(static_cast<int>(i));
    check_submitted(x, launches, mine, "this task runs nothing");
    return run_here(options, x, points, launches, selected, interrupted);
  }
  // Slurm is there (its programs, its controller) before anything is made on the disk.
  std::optional<cluster::Slurm> slurm;
  if (options.slurm) {
    try {
      slurm.emplace(*options.slurm);
    } catch (const cluster::SlurmError& e) {
      options.observer->message("--slurm: " + std::string(e.what()));
      return exit_status::kRunFailed;
    }
  }
  const OutLock out_lock = OutLock::acquire(x.out);
  refuse_other_kind_of_run(x.out, RunKind::kExperiment);
  fs::create_directories(x.out);
  if (slurm) return run_on_slurm(options, *slurm, x, points, launches, selected, interrupted);
  refuse_while_on_slurm(x);
  return run_here(options, x, points, launches, selected, interrupted);
}

}  // namespace tasknet::runtime
