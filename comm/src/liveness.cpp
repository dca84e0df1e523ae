#include "tasknet/comm/liveness.hpp"

#include <unistd.h>

#include "tasknet/msg/tasknet.h"
#include "tasknet/msg/tasknetPubSubTypes.h"

namespace tasknet::comm {

HeartbeatPublisher::HeartbeatPublisher(Participant& participant, std::string robot,
                                       std::chrono::milliseconds period)
    : robot_(std::move(robot)), team_(participant.config().team), period_(period) {
  writer_ = std::make_unique<Writer<msg::Heartbeat, msg::HeartbeatPubSubType>>(
      participant, sender_topic("heartbeat", robot_), TopicKind::kHeartbeat);
  thread_ = std::thread([this] { run(); });
}

HeartbeatPublisher::~HeartbeatPublisher() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void HeartbeatPublisher::run() {
  msg::Heartbeat h;
  h.team(team_);
  h.robot(robot_);
  h.pid(static_cast<std::uint32_t>(::getpid()));
  std::uint64_t n = 0;
  auto next = std::chrono::steady_clock::now();
  while (!stop_.load()) {
    h.number(n++);
    h.sim_time(sim_time_.load());
    writer_->write(h);  // best effort: a lost heartbeat is replaced by the next
    next += period_;
    std::this_thread::sleep_until(next);
  }
}

LivenessMonitor::LivenessMonitor(Participant& participant, std::chrono::milliseconds bound,
                                 const std::vector<std::string>& robots,
                                 std::function<void(const std::string&, bool)> on_change,
                                 std::function<bool(const std::string&)> hears)
    : bound_(bound), on_change_(std::move(on_change)), hears_(std::move(hears)) {
  readers_ = std::make_unique<SenderReaders<msg::Heartbeat, msg::HeartbeatPubSubType>>(
      participant, "heartbeat", TopicKind::kHeartbeat, robots);
  thread_ = std::thread([this] { run(); });
}

LivenessMonitor::~LivenessMonitor() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void LivenessMonitor::expect(const std::string& robot) {
  std::lock_guard<std::mutex> lock(mutex_);
  robots_.try_emplace(robot, State{Clock::now(), true, false, 0});
}

bool LivenessMonitor::heard(const std::string& robot) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = robots_.find(robot);
  return it != robots_.end() && it->second.heard;
}

int LivenessMonitor::restarts(const std::string& robot) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = robots_.find(robot);
  return it == robots_.end() ? 0 : it->second.restarts;
}

bool LivenessMonitor::alive(const std::string& robot) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = robots_.find(robot);
  return it != robots_.end() && it->second.alive;
}

std::map<std::string, LivenessMonitor::Clock::time_point> LivenessMonitor::last_heard() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::map<std::string, Clock::time_point> out;
  for (const auto& [r, s] : robots_) out[r] = s.last;
  return out;
}

void LivenessMonitor::discount_own_pause(Clock::duration since_last_look,
                                         std::chrono::milliseconds tick) {
  // The monitor hears nothing while its own process is stopped (SIGSTOP, a debugger, a starved
  // machine): silence that overlaps the pause is no evidence against anyone. A look that comes
  // more than four ticks late is such a pause; every clock is moved on by it, so a robot is
  // judged only on the silence the monitor was awake to hear. A few ticks of lateness are normal
  // scheduling and are not counted.
  const auto late = since_last_look - tick;
  if (late <= 4 * tick) return;
  for (auto& [robot, s] : robots_) s.last += late;
  ++pauses_;
  last_pause_ = std::max(last_pause_, std::chrono::duration_cast<std::chrono::milliseconds>(late));
}

int LivenessMonitor::pauses() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pauses_;
}

std::chrono::milliseconds LivenessMonitor::last_pause() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_pause_;
}

void LivenessMonitor::run() {
  // A robot silent for 70 % of the bound is lost; checking fifty times per bound leaves a quarter
  // of the bound for a loaded machine to schedule the report (seven heartbeats missed at the
  // default period is no ordinary jitter).
  const auto silence = bound_ * 7 / 10;
  const auto tick = std::max(std::chrono::milliseconds(5), bound_ / 50);
  auto previous = Clock::now();
  while (!stop_.load()) {
    readers_->wait(tick);
    const auto now = Clock::now();
    std::vector<std::pair<std::string, bool>> changes;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      discount_own_pause(now - previous, tick);
      previous = now;
      // The topic a heartbeat came on says whose it is (a robot speaks only on its own topic).
      for (const auto& [robot, h] : readers_->take()) {
        if (hears_ && !hears_(robot)) continue;
        auto [it, inserted] = robots_.try_emplace(robot, State{now, true, true, h.pid()});
        State& s = it->second;
        // Another process speaks for the robot: the one that was has died, even if it was
        // restarted faster than the bound could tell.
        if (s.heard && s.alive && h.pid() != s.pid) {
          changes.emplace_back(robot, false);
          s.alive = false;
          ++s.restarts;
        }
        s.last = now;
        s.heard = true;
        s.pid = h.pid();
        if (!s.alive) changes.emplace_back(robot, true);
        s.alive = true;
      }
      for (auto& [robot, s] : robots_) {
        if (s.alive && now - s.last > silence) {
          s.alive = false;
          changes.emplace_back(robot, false);
        }
      }
    }
    for (const auto& [robot, alive] : changes)
      if (on_change_) on_change_(robot, alive);
  }
}

}  // namespace tasknet::comm
