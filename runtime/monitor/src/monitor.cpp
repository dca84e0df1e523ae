// tasknet monitor (see tasknet/monitor/monitor.hpp): the page model, the live feed and the replay.
#include "tasknet/monitor/monitor.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>

#include "net_drawing.hpp"
#include "page.hpp"
#include "page_server.hpp"
#include "predicate_line.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/comm/dds.hpp"
#include "tasknet/comm/trace_feed.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/executor/trace.hpp"
#include "tasknet/framework/plan.hpp"
#include "tasknet/msg/tasknet.h"
#include "tasknet/msg/tasknetPubSubTypes.h"
#include "tasknet/runs/episodes.hpp"
#include "tasknet/runs/point_measures.hpp"
#include "tasknet/runs/team_record.hpp"
#include "team_view.hpp"

namespace tasknet::runtime {

namespace fs = std::filesystem;
using monitor::TeamView;
using nlohmann::json;
using tasknet::InputError;
using SteadyClock = std::chrono::steady_clock;

namespace {

constexpr int kMonitorNice = 10;

// What the page needs of the scenario: the drawing, each robot's initial plan state and the
// place of each of its actions.
struct PageModel {
  std::string scenario_file;
  std::vector<std::string> sets;
  analysis::Scenario scenario;
  analysis::ScenarioNet net;
  std::vector<std::string> robots;
  std::map<std::string, std::vector<std::string>> initial_marked;
  json actions = json::object();
  monitor::NetDrawing drawing;
};

std::unique_ptr<PageModel> load_page_model(const std::string& file,
                                           const std::vector<std::string>& sets) {
  auto m = std::make_unique<PageModel>();
  m->scenario_file = file;
  m->sets = sets;
  m->scenario = analysis::load_scenario(file, sets);
  m->net = analysis::build_scenario(m->scenario);
  m->robots = m->scenario.robots.empty() ? std::vector<std::string>{"R1"} : m->scenario.robots;
  const analysis::Marking initial = m->net.expanded.net.initial_marking();
  for (const std::string& r : m->robots) {
    const analysis::PlanProgram program =
        analysis::PlanProgram::build(m->scenario, m->net.expanded, r);
    for (analysis::PlaceIndex p : program.robot_places())
      if (initial[p] > 0) m->initial_marked[r].push_back(m->net.expanded.net.place(p).id);
    json places = json::object();
    for (const analysis::ActionPlace& a : program.actions())
      places[a.name] = m->net.expanded.net.place(a.place).id;
    m->actions[r] = places;
  }
  m->drawing = monitor::draw_net(m->net.expanded);
  return m;
}

json page_config(const PageModel& m, const std::string& mode, const std::string& run,
                 std::size_t steps) {
  return {{"mode", mode},
          {"title", "TaskNet · " + m.scenario.name},
          {"scenario", m.scenario_file},
          {"sets", m.sets},
          {"robots", m.robots},
          {"actions", m.actions},
          {"run", run},
          {"steps", steps}};
}

// A launch's predicted-vs-measured rows, as its results.json will judge them.
class LaunchTable {
 public:
  LaunchTable(const PageModel& model, fs::path run) : model_(model), run_(std::move(run)) {}

  // Rereads the world's episode lines (at most once a second) and returns the rows.
  const json& rows() {
    const auto now = SteadyClock::now();
    if (now - read_ < std::chrono::seconds(1) && !rows_.is_null()) return rows_;
    read_ = now;
    read_predictions();
    rows_from(finished_episodes(run_ / "logs" / "world.out"));
    return rows_;
  }

  // The rows as they stood before episode `episode` began (a replay's step): the episodes that had
  // finished by then.
  json rows_before(std::uint32_t episode) {
    read_predictions();
    if (episodes_.empty()) episodes_ = finished_episodes(run_ / "logs" / "world.out");
    std::vector<json> before;
    for (const json& e : episodes_)
      if (e.value("episode", 0u) < episode) before.push_back(e);
    rows_from(before);
    return rows_;
  }

 private:
  void read_predictions() {
    if (until_.empty()) {  // the run's end condition, as config.json names it
      std::ifstream in(run_ / "config.json");
      try {
        if (in) until_ = json::parse(in).value("until", "");
      } catch (const json::exception&) {
        // still being written: read again next time
      }
    }
    if (!predictions_) {
      const fs::path file = run_ / "prediction.json";
      std::ifstream in(file);
      if (in) {
        try {
          predictions_ = predictions_from_json(json::parse(in));
        } catch (const json::exception&) {
          // still being written: read again next time
        }
      }
    }
  }

  void rows_from(const std::vector<json>& episodes) {
    const Predictions predictions = predictions_.value_or(Predictions{});
    const json point = measure_point(model_.net, episodes, predictions);
    rows_ = json::array();
    for (const auto& [name, m] : point.items()) add_rows(name, m);
    add_timing_row(episodes, predictions);
  }

  // The time to the end: the measured P(end by t) against the predicted curve, judged by the
  // Kolmogorov–Smirnov test as the results will judge it.
  void add_timing_row(const std::vector<json>& episodes, const Predictions& predictions) {
    const json& curve = predictions.handwritten.value("until_curve", json());
    if (!curve.is_object() || !curve.contains("times")) return;
    const json c =
        end_time_curve(until_, curve["times"].get<std::vector<double>>(), episodes, predictions);
    json row = {{"measure", "P(" + until_ + " by t)"},
                {"kind", "timing"},
                {"count", episodes.size()},
                {"n", episodes.size()}};
    if (!c.contains("ks_test") || !c["ks_test"].contains("handwritten")) {
      row["verdict"] = "no episodes yet";
    } else {
      const json& t = c["ks_test"]["handwritten"];
      row["proportion"] = t["distance"];
      char text[160];
      std::snprintf(text, sizeof text,
                    "%s: largest gap %.3f %s critical %.3f (Kolmogorov–Smirnov, 99 %%)",
                    t.value("agrees", false) ? "agrees" : "differs", t.value("distance", 0.0),
                    t.value("agrees", false) ? "≤" : ">", t.value("critical", 0.0));
      row["verdict"] = text;
    }
    rows_.push_back(row);
  }

  void add_rows(const std::string& name, const json& m) {
    const std::uint64_t n = m.value("n", 0);
    json row = {{"measure", name},
                {"kind", "at the end of an episode"},
                {"count", m.value("count", 0)},
                {"n", n},
                {"proportion", m.value("proportion", 0.0)},
                {"interval", m.value("interval", json::array({0.0, 1.0}))}};
    if (m.contains("prediction")) row["predicted"] = m["prediction"];
    row["verdict"] = verdict(n, m, "inside");
    rows_.push_back(row);
    if (!m.contains("time_share")) return;
    const json& share = m["time_share"];
    json shares = {{"measure", name},
                   {"kind", "share of time"},
                   {"count", share.value("batches", 0)},
                   {"n", share.value("batches", 0)},
                   {"proportion", share.value("mean", 0.0)},
                   {"interval", share.value("interval", json::array({0.0, 1.0}))}};
    if (share.contains("prediction")) shares["predicted"] = share["prediction"];
    const double width = shares["interval"][1].get<double>() - shares["interval"][0].get<double>();
    shares["verdict"] = width <= 0 && share.value("batches", 0) > 0
                            ? "no verdict: every episode gave the same share, there is no "
                              "interval to compare with"
                            : verdict(share.value("batches", 0), share, "inside");
    rows_.push_back(shares);
  }

  // What the table's verdict column says: an exact prediction inside or outside the measured
  // interval, a simulated one agreeing or differing by its two-sample test.
  static std::string verdict(std::uint64_t n, const json& m, const char* key) {
    if (n == 0) return "no episodes yet";
    if (!m.contains("prediction")) return "no prediction";
    if (!m.contains(key) && !m.contains("prediction_test")) return "no verdict";
    if (m.contains("prediction_test"))
      return m["prediction_test"].value("agree", false) ? "agrees" : "differs";
    return m[key].get<bool>() ? "inside" : "outside";
  }

  const PageModel& model_;
  fs::path run_;
  std::optional<Predictions> predictions_;
  std::vector<json> episodes_;  // a replay's: read once
  std::string until_;
  json rows_;
  SteadyClock::time_point read_{};
};

void announce(const MonitorOptions& o, int port, const std::string& what) {
  const std::string address = "http://" + o.bind + ":" + std::to_string(port) + "/";
  std::printf("tasknet monitor: %s on %s\n", what.c_str(), address.c_str());
  std::fflush(stdout);
  if (!o.ready_file.empty()) analysis::write_file_atomically(o.ready_file, address + "\n");
}

void wait_for_interrupt(const std::atomic<bool>& interrupted) {
  while (!interrupted.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

// ----------------------------------------------------------------------------------- replay

struct ReplayEvent {
  std::uint32_t episode = 0;
  std::uint64_t tick = 0;
  std::string process;
  std::uint64_t number = 0;
  json line;
  std::optional<std::vector<std::string>> marked;  // robots: the replay's plan state
};

RunDirectory one_run(const std::string& dir) {
  std::vector<RunDirectory> runs = run_directories({dir}, "RUN_DIR");
  if (runs.size() != 1)
    throw InputError({dir, 0}, "is an experiment of " + std::to_string(runs.size()) +
                                   " points; give one point's directory (" +
                                   runs.front().dir.string() + ", ...)");
  return std::move(runs.front());
}

// Every line of the run's traces, robots' replayed as `tasknet trace check` does.
std::vector<ReplayEvent> replay_events(const RunDirectory& run, const PageModel& m,
                                       RunObserver& observer) {
  std::vector<ReplayEvent> events;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(run.dir / "traces"))
    if (entry.path().extension() == ".jsonl") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError({run.dir.string(), 0}, "has no traces (traces/*.jsonl)");
  std::size_t errors = 0;
  for (const fs::path& file : files) {
    const TraceCheckResult r =
        replay_trace(file.string(), m.scenario, m.net.expanded, [&](const ReplayedLine& l) {
          events.push_back({l.line.value("episode", 0u), l.line.value("tick", std::uint64_t{0}),
                            l.line.value("process", ""), static_cast<std::uint64_t>(l.number),
                            l.line, l.marked});
        });
    for (const std::string& e : r.errors) observer.message(e);
    errors += r.errors.size();
    if (file.stem() == "world") {
      std::uint64_t number = 0;
      for (const json& line : read_json_lines(file.string()))
        events.push_back({line.value("episode", 0u), line.value("tick", std::uint64_t{0}), "world",
                          ++number, line, std::nullopt});
    }
  }
  // A replay of traces that do not replay would show a run that did not happen.
  if (errors > 0)
    throw InputError({run.dir.string(), 0}, "its traces do not replay (" + std::to_string(errors) +
                                                " error(s) above): nothing is served");
  std::stable_sort(events.begin(), events.end(), [](const ReplayEvent& a, const ReplayEvent& b) {
    return std::tie(a.episode, a.tick) < std::tie(b.episode, b.tick);
  });
  return events;
}

class Replay {
 public:
  Replay(const PageModel& m, std::vector<ReplayEvent> events, fs::path run)
      : model_(m), events_(std::move(events)), table_(m, std::move(run)) {
    for (std::size_t i = 0; i < events_.size(); ++i)
      if (i + 1 == events_.size() || std::tie(events_[i].episode, events_[i].tick) !=
                                         std::tie(events_[i + 1].episode, events_[i + 1].tick))
        step_ends_.push_back(i + 1);
  }
  std::size_t steps() const { return step_ends_.size(); }

  // The team after every line of steps 0..step.
  json state(long step) const {
    const std::size_t k =
        step < 0 ? 0 : std::min<std::size_t>(static_cast<std::size_t>(step), steps() - 1);
    TeamView view(model_.robots, model_.initial_marked);
    for (std::size_t i = 0; i < step_ends_[k]; ++i) {
      const ReplayEvent& e = events_[i];
      view.apply(e.process, e.number, e.line, e.marked ? &*e.marked : nullptr);
    }
    json s = view.to_json();
    s["step"] = k;
    s["step_episode"] = events_[step_ends_[k] - 1].episode;
    s["step_tick"] = events_[step_ends_[k] - 1].tick;
    // Predicted vs measured over the episodes finished by this step, as the live page had it.
    const std::lock_guard<std::mutex> lock(table_mutex_);
    s["table"] = table_.rows_before(events_[step_ends_[k] - 1].episode);
    s["table_note"] = "over the episodes finished before episode " +
                      std::to_string(events_[step_ends_[k] - 1].episode) + " (this step's)";
    return s;
  }

 private:
  const PageModel& model_;
  std::vector<ReplayEvent> events_;
  std::vector<std::size_t> step_ends_;  // events of steps 0..k: [0, step_ends_[k])
  mutable LaunchTable table_;           // pages may be served on several threads
  mutable std::mutex table_mutex_;
};

int run_replay(const MonitorOptions& o, const std::atomic<bool>& interrupted) {
  const RunDirectory run = one_run(o.run_dir);
  const auto model = load_page_model(run.config.value("scenario", ""),
                                     run.config.value("sets", std::vector<std::string>{}));
  const Replay replay(*model, replay_events(run, *model, *o.observer), run.dir);
  const json config = page_config(*model, "replay", run.dir.string(), replay.steps());
  monitor::PageServer server(
      [&](long step) { return monitor::page_html(config, model->drawing.svg, replay.state(step)); },
      [&](long step) { return replay.state(step).dump(); }, model->drawing.svg);
  const int port = server.start(o.bind, o.port);
  announce(o, port,
           "replay of " + run.dir.string() + " (" + std::to_string(replay.steps()) + " steps)");
  wait_for_interrupt(interrupted);
  return exit_status::kOk;
}

// ------------------------------------------------------------------------------------- live

using TraceReader = comm::Reader<msg::TraceLines, msg::TraceLinesPubSubType>;

// One line of a process's trace as it came over DDS.
struct FedLine {
  std::string process;
  std::uint64_t line = 0, wall_ns = 0;
  std::string text;
};

// "tasknet/<team>/<kind>/<process>" → {team, process} when kind matches.
std::optional<std::pair<std::string, std::string>> split_topic(const std::string& topic,
                                                               const std::string& kind) {
  const std::string prefix = "tasknet/";
  if (topic.rfind(prefix, 0) != 0) return std::nullopt;
  const std::size_t team_end = topic.find('/', prefix.size());
  if (team_end == std::string::npos) return std::nullopt;
  const std::string rest = topic.substr(team_end + 1);
  if (rest.rfind(kind + "/", 0) != 0) return std::nullopt;
  return std::pair{topic.substr(prefix.size(), team_end - prefix.size()),
                   rest.substr(kind.size() + 1)};
}

// The team on the domain, found by discovery (the topics its processes write).
std::string discover_team(const MonitorOptions& o, comm::DdsRuntime& dds,
                          const std::atomic<bool>& interrupted) {
  comm::ParticipantConfig config = comm::make_participant_config(o.dds, "monitor");
  const auto participant = dds.create_participant(config);
  const auto deadline = SteadyClock::now() + std::chrono::duration<double>(o.wait);
  std::set<std::string> teams;
  while (SteadyClock::now() < deadline && !interrupted.load()) {
    for (const std::string& topic : participant->discovered_topics())
      if (auto t = split_topic(topic, "start")) teams.insert(t->first);
    if (!teams.empty()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));  // a second team, if any
      for (const std::string& topic : participant->discovered_topics())
        if (auto t = split_topic(topic, "start")) teams.insert(t->first);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (teams.size() > 1) {
    std::string list;
    for (const std::string& t : teams) list += (list.empty() ? "" : ", ") + t;
    throw InputError({"--team", 0}, "DDS domain " + std::to_string(o.dds.domain) +
                                        " carries several teams (" + list + "): choose one");
  }
  return teams.empty() ? std::string() : *teams.begin();
}

class LiveTeam {
 public:
  LiveTeam(const MonitorOptions& o, comm::Participant& participant)
      : o_(o), participant_(participant) {}

  // New processes of the team (their trace topics), subscribed to.
  void subscribe_new() {
    for (const std::string& topic : participant_.discovered_topics()) {
      const auto t = split_topic(topic, "start");
      if (!t || t->first != participant_.config().team || readers_.count(t->second)) continue;
      auto& r = readers_[t->second];
      r.start = std::make_unique<TraceReader>(participant_, comm::start_topic(t->second),
                                              comm::TopicKind::kState, [this] { notify(); });
      r.lines = std::make_unique<TraceReader>(participant_, comm::trace_topic(t->second),
                                              comm::TopicKind::kFeed, [this] { notify(); });
    }
  }
  bool heard() const { return !readers_.empty(); }

  // Lines that arrived, in arrival order per process; a process's start line once. A batch of
  // another team (a sender that names another team on this team's topic) is ignored.
  std::vector<FedLine> take() {
    std::vector<FedLine> out;
    const std::string& team = participant_.config().team;
    for (auto& [process, r] : readers_) {
      for (msg::TraceLines& batch : r.start->take()) {
        if (batch.team() != team || r.started || batch.entries().empty()) continue;
        r.started = true;
        msg::TraceEntry& e = batch.entries().front();
        out.push_back({process, e.line(), e.wall_ns(), std::move(e.text())});
      }
      for (msg::TraceLines& batch : r.lines->take()) {
        if (batch.team() != team) continue;
        for (msg::TraceEntry& e : batch.entries()) {
          if (e.line() == 1) {
            if (r.started) continue;  // the start line came on its own topic already
            r.started = true;
          }
          out.push_back({process, e.line(), e.wall_ns(), std::move(e.text())});
        }
      }
    }
    return out;
  }

  void wait(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    arrived_.wait_for(lock, timeout, [this] { return arrivals_ > 0; });
    arrivals_ = 0;
  }

 private:
  void notify() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++arrivals_;
    }
    arrived_.notify_all();
  }

  struct Readers {
    std::unique_ptr<TraceReader> start, lines;
    bool started = false;
  };
  const MonitorOptions& o_;
  comm::Participant& participant_;
  std::mutex mutex_;  // before the readers: their listeners notify until they are gone
  std::condition_variable arrived_;
  int arrivals_ = 0;
  std::map<std::string, Readers> readers_;
};

// The scenario: the launch's (its config.json), or the first start line's.
std::unique_ptr<PageModel> live_model(const MonitorOptions& o, const json& start) {
  if (!o.run_dir.empty()) {
    const RunDirectory run = one_run(o.run_dir);
    return load_page_model(run.config.value("scenario", ""),
                           run.config.value("sets", std::vector<std::string>{}));
  }
  const std::string file = start.value("scenario", "");
  std::vector<std::string> sets;
  if (start.contains("overrides") && start["overrides"].is_array())
    for (const json& s : start["overrides"])
      if (s.is_string()) sets.push_back(s);
  try {
    return load_page_model(file, sets);
  } catch (const InputError& e) {
    throw InputError({file, 0}, "the team's scenario (named by " +
                                    start.value("process", std::string("its")) +
                                    "'s start line) cannot be loaded here: " + e.message());
  }
}

// The event of a trace line ("ev"), found without parsing it; empty when there is none.
std::string_view event_of(const std::string& text) {
  const std::string key = "\"ev\":\"";
  const std::size_t at = text.find(key);
  if (at == std::string::npos) return {};
  const std::size_t begin = at + key.size(), end = text.find('"', begin);
  if (end == std::string::npos) return {};
  return std::string_view(text).substr(begin, end - begin);
}

// Which of the lines that arrived together the page needs read: of each robot's plan states and
// action sets only the last, the firings of its last settle and after; of the world, no firing
// (counted). Every other line (predicate changes, episode, comm, stop, ...). On a busy machine the
// monitor's time is the team's: most lines are skipped unread.
std::vector<bool> lines_to_read(const std::vector<FedLine>& lines) {
  std::map<std::string, std::size_t> last_marking, previous_marking, last_actions;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string_view ev = event_of(lines[i].text);
    const std::string& p = lines[i].process;
    if (ev == "marking") {
      if (last_marking.count(p)) previous_marking[p] = last_marking[p];
      last_marking[p] = i;
    } else if (ev == "actions") {
      last_actions[p] = i;
    }
  }
  std::vector<bool> read(lines.size(), true);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string_view ev = event_of(lines[i].text);
    const std::string& p = lines[i].process;
    if (ev == "world" && p == "world")
      read[i] = false;
    else if (ev == "marking")
      read[i] = last_marking[p] == i;
    else if (ev == "actions")
      read[i] = last_actions[p] == i;
    else if (ev == "fired")
      read[i] = !previous_marking.count(p) || i > previous_marking[p];
  }
  return read;
}

// Seconds as the messages print them ("%g s": 10 s, 0.5 s).
std::string seconds_text(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%g s", seconds);
  return text;
}

constexpr const char* kSecurityHint =
    " (a team with DDS Security is heard only with a watcher's certificate: --security DIR)";

// The running team as the page shows it: lines applied by the monitor's loop, states asked for by
// the page's server (and pushed to open pages).
class LiveView {
 public:
  LiveView(const PageModel& model, const std::string& run_dir, std::string team, int domain,
           RunObserver& observer)
      : view_(model.robots, model.initial_marked),
        team_(std::move(team)),
        domain_(domain),
        observer_(observer) {
    if (!run_dir.empty()) table_.emplace(model, fs::path(run_dir));
  }

  void apply(std::vector<FedLine> lines) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::vector<bool> read = lines_to_read(lines);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      ++version_;
      if (!read[i]) {
        if (lines[i].process == "world")
          view_.count_world_firing();
        else
          view_.skip_robot_line(lines[i].process, event_of(lines[i].text));
        continue;
      }
      apply_line(lines[i]);
    }
  }

  // The state's JSON, rebuilt when lines arrived since (or, for a launch, the table is due).
  std::string state() {
    std::lock_guard<std::mutex> lock(mutex_);
    return current();
  }
  // The state if it changed since the last call that returned one; else empty.
  std::string state_if_new() {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::uint64_t before = pushed_version_;
    std::string text = current();
    if (built_version_ == before && !table_due_) return {};
    pushed_version_ = built_version_;
    table_due_ = false;
    return text;
  }

  bool stopped() {
    std::lock_guard<std::mutex> lock(mutex_);
    return view_.stopped();
  }

 private:
  void apply_line(const FedLine& l) {
    if (event_of(l.text) == "predicates" && l.process != "world")
      if (const auto p = monitor::read_predicate_line(l.text)) {
        view_.apply_predicates(l.process, l.line, *p);
        return;
      }
    const json line = json::parse(l.text, nullptr, false);
    if (!line.is_object()) {
      if (bad_lines_++ == 0)
        WarningPolicy(false, [this](const std::string& w) { observer_.warning(w); })
            .warn({"tasknet monitor", 0},
                  l.process + " sent a line that is not JSON; such lines are ignored");
      return;
    }
    view_.apply(l.process, l.line, line, nullptr, l.wall_ns);
  }

  const std::string& current() {
    const auto now = SteadyClock::now();
    const bool table_old = table_ && now - table_read_ >= std::chrono::seconds(1);
    if (built_version_ == version_ && !table_old && !cached_.empty()) return cached_;
    json s = view_.to_json();
    s["team"] = team_;
    s["domain"] = domain_;
    if (table_) {
      s["table"] = table_->rows();
      if (table_old) {
        table_read_ = now;
        table_due_ = true;
      }
    }
    cached_ = s.dump();
    built_version_ = version_;
    return cached_;
  }

  std::mutex mutex_;
  TeamView view_;
  std::optional<LaunchTable> table_;
  std::string team_;
  int domain_;
  std::uint64_t version_ = 1, built_version_ = 0, pushed_version_ = 0;
  std::string cached_;
  SteadyClock::time_point table_read_{};
  bool table_due_ = false;
  std::size_t bad_lines_ = 0;
  RunObserver& observer_;
};

int run_live(const MonitorOptions& o, const std::atomic<bool>& interrupted, comm::DdsRuntime& dds) {
  MonitorOptions options = o;
  if (!o.team_given) {
    options.dds.team = discover_team(o, dds, interrupted);
    if (interrupted.load()) return exit_status::kOk;
    if (options.dds.team.empty()) {
      o.observer->message("tasknet monitor: error: no team on DDS domain " +
                          std::to_string(o.dds.domain) + ": no TaskNet process was heard within " +
                          seconds_text(o.wait) + kSecurityHint);
      return exit_status::kRunFailed;
    }
  }
  const auto participant =
      dds.create_participant(comm::make_participant_config(options.dds, "monitor"));
  LiveTeam team(options, *participant);
  const auto deadline = SteadyClock::now() + std::chrono::duration<double>(o.wait);
  std::vector<FedLine> pending;
  std::unique_ptr<PageModel> model;
  if (!o.run_dir.empty()) model = live_model(options, json::object());
  while (!model && !interrupted.load()) {
    team.subscribe_new();
    for (FedLine& l : team.take()) pending.push_back(std::move(l));
    for (const FedLine& l : pending)
      if (l.line == 1 && l.process != "world") {
        model = live_model(options, json::parse(l.text, nullptr, false));
        break;
      }
    if (!model && SteadyClock::now() > deadline) {
      o.observer->message("tasknet monitor: error: no process of team '" + options.dds.team +
                          "' on DDS domain " + std::to_string(o.dds.domain) + " was heard within " +
                          seconds_text(o.wait) + kSecurityHint);
      return exit_status::kRunFailed;
    }
    team.wait(std::chrono::milliseconds(50));
  }
  if (!model) return exit_status::kOk;

  LiveView live(*model, o.run_dir, options.dds.team, o.dds.domain, *o.observer);
  live.apply(std::move(pending));
  const json config = page_config(*model, "live", o.run_dir, 0);
  monitor::PageServer server(
      [&](long) {
        return monitor::page_html(config, model->drawing.svg, json::parse(live.state()));
      },
      [&](long) { return live.state(); }, model->drawing.svg);
  const int port = server.start(o.bind, o.port);
  announce(o, port,
           "team '" + options.dds.team + "' on DDS domain " + std::to_string(o.dds.domain));

  auto last_rescan = SteadyClock::now(), last_publish = SteadyClock::time_point{};
  while (!interrupted.load()) {
    live.apply(team.take());
    const auto now = SteadyClock::now();
    // Pushed to open pages at most every 50 ms (20 Hz), and once a second for the launch's
    // table; nothing is built while no page is open.
    if (server.streams() > 0 && now - last_publish >= std::chrono::milliseconds(50)) {
      if (std::string state = live.state_if_new(); !state.empty()) server.publish(std::move(state));
      last_publish = now;
    }
    if (o.once && live.stopped()) break;
    if (now - last_rescan >= std::chrono::milliseconds(500)) {
      team.subscribe_new();  // a restarted robot, a late process
      last_rescan = now;
    }
    team.wait(std::chrono::milliseconds(20));
  }
  return exit_status::kOk;
}

}  // namespace

std::string monitor_port_problem(const std::string& bind, int port) {
  return monitor::port_problem(bind, port);
}

int run_monitor(const MonitorOptions& o, const std::atomic<bool>& interrupted,
                comm::DdsRuntime& dds) {
  if (const std::string why = monitor::port_problem(o.bind, o.port); !why.empty())
    throw InputError({"--port", 0},
                     "cannot listen on " + o.bind + ":" + std::to_string(o.port) + ": " + why);
  if (!o.live) return run_replay(o, interrupted);
  // Watching must not slow the team: on a busy machine the team's processes come first.
  if (::setpriority(PRIO_PROCESS, 0, kMonitorNice) != 0)
    o.observer->message(std::string("tasknet monitor: note: could not lower its CPU priority: ") +
                        std::strerror(errno));
  return run_live(o, interrupted, dds);
}

}  // namespace tasknet::runtime
