// tasknet-robot (see tasknet/robot/robot.hpp).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "tasknet/comm/comm_actions.hpp"
#include "tasknet/comm/dds.hpp"
#include "tasknet/comm/liveness.hpp"
#include "tasknet/comm/participant_options.hpp"
#include "tasknet/comm/trace_feed.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/program.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/executor/collector.hpp"
#include "tasknet/executor/executor.hpp"
#include "tasknet/executor/trace.hpp"
#include "tasknet/framework/plan.hpp"
#include "tasknet/framework/scenario.hpp"
#include "tasknet/msg/tasknet.h"
#include "tasknet/msg/tasknetPubSubTypes.h"
#include "tasknet/robot/robot.hpp"
#include "tasknet/team_options/team_options.hpp"

namespace tasknet::runtime {
namespace {

using namespace std::chrono_literals;
using analysis::PlanProgram;
using tasknet::InputError;

using exit_status::kBadInput;
using exit_status::kBadUsage;
using exit_status::kInterrupted;
using exit_status::kOk;
using exit_status::kRunFailed;

// What tasknet launch tells a robot, and what only a robot process is told: the older spelling of
// the delay law (a number in --delay with --delay-law, --delay-rate, --delay-max) and how long it
// waits for acknowledgements.
struct RobotOptions : team_options::RobotRunOptions {
  team_options::OlderDelayOptions older_delay;
  bool delay_given = false;
  double flush_timeout = 2.0;
};

// Everything decided before DDS starts: a bad scenario or robot fails here.
struct Loaded {
  analysis::Scenario scenario;
  analysis::ScenarioNet net;
  PlanProgram program;
  std::vector<analysis::CollectionAction> collection;  // --collect
};

Loaded load(const RobotOptions& o) {
  Loaded l;
  l.scenario = analysis::load_scenario(o.scenario, o.sets);
  l.net = analysis::build_scenario(l.scenario);
  l.program = PlanProgram::build(l.scenario, l.net.expanded, o.robot);
  if (o.collect) {
    l.collection = analysis::collection_actions(l.scenario);
    // A team's actions are per robot: the collecting robot runs its own instances.
    if (!l.scenario.robots.empty() && l.scenario.robots.size() > 1)
      for (const auto& a : l.collection)
        if (analysis::robot_of_name(a.name, l.scenario.robots) != o.robot)
          throw InputError(l.scenario.request.origin, "--collect: the action '" + a.name +
                                                          "' of 'episodes.actions' is not robot " +
                                                          o.robot + "'s");
  }
  return l;
}

// The fault options replace their part of the scenario's communication model on every link: --loss
// the loss (bursts included), --burst the loss by bursts, --delay the delay law; a part not given
// stays the scenario's (per message).
comm::LinkFaults with_options(comm::LinkFaults model, const RobotOptions& o) {
  const team_options::LinkFaultOptions& f = o.faults;
  f.check();
  if (!f.burst.empty()) model.burst = comm::parse_burst(f.burst);
  if (f.loss) model.burst = {};  // --loss replaces the scenario's bursts too
  if (!f.loss && !o.delay_given) return model;
  const comm::LinkFaults given = o.older_delay.link_faults(f.loss.value_or(model.loss), f);
  model.loss = given.loss;
  if (o.delay_given) {
    model.law = given.law;
    model.delay = given.delay;
    model.rate = given.rate;
    model.delay_max = given.delay_max;
  }
  return model;
}

comm::FaultInjector make_injector(const RobotOptions& o, const Loaded& l) {
  comm::FaultInjector injector(o.seed);
  const auto& team = l.program.team();
  const tasknet::CommSettings& comm = l.scenario.request.comm;
  // The scenario's communication model seen as an injector (the one conversion).
  injector.set_default(with_options(comm::LinkFaults::from_model(comm.defaults), o));
  for (const std::string& message : l.program.messages())
    for (const std::string& s : team)
      for (const std::string& r : team)
        if (s != r)
          injector.set(s, r, message,
                       with_options(comm::LinkFaults::from_model(comm.for_message(message)), o));
  for (const std::string& text : o.faults.partitions) {
    comm::Partition p = comm::checked_partition(text, team);
    p.seed = o.partition_seed.value_or(o.seed);
    injector.add_partition(p);
  }
  return injector;
}

class RobotProcess {
 public:
  RobotProcess(const RobotOptions& o, Loaded& l, comm::Participant& participant,
               const comm::FaultInjector& injector, TraceWriter* trace,
               std::shared_ptr<spdlog::logger> log)
      : o_(o),
        l_(l),
        participant_(participant),
        executor_(l.program, o.seed ^ (std::hash<std::string>{}(o.robot) * 0x9E3779B97F4A7C15ull)),
        trace_(trace),
        log_(std::move(log)),
        comm_(
            participant, o.robot, {l.program.team().begin(), l.program.team().end()},
            [&] {
              auto m = l.program.messages();
              return std::set<std::string>(m.begin(), m.end());
            }(),
            injector),
        world_(participant, "world", comm::TopicKind::kState),
        control_(participant, "episode", comm::TopicKind::kCommand),
        commands_(participant, comm::sender_topic("command", o.robot), comm::TopicKind::kCommand),
        status_(participant, comm::sender_topic("status", o.robot), comm::TopicKind::kCommand),
        heartbeat_(participant, o.robot) {
    for (const Link& send : l.program.sends())
      if (send.rendezvous) comm_.set_rendezvous(send.message, send.lost.has_value());
    if (!o.collect && (!l.program.peers().empty() || !o.faults.partitions.empty()))
      watch_peers(injector);
    if (o.collect)
      collector_.emplace(l.collection,
                         o.seed ^ (std::hash<std::string>{}(o.robot) * 0x9E3779B97F4A7C15ull));
    if (trace_) {
      executor_.add_observer(trace_);
      comm_.add_observer(trace_);
      trace_->set_marking_source(&executor_);
    }
  }

  int run(const std::atomic<bool>& interrupted) {
    if (trace_)
      trace_->write(0, "start",
                    {{"format", kTraceFormat},
                     {"scenario", l_.scenario.file},
                     {"name", l_.scenario.name},
                     {"seed", o_.seed},
                     {"overrides", l_.scenario.overrides},
                     {"team", participant_.config().team},
                     {"domain", participant_.config().domain}});
    log_->info(
        "{} ready: {} plan transitions, {} actions, {} sends, {} receives (team {}, domain {})",
        o_.robot, l_.program.transitions().size(), l_.program.actions().size(),
        l_.program.sends().size(), l_.program.receives().size(), participant_.config().team,
        participant_.config().domain);
    std::string stop_reason = "signal";
    while (!interrupted.load()) {
      handle_control(control_.take());
      if (shutdown_) {
        stop_reason = "shutdown";
        break;
      }
      world_.wait(20ms);
      for (const msg::WorldPredicates& w : world_.take()) {
        if (w.team() != participant_.config().team) continue;
        on_world(w);
      }
    }
    finish(stop_reason);
    // Stopped by a signal (Ctrl-C, SIGTERM) rather than by the world: 130, as every program.
    return stop_reason == "signal" ? kInterrupted : kOk;
  }

 private:
  // The other robots' heartbeats, as they come over each link: one cut by a partition is not
  // heard (judged at this robot's simulated time and episode), so the peer is reported lost.
  void watch_peers(const comm::FaultInjector& injector) {
    std::vector<std::string> peers;
    for (const std::string& r : l_.program.team())
      if (r != o_.robot) peers.push_back(r);
    peer_monitor_ = std::make_unique<comm::LivenessMonitor>(
        participant_, std::chrono::milliseconds(o_.liveness_ms), peers,
        [this](const std::string& peer, bool alive) { on_peer(peer, alive); },
        [this, &injector](const std::string& peer) {
          return !injector.cut(peer, o_.robot, sim_now_.load(), episode_now_.load());
        });
    for (const std::string& peer : peers) peer_monitor_->expect(peer);
  }

  // From the monitor's thread: the view is taken over at the next world update.
  void on_peer(const std::string& peer, bool alive) {
    {
      std::lock_guard<std::mutex> lock(peers_mutex_);
      peer_lost_[peer] = !alive;
    }
    if (alive)
      log_->info("{}: {} reachable again", o_.robot, peer);
    else
      log_->warn("{}: {} unreachable: no heartbeat over the link for {} ms", o_.robot, peer,
                 o_.liveness_ms * 7 / 10);
  }

  // The liveness monitor's view, into the trace when it changed and into the plan's
  // <robot>Lost<peer> predicates (again after an episode's reset).
  void apply_peers(double t) {
    std::map<std::string, bool> view;
    {
      std::lock_guard<std::mutex> lock(peers_mutex_);
      view = peer_lost_;
    }
    for (const auto& [peer, lost] : view) {
      if (auto it = peer_applied_.find(peer); it == peer_applied_.end() || it->second != lost) {
        peer_applied_[peer] = lost;
        if (trace_) trace_->write(t, "liveness", {{"robot", peer}, {"alive", !lost}});
      }
      executor_.set_peer(t, peer, lost);
    }
  }

  // The world starts once it sees every robot; the robots' own topics may match a little later
  // (much later with DDS Security): a message sent before would be lost to DDS, not to the model.
  void wait_for_peers() {
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (!comm_.peers_ready()) {
      if (std::chrono::steady_clock::now() > deadline) {
        log_->warn("{}: not every other robot's topic matched within 20 s; messages may be lost",
                   o_.robot);
        return;
      }
      std::this_thread::sleep_for(10ms);
    }
  }

  void on_world(const msg::WorldPredicates& w) {
    const double t = w.sim_time();
    // A robot restarted mid-episode joins at the next episode's first update (the world aborts
    // the one in flight); updates of an episode already ended (a robot frozen past its end) are
    // stale.
    if (!started_ && w.tick() != 0) return;
    if (started_ && ended_ && w.episode() == episode_) return;
    if (!started_) wait_for_peers();
    if (!started_ || w.episode() != episode_) {
      // The end of the last episode comes on another topic: take it first if it is there.
      handle_control(control_.poll());
      if (started_ && !ended_) end_episode(executor_.time(), "next episode started");
      started_ = true;
      ended_ = false;
      episode_ = w.episode();
      comm_.set_episode(episode_);
      tick_ = 0;
      handled_any_ = false;
      executor_.reset(0);
      for (const Link& r : l_.program.receives()) comm_.set_listening(r.message, r.peer, false);
      outgoing_.clear();
      if (collector_) collector_->start_episode();
      observed_any_ = false;
      if (trace_) {
        trace_->set_episode(episode_);
        trace_->set_tick(w.tick());
        trace_->write(0, "episode", {{"action", "start"}});
      }
    } else if (handled_any_ && w.tick() <= tick_) {
      // The world repeats an update it has not seen acknowledged: acknowledge it again.
      if (w.tick() == tick_) publish(t);
      return;
    }
    tick_ = w.tick();
    handled_any_ = true;
    if (trace_) trace_->set_tick(tick_);
    heartbeat_.set_sim_time(t);
    if (collector_) {
      collect(w, t);
      publish(t);
      return;
    }

    episode_now_.store(episode_);
    sim_now_.store(t);
    executor_.advance_perception(t);
    apply_peers(t);
    std::vector<std::pair<std::string, bool>> values;
    values.reserve(w.predicates().size());
    for (const msg::Predicate& p : w.predicates()) values.emplace_back(p.name(), p.value());
    executor_.set_world(t, values);
    bool sent = false;
    for (int round = 0; round < 1000; ++round) {
      const Effects effects = executor_.settle(t);
      for (const auto& [link, on] : effects.listening)
        comm_.set_listening(link->message, link->peer, on);
      for (const Link* link : effects.sends) {
        const comm::FaultDecision d = comm_.send(link->message, link->peer, t, tick_);
        if (!d.dropped) outgoing_.push_back({t + d.delay, tick_});
        sent = true;
      }
      const std::vector<comm::Delivery> deliveries = comm_.advance(t, tick_);
      const std::vector<comm::SendOutcome> ended = comm_.take_outcomes();
      if (deliveries.empty() && ended.empty()) break;
      for (const comm::Delivery& d : deliveries)
        for (const Link& r : l_.program.receives())
          if (r.message == d.message && r.peer == d.sender) executor_.deliver(t, r);
      for (const comm::SendOutcome& o : ended)
        for (const Link& send : l_.program.sends())
          if (send.rendezvous && send.message == o.message && send.peer == o.receiver &&
              executor_.end_send(t, send, o.delivered))
            break;
    }
    // Lockstep: the receiver must hold the message (and a sender its rendezvous reply) before
    // the world moves on.
    sent = sent || comm_.unflushed();
    if (sent && !comm_.flush(std::chrono::milliseconds(static_cast<int>(o_.flush_timeout * 1000))))
      log_->warn("{}: messages sent at t={} not acknowledged by every peer within {} s", o_.robot,
                 t, o_.flush_timeout);
    // A message is the receiver's once a later update reached its delivery time.
    outgoing_.erase(std::remove_if(outgoing_.begin(), outgoing_.end(),
                                   [&](const Outgoing& m) {
                                     return m.sent_tick < tick_ && m.deliver_time <= t;
                                   }),
                    outgoing_.end());
    publish(t);
  }

  void handle_control(const std::vector<msg::EpisodeControl>& controls) {
    for (const msg::EpisodeControl& c : controls) {
      if (c.team() != participant_.config().team) continue;
      if (c.command() == 3) shutdown_ = true;
      if (c.command() == 1 && started_ && c.episode() == episode_ && !ended_) {
        // The update that ended the episode reaches the robots only in the end message.
        if (collector_ && trace_ && !c.predicates().empty())
          trace_->write(std::max(c.sim_time(), last_observed_), "observe",
                        {{"state", true_predicates(c.predicates())},
                         {"action", observed_action_},
                         {"selected", false},
                         {"final", true}});
        end_episode(c.sim_time(), c.detail());
      }
    }
  }

  static std::vector<std::string> true_predicates(const std::vector<msg::Predicate>& predicates) {
    std::vector<std::string> out;
    for (const msg::Predicate& p : predicates)
      if (p.value()) out.push_back(p.name());
    return out;
  }

  // The data collection experiment (§7.1): an observation line whenever the predicates or the
  // running action change, or an action is chosen.
  void collect(const msg::WorldPredicates& w, double t) {
    std::map<std::string, bool> values;
    for (const msg::Predicate& p : w.predicates()) values[p.name()] = p.value();
    std::vector<std::string> state = true_predicates(w.predicates());
    const DataCollector::Decision d = collector_->update(values);
    if (trace_ &&
        (!observed_any_ || d.selected || d.action != observed_action_ || state != observed_state_))
      trace_->write(t, "observe",
                    {{"state", state}, {"action", d.action}, {"selected", d.selected}});
    observed_any_ = true;
    observed_action_ = d.action;
    observed_state_ = std::move(state);
    last_observed_ = t;
  }

  void end_episode(double t, const std::string& detail) {
    ended_ = true;
    last_ended_ = std::max(t, executor_.time());
    if (trace_) trace_->write(last_ended_, "episode", {{"action", "end"}, {"detail", detail}});
  }

  double next_event() const {
    double next = -1;
    auto consider = [&](double v) {
      if (next < 0 || v < next) next = v;
    };
    if (collector_) return next;
    if (auto p = executor_.next_perception_event()) consider(*p);
    if (auto d = comm_.next_delivery()) consider(*d);
    for (const Outgoing& m : outgoing_) consider(m.deliver_time);
    // The plan reads a peer's reachability: the world must wake this robot to see it change.
    if (peer_monitor_ && !l_.program.peers().empty()) consider(executor_.time() + kPeerPoll);
    return next;
  }

  void publish(double t) {
    msg::ActionCommand command;
    command.team(participant_.config().team);
    command.robot(o_.robot);
    command.episode(episode_);
    command.tick(tick_);
    command.sim_time(t);
    if (collector_) {
      command.actions(observed_action_.empty() ? std::vector<std::string>{}
                                               : std::vector<std::string>{observed_action_});
    } else {
      command.actions(executor_.commanded_actions());
      command.active(executor_.active_action_places());
      command.held(executor_.held_predicates());
    }
    if (commands_.write(command) != comm::WriteStatus::kOk)
      log_->warn("{}: action command for tick {} not written", o_.robot, tick_);
    msg::RobotStatus status;
    status.team(participant_.config().team);
    status.robot(o_.robot);
    status.episode(episode_);
    status.tick(tick_);
    status.sim_time(t);
    status.settled(true);
    status.next_event(next_event());
    std::uint64_t fired = 0;
    for (auto f : executor_.counters().fired) fired += f;
    status.fired(fired);
    if (status_.write(status) != comm::WriteStatus::kOk)
      log_->warn("{}: status for tick {} not written", o_.robot, tick_);
  }

  void finish(const std::string& reason) {
    if (!trace_) return;
    nlohmann::json fired = nlohmann::json::object();
    const auto& counters = executor_.counters();
    for (TransitionIndex t = 0; t < counters.fired.size(); ++t)
      if (counters.fired[t]) fired[l_.program.net().transition(t).id] = counters.fired[t];
    nlohmann::json action_time = nlohmann::json::object();
    for (std::size_t i = 0; i < l_.program.actions().size(); ++i)
      action_time[l_.program.net().place(l_.program.actions()[i].place).id] =
          counters.action_time[i];
    nlohmann::json links = nlohmann::json::object();
    for (const auto& [key, c] : comm_.counters())
      links[key] = {{"sent", c.sent},           {"dropped", c.dropped}, {"delivered", c.delivered},
                    {"discarded", c.discarded}, {"unheard", c.unheard}, {"rejected", c.rejected}};
    nlohmann::json fields = {{"reason", reason},
                             {"fired", fired},
                             {"action_time", action_time},
                             {"links", links},
                             {"rejected", comm_.rejected()}};
    if (collector_) {
      nlohmann::json selections = nlohmann::json::object();
      for (std::size_t a = 0; a < collector_->actions().size(); ++a)
        selections[collector_->actions()[a].name] = collector_->selections()[a];
      fields["selections"] = selections;
    }
    // An episode cut at --max-time ends after the robot's last event: the stop comes after both.
    trace_->write(std::max({executor_.time(), last_observed_, last_ended_}), "stop", fields);
  }

  const RobotOptions& o_;
  Loaded& l_;
  comm::Participant& participant_;
  Executor executor_;
  TraceWriter* trace_;
  std::shared_ptr<spdlog::logger> log_;
  comm::CommActions comm_;
  comm::Reader<msg::WorldPredicates, msg::WorldPredicatesPubSubType> world_;
  comm::Reader<msg::EpisodeControl, msg::EpisodeControlPubSubType> control_;
  comm::Writer<msg::ActionCommand, msg::ActionCommandPubSubType> commands_;
  comm::Writer<msg::RobotStatus, msg::RobotStatusPubSubType> status_;
  comm::HeartbeatPublisher heartbeat_;
  bool started_ = false;
  bool ended_ = false;
  bool shutdown_ = false;
  bool handled_any_ = false;
  std::uint32_t episode_ = 0;
  std::uint64_t tick_ = 0;
  // Messages this robot has in flight: the world must wake the receiver at their delivery time.
  struct Outgoing {
    double deliver_time;
    std::uint64_t sent_tick;
  };
  std::vector<Outgoing> outgoing_;
  std::optional<DataCollector> collector_;
  bool observed_any_ = false;
  std::string observed_action_;
  std::vector<std::string> observed_state_;
  double last_observed_ = 0;
  double last_ended_ = 0;  // when the last episode ended
  // Peer liveness (watch_peers): what the monitor's thread saw, what the plan was given.
  static constexpr double kPeerPoll = 0.025;  // simulated s between updates for peer predicates
  std::atomic<double> sim_now_{0.0};
  std::atomic<std::uint32_t> episode_now_{0};
  std::mutex peers_mutex_;
  std::map<std::string, bool> peer_lost_;  // by peer, under peers_mutex_
  std::map<std::string, bool> peer_applied_;
  std::unique_ptr<comm::LivenessMonitor> peer_monitor_;  // last: stopped before the rest
};

// The robot once its options are read: loads its plan, checks the faults, then runs its episodes.
// Throws what run_program turns into the exit status.
int run_robot(RobotOptions& o, const std::atomic<bool>& interrupted, comm::DdsRuntime& dds,
              const std::shared_ptr<spdlog::logger>& log) {
  Loaded loaded = load(o);
  if (!o.team_given) o.dds.team = loaded.scenario.name;
  const comm::ParticipantConfig config = comm::make_participant_config(o.dds, o.robot);
  const comm::FaultInjector injector = make_injector(o, loaded);  // checked before anything starts
  // Without --trace the lines still go to watchers (tasknet monitor) over DDS.
  TraceWriter trace(o.trace, o.robot, &loaded.program);
  auto participant = dds.create_participant(config);
  int status = kOk;
  {
    comm::TraceFeed feed(*participant, o.robot);
    if (!feed.active())
      log->info("{}: watchers (tasknet monitor) will not see {}: {}", o.robot, o.robot,
                feed.problem());
    trace.set_feed(&feed);
    RobotProcess process(o, loaded, *participant, injector, &trace, log);
    status = process.run(interrupted);
  }
  log->info("{} stopped", o.robot);
  return status;
}

}  // namespace

int robot_main(int argc, char** argv, const std::atomic<bool>& interrupted, comm::DdsRuntime& dds) {
  RobotOptions o;
  CLI::App app{
      "tasknet-robot: one robot of a scenario, executing its plan net over DDS "
      "(docs/execution.md)"};
  app.set_version_flag("--version", std::string("tasknet-robot ") + TASKNET_VERSION);
  o.add_to(app);
  o.older_delay.add_to(app);
  app.add_option("--flush-timeout", o.flush_timeout,
                 "Seconds to wait for peers to acknowledge a message (lockstep)")
      ->capture_default_str()
      ->check(tasknet::seconds_check<CLI::Validator>(86400));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kOk : kBadUsage;  // --help is no error
  }
  o.delay_given = o.older_delay.law_given || app.count("--delay") > 0;
  auto log = spdlog::stderr_color_mt("tasknet-robot");
  log->set_pattern("%H:%M:%S.%e %^%l%$ %v");
  log->set_level(spdlog::level::from_str(o.log.effective_level()));

  const FailureReport report = [&](const std::exception& e) {
    if (dynamic_cast<const comm::DdsError*>(&e))
      log->error("{}: DDS: {}", o.robot, e.what());
    else
      log->error("{}: {}", o.robot, e.what());
  };
  return run_program(
      "tasknet-robot", [&] { return run_robot(o, interrupted, dds, log); }, kRunFailed, report);
}

}  // namespace tasknet::runtime
