// tasknet launch: one point (see tasknet/launch/launch.hpp).
#include <signal.h>
#include <string.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "domain_lock.hpp"
#include "netns.hpp"
#include "out_lock.hpp"
#include "prediction.hpp"
#include "run_record.hpp"
#include "tasknet/analysis/analyse.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/analysis/measures.hpp"
#include "tasknet/analysis/symmetry.hpp"
#include "tasknet/comm/dds.hpp"
#include "tasknet/comm/faults.hpp"
#include "tasknet/comm/participant_options.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/field_config/field_config.hpp"
#include "tasknet/framework/plan.hpp"
#include "tasknet/framework/scenario.hpp"
#include "tasknet/launch/launch.hpp"
#include "tasknet/launch/lint.hpp"
#include "tasknet/monitor/monitor.hpp"
#include "tasknet/runs/episodes.hpp"
#include "tasknet/runs/point_measures.hpp"
#include "team_process.hpp"

namespace tasknet::runtime {

namespace fs = std::filesystem;
using nlohmann::json;
using tasknet::InputError;
using SteadyClock = std::chrono::steady_clock;

namespace {

constexpr double kZ95 = 1.959963984540054;
constexpr int kMaxRestarts = 10;       // robot restarts per launch (restart policy)
constexpr double kRejoinSeconds = 30;  // a lost robot's time to come back (restart policy)

// A fixed delay as 20 stages (c² = 0.05): on the identified PASS 27,161 states against 96,041
// with 100 stages, for a largest gap to the measured time to the pass of 0.178 against 0.167.
constexpr int kPredictedDelayStages = 20;

double delay_mean(const comm::LinkFaults& f) {
  switch (f.law) {
    case comm::DelayLaw::kNone:
      return 0;
    case comm::DelayLaw::kFixed:
      return f.delay;
    case comm::DelayLaw::kExponential:
      return 1 / f.rate;
    case comm::DelayLaw::kUniform:
      return (f.delay + f.delay_max) / 2;
  }
  return 0;
}

// The Erlang stages whose squared coefficient of variation 1/k comes nearest the law's:
// exponential 1, uniform(a, b) (b − a)² / (3 (a + b)²), fixed 0 (as many as the model takes).
int delay_stages(const comm::LinkFaults& f) {
  if (f.law == comm::DelayLaw::kExponential || f.law == comm::DelayLaw::kNone) return 1;
  const double a = f.delay, b = f.delay_max;
  const double scv =
      f.law == comm::DelayLaw::kUniform ? (b - a) * (b - a) / (3 * (a + b) * (a + b)) : 0;
  const double k = scv > 0 ? std::round(1 / scv) : tasknet::kMaxDelayStages;
  return static_cast<int>(std::clamp(k, 1.0, double{kPredictedDelayStages}));
}

// The launch's delay law, read as every program reads --delay; the model uses its mean.
comm::LinkFaults parse_delay(const std::string& text) {
  return comm::parse_delay_spec(text.empty() ? "none" : text);
}

// A rendezvous message's tries after the first come a fresh delay apart in the robots, at the
// rate of the model's last (exponential) stage in the analysis: the same for the exponential law
// only.
void check_rendezvous_delay(const analysis::Scenario& s, const comm::LinkFaults& delay) {
  if ((delay.law == comm::DelayLaw::kFixed || delay.law == comm::DelayLaw::kUniform) &&
      s.request.comm.any_rendezvous())
    throw InputError({"--delay", 0},
                     std::string("a ") + std::string(comm::to_string(delay.law)) +
                         " delay with comm.semantics rendezvous: the robots' later tries would "
                         "follow that law and the model's its exponential last stage; give an "
                         "exponential delay");
}

// The overrides that make the model and the robots see the same communication.
std::vector<std::string> effective_sets(const LaunchOptions& o) {
  std::vector<std::string> sets = o.sets;
  if (o.faults.loss) {
    if (!(*o.faults.loss >= 0 && *o.faults.loss <= 1))
      throw InputError({"--loss", 0}, "must be in [0, 1]");
    sets.push_back("comm.loss=" + tasknet::format_double(*o.faults.loss));
  }
  if (!o.faults.burst.empty()) sets.push_back("comm.burst=" + o.faults.burst);
  const comm::LinkFaults d = parse_delay(o.faults.delay);
  // The model's delay has the law's mean and, as Erlang stages, about its spread.
  if (d.law != comm::DelayLaw::kNone && delay_mean(d) > 0) {
    sets.push_back("comm.delay_rate=" + tasknet::format_double(1.0 / delay_mean(d)));
    if (delay_stages(d) > 1) sets.push_back("comm.delay_stages=" + std::to_string(delay_stages(d)));
  }
  return sets;
}

// A bare name that is no measure and no place is most likely a mistyped measure: say so, with the
// measures there are, rather than "unknown place".
void check_until(const analysis::Scenario& s, const analysis::ScenarioNet& net,
                 const std::string& until) {
  try {
    analysis::Expression::parse(until, net.expanded.net, {"--until", 0});
  } catch (const InputError&) {
    const bool bare_name = std::regex_match(until, std::regex("[A-Za-z_][A-Za-z0-9_.:]*"));
    if (!bare_name) throw;
    std::string names;
    for (const auto& [name, definition] : s.measures) names += (names.empty() ? "" : ", ") + name;
    throw InputError({"--until", 0},
                     "'" + until + "' is neither a measure of the scenario (" +
                         (names.empty() ? std::string("it has none") : names) +
                         ") nor a place; give a measure's name or a condition such as '#" + until +
                         " > 0'");
  }
}

std::string until_condition(const analysis::Scenario& s, const std::string& until) {
  for (const auto& [name, def] : s.measures)
    if (name == until) return def;
  return until;
}

// What was appended to a file since the last call, whole lines only (live progress reads each
// byte once however long the run).
class FileTail {
 public:
  explicit FileTail(fs::path file) : file_(std::move(file)) {}
  std::vector<std::string> lines() {
    std::vector<std::string> out;
    std::ifstream in(file_, std::ios::binary);
    if (!in) return out;
    in.seekg(static_cast<std::streamoff>(offset_));
    const std::string chunk((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::size_t start = 0;
    for (std::size_t end = chunk.find('\n'); end != std::string::npos;
         end = chunk.find('\n', start)) {
      out.push_back(chunk.substr(start, end - start));
      start = end + 1;
    }
    offset_ += start;
    return out;
  }

 private:
  fs::path file_;
  std::size_t offset_ = 0;
};

}  // namespace

json predict(const LaunchOptions& o, const std::vector<double>& times,
             const std::atomic<bool>* cancel) {
  const analysis::Scenario scenario = analysis::load_scenario(o.scenario, effective_sets(o));
  return predict_loaded(o, scenario, analysis::build_scenario(scenario),
                        o.episode.until.empty() ? "" : until_condition(scenario, o.episode.until),
                        times, cancel);
}

namespace {

// FNV-1a over a file's bytes (an unreadable file hashes as its name).
std::string file_hash(const fs::path& file) {
  std::uint64_t h = 1469598103934665603ull;
  std::ifstream in(file, std::ios::binary);
  const std::string bytes =
      in ? std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>())
         : file.string();
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// The scenario file and the model files it names.
json scenario_hashes(const std::string& scenario) {
  json out = {{fs::path(scenario).filename().string(), file_hash(scenario)}};
  try {
    const YAML::Node root = YAML::LoadFile(scenario);
    for (const auto& m : root["models"]) {
      const fs::path model = fs::path(scenario).parent_path() / m.as<std::string>();
      out[m.as<std::string>()] = file_hash(model);
    }
  } catch (const std::exception&) {
    // the scenario is checked elsewhere; its own hash says enough
  }
  return out;
}

}  // namespace

json launch_identity(const LaunchOptions& o) {
  json identity = {
      {"scenario", fs::absolute(o.scenario).lexically_normal().string()},
      {"files", scenario_hashes(o.scenario)},
      {"sets", effective_sets(o)},
      {"world", team_options::name(o.episode.world)},
      {"field", o.episode.field},
      {"field_hash", o.episode.field.empty() ? "" : file_hash(o.episode.field)},
      {"episodes", o.episode.episodes},
      {"seed", o.episode.seed},
      {"mode", team_options::name(o.episode.mode)},
      {"max_time", o.episode.max_time},
      {"until", o.episode.until},
      {"delay", o.faults.delay},
      {"restart", team_options::name(o.restart)},
      {"collect", o.collect},
      {"stall_time", o.stall_time ? json(*o.stall_time) : json(nullptr)},
      {"identified", o.identified.empty() ? json("") : json(scenario_hashes(o.identified))},
      {"version", TASKNET_VERSION}};
  if (!o.faults.partitions.empty()) identity["partitions"] = o.faults.partitions;
  if (!o.faults.burst.empty()) identity["burst"] = o.faults.burst;
  if (o.episode.liveness_ms != 1000) identity["liveness_bound_ms"] = o.episode.liveness_ms;
  return identity;
}

namespace {

// Predicates the plan reads or a measure names that the ODE field does not compute would keep
// their initial values: the run would say nothing about them, so it does not start (unless
// forced). Others are only reported.
void check_field_predicates(const analysis::Scenario& scenario, const analysis::ScenarioNet& net,
                            const std::string& until, bool force, WarningPolicy& warnings) {
  const MissingFieldPredicates missing = missing_field_predicates(scenario, net, until);
  auto join = [](const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
  };
  const std::string fatal = join(missing.read);
  std::string other = join(missing.unread);
  if (!other.empty() && !fatal.empty()) other = "; also " + other;
  if (!fatal.empty() && !force)
    throw InputError({scenario.file, 1},
                     "the ODE field computes no predicate named " + fatal +
                         ", which the plan or a measure reads: it would keep its initial value and "
                         "the run would mean nothing (docs/world.md lists the field's predicates" +
                         (warnings.strict() ? ")" : "; --force runs it anyway)") + other);
  if (!fatal.empty() || !other.empty())
    warnings.warn({scenario.file, 1}, "the ODE field computes no predicate named " + fatal + other +
                                          " (kept at their initial values)");
}

// The scenario's lint findings, printed; a receive that no robot sends to makes the run mean
// nothing (the robot waits for ever where the plan expects a message), so it stops the launch
// before it starts, unless forced.
void check_lint(const analysis::Scenario& scenario, const analysis::ScenarioNet& net, bool force,
                WarningPolicy& warnings) {
  LintOptions options;
  options.explore = false;  // the field's predicates are checked on their own
  std::string never_sent;
  for (const Finding& f : lint(scenario, net, options)) {
    warnings.warn(f.where, finding_text(f));
    if (f.check == "never-sent" && never_sent.empty()) never_sent = f.message;
  }
  if (!never_sent.empty() && !force)
    throw InputError({scenario.file, 1}, never_sent +
                                             ": the run would wait for it and mean nothing "
                                             "(tasknet lint shows why; --force runs it anyway)");
}

std::vector<double> prediction_grid(double max_time) {
  std::vector<double> grid;
  for (int i = 0; i <= 300; ++i) grid.push_back(max_time * i / 300);
  return grid;
}

// The scenario's prediction (of the scenario as loaded) and, with `identified`, the identified
// models' (same overrides).
Predictions predict_both(const LaunchOptions& o, const analysis::Scenario& scenario,
                         const analysis::ScenarioNet& net, const std::vector<double>& grid,
                         const std::atomic<bool>& interrupted) {
  Predictions p;
  try {
    p.handwritten = predict_loaded(
        o, scenario, net, o.episode.until.empty() ? "" : until_condition(scenario, o.episode.until),
        grid, &interrupted);
  } catch (const PredictionInterrupted&) {
    throw;
  } catch (const std::exception& e) {
    p.error = e.what();
  }
  if (!o.identified.empty()) {
    LaunchOptions other = o;
    other.scenario = o.identified;
    try {
      p.identified = predict(other, grid, &interrupted);
    } catch (const InputError&) {
      throw;  // a second model that does not load is bad input: nothing starts
    } catch (const PredictionInterrupted&) {
      throw;
    } catch (const std::exception& e) {
      p.identified_error = e.what();
    }
  }
  return p;
}

}  // namespace

namespace {

constexpr const char* kMessageCounts[] = {"sent",      "dropped", "delivered",
                                          "discarded", "unheard", "rejected"};

void add_counts(json& messages, const json& counts) {
  for (const char* key : kMessageCounts)
    messages[key] = messages[key].get<std::uint64_t>() + counts.value(key, std::uint64_t{0});
}

// A robot's message counts from its trace's comm events, for a robot that never wrote its stop
// line (it was killed): a dropped message was sent too.
json counts_from_events(const std::vector<json>& trace) {
  json counts = json::object();
  for (const char* key : kMessageCounts) counts[key] = 0;
  for (const json& line : trace) {
    if (line.value("ev", "") != "comm") continue;
    const std::string kind = line.value("kind", "");
    if (!counts.contains(kind)) continue;
    counts[kind] = counts[kind].get<std::uint64_t>() + 1;
    if (kind == "dropped") counts["sent"] = counts["sent"].get<std::uint64_t>() + 1;
    if (kind == "discarded" && line.value("reason", "").rfind("not running Recv_", 0) == 0)
      counts["unheard"] = counts["unheard"].get<std::uint64_t>() + 1;
  }
  return counts;
}

// Messages and time per action, from the robots' stop lines, or from the comm events of a robot
// whose trace has none (its messages are counted all the same, and the robot named).
std::pair<json, json> robot_counts(const fs::path& dir, const std::vector<std::string>& robots,
                                   const std::vector<json>& episodes) {
  json messages = json::object();
  for (const char* key : kMessageCounts) messages[key] = 0;
  json action_time = json::object(), from_events = json::array();
  double total_time = 0;
  for (const json& e : episodes) total_time += e.value("time", 0.0);
  std::map<std::string, double> seconds_per_action;
  for (const std::string& r : robots) {
    // A restarted robot has one trace per process; a killed process's has no stop line.
    for (const fs::path& file : robot_trace_files(dir / "traces", r)) {
      const std::vector<json> trace = read_json_lines(file.string());
      bool stopped = false;
      for (const json& line : trace) {
        if (line.value("ev", "") != "stop") continue;
        stopped = true;
        const json links = line.value("links", json::object()),
                   times_per_action = line.value("action_time", json::object());
        for (const auto& [link, c] : links.items()) add_counts(messages, c);
        for (const auto& [place, secs] : times_per_action.items())
          seconds_per_action[place] += secs.get<double>();
      }
      if (!stopped) {
        add_counts(messages, counts_from_events(trace));
        from_events.push_back(file.stem().string());  // R2, R2.restart-1, …
      }
    }
  }
  for (const auto& [place, secs] : seconds_per_action)
    action_time[place] = total_time > 0 ? secs / total_time : 0.0;
  if (!from_events.empty()) messages["counted_from_trace_events"] = from_events;
  return {messages, action_time};
}

}  // namespace

constexpr const char* kUnfinished =
    "unfinished: written while the run was going; if its launcher was killed, these are the "
    "episodes it finished";

namespace {

// --monitor: a port free now, a host the monitor can reach the team from, its certificate.
void check_monitor_options(const LaunchOptions& o) {
  if (o.monitor_port < 0) return;
  if (o.monitor_port == 0 || o.monitor_port > 65535)
    throw InputError({"--monitor", 0}, "must be a TCP port in 1..65535");
  if (const std::string why = monitor_port_problem(o.monitor_bind, o.monitor_port); !why.empty())
    throw InputError({"--monitor", 0}, "cannot listen on " + o.monitor_bind + ":" +
                                           std::to_string(o.monitor_port) + ": " + why);
  if (o.netns)
    throw InputError({"--monitor", 0},
                     "cannot watch a team on simulated hosts (--netns) yet; run it without "
                     "--netns, or replay it afterwards: tasknet monitor RUN_DIR");
  if (!o.dds.security_dir.empty() && !fs::exists(fs::path(o.dds.security_dir) / "monitor_cert.pem"))
    throw InputError({"--monitor", 0},
                     "the team uses DDS Security: the monitor needs a certificate of its own; make "
                     "it with scripts/make-certs " +
                         o.dds.security_dir +
                         " --team TEAM --participants "
                         "... --watcher monitor");
}

// Everything that can be wrong with the options fails here, before any process starts.
void check_launch_options(const LaunchOptions& o) {
  static const std::set<std::string> kLevels = {"trace", "debug", "info", "warn", "error", "off"};
  if (!o.log_level.empty() && !kLevels.count(o.log_level))
    throw InputError({"--log-level", 0},
                     "'" + o.log_level + "'; expected trace, debug, info, warn, error or off");
  if (o.out.empty()) throw InputError({"--out", 0}, "an output directory is needed");
  if (o.episode.episodes < 1) throw InputError({"--episodes", 0}, "must be ≥ 1");
  // A field file given to the GSPN world would be ignored: the run would silently measure the
  // hand-written models instead of the physics.
  if (!o.episode.field.empty() && o.episode.world != team_options::World::kOde)
    throw InputError({"--field", 0}, "a field file is for the ODE world; add --world ode (the " +
                                         team_options::name(o.episode.world) +
                                         " world has no field)");
  if (o.stall_time && !(*o.stall_time > 0))
    throw InputError({"--stall-time", 0}, "must be > 0 simulated seconds");
  if (!(o.episode.max_time > 0) || !std::isfinite(o.episode.max_time))
    throw InputError({"--max-time", 0}, "must be > 0 simulated seconds");
  if (o.episode.liveness_ms < 100 || o.episode.liveness_ms > 600000)
    throw InputError({"--liveness-bound", 0}, "must be in 100..600000 milliseconds, not " +
                                                  std::to_string(o.episode.liveness_ms));
  if (o.dds.domain > 232) throw InputError({"--domain", 0}, "must be a DDS domain id in 0..232");
  if (o.dds.transport != "default" && o.dds.transport != "udp" && o.dds.transport != "lossy-udp")
    throw InputError({"--transport", 0},
                     "'" + o.dds.transport + "'; expected default, udp or lossy-udp");
  if (!o.faults.burst.empty()) comm::parse_burst(o.faults.burst);
  o.faults.check();
  check_monitor_options(o);
  if (o.netns && !o.dds.discovery_server.empty())
    throw InputError({"--netns", 0},
                     "starts a discovery server of its own on a simulated host; leave "
                     "--discovery-server out");
  if (o.netns) {
    if (const std::string why = SimulatedNetwork::unavailable_reason(); !why.empty())
      throw InputError({"--netns", 0}, why);
    try {
      find_executable("fast-discovery-server", "TASKNET_DISCOVERY_SERVER");
    } catch (const std::runtime_error&) {
      throw InputError({"--netns", 0},
                       "needs fast-discovery-server (Debian package fastdds-tools) for the "
                       "team's discovery server");
    }
  }
  if (!o.dds.discovery_server.empty())
    comm::check_discovery_server(o.dds.discovery_server, false,
                                 "tasknet launch runs the whole team on this machine: start the "
                                 "server on 127.0.0.1");
  if (!o.dds.security_dir.empty() && o.dds.team.empty())
    throw InputError({"--security", 0},
                     "needs --team: the certificates name the team's topics (scripts/make-certs "
                     "DIR --team NAME --participants R1,R2,world)");
  if (!o.dds.security_dir.empty() &&
      !fs::is_regular_file(fs::path(o.dds.security_dir) / "governance.p7s"))
    throw InputError({"--security", 0}, "'" + o.dds.security_dir +
                                            "' holds no governance.p7s (make it with "
                                            "scripts/make-certs)");
  if (!o.episode.field.empty()) sim_ode::load_field_config(o.episode.field);
}

// What a launch fixes before its team starts: the scenario, loaded and expanded once, the end
// condition, the programs, and the predictions (an edit of the scenario during the run changes
// nothing), on a grid over the whole horizon; the report shows the part the run used.
struct LaunchInputs {
  std::vector<std::string> sets;
  comm::LinkFaults delay;  // the law of --delay (its loss unused)
  analysis::Scenario scenario;
  analysis::ScenarioNet net;
  std::string until;
  std::vector<std::string> robots;
  std::string robot_bin, sim_bin;
  std::vector<double> grid;
  Predictions predicted;
};

}  // namespace

void check_launch(const LaunchOptions& o) {
  check_launch_options(o);
  parse_delay(o.faults.delay);
  // Built as well as loaded: a measure or condition that does not parse is found only then.
  const analysis::Scenario scenario = analysis::load_scenario(o.scenario, effective_sets(o));
  check_rendezvous_delay(scenario, parse_delay(o.faults.delay));
  const analysis::ScenarioNet net = analysis::build_scenario(scenario);
  if (!o.episode.until.empty())
    check_until(scenario, net, until_condition(scenario, o.episode.until));
  // The second model is loaded with the same overrides when the prediction is made.
  if (!o.identified.empty())
    analysis::build_scenario(analysis::load_scenario(o.identified, effective_sets(o)));
}

namespace {

LaunchInputs prepare_launch(const LaunchOptions& o, const std::atomic<bool>& interrupted) {
  LaunchInputs in;
  in.sets = effective_sets(o);
  in.delay = parse_delay(o.faults.delay);
  in.scenario = analysis::load_scenario(o.scenario, in.sets);
  check_rendezvous_delay(in.scenario, in.delay);
  in.net = analysis::build_scenario(in.scenario);
  if (!o.episode.until.empty()) {
    in.until = until_condition(in.scenario, o.episode.until);
    check_until(in.scenario, in.net, in.until);
  }
  in.robots = in.scenario.robots.empty() ? std::vector<std::string>{"R1"} : in.scenario.robots;
  in.robot_bin = find_executable("tasknet-robot", "TASKNET_ROBOT");
  in.sim_bin = find_executable("tasknet-sim", "TASKNET_SIM");
  WarningPolicy warnings(o.strict, [&o](const std::string& line) { o.observer->warning(line); });
  if (o.episode.world == team_options::World::kOde)
    check_field_predicates(in.scenario, in.net, in.until, o.force, warnings);
  if (!o.collect) check_lint(in.scenario, in.net, o.force, warnings);
  if (!in.until.empty()) in.grid = prediction_grid(o.episode.max_time);
  for (const std::string& p : o.faults.partitions) comm::checked_partition(p, in.robots);
  // What the analysis has no model of yet: predicting without it would judge another channel.
  const char* unmodelled = !o.faults.partitions.empty() ? "a --partition" : nullptr;
  if (!o.collect && o.predict && !unmodelled)
    in.predicted = predict_both(o, in.scenario, in.net, in.grid, interrupted);
  else if (!o.collect)
    in.predicted.error =
        o.predict ? std::string("not computed: the analysis has no model of ") + unmodelled
                  : "not computed (--no-prediction)";
  return in;
}

// Where the team of a point runs and writes.
struct TeamPlace {
  int domain = 0;
  int domain_lock = -1;  // the lock's descriptor, which the team's processes inherit
  std::string team_id;
  fs::path dir;
  comm::ParticipantOptions dds;               // every process's DDS options
  const SimulatedNetwork* network = nullptr;  // --netns: the team's simulated hosts
};

constexpr const char* kServerHost = "discovery-server";  // --netns: its host's name
constexpr int kServerPort = 11811;                       // Fast DDS's default server port

// --netns: the discovery server, the world and every robot each on a host of its own.
std::vector<std::string> team_hosts(const std::vector<std::string>& robots) {
  std::vector<std::string> hosts = {kServerHost, "world"};
  hosts.insert(hosts.end(), robots.begin(), robots.end());
  return hosts;
}

// A process's command line, run on its simulated host under --netns.
std::vector<std::string> on_host(const TeamPlace& place, const std::string& host,
                                 const std::vector<std::string>& argv) {
  return place.network ? place.network->wrap(host, argv) : argv;
}

// The team's transport. Between simulated hosts, UDP only: shared memory would bypass their
// network. Under the restart policy too: a process killed by a signal can leave its
// shared-memory port broken for the process that takes its place (matched, but no data arrives;
// Fast DDS issue #5053).
std::string team_transport(const LaunchOptions& o, const TeamPlace& place) {
  const bool udp_only = place.network || o.restart == team_options::RestartPolicy::kRestart;
  return udp_only && o.dds.transport == "default" ? "udp" : o.dds.transport;
}

// The DDS options every process of the team gets.
comm::ParticipantOptions team_dds(const LaunchOptions& o, const TeamPlace& place) {
  comm::ParticipantOptions dds;
  dds.domain = place.domain;
  dds.team = place.team_id;
  dds.transport = team_transport(o, place);
  // A frozen robot must outlive its liveness bound in DDS too: dropped and matched again, it
  // would lose the messages sent to it meanwhile.
  dds.lease_ms = std::max(3000, 2 * o.episode.liveness_ms);
  if (place.network) {
    dds.any_interface = true;
    dds.discovery_server = place.network->address(kServerHost) + ":" + std::to_string(kServerPort);
  } else {
    dds.discovery_server = o.dds.discovery_server;
  }
  if (!o.dds.security_dir.empty()) dds.security_dir = fs::absolute(o.dds.security_dir).string();
  return dds;
}

// The point's parameters as the results name them: the overrides, and the delay law.
json point_parameters(const LaunchOptions& o, const LaunchInputs& in) {
  json parameters = json::object();
  for (const std::string& s : in.sets) {
    const auto eq = s.find('=');
    if (eq != std::string::npos) parameters[s.substr(0, eq)] = s.substr(eq + 1);
  }
  if (in.delay.law != comm::DelayLaw::kNone) parameters["delay"] = o.faults.delay;
  return parameters;
}

json launch_config(const LaunchOptions& o, const LaunchInputs& in, const TeamPlace& place,
                   const json& parameters) {
  json config = {{"scenario", fs::absolute(o.scenario).lexically_normal().string()},
                 {"name", in.scenario.name},
                 {"world", team_options::name(o.episode.world)},
                 {"field", o.episode.field},
                 {"episodes", o.episode.episodes},
                 {"seed", o.episode.seed},
                 {"domain", place.domain},
                 {"team", place.team_id},
                 {"mode", team_options::name(o.episode.mode)},
                 {"max_time", o.episode.max_time},
                 {"until", o.episode.until},
                 {"sets", in.sets},
                 {"parameters", parameters},
                 {"robots", in.robots},
                 {"restart", team_options::name(o.restart)},
                 {"transport", team_transport(o, place)},
                 {"discovery_server", o.dds.discovery_server},
                 {"partitions", o.faults.partitions},
                 {"burst", o.faults.burst},
                 {"liveness_bound_ms", o.episode.liveness_ms},
                 {"security", !o.dds.security_dir.empty()},
                 {"identified", o.identified},
                 {"identity", launch_identity(o)}};
  if (place.network) config["netns"] = place.network->describe();
  return config;
}

// A robot's K-th restart writes its own trace (robot_process_stem), and draws from its own
// seed: the first process's trace stays whole for `tasknet trace check`, and the new process
// does not repeat the random choices of the episodes already run.
std::uint64_t robot_seed(std::uint64_t seed, int restart) {
  return seed + static_cast<std::uint64_t>(restart) * 0x9E3779B97F4A7C15ull;
}

// The team's programs log at --log-level L, or warnings and errors only.
team_options::LogOptions team_log(const LaunchOptions& o) {
  team_options::LogOptions log;
  log.level = o.log_level;
  log.quiet = o.log_level.empty();
  return log;
}

std::vector<std::string> robot_arguments(const LaunchOptions& o, const LaunchInputs& in,
                                         const TeamPlace& place, const std::string& robot,
                                         int restart) {
  team_options::RobotRunOptions r;
  r.scenario = o.scenario;
  r.sets = in.sets;
  r.robot = robot;
  r.seed = robot_seed(o.episode.seed, restart);
  r.trace = (place.dir / "traces" / (robot_process_stem(robot, restart) + ".jsonl")).string();
  r.liveness_ms = o.episode.liveness_ms;
  r.collect = o.collect;
  r.dds = place.dds;
  r.team_given = true;
  r.log = team_log(o);
  // --loss and --burst reach the robots through the scenario (comm.loss, comm.burst); a delay the
  // model has no law for is given to them directly, and the loss stays the scenario's.
  if (in.delay.law == comm::DelayLaw::kFixed || in.delay.law == comm::DelayLaw::kUniform)
    r.faults.delay = o.faults.delay;
  r.faults.partitions = o.faults.partitions;
  // One seed for the partitions' random starts, restarted robots included: both ends agree.
  if (!o.faults.partitions.empty()) r.partition_seed = o.episode.seed;
  std::vector<std::string> a = {in.robot_bin};
  r.write(a);
  return a;
}

std::vector<std::string> world_arguments(const LaunchOptions& o, const LaunchInputs& in,
                                         const TeamPlace& place) {
  team_options::WorldRunOptions w;
  w.scenario = o.scenario;
  w.sets = in.sets;
  w.episode = o.episode;
  w.episode.until = in.until;
  w.trace = (place.dir / "traces" / "world.jsonl").string();
  w.dds = place.dds;
  w.team_given = true;
  w.log = team_log(o);
  // Under the restart policy a lost robot aborts its episode instead of ending the run.
  if (o.restart == team_options::RestartPolicy::kRestart) w.rejoin_timeout = kRejoinSeconds;
  if (o.episode.world == team_options::World::kOde && (o.stall_time || !o.collect))
    w.stall_time = o.stall_time.value_or(o.episode.max_time);
  std::vector<std::string> a = {in.sim_bin};
  w.write(a);
  return a;
}

std::unique_ptr<TeamProcess> start_robot(const LaunchOptions& o, const LaunchInputs& in,
                                         const TeamPlace& place, const std::string& robot,
                                         int restart) {
  const fs::path logs = place.dir / "logs";
  const std::string stem = robot_process_stem(robot, restart);
  return std::make_unique<TeamProcess>(
      robot, on_host(place, robot, robot_arguments(o, in, place, robot, restart)),
      (logs / (stem + ".out")).string(), (logs / (stem + ".log")).string(), place.domain_lock);
}

// A tasknet monitor of the team (--monitor): a watcher, outside the team's supervision — the run
// neither waits for it nor fails with it.
std::unique_ptr<TeamProcess> start_monitor(const LaunchOptions& o, const TeamPlace& place) {
  std::vector<std::string> argv = {find_executable("tasknet", "TASKNET_CLI"),
                                   "monitor",
                                   "--run",
                                   place.dir.string(),
                                   "--port",
                                   std::to_string(o.monitor_port),
                                   "--bind",
                                   o.monitor_bind,
                                   "--ready-file",
                                   (place.dir / "logs" / "monitor.address").string()};
  comm::write_participant_options(place.dds, argv);
  const fs::path logs = place.dir / "logs";
  return std::make_unique<TeamProcess>("monitor", argv, (logs / "monitor.out").string(),
                                       (logs / "monitor.log").string(), place.domain_lock);
}

// Waits (at most 20 s) until the monitor serves its page, so that it sees the team from its
// first line; says where. A monitor that failed is reported, and the run goes on without it.
void announce_monitor(TeamProcess& monitor, const TeamPlace& place, RunObserver& observer) {
  const fs::path ready = place.dir / "logs" / "monitor.address";
  const auto until = SteadyClock::now() + std::chrono::seconds(20);
  while (monitor.running() && !fs::exists(ready) && SteadyClock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (fs::exists(ready)) {
    std::ifstream in(ready);
    std::string address;
    std::getline(in, address);
    observer.message("tasknet launch: the team's monitor is on " + address);
  } else {
    // Said, not refused under --strict: the run does not depend on its watcher.
    WarningPolicy(false, [&](const std::string& line) { observer.warning(line); })
        .warn({"tasknet launch", 0}, "the monitor did not start (see " +
                                         (place.dir / "logs" / "monitor.log").string() +
                                         "); the run goes on without it");
  }
}

// One row per episode: its end, its time and each probability measure's outcome.
std::string episodes_csv(const analysis::ScenarioNet& net, const std::vector<json>& episodes) {
  std::ostringstream csv;
  csv << "episode,end,time";
  for (const auto& m : net.measures)
    if (m.kind == analysis::MeasureKind::kProbability) csv << "," << m.name;
  csv << "\n";
  for (const json& e : episodes) {
    csv << e.value("episode", 0) << "," << e.value("end", "") << "," << e.value("time", 0.0);
    for (const auto& m : net.measures)
      if (m.kind == analysis::MeasureKind::kProbability)
        csv << "," << (e.contains("measures") && e["measures"].value(m.name, false) ? 1 : 0);
    csv << "\n";
  }
  return csv.str();
}

// results.json and episodes.csv from what the world has recorded so far; written during the run
// too (marked unfinished), so that a launcher killed mid-run leaves readable results.
class PointResults {
 public:
  PointResults(const LaunchOptions& o, const LaunchInputs& in, const TeamPlace& place, json config,
               json parameters)
      : o_(o),
        in_(in),
        place_(place),
        config_(std::move(config)),
        parameters_(std::move(parameters)),
        start_(SteadyClock::now()) {}

  // The point as the world has recorded it so far, without writing anything.
  json point(const std::string& failure) const {
    std::vector<json> episodes, aborted;
    read_episodes(episodes, aborted);
    return point_of(episodes, aborted, failure);
  }

  // Throws std::runtime_error naming the file when one cannot be written (a full disk).
  json write(const std::string& failure) const {
    std::vector<json> episodes, aborted;
    read_episodes(episodes, aborted);
    analysis::write_file_atomically((place_.dir / "episodes.csv").string(),
                                    episodes_csv(in_.net, episodes));
    const json point = point_of(episodes, aborted, failure);
    const json results = {{"format", "tasknet-results/1"},
                          {"scenario", config_["scenario"]},
                          {"name", in_.scenario.name},
                          {"description", in_.scenario.description},
                          {"source", in_.scenario.source},
                          {"config", placement_free(config_)},
                          {"versions",
                           {{"tasknet", TASKNET_VERSION},
                            {"fastdds", comm::fastdds_version()},
                            {"ode", sim_ode::ode_version()}}},
                          {"points", json::array({point})}};
    analysis::write_file_atomically((place_.dir / "results.json").string(), results.dump(2) + "\n");
    write_run_record(place_.dir, config_, seconds());
    return point;
  }

  fs::path world_out() const { return place_.dir / "logs" / "world.out"; }

  // An aborted episode (a robot lost in it) has no outcome: it is listed, never counted.
  void read_episodes(std::vector<json>& episodes, std::vector<json>& aborted) const {
    if (!fs::exists(world_out())) return;
    for (json& e : read_json_lines(world_out().string()))
      (is_aborted(e) ? aborted : episodes).push_back(std::move(e));
  }
  double seconds() const {
    return std::chrono::duration<double>(SteadyClock::now() - start_).count();
  }

 private:
  json point_of(const std::vector<json>& episodes, const std::vector<json>& aborted,
                const std::string& failure) const {
    std::map<std::string, int> ends;
    for (const json& e : episodes) ++ends[e.value("end", "?")];
    const Predictions& predicted = in_.predicted;
    const json curve = in_.until.empty() ? json::object()
                                         : end_time_curve(in_.until, in_.grid, episodes, predicted);
    const auto [messages, action_time] = robot_counts(place_.dir, in_.robots, episodes);
    const json& prediction = predicted.handwritten;
    const bool complete = failure.empty() &&
                          static_cast<int>(episodes.size() + aborted.size()) == o_.episode.episodes;
    json aborted_list = json::array();
    std::map<std::string, int> aborted_reasons;
    for (const json& e : aborted) {
      aborted_list.push_back({{"episode", e.value("episode", 0)},
                              {"reason", e.value("reason", "")},
                              {"time", e.value("time", 0.0)}});
      ++aborted_reasons[e.value("reason", "")];
    }
    json point = {{"parameters", parameters_},
                  {"world", team_options::name(o_.episode.world)},
                  {"episodes_requested", o_.episode.episodes},
                  {"episodes", episodes.size()},
                  {"episodes_aborted", aborted.size()},
                  {"aborted_reasons", aborted_reasons},
                  {"aborted", aborted_list},
                  {"complete", complete},
                  {"seed", o_.episode.seed},
                  {"measures", measure_point(in_.net, episodes, predicted)},
                  {"ends", ends},
                  {"messages", messages},
                  {"action_share", action_time},
                  {"curve", curve},
                  {"verdicts", prediction.value("verdicts", json::array())},
                  {"states", prediction.value("states", 0)}};
    if (!predicted.error.empty()) point["prediction_error"] = predicted.error;
    // Which engine made each prediction, and how (docs/statistical.md).
    for (const auto& [key, p] : {std::pair{"handwritten", &predicted.handwritten},
                                 std::pair{"identified", &predicted.identified}}) {
      if (!p->contains("engine")) continue;
      json engine = {{"engine", (*p)["engine"]}};
      if (p->contains("simulation")) engine["simulation"] = (*p)["simulation"];
      point["prediction_engine"][key] = engine;
    }
    if (!o_.identified.empty()) {
      point["identified_scenario"] = fs::absolute(o_.identified).lexically_normal().string();
      if (!predicted.identified_error.empty())
        point["identified_error"] = predicted.identified_error;
    }
    if (!failure.empty()) point["failure"] = failure;
    return point;
  }

  const LaunchOptions& o_;
  const LaunchInputs& in_;
  const TeamPlace& place_;
  json config_, parameters_;
  SteadyClock::time_point start_;
};

// The progress line: episodes so far, the first measure's count, messages dropped.
class LaunchProgress {
 public:
  LaunchProgress(const LaunchInputs& in, const TeamPlace& place, int episodes,
                 const PointResults& results, RunObserver& observer)
      : observer_(observer),
        in_(in),
        traces_(place.dir / "traces"),
        episodes_(episodes),
        results_(results),
        world_(results.world_out()) {}

  void show() {
    const auto& measures = in_.net.measures;
    for (const std::string& line : world_.lines()) {
      try {
        const json e = json::parse(line);
        if (is_aborted(e)) {
          ++aborted_;
          continue;
        }
        ++shown_;
        if (!measures.empty() && e.contains("measures"))
          outcomes_ += e["measures"].value(measures.front().name, false);
      } catch (const json::exception&) {
        // not an episode line
      }
    }
    for (const std::string& r : in_.robots)  // a restarted robot's new trace joins in
      for (const fs::path& file : robot_trace_files(traces_, r))
        robot_traces_.try_emplace(file.string(), file);
    for (auto& [file, tail] : robot_traces_)
      for (const std::string& line : tail.lines())
        dropped_ += line.find("\"kind\":\"dropped\"") != std::string::npos;
    std::string outcome;
    if (!measures.empty() && shown_ > 0)
      outcome = " · " + measures.front().name + " " + std::to_string(outcomes_) + "/" +
                std::to_string(shown_);
    const std::string aborted =
        aborted_ ? " (" + std::to_string(aborted_) + " aborted)" : std::string();
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.1f s", results_.seconds());
    observer_.progress(in_.scenario.name + ": episode " + std::to_string(shown_ + aborted_) + "/" +
                       std::to_string(episodes_) + aborted + outcome + " · " +
                       std::to_string(dropped_) + " messages dropped · " + seconds);
  }

 private:
  RunObserver& observer_;
  const LaunchInputs& in_;
  fs::path traces_;
  int episodes_;
  const PointResults& results_;
  FileTail world_;
  std::map<std::string, FileTail> robot_traces_;
  std::size_t shown_ = 0, aborted_ = 0, outcomes_ = 0, dropped_ = 0;
};

// Watches the team until the world ends: restarts a robot that died (restart policy), rewrites
// the results now and then, shows progress. Returns why the run failed (empty: it did not).
std::string supervise(const LaunchOptions& o, const LaunchInputs& in, const TeamPlace& place,
                      TeamProcess& world, std::vector<std::unique_ptr<TeamProcess>>& team,
                      const PointResults& results, const std::atomic<bool>& interrupted,
                      int& status) {
  RunObserver& observer = *o.observer;
  LaunchProgress progress(in, place, o.episode.episodes, results, observer);
  double last_line = -1e9, last_results = 0, results_every = 10;
  int restarts = 0;
  std::map<std::string, int> restarts_of;
  std::string failure;
  while (world.running()) {
    if (interrupted.load()) {
      status = exit_status::kInterrupted;
      failure = "interrupted";
      break;
    }
    for (auto& r : team) {
      if (r->running()) continue;
      if (r->status() == 0) {
        // A robot stops cleanly when the world tells it the run is over: give the world a moment
        // to end too before calling it a failure.
        const auto until = SteadyClock::now() + std::chrono::seconds(3);
        while (world.running() && SteadyClock::now() < until)
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        if (!world.running()) break;
      }
      if (o.restart == team_options::RestartPolicy::kRestart && restarts < kMaxRestarts) {
        observer.message("tasknet launch: " + r->name() + " exited (status " +
                         std::to_string(r->status()) + "); restarting it");
        ++restarts;
        r = start_robot(o, in, place, r->name(), ++restarts_of[r->name()]);
        continue;
      }
      failure = r->name() + " exited with status " + std::to_string(r->status());
    }
    if (!failure.empty()) {
      status = exit_status::kRunFailed;
      break;
    }
    const double now_s = results.seconds();
    if (o.progress && (observer.live() || now_s - last_line >= 5)) {
      last_line = now_s;
      progress.show();
    }
    if (now_s - last_results >= results_every) {
      // Rewriting costs a read of every trace: never more than a fifth of the time.
      const auto began = SteadyClock::now();
      try {
        results.write(kUnfinished);
      } catch (const std::runtime_error& e) {
        // The disk is full (or the directory went): going on would lose what the robots record.
        status = exit_status::kRunFailed;
        failure = e.what();
        break;
      }
      const double took = std::chrono::duration<double>(SteadyClock::now() - began).count();
      results_every = std::max(10.0, 5 * took);
      last_results = now_s;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  // Off a terminal the last periodic line may be seconds old: the final counts end the log.
  if (o.progress && !observer.live()) progress.show();
  if (o.progress) observer.end_progress();
  return failure;
}

// Stops whatever still runs: the world tells the robots to stop at its end; a signal does the
// rest. Returns the world's exit status.
int stop_team(TeamProcess& world, std::vector<std::unique_ptr<TeamProcess>>& team) {
  auto wait_all = [&](std::chrono::milliseconds grace) {
    const auto deadline = SteadyClock::now() + grace;
    while (SteadyClock::now() < deadline &&
           (world.running() ||
            std::any_of(team.begin(), team.end(), [](auto& r) { return r->running(); })))
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  };
  // A world that ended by itself has told the robots to stop: they get a moment to finish.
  if (!world.running()) wait_all(std::chrono::seconds(5));
  // The rest are told at once and given one grace period together: one after the other, sixty
  // robots still loading their plan took minutes to stop after Ctrl-C.
  if (world.running()) world.signal(SIGTERM);
  for (auto& r : team)
    if (r->running()) r->signal(SIGTERM);
  wait_all(std::chrono::seconds(3));
  // Killed all at once, then reaped: each kill-and-wait in turn waits for one exit at a time.
  world.signal(SIGKILL);
  for (auto& r : team) r->signal(SIGKILL);
  world.stop(std::chrono::milliseconds(0));
  for (auto& r : team) r->stop(std::chrono::milliseconds(0));
  return world.status();
}

// How the world ended, when it ended the run: killed by a signal, or exited with a status.
std::string world_failure(int world_status, const TeamPlace& place) {
  const std::string log = (place.dir / "logs" / "world.log").string();
  const bool killed =
      world_status > 128 && world_status < 128 + NSIG && world_status != exit_status::kInterrupted;
  if (!killed)
    return "the world exited with status " + std::to_string(world_status) + " (see " + log + ")";
  return "the world was killed by signal " + std::to_string(world_status - 128) + " (SIG" +
         sigabbrev_np(world_status - 128) +
         "); the robots were stopped, the episodes it finished are kept (see " + log + ")";
}

// The robots that ended with a failure of their own (a trace they could not write, bad input):
// each is named, so that a run stopped by one failure does not hide the others.
std::string robot_failures(const std::vector<std::unique_ptr<TeamProcess>>& team,
                           const TeamPlace& place, const std::string& said) {
  std::string out;
  for (const auto& r : team) {
    const int st = r->status();
    if (st == 0 || st > 128) continue;  // finished, or stopped by the launcher's signal
    if (said.find(r->name() + " exited") != std::string::npos) continue;
    out += (out.empty() ? "" : "; ") + r->name() + " exited with status " + std::to_string(st) +
           " (see " + (place.dir / "logs" / (r->name() + ".log")).string() + ")";
  }
  return out;
}

// An argument as a POSIX shell reads it back.
std::string shell_quoted(const std::string& a) {
  if (!a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789-_./:=@,+%") == std::string::npos)
    return a;
  std::string out = "'";
  for (char c : a) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string command_line(const std::vector<std::string>& argv) {
  std::string out;
  for (const std::string& a : argv) out += (out.empty() ? "" : " ") + shell_quoted(a);
  return out;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> dry_run(const LaunchOptions& options) {
  LaunchOptions o = options;
  o.predict = false;                 // a dry run computes nothing
  if (o.out.empty()) o.out = "OUT";  // no --out yet: its place in the command lines
  check_launch_options(o);
  const std::atomic<bool> never{false};
  const LaunchInputs in = prepare_launch(o, never);
  TeamPlace place;
  {
    // The domain it would take now (a run may find another taken by then).
    const DomainLock lock = DomainLock::acquire(o.dds.domain);
    place.domain = lock.domain();
  }
  place.team_id = o.dds.team.empty() ? unique_team_id(in.scenario.name) : o.dds.team;
  place.dir = o.out;
  place.dds = team_dds(o, place);
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& r : in.robots)
    out.emplace_back(r, command_line(robot_arguments(o, in, place, r, 0)));
  out.emplace_back("world", command_line(world_arguments(o, in, place)));
  return out;
}

LaunchReport launch_point(const LaunchOptions& o, const std::atomic<bool>& interrupted) {
  check_launch_options(o);
  const OutLock out_lock = OutLock::acquire(o.out);
  refuse_other_kind_of_run(o.out, RunKind::kLaunch);
  LaunchInputs in;
  try {
    in = prepare_launch(o, interrupted);
  } catch (const PredictionInterrupted&) {
    return {exit_status::kInterrupted, json(), "interrupted while predicting; nothing ran"};
  }
  const DomainLock domain_lock = DomainLock::acquire(o.dds.domain);
  TeamPlace place;
  place.domain = domain_lock.domain();
  place.domain_lock = domain_lock.fd();
  place.team_id = o.dds.team.empty() ? unique_team_id(in.scenario.name) : o.dds.team;
  place.dir = o.out;
  std::optional<SimulatedNetwork> network;  // outlives every process of the team
  if (o.netns) {
    try {
      network.emplace(place.domain, team_hosts(in.robots));
    } catch (const std::runtime_error& e) {
      return {exit_status::kRunFailed, json(),
              std::string("cannot make the simulated hosts (--netns): ") + e.what()};
    }
    place.network = &*network;
  }
  place.dds = team_dds(o, place);
  fs::create_directories(place.dir / "traces");
  fs::create_directories(place.dir / "logs");
  const json parameters = point_parameters(o, in);
  const json config = launch_config(o, in, place, parameters);
  const PointResults results(o, in, place, config, parameters);
  try {
    analysis::write_file_atomically((place.dir / "config.json").string(), config.dump(2) + "\n");
    // What the run is judged against, for whoever watches it before results.json is written.
    analysis::write_file_atomically((place.dir / "prediction.json").string(),
                                    to_json(in.predicted).dump() + "\n");
    // An unfinished results.json from the start: a disk that fills up later keeps this one or a
    // later one whole (each is written whole or not at all).
    results.write(kUnfinished);
  } catch (const std::runtime_error& e) {
    return {exit_status::kRunFailed, json(), std::string(e.what()) + "; nothing was started"};
  }

  std::unique_ptr<TeamProcess> server;
  if (network) {
    const std::vector<std::string> argv = {
        find_executable("fast-discovery-server", "TASKNET_DISCOVERY_SERVER"),
        "-i",
        "0",
        "-l",
        network->address(kServerHost),
        "-p",
        std::to_string(kServerPort)};
    server = std::make_unique<TeamProcess>(kServerHost, network->wrap(kServerHost, argv),
                                           (place.dir / "logs" / "discovery-server.out").string(),
                                           (place.dir / "logs" / "discovery-server.log").string(),
                                           place.domain_lock);
  }
  std::unique_ptr<TeamProcess> monitor;
  if (o.monitor_port > 0) {
    monitor = start_monitor(o, place);
    announce_monitor(*monitor, place, *o.observer);
  }
  // The team: robots first, so that the world finds them.
  std::vector<std::unique_ptr<TeamProcess>> team;
  for (const std::string& r : in.robots) {
    if (interrupted.load()) break;  // Ctrl-C while the team starts: start no more
    team.push_back(start_robot(o, in, place, r, 0));
  }
  TeamProcess world("world", on_host(place, "world", world_arguments(o, in, place)),
                    results.world_out().string(), (place.dir / "logs" / "world.log").string(),
                    place.domain_lock);

  LaunchReport report;
  std::string failure = supervise(o, in, place, world, team, results, interrupted, report.status);
  const int world_status = stop_team(world, team);
  if (server) server->stop(std::chrono::milliseconds(2000));
  if (monitor) monitor->stop(std::chrono::milliseconds(2000));
  if (failure.empty() && world_status != 0) {
    // The world owns the episodes: without it the run cannot go on, whatever the restart policy.
    failure = world_failure(world_status, place);
    report.status = world_status == exit_status::kInterrupted ? exit_status::kInterrupted
                                                              : exit_status::kRunFailed;
  }
  if (const std::string others = robot_failures(team, place, failure); !others.empty()) {
    failure += (failure.empty() ? "" : "; ") + others;
    if (report.status == exit_status::kOk) report.status = exit_status::kRunFailed;
  }
  try {
    report.point = results.write(failure);
  } catch (const std::runtime_error& e) {
    report.status = exit_status::kRunFailed;
    failure += (failure.empty() ? "" : "; ") + std::string(e.what()) +
               " (results.json is the last one written, marked unfinished)";
    report.point = results.point(failure);
  }
  report.message = failure;
  return report;
}

}  // namespace tasknet::runtime
