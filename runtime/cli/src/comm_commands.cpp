// tasknet comm …: diagnostics and test peers over the comm library — latency, what a team says,
// fault-injected message streams, heartbeats and liveness, transport-level reliability.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "console.hpp"
#include "tasknet/comm/comm_actions.hpp"
#include "tasknet/comm/dds.hpp"
#include "tasknet/comm/faults.hpp"
#include "tasknet/comm/liveness.hpp"
#include "tasknet/comm/participant_options.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/msg/tasknet.h"
#include "tasknet/msg/tasknetPubSubTypes.h"
#include "tasknet/team_options/team_options.hpp"

namespace tasknet::runtime::cli {
namespace {

using tasknet::InputError;
using namespace std::chrono_literals;
using SteadyClock = std::chrono::steady_clock;

using DdsOptions = comm::ParticipantOptions;

void add_dds_options(CLI::App* sub, DdsOptions& o) {
  comm::add_participant_options(sub, o);
}

comm::ParticipantConfig participant_config(const DdsOptions& o, const std::string& name) {
  return comm::make_participant_config(o, name);
}

void print_json(const nlohmann::json& j) {
  std::printf("%s\n", j.dump().c_str());
  std::fflush(stdout);
}

// What a verb that ran to its end returns: 130 when a signal ended it (as every program).
int finished(const CommandContext& ctx) {
  return ctx.interrupted.load() ? kInterrupted : kOk;
}

bool wait_until(const std::atomic<bool>& interrupted, std::chrono::milliseconds timeout,
                const std::function<bool()>& done) {
  const auto deadline = SteadyClock::now() + timeout;
  while (SteadyClock::now() < deadline && !interrupted.load()) {
    if (done()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return done();
}

using PingWriter = comm::Writer<msg::Ping, msg::PingPubSubType>;
using PingReader = comm::Reader<msg::Ping, msg::PingPubSubType>;

// ------------------------------------------------------------------------ ping / pong

struct PingOptions {
  DdsOptions dds;
  int count = 1000;
  int size = 16;
  int warmup = 50;
};

std::uint64_t now_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(SteadyClock::now().time_since_epoch())
          .count());
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

int run_ping(const PingOptions& o, const CommandContext& ctx) {
  auto participant = ctx.dds.create_participant(participant_config(o.dds, "ping"));
  PingWriter writer(*participant, "ping", comm::TopicKind::kPing);
  PingReader reader(*participant, "pong", comm::TopicKind::kPing);
  if (!wait_until(ctx.interrupted, 10s,
                  [&] { return writer.matched() > 0 && reader.matched() > 0; })) {
    std::fprintf(stderr, "tasknet comm ping: no pong peer in domain %d (team %s)\n", o.dds.domain,
                 o.dds.team.c_str());
    return ctx.interrupted.load() ? kInterrupted : kIncomplete;
  }
  msg::Ping p;
  p.payload(std::vector<std::uint8_t>(static_cast<std::size_t>(o.size), 0x5a));
  std::vector<double> rtt_us;
  for (int i = 0; i < o.warmup + o.count && !ctx.interrupted.load(); ++i) {
    p.number(static_cast<std::uint64_t>(i));
    p.sent_ns(now_ns());
    writer.write(p);
    bool answered = false;
    const auto deadline = SteadyClock::now() + 2s;
    while (!answered && SteadyClock::now() < deadline) {
      reader.wait(100ms);
      for (const msg::Ping& r : reader.take()) {
        if (r.number() != static_cast<std::uint64_t>(i)) continue;
        answered = true;
        if (i >= o.warmup) rtt_us.push_back(static_cast<double>(now_ns() - r.sent_ns()) / 1000.0);
      }
    }
    // A warm-up ping may go out before the pong's side has matched ours (discovery ends at each
    // side on its own); only a measured one unanswered is a failure.
    if (!answered && i >= o.warmup) {
      std::fprintf(stderr, "tasknet comm ping: ping %d unanswered\n", i);
      return kIncomplete;
    }
  }
  nlohmann::json j = {{"count", rtt_us.size()},
                      {"size", o.size},
                      {"transport", o.dds.transport},
                      {"p50_us", percentile(rtt_us, 0.5)},
                      {"p90_us", percentile(rtt_us, 0.9)},
                      {"p99_us", percentile(rtt_us, 0.99)},
                      {"max_us", percentile(rtt_us, 1.0)}};
  print_json(j);
  return finished(ctx);
}

int run_pong(const DdsOptions& o, int count, const CommandContext& ctx) {
  auto participant = ctx.dds.create_participant(participant_config(o, "pong"));
  PingReader reader(*participant, "ping", comm::TopicKind::kPing);
  PingWriter writer(*participant, "pong", comm::TopicKind::kPing);
  int answered = 0;
  while (!ctx.interrupted.load() && (count <= 0 || answered < count)) {
    reader.wait(100ms);
    for (msg::Ping& p : reader.take()) {
      writer.write(p);
      ++answered;
    }
  }
  return finished(ctx);
}

// ------------------------------------------------------------------------ send / receive

struct StreamOptions {
  DdsOptions dds;
  std::string robot = "R1";
  std::string peer = "R2";
  std::vector<std::string> robots;  // the team's robots besides --robot and --peer
  std::string kind = "Hello";
  int count = 100;
  team_options::LinkFaultOptions faults;  // the loss (default 0) and the delay
  team_options::OlderDelayOptions older_delay;
  std::uint64_t seed = 1;
  double timeout = 30;
  double idle = 3;  // receive: stop this long after the last message
  bool no_wait = false;
};

std::set<std::string> team_of(const StreamOptions& o) {
  std::set<std::string> team(o.robots.begin(), o.robots.end());
  team.insert(o.robot);
  team.insert(o.peer);
  return team;
}

comm::LinkFaults faults_from(const StreamOptions& o) {
  return o.older_delay.link_faults(o.faults.loss.value_or(0.0), o.faults);
}

int run_send(const StreamOptions& o, const CommandContext& ctx) {
  comm::FaultInjector injector(o.seed);
  injector.set_default(faults_from(o));
  auto participant = ctx.dds.create_participant(participant_config(o.dds, o.robot));
  comm::CommActions actions(*participant, o.robot, team_of(o), {o.kind}, injector);
  // The receiver announces itself with a heartbeat; wait for it so no message goes unheard.
  comm::LivenessMonitor monitor(*participant, 5s, {o.peer}, {});
  if (o.no_wait) {
    std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(o.timeout * 1000)));
  } else {
    if (!wait_until(ctx.interrupted, std::chrono::milliseconds(static_cast<int>(o.timeout * 1000)),
                    [&] { return monitor.alive(o.peer) && !monitor.last_heard().empty(); })) {
      std::fprintf(stderr, "tasknet comm send: %s did not show up\n", o.peer.c_str());
      return ctx.interrupted.load() ? kInterrupted : kIncomplete;
    }
    std::this_thread::sleep_for(300ms);  // let the comm topic match as well
  }
  nlohmann::json dropped = nlohmann::json::array();
  for (int i = 0; i < o.count && !ctx.interrupted.load(); ++i) {
    const comm::FaultDecision d = actions.send(o.kind, o.peer, 0.01 * i);
    if (d.dropped) dropped.push_back(i);
  }
  actions.flush(10s);
  const auto& c = actions.counters().begin()->second;
  print_json({{"sent", c.sent}, {"dropped", c.dropped}, {"dropped_numbers", dropped}});
  return finished(ctx);
}

int run_receive(const StreamOptions& o, const CommandContext& ctx) {
  comm::FaultInjector injector(o.seed);
  auto participant = ctx.dds.create_participant(participant_config(o.dds, o.robot));
  comm::CommActions actions(*participant, o.robot, team_of(o), {o.kind}, injector);
  actions.set_listening(o.kind, o.peer, true);
  comm::HeartbeatPublisher heartbeat(*participant, o.robot, 50ms);
  struct Collector : comm::CommObserver {
    nlohmann::json delivered = nlohmann::json::array(), latency = nlohmann::json::array();
    std::uint64_t rejected = 0;
    void on_comm_event(const comm::CommEvent& e) override {
      if (e.kind == comm::CommEvent::Kind::kDelivered) {
        delivered.push_back(e.number);
        latency.push_back(e.deliver_time - e.send_time);
      }
      if (e.kind == comm::CommEvent::Kind::kRejected) {
        ++rejected;
        std::fprintf(stderr, "rejected a message from %s: %s\n", e.sender.c_str(),
                     e.reason.c_str());
      }
    }
  } collector;
  actions.add_observer(&collector);
  // Virtual time far ahead: every message is due; stop once the sender's total has arrived or
  // nothing new came for a while.
  const auto deadline =
      SteadyClock::now() + std::chrono::milliseconds(static_cast<int>(o.timeout * 1000));
  auto last_new = SteadyClock::now();
  std::size_t seen = 0;
  while (!ctx.interrupted.load() && SteadyClock::now() < deadline) {
    actions.advance(1e12);
    const std::size_t now_seen = collector.delivered.size() + collector.rejected;
    if (now_seen != seen) {
      seen = now_seen;
      last_new = SteadyClock::now();
    }
    if (static_cast<int>(collector.delivered.size()) >= o.count) break;
    if (seen > 0 && SteadyClock::now() - last_new > std::chrono::duration<double>(o.idle)) break;
    std::this_thread::sleep_for(5ms);
  }
  print_json({{"delivered", collector.delivered.size()},
              {"numbers", collector.delivered},
              {"latency", collector.latency},
              {"rejected", collector.rejected}});
  return finished(ctx);
}

// ------------------------------------------------------------------------ heartbeat / monitor

int run_heartbeat(const DdsOptions& o, const std::string& robot, int period_ms,
                  const CommandContext& ctx) {
  auto participant = ctx.dds.create_participant(participant_config(o, robot));
  comm::HeartbeatPublisher heartbeat(*participant, robot, std::chrono::milliseconds(period_ms));
  std::printf("ready\n");
  std::fflush(stdout);
  while (!ctx.interrupted.load()) std::this_thread::sleep_for(20ms);
  return finished(ctx);
}

int run_monitor(const DdsOptions& o, const std::vector<std::string>& expect, int bound_ms,
                double duration, const CommandContext& ctx) {
  auto participant = ctx.dds.create_participant(participant_config(o, "monitor"));
  const auto start = SteadyClock::now();
  std::mutex out;
  comm::LivenessMonitor monitor(
      *participant, std::chrono::milliseconds(bound_ms), expect,
      [&](const std::string& r, bool alive) {
        std::lock_guard<std::mutex> lock(out);
        const double t = std::chrono::duration<double>(SteadyClock::now() - start).count();
        print_json({{"robot", r}, {"alive", alive}, {"t", t}});
      });
  for (const std::string& r : expect) monitor.expect(r);
  std::set<std::string> announced;
  while (!ctx.interrupted.load() &&
         (duration <= 0 || SteadyClock::now() - start < std::chrono::duration<double>(duration))) {
    for (const std::string& r : expect) {
      if (announced.count(r) || !monitor.heard(r)) continue;
      announced.insert(r);
      std::lock_guard<std::mutex> lock(out);
      print_json({{"heard", r}});
    }
    std::this_thread::sleep_for(20ms);
  }
  return finished(ctx);
}

// ------------------------------------------------------------------------ stream / collect

int run_stream(const DdsOptions& o, int count, const std::string& qos, int burst,
               const CommandContext& ctx) {
  auto participant = ctx.dds.create_participant(participant_config(o, "stream"));
  const comm::TopicKind kind =
      qos == "keep-last" ? comm::TopicKind::kLatest : comm::TopicKind::kCommand;
  PingWriter writer(*participant, "stream", kind);
  if (!wait_until(ctx.interrupted, 20s, [&] { return writer.matched() > 0; })) return kIncomplete;
  std::this_thread::sleep_for(200ms);
  msg::Ping p;
  for (int i = 0; i < count && !ctx.interrupted.load(); ++i) {
    p.number(static_cast<std::uint64_t>(i));
    p.sent_ns(now_ns());
    if (writer.write(p) != comm::WriteStatus::kOk) std::fprintf(stderr, "write %d failed\n", i);
    if (burst <= 0 || (i + 1) % burst == 0) std::this_thread::sleep_for(1ms);
  }
  const bool acked = writer.wait_for_acknowledgments(60s);
  print_json({{"written", count}, {"acknowledged", acked}});
  // Stay until the collector is done (it exits first) so a reliable writer can repair losses.
  wait_until(ctx.interrupted, 30s, [&] { return writer.matched() == 0; });
  return finished(ctx);
}

int run_collect(const DdsOptions& o, int count, const std::string& qos, double timeout, double idle,
                const CommandContext& ctx) {
  auto participant = ctx.dds.create_participant(participant_config(o, "collect"));
  const comm::TopicKind kind =
      qos == "keep-last" ? comm::TopicKind::kLatest : comm::TopicKind::kCommand;
  PingReader reader(*participant, "stream", kind);
  std::printf("ready\n");
  std::fflush(stdout);
  nlohmann::json numbers = nlohmann::json::array();
  const auto deadline =
      SteadyClock::now() + std::chrono::milliseconds(static_cast<int>(timeout * 1000));
  auto last = SteadyClock::now();
  while (!ctx.interrupted.load() && SteadyClock::now() < deadline &&
         static_cast<int>(numbers.size()) < count) {
    reader.wait(50ms);
    for (const msg::Ping& p : reader.poll()) {
      numbers.push_back(p.number());
      last = SteadyClock::now();
    }
    if (!numbers.empty() && SteadyClock::now() - last > std::chrono::duration<double>(idle)) break;
  }
  print_json({{"received", numbers.size()},
              {"numbers", numbers},
              {"matched", reader.matched()},
              {"unread", reader.raw()->get_unread_count()}});
  return finished(ctx);
}

// ------------------------------------------------------------------------ listen

int run_listen(const DdsOptions& o, const std::string& name, std::vector<std::string> robots,
               double duration, const CommandContext& ctx) {
  auto participant = ctx.dds.create_participant(participant_config(o, name));
  comm::SenderReaders<msg::CommMessage, msg::CommMessagePubSubType> comm(
      *participant, "comm", comm::TopicKind::kCommand, robots);
  comm::SenderReaders<msg::ActionCommand, msg::ActionCommandPubSubType> commands(
      *participant, "command", comm::TopicKind::kCommand, robots);
  robots.push_back("world");
  comm::SenderReaders<msg::Heartbeat, msg::HeartbeatPubSubType> heartbeats(
      *participant, "heartbeat", comm::TopicKind::kHeartbeat, robots);
  comm::Reader<msg::WorldPredicates, msg::WorldPredicatesPubSubType> world(*participant, "world",
                                                                           comm::TopicKind::kState);
  const auto start = SteadyClock::now();
  std::set<std::string> heard;
  while (!ctx.interrupted.load() &&
         (duration <= 0 || SteadyClock::now() - start < std::chrono::duration<double>(duration))) {
    comm.wait(100ms);
    for (const auto& [topic_of, m] : comm.take())
      print_json({{"topic", "comm"},
                  {"on_topic_of", topic_of},
                  {"sender", m.sender()},
                  {"receiver", m.receiver()},
                  {"kind", m.kind()},
                  {"number", m.number()},
                  {"send_time", m.send_time()},
                  {"deliver_time", m.deliver_time()}});
    for (const auto& [topic_of, h] : heartbeats.take())
      if (heard.insert(topic_of).second)
        print_json({{"topic", "heartbeat"}, {"robot", topic_of}, {"pid", h.pid()}});
    for (const auto& w : world.take()) {
      nlohmann::json preds = nlohmann::json::array();
      for (const auto& p : w.predicates())
        if (p.value()) preds.push_back(p.name());
      print_json(
          {{"topic", "world"}, {"tick", w.tick()}, {"sim_time", w.sim_time()}, {"true", preds}});
    }
    for (const auto& [topic_of, c] : commands.take())
      print_json({{"topic", "command"},
                  {"on_topic_of", topic_of},
                  {"robot", c.robot()},
                  {"tick", c.tick()},
                  {"actions", c.actions()}});
  }
  return finished(ctx);
}

// ------------------------------------------------------------------------ forge

struct ForgeOptions {
  DdsOptions dds;
  std::string name = "forger";
  std::string topic = "comm";
  std::string as;            // comm: whose topic to write on (default: --name)
  std::string message_team;  // default: --team
  std::string sender = "R1", receiver = "R2", kind = "Hello";
  double send_time = 0, deliver_time = 0;
  std::vector<std::string> predicates;
  int count = 10;
  double wait = 2;
};

// Writes raw samples, malformed if asked: for tests of what receivers reject and of intruders.
int run_forge(const ForgeOptions& o, const CommandContext& ctx) {
  auto participant = ctx.dds.create_participant(participant_config(o.dds, o.name));
  const std::string team = o.message_team.empty() ? o.dds.team : o.message_team;
  // Up to --wait seconds for a reader to match (an intruder that is refused never matches).
  auto wait_for_reader = [&](auto& writer) {
    wait_until(ctx.interrupted, std::chrono::milliseconds(static_cast<int>(o.wait * 1000) + 500),
               [&] { return writer.matched() > 0; });
  };
  if (o.topic == "comm") {
    comm::Writer<msg::CommMessage, msg::CommMessagePubSubType> w(
        *participant, comm::sender_topic("comm", o.as.empty() ? o.name : o.as),
        comm::TopicKind::kCommand);
    wait_for_reader(w);
    for (int i = 0; i < o.count && !ctx.interrupted.load(); ++i) {
      msg::CommMessage m;
      m.team(team);
      m.sender(o.sender);
      m.receiver(o.receiver);
      m.kind(o.kind);
      m.number(static_cast<std::uint64_t>(i));
      m.send_time(o.send_time);
      m.deliver_time(o.deliver_time);
      w.write(m);
    }
    w.wait_for_acknowledgments(3s);
  } else if (o.topic == "world") {
    comm::Writer<msg::WorldPredicates, msg::WorldPredicatesPubSubType> w(*participant, "world",
                                                                         comm::TopicKind::kState);
    wait_for_reader(w);
    for (int i = 0; i < o.count && !ctx.interrupted.load(); ++i) {
      msg::WorldPredicates m;
      m.team(team);
      m.tick(static_cast<std::uint64_t>(i));
      m.sim_time(o.send_time);
      for (const std::string& p : o.predicates) {
        msg::Predicate pr;
        pr.name(p);
        pr.value(true);
        m.predicates().push_back(pr);
      }
      w.write(m);
    }
    w.wait_for_acknowledgments(3s);
  } else {
    throw InputError({"--topic", 0}, "'" + o.topic + "'; expected comm or world");
  }
  print_json({{"forged", o.count}, {"topic", o.topic}});
  return finished(ctx);
}

}  // namespace

namespace {

// The options of send and receive.
void add_stream_options(CLI::App* sub, StreamOptions& o) {
  add_dds_options(sub, o.dds);
  sub->add_option("--robot", o.robot, "This robot")->capture_default_str();
  sub->add_option("--peer", o.peer, "The other robot")->capture_default_str();
  sub->add_option("--robots", o.robots,
                  "Further robots of the team: their topics are read and their messages checked")
      ->delimiter(',');
  sub->add_option("--kind", o.kind, "Message kind")->capture_default_str();
  sub->add_option("--count", o.count, "Messages")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 30));
  o.faults.add_to(*sub, team_options::LinkFaultOptions::Scope::kLossAndDelay);
  o.older_delay.add_to(*sub);
  sub->add_option("--seed", o.seed, "Fault injector seed")
      ->check(tasknet::unsigned_check<CLI::Validator>("a seed"))
      ->capture_default_str();
  sub->add_option("--timeout", o.timeout, "Seconds")->capture_default_str();
  sub->add_option("--idle", o.idle, "receive: stop this many seconds after the last message")
      ->capture_default_str();
  sub->add_flag("--no-wait", o.no_wait,
                "send: do not wait for the peer; send after --timeout seconds");
}

void add_comm_ping(CLI::App* comm, CommandContext& ctx) {
  auto o = std::make_shared<PingOptions>();
  CLI::App* sub = comm->add_subcommand(
      "ping", "Round trips to a `tasknet comm pong`; prints latency percentiles (JSON)");
  add_dds_options(sub, o->dds);
  sub->add_option("--count", o->count, "Round trips measured")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 30));
  sub->add_option("--size", o->size, "Payload bytes")
      ->capture_default_str()
      ->check(CLI::Range(0, 1 << 20));
  sub->add_option("--warmup", o->warmup, "Round trips not measured first")->capture_default_str();
  sub->callback([o, &ctx] { ctx.run = [o, &ctx] { return run_ping(*o, ctx); }; });
}

void add_comm_pong(CLI::App* comm, CommandContext& ctx) {
  auto o = std::make_shared<DdsOptions>();
  auto count = std::make_shared<int>(0);
  CLI::App* sub = comm->add_subcommand("pong", "Answers pings until interrupted (or --count)");
  add_dds_options(sub, *o);
  sub->add_option("--count", *count, "Stop after this many answers (0: never)")
      ->check(CLI::Range(0, 1 << 30));
  sub->callback(
      [o, count, &ctx] { ctx.run = [o, count, &ctx] { return run_pong(*o, *count, ctx); }; });
}

void add_comm_listen(CLI::App* comm, CommandContext& ctx) {
  auto o = std::make_shared<DdsOptions>();
  auto duration = std::make_shared<double>(0);
  auto name = std::make_shared<std::string>("listener");
  auto robots = std::make_shared<std::vector<std::string>>(std::vector<std::string>{"R1", "R2"});
  CLI::App* sub =
      comm->add_subcommand("listen", "Prints what a team says (JSON lines) until interrupted");
  add_dds_options(sub, *o);
  sub->add_option("--duration", *duration, "Seconds (0: until interrupted)");
  sub->add_option("--name", *name, "Participant name (its identity with --security)")
      ->capture_default_str();
  sub->add_option("--robots", *robots, "The team's robots, whose topics are read")
      ->delimiter(',')
      ->capture_default_str();
  sub->callback([=, &ctx] {
    ctx.run = [=, &ctx] { return run_listen(*o, *name, *robots, *duration, ctx); };
  });
}

void add_comm_send(CLI::App* comm, CommandContext& ctx) {
  auto o = std::make_shared<StreamOptions>();
  CLI::App* sub = comm->add_subcommand(
      "send", "Sends --count messages through the fault injector (JSON summary)");
  add_stream_options(sub, *o);
  sub->callback([o, &ctx] { ctx.run = [o, &ctx] { return run_send(*o, ctx); }; });
}

void add_comm_receive(CLI::App* comm, CommandContext& ctx) {
  auto o = std::make_shared<StreamOptions>();
  CLI::App* sub =
      comm->add_subcommand("receive", "Receives a `send` stream while listening (JSON summary)");
  add_stream_options(sub, *o);
  sub->callback([o, &ctx] { ctx.run = [o, &ctx] { return run_receive(*o, ctx); }; });
}

void add_comm_forge(CLI::App* comm, CommandContext& ctx) {
  auto o = std::make_shared<ForgeOptions>();
  CLI::App* sub = comm->add_subcommand(
      "forge", "Writes raw, possibly malformed samples (tests of receivers and intruders)");
  add_dds_options(sub, o->dds);
  sub->add_option("--name", o->name, "Participant name")->capture_default_str();
  sub->add_option("--topic", o->topic, "comm or world")->capture_default_str();
  sub->add_option("--as", o->as,
                  "comm: write on this robot's topic (default: --name; with --security only the "
                  "robot itself may)");
  sub->add_option("--message-team", o->message_team,
                  "Team written in the samples (default: --team)");
  sub->add_option("--sender", o->sender, "comm: sender")->capture_default_str();
  sub->add_option("--receiver", o->receiver, "comm: receiver")->capture_default_str();
  sub->add_option("--kind", o->kind, "comm: message kind")->capture_default_str();
  sub->add_option("--send-time", o->send_time, "comm: send time; world: simulated time");
  sub->add_option("--deliver-time", o->deliver_time, "comm: delivery time");
  sub->add_option("--predicate", o->predicates, "world: a predicate to claim true; repeatable");
  sub->add_option("--count", o->count, "Samples")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 30));
  sub->add_option("--wait", o->wait, "Seconds before writing")->capture_default_str();
  sub->callback([o, &ctx] { ctx.run = [o, &ctx] { return run_forge(*o, ctx); }; });
}

void add_comm_heartbeat(CLI::App* comm, CommandContext& ctx) {
  auto o = std::make_shared<DdsOptions>();
  auto robot = std::make_shared<std::string>("R1");
  auto period = std::make_shared<int>(100);
  CLI::App* sub =
      comm->add_subcommand("heartbeat", "Publishes heartbeats as a robot until interrupted");
  add_dds_options(sub, *o);
  sub->add_option("--robot", *robot, "Robot tag")->capture_default_str();
  sub->add_option("--period", *period, "Milliseconds")->capture_default_str();
  sub->callback([o, robot, period, &ctx] {
    ctx.run = [=, &ctx] { return run_heartbeat(*o, *robot, *period, ctx); };
  });
}

void add_comm_monitor(CLI::App* comm, CommandContext& ctx) {
  auto o = std::make_shared<DdsOptions>();
  auto expect = std::make_shared<std::vector<std::string>>();
  auto bound = std::make_shared<int>(1000);
  auto duration = std::make_shared<double>(0);
  CLI::App* sub = comm->add_subcommand(
      "monitor", "Reports robots lost (silent > --bound ms) and back (JSON lines)");
  add_dds_options(sub, *o);
  sub->add_option("--expect", *expect, "Robots to watch (their heartbeat topics)")
      ->delimiter(',')
      ->required();
  sub->add_option("--bound", *bound, "Milliseconds of silence before a robot is lost")
      ->capture_default_str();
  sub->add_option("--duration", *duration, "Seconds (0: until interrupted)");
  sub->callback([=, &ctx] {
    ctx.run = [=, &ctx] { return run_monitor(*o, *expect, *bound, *duration, ctx); };
  });
}

void add_comm_stream(CLI::App* comm, CommandContext& ctx) {
  auto o = std::make_shared<DdsOptions>();
  auto count = std::make_shared<int>(1000);
  auto qos = std::make_shared<std::string>("keep-all");
  auto burst = std::make_shared<int>(0);
  CLI::App* sub =
      comm->add_subcommand("stream", "Writes --count numbered samples (reliability tests)");
  add_dds_options(sub, *o);
  sub->add_option("--count", *count, "Samples")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 30));
  sub->add_option("--qos", *qos, "keep-all (reliable) or keep-last (reliable, depth 1)")
      ->capture_default_str();
  sub->add_option("--burst", *burst,
                  "Write this many samples back to back between pauses (0: pause every sample)")
      ->check(CLI::Range(0, 1 << 30));
  sub->callback(
      [=, &ctx] { ctx.run = [=, &ctx] { return run_stream(*o, *count, *qos, *burst, ctx); }; });
}

void add_comm_collect(CLI::App* comm, CommandContext& ctx) {
  auto o = std::make_shared<DdsOptions>();
  auto count = std::make_shared<int>(1000);
  auto qos = std::make_shared<std::string>("keep-all");
  auto timeout = std::make_shared<double>(60);
  auto idle = std::make_shared<double>(20);
  CLI::App* sub =
      comm->add_subcommand("collect", "Reads a `stream` and prints the numbers received (JSON)");
  add_dds_options(sub, *o);
  sub->add_option("--count", *count, "Stop after this many samples")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 30));
  sub->add_option("--qos", *qos, "keep-all or keep-last, as the stream")->capture_default_str();
  sub->add_option("--timeout", *timeout, "Seconds")->capture_default_str();
  sub->add_option("--idle", *idle, "Stop this many seconds after the last sample")
      ->capture_default_str();
  sub->callback([=, &ctx] {
    ctx.run = [=, &ctx] { return run_collect(*o, *count, *qos, *timeout, *idle, ctx); };
  });
}

}  // namespace

void add_comm_commands(CLI::App& app, CommandContext& ctx) {
  CLI::App* comm = app.add_subcommand(
      "comm", "DDS diagnostics: latency, team traffic, fault injection, liveness");
  comm->require_subcommand(1);
  add_comm_ping(comm, ctx);
  add_comm_pong(comm, ctx);
  add_comm_listen(comm, ctx);
  add_comm_send(comm, ctx);
  add_comm_receive(comm, ctx);
  add_comm_forge(comm, ctx);
  add_comm_heartbeat(comm, ctx);
  add_comm_monitor(comm, ctx);
  add_comm_stream(comm, ctx);
  add_comm_collect(comm, ctx);
}

}  // namespace tasknet::runtime::cli
