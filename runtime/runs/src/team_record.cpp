#include "tasknet/runs/team_record.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "tasknet/analysis/file_io.hpp"
#include "tasknet/comm/faults.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/framework/plan.hpp"
#include "tasknet/runs/episodes.hpp"
#include "tasknet/runs/statistics.hpp"

namespace tasknet::runtime {

namespace fs = std::filesystem;
using nlohmann::json;
using tasknet::InputError;

namespace {

// The keys the readers of a run use, checked once: a config.json edited by hand or damaged is
// told which key is wrong rather than failing later where the key is used.
void check_config_types(const fs::path& file, const json& config) {
  if (!config.is_object())
    throw InputError({file.string(), 1},
                     std::string("not a launch configuration: expected a JSON object, got ") +
                         config.type_name());
  auto wrong = [&](const char* key, const char* expected) {
    return InputError({file.string(), 0}, std::string("'") + key + "' must be " + expected +
                                              ", got " + config[key].type_name());
  };
  for (const char* key : {"scenario", "name", "world", "until", "team"})
    if (config.contains(key) && !config[key].is_string()) throw wrong(key, "a text");
  for (const char* key : {"sets", "robots"})
    if (config.contains(key)) {
      const json& v = config[key];
      if (!v.is_array() ||
          !std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_string(); }))
        throw wrong(key, "a list of texts");
    }
  for (const char* key : {"parameters", "identity"})
    if (config.contains(key) && !config[key].is_object()) throw wrong(key, "an object");
}

std::optional<RunDirectory> launch_directory(const fs::path& dir) {
  const fs::path config = dir / "config.json";
  if (!fs::is_regular_file(config) || !fs::is_directory(dir / "traces")) return std::nullopt;
  json parsed;
  try {
    parsed = json::parse(analysis::read_text_file(config.string()));
  } catch (const json::exception& e) {
    throw InputError({config.string(), 1}, std::string("not a launch configuration: ") + e.what());
  }
  check_config_types(config, parsed);
  return RunDirectory{dir, std::move(parsed)};
}

// Two runs of one team id are one run (a copied directory); two lockstep runs of one
// configuration and seed are the same episodes run twice (the lockstep world repeats them byte for
// byte). Either would count its episodes twice.
void refuse_shared_episodes(const std::vector<RunDirectory>& runs, const std::string& option) {
  for (std::size_t i = 0; i < runs.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      const json &a = runs[j].config, &b = runs[i].config;
      const std::string team = a.value("team", "");
      const bool one_team = !team.empty() && team == b.value("team", "");
      const bool same_episodes = a.contains("identity") &&
                                 a["identity"] == b.value("identity", json()) &&
                                 a["identity"].value("mode", "") == "lockstep";
      if (!one_team && !same_episodes) continue;
      throw InputError({option, 0}, "the runs '" + runs[j].dir.string() + "' and '" +
                                        runs[i].dir.string() + "' hold the same episodes (" +
                                        (one_team ? "one team, " + team + ": a copy of one run?"
                                                  : "the same configuration and seed in lockstep") +
                                        "): they would count twice");
    }
}

}  // namespace

std::vector<RunDirectory> run_directories(const std::vector<std::string>& given,
                                          const std::string& option) {
  std::vector<RunDirectory> out;
  for (const std::string& g : given) {
    const fs::path dir(g);
    if (!fs::is_directory(dir)) throw InputError({option, 0}, "'" + g + "' is not a directory");
    if (auto run = launch_directory(dir)) {
      out.push_back(std::move(*run));
      continue;
    }
    std::vector<fs::path> points;
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.is_directory() && entry.path().filename().string().rfind("point-", 0) == 0)
        points.push_back(entry.path());
    std::sort(points.begin(), points.end());
    std::size_t found = 0;
    for (const fs::path& p : points)
      if (auto run = launch_directory(p)) {
        out.push_back(std::move(*run));
        ++found;
      }
    if (found == 0)
      throw InputError({option, 0},
                       "'" + g +
                           "' holds no run: expected a tasknet launch directory (config.json, "
                           "traces/) or a tasknet experiment directory (point-*/)");
  }
  // A run given twice (the same directory, another path to it, or an experiment and one of its
  // points) would count its episodes twice: intervals narrower than the data support.
  std::map<fs::path, std::string> seen;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const fs::path canonical = fs::canonical(out[i].dir);
    const auto [it, fresh] = seen.emplace(canonical, out[i].dir.string());
    if (!fresh)
      throw InputError({option, 0}, "the run '" + it->second + "' is given twice ('" +
                                        out[i].dir.string() +
                                        "' is the same one): its episodes would count twice");
  }
  refuse_shared_episodes(out, option);
  return out;
}

std::vector<fs::path> expected_traces(const RunDirectory& run) {
  std::vector<std::string> writers = run.config.value("robots", std::vector<std::string>{});
  writers.push_back("world");
  std::vector<fs::path> out;
  for (const std::string& w : writers) out.push_back(run.dir / "traces" / (w + ".jsonl"));
  return out;
}

std::vector<bool> initial_values(const analysis::TeamScope& scope, const analysis::Net& net) {
  std::map<std::string, bool> value;
  for (const analysis::PredicatePlaces& p : analysis::predicates_of(net))
    value[p.name] = net.place(p.positive).initial > 0;
  std::vector<bool> out;
  for (const std::string& p : scope.predicates) out.push_back(value[p]);
  return out;
}

namespace {

// One robot's trace, per episode: what changed and what it ran, by world update.
struct TickView {
  double time = 0;
  std::vector<std::pair<std::string, bool>> world;  // world predicates changed at this update
  std::optional<std::string> action;  // the action it runs after this update, if it changed
};

struct EpisodeView {
  std::map<std::uint64_t, TickView> ticks;
  double end = 0;
  bool ended = false;
};

// The first action of `active` the scope knows for this robot (communication actions are not
// action places: they never appear).
std::string running_action(const json& active, const std::set<std::string>& known) {
  for (const json& a : active)
    if (a.is_string() && known.count(a.get<std::string>())) return a.get<std::string>();
  return {};
}

std::map<std::uint64_t, EpisodeView> read_robot(const fs::path& trace,
                                                const std::set<std::string>& known) {
  std::map<std::uint64_t, EpisodeView> episodes;
  for (const json& line : read_json_lines(trace.string())) {
    const std::string ev = line.value("ev", "");
    const std::uint64_t episode = line.value("episode", std::uint64_t{0});
    if (episode == 0) continue;
    EpisodeView& e = episodes[episode];
    const std::uint64_t tick = line.value("tick", std::uint64_t{0});
    const double t = line.value("t", 0.0);
    if (ev == "predicates") {
      TickView& v = e.ticks[tick];
      v.time = t;
      for (const json& c : line.value("changes", json::array()))
        if (c.value("source", "") == "world")
          v.world.emplace_back(c.value("name", ""), c.value("value", false));
    } else if (ev == "actions") {
      TickView& v = e.ticks[tick];
      v.time = t;
      v.action = running_action(line.value("active", json::array()), known);
    } else if (ev == "episode" && line.value("action", "") == "end") {
      e.end = t;
      // An aborted episode (a robot lost in it) is no sample of the team's behaviour.
      e.ended = line.value("detail", "").rfind("aborted", 0) != 0;
    }
  }
  return episodes;
}

}  // namespace

analysis::TeamRecord read_team_record(const RunDirectory& run, const analysis::TeamScope& scope,
                                      const std::vector<bool>& initial) {
  analysis::TeamRecord record;
  record.robots = scope.robots;
  record.predicates = scope.predicates;
  std::map<std::string, std::uint32_t> position;
  for (std::uint32_t i = 0; i < scope.predicates.size(); ++i) position[scope.predicates[i]] = i;
  std::vector<std::map<std::uint64_t, EpisodeView>> robots;
  for (const std::string& r : scope.robots) {
    std::set<std::string> known;
    for (const analysis::ActionScope& a : scope.actions)
      if (a.robot == r) known.insert(a.name);
    // A restarted robot: its processes' traces hold different episodes.
    std::map<std::uint64_t, EpisodeView> episodes;
    for (const fs::path& file : robot_trace_files(run.dir / "traces", r))
      for (auto& [episode, view] : read_robot(file, known)) episodes[episode] = std::move(view);
    robots.push_back(std::move(episodes));
  }
  // Episodes every robot recorded to their end (a robot killed mid-episode leaves it out).
  for (const auto& [episode, first] : robots.front()) {
    bool complete = true;
    for (const auto& r : robots) complete = complete && r.count(episode) && r.at(episode).ended;
    if (!complete) continue;
    std::set<std::uint64_t> ticks;
    double end = 0;
    for (const auto& r : robots) {
      for (const auto& [tick, view] : r.at(episode).ticks) ticks.insert(tick);
      end = std::max(end, r.at(episode).end);
    }
    analysis::RecordedEpisode e;
    e.episode = episode;
    e.end = end;
    std::vector<bool> values = initial;
    std::vector<std::string> actions(robots.size());
    for (const std::uint64_t tick : ticks) {
      analysis::RecordedStep step;
      step.started.assign(robots.size(), false);
      // Every robot sees the same world predicates: take the changes from whoever wrote them.
      std::map<std::string, bool> world;
      for (std::size_t r = 0; r < robots.size(); ++r) {
        const auto& views = robots[r].at(episode).ticks;
        const auto it = views.find(tick);
        if (it == views.end()) continue;
        step.time = it->second.time;
        for (const auto& [name, value] : it->second.world) world[name] = value;
        if (it->second.action && *it->second.action != actions[r]) {
          actions[r] = *it->second.action;
          step.started[r] = !actions[r].empty();
        }
      }
      for (const auto& [name, value] : world) {
        const auto p = position.find(name);
        if (p == position.end() || values[p->second] == value) continue;
        values[p->second] = value;
        if (tick > 0) step.changed.push_back(p->second);
      }
      step.actions = actions;
      if (e.steps.empty()) {
        e.initial = values;  // the state the robots saw at the first update
        step.time = 0;
        step.changed.clear();
      }
      e.steps.push_back(std::move(step));
    }
    if (e.steps.empty()) continue;
    record.episodes.push_back(std::move(e));
  }
  return record;
}

namespace {

constexpr double kZ99 = 2.5758293035489004;

}  // namespace

json check_channel(const RunDirectory& run, const analysis::Scenario& scenario) {
  struct Seen {
    std::uint64_t sent = 0, dropped = 0;
    std::vector<double> delays;
  };
  std::map<std::string, Seen> seen;
  for (const std::string& r : scenario.robots)
    for (const fs::path& file : robot_trace_files(run.dir / "traces", r))
      for (const json& line : read_json_lines(file.string())) {
        if (line.value("ev", "") != "comm" || line.value("sender", "") != r) continue;
        const std::string kind = line.value("kind", "");
        if (kind != "sent" && kind != "dropped") continue;
        Seen& s = seen[line.value("message", "")];
        ++s.sent;
        if (kind == "dropped") ++s.dropped;
        s.delays.push_back(line.value("deliver_time", 0.0) - line.value("send_time", 0.0));
      }
  json out = json::array();
  for (const auto& [message, s] : seen) {
    const comm::LinkFaults model =
        comm::LinkFaults::from_model(scenario.request.comm.for_message(message));
    const auto [lo, hi] = wilson_interval(s.dropped, s.sent, kZ99);
    double mean = 0;
    for (double d : s.delays) mean += d;
    mean = s.delays.empty() ? 0 : mean / static_cast<double>(s.delays.size());
    // The mean of n exponential delays: an interval from the normal limit of the sample mean.
    const double half =
        s.delays.empty() ? 0 : kZ99 * mean / std::sqrt(static_cast<double>(s.delays.size()));
    const double model_delay = model.mean_delay();
    const bool loss_ok = model.loss >= lo && model.loss <= hi;
    const bool delay_ok = s.delays.size() < 2 || std::abs(mean - model_delay) <= half + 1e-9;
    out.push_back(
        {{"message", message},
         {"sent", s.sent},
         {"dropped", s.dropped},
         {"loss", s.sent ? static_cast<double>(s.dropped) / static_cast<double>(s.sent) : 0.0},
         {"loss_interval", {lo, hi}},
         {"model_loss", model.loss},
         {"mean_delay", mean},
         {"delay_interval", {std::max(0.0, mean - half), mean + half}},
         {"model_delay", model_delay},
         {"confidence", 0.99},
         {"agrees", loss_ok && delay_ok}});
  }
  return out;
}

}  // namespace tasknet::runtime
