// tasknet-sim (see tasknet/sim_ode/world.hpp).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <thread>

#include "tasknet/analysis/measures.hpp"
#include "tasknet/comm/dds.hpp"
#include "tasknet/comm/liveness.hpp"
#include "tasknet/comm/participant_options.hpp"
#include "tasknet/comm/trace_feed.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/program.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/framework/plan.hpp"
#include "tasknet/framework/scenario.hpp"
#include "tasknet/msg/tasknet.h"
#include "tasknet/msg/tasknetPubSubTypes.h"
#include "tasknet/sim_ode/gspn_world.hpp"
#include "tasknet/sim_ode/world.hpp"
#include "tasknet/team_options/team_options.hpp"
#include "world_models.hpp"

namespace tasknet::sim_ode {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using tasknet::InputError;
using SteadyClock = std::chrono::steady_clock;

using exit_status::kBadInput;
using exit_status::kBadUsage;
using exit_status::kInterrupted;
using exit_status::kOk;
using exit_status::kRunFailed;

// What tasknet launch tells the world, and what only the world process is told.
struct SimOptions : team_options::WorldRunOptions {
  double ack_timeout = 30;
  double start_timeout = 30;
  bool keep_robots = false;
  double period = 0.05;  // ODE: simulated seconds between updates
};

// A JSON Lines trace of the world (same envelope as the robots', docs/trace-format.md).
class WorldTrace {
 public:
  // Every line also goes to `feed` (watchers such as tasknet monitor), with or without a file.
  WorldTrace(const std::string& path, comm::TraceFeed* feed) : out_(path) { out_.set_feed(feed); }
  void write(double t, const std::string& ev, std::uint32_t episode, std::uint64_t tick,
             json fields = json::object()) {
    json line = {{"t", t}, {"ev", ev}, {"process", "world"}, {"episode", episode}, {"tick", tick}};
    for (auto it = fields.begin(); it != fields.end(); ++it) line[it.key()] = it.value();
    out_.write(line.dump(), ev == "start");
  }

 private:
  comm::TraceOutput out_;
};

struct RobotView {
  std::uint32_t episode = 0;
  std::uint64_t status_tick = 0, command_tick = 0;
  bool status_seen = false, command_seen = false;
  double next_event = -1;
  std::vector<std::string> active;
  std::vector<std::string> commanded;
  std::vector<std::string> held;  // the robot's own predicates that hold (ActionCommand)
};

class WorldProcess {
 public:
  WorldProcess(const SimOptions& o, const analysis::Scenario& scenario,
               const analysis::ScenarioNet& net, std::unique_ptr<WorldModel> world,
               comm::Participant& participant, std::shared_ptr<spdlog::logger> log)
      : o_(o),
        scenario_(scenario),
        net_(net),
        world_(std::move(world)),
        robots_(scenario.robots.empty() ? std::vector<std::string>{"R1"} : scenario.robots),
        participant_(participant),
        log_(std::move(log)),
        feed_(participant, "world"),
        trace_(o.trace, &feed_),
        predicates_(participant, "world", comm::TopicKind::kState),
        clock_(participant, "clock", comm::TopicKind::kClock),
        control_(participant, "episode", comm::TopicKind::kCommand),
        commands_(participant, "command", comm::TopicKind::kCommand, robots_),
        status_(participant, "status", comm::TopicKind::kCommand, robots_),
        heartbeat_(participant, "world"),
        liveness_(participant, std::chrono::milliseconds(o.episode.liveness_ms), robots_,
                  [this](const std::string& r, bool alive) {
                    if (alive) return;
                    lost_robot_set(r);
                    lost_.store(true);
                  }) {
    const auto shared = std::make_shared<const analysis::ExpandedNet>(net.expanded);
    for (const std::string& r : robots_) {
      views_[r] = {};
      owned_[r] = analysis::PlanProgram::build(scenario, shared, r).owned_predicates();
    }
    if (!feed_.active())
      log_->info("world: watchers (tasknet monitor) will not see the world: {}", feed_.problem());
    std::string end = o.episode.until.empty() ? scenario.episodes.end : o.episode.until;
    // --until NAME ends on a measure of the scenario, as tasknet launch --until does.
    for (const auto& [name, definition] : scenario.measures)
      if (!o.episode.until.empty() && name == o.episode.until) end = definition;
    if (!end.empty())
      end_ = analysis::Expression::parse(end, net.expanded.net,
                                         o.episode.until.empty()
                                             ? tasknet::SourceLocation{scenario.file, 0}
                                             : tasknet::SourceLocation{"--until", 0});
  }

  int run(const std::atomic<bool>& interrupted) {
    trace_.write(0, "start", 0, 0,
                 {{"format", "tasknet-trace/1"},
                  {"scenario", scenario_.file},
                  {"name", scenario_.name},
                  {"seed", o_.episode.seed},
                  {"world", team_options::name(o_.episode.world)},
                  {"mode", team_options::name(o_.episode.mode)},
                  {"overrides", scenario_.overrides}});
    // Wait for every robot to be discovered: its readers of the world and its writers of status.
    const auto deadline =
        SteadyClock::now() + std::chrono::milliseconds(static_cast<int>(o_.start_timeout * 1000));
    const int n = static_cast<int>(robots_.size());
    while (predicates_.matched() < n || !status_.unmatched().empty() ||
           !commands_.unmatched().empty()) {
      if (interrupted.load()) return finish(kInterrupted, "signal");
      if (SteadyClock::now() > deadline) {
        std::set<std::string> missing;
        for (const std::string& r : status_.unmatched()) missing.insert(r);
        for (const std::string& r : commands_.unmatched()) missing.insert(r);
        std::string names;
        for (const std::string& r : missing) names += " " + r;
        const std::string& servers = participant_.config().transport.discovery_server;
        log_->error(
            "world: {} of {} robots showed up within {} s (team {}, domain {}); missing:{}{}",
            n - static_cast<int>(missing.size()), n, o_.start_timeout, participant_.config().team,
            participant_.config().domain, missing.empty() ? " (readers of the world)" : names,
            servers.empty()
                ? ""
                : " (discovering through " + servers + ": is a discovery server running there?)");
        return finish(kRunFailed, "robots missing");
      }
      std::this_thread::sleep_for(10ms);
    }
    for (const std::string& r : robots_) liveness_.expect(r);
    std::map<std::string, int> outcome_counts;
    for (std::uint32_t episode = 1; episode <= static_cast<std::uint32_t>(o_.episode.episodes);
         ++episode) {
      const std::string end = run_episode(episode, interrupted);
      if (end == "signal") return finish(kInterrupted, "signal");
      if (end == "lost" && o_.rejoin_timeout > 0) {
        abort_episode();
        ++outcome_counts["aborted"];
        if (const std::string w = wait_for_team(interrupted); !w.empty())
          return finish(w == "signal" ? kInterrupted : kRunFailed, w);
        continue;
      }
      if (end == "lost" || end == "timeout-ack") return finish(kRunFailed, end);
      ++outcome_counts[end];
    }
    if (!o_.log.quiet) {
      std::string summary;
      for (const auto& [k, v] : outcome_counts) summary += " " + k + "=" + std::to_string(v);
      log_->info("world: {} episodes:{}", o_.episode.episodes, summary);
    }
    return finish(kOk, "done");
  }

 private:
  // The marking measures and the end condition are read in: the world's, with each robot's own
  // predicates (observations, Sent/Got, peers) as the robot last said they are — the world never
  // holds those, and a measure that reads them would otherwise always be false.
  const analysis::Marking& scoring_marking() {
    scoring_ = world_->marking();
    for (const auto& [robot, predicates] : owned_) {
      const std::vector<std::string>& held = views_[robot].held;
      for (const analysis::PredicatePlaces& p : predicates) {
        const bool holds = std::find(held.begin(), held.end(), p.name) != held.end();
        scoring_[p.positive] = holds ? 1 : 0;
        if (p.negative) scoring_[*p.negative] = holds ? 0 : 1;
      }
    }
    return scoring_;
  }

  void accumulate_shares(double dt) {
    if (dt <= 0) return;
    const analysis::Marking& m = scoring_marking();
    for (std::size_t i = 0; i < net_.measures.size(); ++i) {
      const auto& measure = net_.measures[i];
      if (measure.kind == analysis::MeasureKind::kProbability && measure.expression &&
          measure.expression->evaluate(m.data()) != 0)
        shares_[i] += dt;
    }
  }

  // The episode in flight ends without an outcome: an episode line that says so (the launcher
  // counts it apart), and the end sent to the robots still there.
  void abort_episode() {
    std::string robot;
    {
      std::lock_guard<std::mutex> lock(lost_mutex_);
      robot = lost_robot_;
    }
    const std::string reason = robot + " lost";
    const json line = {{"episode", episode_},
                       {"end", "aborted"},
                       {"reason", reason},
                       {"time", last_time_},
                       {"ticks", tick_}};
    if (std::printf("%s\n", line.dump().c_str()) < 0 || std::fflush(stdout) != 0)
      throw std::runtime_error(std::string("cannot write the episode line: ") +
                               std::strerror(errno));
    trace_.write(last_time_, "episode", episode_, tick_,
                 {{"action", "end"}, {"detail", "aborted: " + reason}});
    send_control(1, last_time_, "aborted: " + reason);
  }

  // After an abort: waits until every robot is heard again (restarted, or back from a freeze)
  // and its status topic matched. Empty when the team is whole; else why the run ends.
  std::string wait_for_team(const std::atomic<bool>& interrupted) {
    const auto deadline =
        SteadyClock::now() + std::chrono::milliseconds(static_cast<int>(o_.rejoin_timeout * 1000));
    for (;;) {
      std::vector<std::string> away;
      for (const std::string& r : robots_)
        if (!liveness_.alive(r)) away.push_back(r);
      if (away.empty() && status_.unmatched().empty() && commands_.unmatched().empty()) break;
      if (interrupted.load()) return "signal";
      if (SteadyClock::now() > deadline) {
        std::string names;
        for (const std::string& r : away) names += " " + r;
        log_->error("world: the team did not come back within {} s; still away:{}",
                    o_.rejoin_timeout, names.empty() ? " (their topics did not match)" : names);
        return "lost";
      }
      std::this_thread::sleep_for(10ms);
    }
    lost_.store(false);
    log_->info("world: the whole team is back; episode {} is next", episode_ + 1);
    return {};
  }

  void lost_robot_set(const std::string& r) {
    std::lock_guard<std::mutex> lock(lost_mutex_);
    lost_robot_ = r;
  }

  int finish(int status, const std::string& reason) {
    if (!o_.keep_robots) send_control(3, last_time_, reason);
    // Let the shutdown reach the robots before the participant goes.
    controlled_flush();
    json fields = world_->statistics();
    fields["reason"] = reason;
    trace_.write(last_time_, "stop", episode_, tick_, fields);
    return status;
  }

  void controlled_flush() { control_.wait_for_acknowledgments(2s); }

  void send_control(int command, double t, const std::string& detail) {
    msg::EpisodeControl c;
    c.team(participant_.config().team);
    c.episode(episode_);
    c.command(static_cast<std::uint8_t>(command));
    c.sim_time(t);
    c.detail(detail);
    if (command == 1) c.predicates(predicate_list());
    if (control_.write(c) != comm::WriteStatus::kOk)
      log_->warn("world: episode control not written");
  }

  std::vector<msg::Predicate> predicate_list() const {
    std::vector<msg::Predicate> list;
    for (const auto& [name, value] : world_->predicates()) {
      msg::Predicate p;
      p.name(name);
      p.value(value);
      list.push_back(p);
    }
    return list;
  }

  void publish(double t) {
    msg::WorldPredicates w;
    w.team(participant_.config().team);
    w.episode(episode_);
    w.tick(tick_);
    w.sim_time(t);
    w.predicates(predicate_list());
    if (predicates_.write(w) != comm::WriteStatus::kOk)
      log_->warn("world: predicates of tick {} not written", tick_);
    msg::Clock c;
    c.team(participant_.config().team);
    c.episode(episode_);
    c.tick(tick_);
    c.sim_time(t);
    if (clock_.write(c) != comm::WriteStatus::kOk)
      log_->warn("world: clock of tick {} not written", tick_);
    last_time_ = t;
  }

  // Said once per pause of this process (SIGSTOP, a starved machine): the run goes on, slower
  // than asked, and no robot is lost for the silence the world could not hear.
  void report_own_pause() {
    const int pauses = liveness_.pauses();
    if (pauses == pauses_seen_) return;
    pauses_seen_ = pauses;
    log_->warn(
        "world: this process was paused for {} ms (stopped or starved); the robots' "
        "silence during the pause does not count against them",
        liveness_.last_pause().count());
  }

  // Waits until every robot acknowledged the current tick; republishes it every second.
  std::string wait_for_robots(double t, const std::atomic<bool>& interrupted) {
    const auto deadline =
        SteadyClock::now() + std::chrono::milliseconds(static_cast<int>(o_.ack_timeout * 1000));
    auto republish = SteadyClock::now() + 1s;
    for (;;) {
      for (const auto& [robot, s] : status_.take()) {
        auto it = views_.find(robot);
        if (s.team() != participant_.config().team || s.robot() != robot || it == views_.end() ||
            s.episode() != episode_)
          continue;
        if (s.tick() >= it->second.status_tick || !it->second.status_seen) {
          it->second.status_tick = s.tick();
          it->second.status_seen = true;
          it->second.next_event = s.next_event();
        }
      }
      for (const auto& [robot, c] : commands_.take()) {
        auto it = views_.find(robot);
        if (c.team() != participant_.config().team || c.robot() != robot || it == views_.end() ||
            c.episode() != episode_)
          continue;
        if (c.tick() >= it->second.command_tick || !it->second.command_seen) {
          it->second.command_tick = c.tick();
          it->second.command_seen = true;
          it->second.active = c.active();
          it->second.commanded = c.actions();
          it->second.held = c.held();
        }
      }
      bool all = true;
      for (const auto& [r, v] : views_)
        all = all && v.status_seen && v.command_seen && v.status_tick == tick_ &&
              v.command_tick == tick_;
      if (all) return {};
      if (interrupted.load()) return "signal";
      report_own_pause();
      if (lost_.load()) {
        std::lock_guard<std::mutex> lock(lost_mutex_);
        const bool restarted = liveness_.restarts(lost_robot_) > restarts_seen_[lost_robot_];
        restarts_seen_[lost_robot_] = liveness_.restarts(lost_robot_);
        const std::string why =
            restarted ? "another process speaks for it: restarted"
                      : "no heartbeat for " + std::to_string(o_.episode.liveness_ms) + " ms";
        if (o_.rejoin_timeout > 0)
          log_->warn("world: robot {} lost ({}); episode {} is aborted", lost_robot_, why,
                     episode_);
        else
          log_->error("world: robot {} lost ({})", lost_robot_, why);
        trace_.write(t, "liveness", episode_, tick_,
                     {{"robot", lost_robot_}, {"alive", false}, {"restarted", restarted}});
        return "lost";
      }
      if (SteadyClock::now() > deadline) {
        std::string missing;
        for (const auto& [r, v] : views_)
          if (!(v.status_tick == tick_ && v.command_tick == tick_ && v.status_seen))
            missing += " " + r;
        log_->error("world: no acknowledgement of tick {} within {} s from:{}", tick_,
                    o_.ack_timeout, missing);
        return "timeout-ack";
      }
      if (SteadyClock::now() > republish) {
        publish(t);
        republish = SteadyClock::now() + 1s;
      }
      status_.wait(5ms);
    }
  }

  std::string run_episode(std::uint32_t episode, const std::atomic<bool>& interrupted) {
    episode_ = episode;
    tick_ = 0;
    shares_.assign(net_.measures.size(), 0.0);
    world_->reset();
    for (auto& [r, v] : views_) v = {};
    trace_.write(0, "episode", episode_, tick_, {{"action", "start"}});
    send_control(0, 0, "");
    world_->settle();
    const auto wall_start = SteadyClock::now();
    double t = 0, last_change = 0;
    std::vector<std::pair<std::string, bool>> last_predicates = world_->predicates();
    std::map<std::string, std::vector<std::string>> last_active;
    std::string end;
    for (;;) {
      publish(t);
      if (const std::string w = wait_for_robots(t, interrupted); !w.empty()) return w;
      const std::map<std::string, std::vector<std::string>> active = apply_robot_actions();
      const auto immediates = world_->settle();
      for (const std::string& i : immediates)
        trace_.write(t, "world", episode_, tick_, {{"fired", i}});
      if (end_ && end_->evaluate(scoring_marking().data()) != 0) {
        end = "end";
        break;
      }
      if (active != last_active || world_->predicates() != last_predicates) {
        last_change = t;
        last_active = active;
        last_predicates = world_->predicates();
      } else if (world_->stalls() && t - last_change >= o_.stall_time) {
        end = "stalled";  // nothing changed for a long time: the team is stuck
        break;
      }
      if (!immediates.empty()) {  // the robots must see the consistent predicates first
        ++tick_;
        continue;
      }
      const std::optional<double> next = world_->next_time(t);
      double robot_next = -1;
      for (const auto& [r, v] : views_)
        if (v.next_event >= 0 && (robot_next < 0 || v.next_event < robot_next))
          robot_next = v.next_event;
      if (!next && robot_next < 0) {
        end = "absorbed";  // nothing can happen any more: a deadlock of the composed net
        break;
      }
      const bool world_first = next && (robot_next < 0 || *next <= robot_next);
      const double t_next = world_first ? *next : std::max(robot_next, t);
      if (t_next > o_.episode.max_time) {
        accumulate_shares(o_.episode.max_time - t);
        world_->advance(o_.episode.max_time, false);
        t = o_.episode.max_time;
        end = "max-time";
        break;
      }
      keep_pace(wall_start, t_next, interrupted);
      accumulate_shares(t_next - t);
      t = t_next;
      for (const std::string& f : world_->advance(t, world_first))
        trace_.write(t, "world", episode_, tick_ + 1, {{"fired", f}});
      ++tick_;
    }
    report_episode(t, end);
    return end;
  }

  // What the robots do now, given to the world model (an action it cannot take is ignored).
  std::map<std::string, std::vector<std::string>> apply_robot_actions() {
    std::map<std::string, std::vector<std::string>> active;
    for (const auto& [r, v] : views_) {
      active[r] = v.active;
      try {
        world_->set_robot(r, v.active, v.commanded);
      } catch (const InputError& e) {
        log_->warn("world: {}: ignored: {}", r, e.message());
      }
    }
    return active;
  }

  // In real time (or K times it), waits until simulated time t_next is due on the wall clock.
  void keep_pace(SteadyClock::time_point wall_start, double t_next,
                 const std::atomic<bool>& interrupted) const {
    const double speed = o_.episode.mode.speed();
    if (speed <= 0) return;
    const auto due = wall_start + std::chrono::duration_cast<SteadyClock::duration>(
                                      std::chrono::duration<double>(t_next / speed));
    while (SteadyClock::now() < due && !interrupted.load())
      std::this_thread::sleep_for(std::min<SteadyClock::duration>(due - SteadyClock::now(), 20ms));
  }

  // The episode's outcome: its trace lines, its line of results on stdout, the robots told.
  void report_episode(double t, const std::string& end) {
    json measures = json::object();
    const analysis::Marking& scored = scoring_marking();
    for (const auto& m : net_.measures)
      if (m.kind == analysis::MeasureKind::kProbability && m.expression)
        measures[m.name] = m.expression->evaluate(scored.data()) != 0;
    json actions = json::object();
    for (const auto& [r, v] : views_) actions[r] = v.active;
    trace_.write(t, "outcome", episode_, tick_,
                 {{"end", end}, {"time", t}, {"measures", measures}, {"active", actions}});
    // Time shares: the fraction of the episode's simulated time each probability measure held.
    json shares = json::object();
    for (std::size_t i = 0; i < net_.measures.size(); ++i)
      if (net_.measures[i].kind == analysis::MeasureKind::kProbability && t > 0)
        shares[net_.measures[i].name] = shares_[i] / t;
    json line = {{"episode", episode_}, {"end", end},           {"time", t},
                 {"ticks", tick_},      {"measures", measures}, {"time_share", shares}};
    // The episode lines are the run's results (the launcher reads them): a failed write stops it.
    if (std::printf("%s\n", line.dump().c_str()) < 0 || std::fflush(stdout) != 0)
      throw std::runtime_error(std::string("cannot write the episode line: ") +
                               std::strerror(errno));
    trace_.write(t, "episode", episode_, tick_, {{"action", "end"}, {"detail", end}});
    last_time_ = std::max(last_time_, t);  // cut at --max-time: after the last tick
    send_control(1, t, end);
  }

  const SimOptions& o_;
  const analysis::Scenario& scenario_;
  const analysis::ScenarioNet& net_;
  std::unique_ptr<WorldModel> world_;
  std::vector<std::string> robots_;
  comm::Participant& participant_;
  std::shared_ptr<spdlog::logger> log_;
  comm::TraceFeed feed_;
  WorldTrace trace_;
  comm::Writer<msg::WorldPredicates, msg::WorldPredicatesPubSubType> predicates_;
  comm::Writer<msg::Clock, msg::ClockPubSubType> clock_;
  comm::Writer<msg::EpisodeControl, msg::EpisodeControlPubSubType> control_;
  // One topic per robot: only the participant authenticated as R1 can write on R1's.
  comm::SenderReaders<msg::ActionCommand, msg::ActionCommandPubSubType> commands_;
  comm::SenderReaders<msg::RobotStatus, msg::RobotStatusPubSubType> status_;
  comm::HeartbeatPublisher heartbeat_;
  std::atomic<bool> lost_{false};
  std::mutex lost_mutex_;
  std::string lost_robot_;
  std::map<std::string, int> restarts_seen_;  // per robot: restarts already reported
  int pauses_seen_ = 0;                       // of this process, already reported
  comm::LivenessMonitor liveness_;
  std::map<std::string, RobotView> views_;
  std::optional<analysis::Expression> end_;
  std::map<std::string, std::vector<analysis::PredicatePlaces>> owned_;  // per robot
  analysis::Marking scoring_;
  std::uint32_t episode_ = 0;
  std::uint64_t tick_ = 0;
  double last_time_ = 0;
  std::vector<double> shares_;  // per measure: simulated time it held in this episode
};

// The world of tasknet-sim once its options are read: checks them, loads the scenario and the
// model, then runs its episodes. Throws what run_program turns into the exit status.
int run_world(SimOptions& o, const std::atomic<bool>& interrupted, comm::DdsRuntime& dds,
              const std::shared_ptr<spdlog::logger>& log) {
  if (!(o.period > 0 && o.period <= 10))
    throw InputError({"--period", 0}, "must be in (0, 10] simulated seconds");
  const analysis::Scenario scenario = analysis::load_scenario(o.scenario, o.sets);
  const analysis::ScenarioNet net = analysis::build_scenario(scenario);
  if (!o.team_given) o.dds.team = scenario.name;
  const comm::ParticipantConfig config = comm::make_participant_config(o.dds, "world");
  std::unique_ptr<WorldModel> model;
  if (o.episode.world == team_options::World::kOde) {
    const FieldConfig field =
        o.episode.field.empty() ? FieldConfig{} : load_field_config(o.episode.field);
    std::vector<std::string> warnings;
    model = std::make_unique<OdeWorldModel>(scenario, net.expanded, field, o.episode.seed, o.period,
                                            warnings);
    for (const auto& w : warnings) log->warn("world: {}", w);
  } else {
    model = std::make_unique<GspnWorldModel>(scenario, net.expanded, o.episode.seed);
  }
  auto participant = dds.create_participant(config);
  WorldProcess world(o, scenario, net, std::move(model), *participant, log);
  return world.run(interrupted);
}

}  // namespace

int sim_main(int argc, char** argv, const std::atomic<bool>& interrupted, comm::DdsRuntime& dds,
             const OdeLibrary&) {
  SimOptions o;
  CLI::App app{
      "tasknet-sim: the world of a scenario — the GSPN world or the ODE soccer field "
      "(docs/world.md) — "
      "serving predicates and simulated time over DDS"};
  app.set_version_flag("--version", std::string("tasknet-sim ") + TASKNET_VERSION);
  o.add_to(app);
  app.add_option("--ack-timeout", o.ack_timeout,
                 "Seconds to wait for every robot to acknowledge an update")
      ->capture_default_str()
      ->check(tasknet::seconds_check<CLI::Validator>(86400));
  app.add_option("--start-timeout", o.start_timeout, "Seconds to wait for every robot to show up")
      ->capture_default_str()
      ->check(tasknet::seconds_check<CLI::Validator>(86400));
  app.add_flag("--keep-robots", o.keep_robots, "Do not tell the robots to stop at the end");
  app.add_option("--period", o.period, "ODE: simulated seconds between world updates")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kOk : kBadUsage;  // --help is no error
  }
  auto log = spdlog::stderr_color_mt("tasknet-sim");
  log->set_pattern("%H:%M:%S.%e %^%l%$ %v");
  log->set_level(spdlog::level::from_str(o.log.effective_level()));
  const FailureReport report = [&log](const std::exception& e) {
    if (dynamic_cast<const comm::DdsError*>(&e))
      log->error("world: DDS: {}", e.what());
    else
      log->error("world: {}", e.what());
  };
  return run_program(
      "tasknet-sim", [&] { return run_world(o, interrupted, dds, log); }, kRunFailed, report);
}

}  // namespace tasknet::sim_ode
