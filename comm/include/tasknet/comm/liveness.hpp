#pragma once
// Liveness that does not rely on DDS automatic liveliness (in Fast DDS 2.9 a killed participant
// can look alive for about 20 s with two or more remote peers, upstream issue #4373): every
// process publishes a heartbeat every `period`; a monitor reports a robot as lost within `bound`
// of its last heartbeat (it waits 70 % of the bound, checking every bound/50), and as back when it
// is heard again. Silence while the monitor's own process is paused (stopped, starved) is not
// counted: a frozen world does not blame the robots it could not hear. A heartbeat from another
// process (a robot restarted) reports the robot lost and back at once. The period must be well
// below the bound (default 100 ms for 1 s).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tasknet/comm/dds.hpp"

namespace tasknet::msg {
class Heartbeat;
class HeartbeatPubSubType;
}  // namespace tasknet::msg

namespace tasknet::comm {

class HeartbeatPublisher {
 public:
  HeartbeatPublisher(Participant& participant, std::string robot,
                     std::chrono::milliseconds period = std::chrono::milliseconds(100));
  ~HeartbeatPublisher();
  void set_sim_time(double t) { sim_time_.store(t); }

 private:
  void run();
  std::unique_ptr<Writer<msg::Heartbeat, msg::HeartbeatPubSubType>> writer_;
  std::string robot_;
  std::string team_;
  std::chrono::milliseconds period_;
  std::atomic<double> sim_time_{0.0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class LivenessMonitor {
 public:
  using Clock = std::chrono::steady_clock;
  // Watches the heartbeat topics of `robots` ("heartbeat/<robot>"); on_change(robot, alive) is
  // called from the monitor's thread.
  // `hears(robot)`, when given, says whether a heartbeat of the robot arriving now comes over the
  // link (false: a partition cuts it, the heartbeat is ignored as if lost on the way).
  LivenessMonitor(Participant& participant, std::chrono::milliseconds bound,
                  const std::vector<std::string>& robots,
                  std::function<void(const std::string&, bool)> on_change,
                  std::function<bool(const std::string&)> hears = {});
  ~LivenessMonitor();

  // Starts the clock of a watched robot before its first heartbeat (lost after `bound` from now).
  void expect(const std::string& robot);
  bool alive(const std::string& robot) const;
  // Whether a heartbeat of the robot has ever been received.
  bool heard(const std::string& robot) const;
  // How often the robot's heartbeat came from a new process.
  int restarts(const std::string& robot) const;
  std::map<std::string, Clock::time_point> last_heard() const;
  // How often the monitor's own process was paused (stopped, or starved of the processor) long
  // enough to matter, and how long the last one was: silence during a pause is not counted.
  int pauses() const;
  std::chrono::milliseconds last_pause() const;

 private:
  void run();
  void discount_own_pause(Clock::duration since_last_look, std::chrono::milliseconds tick);
  std::unique_ptr<SenderReaders<msg::Heartbeat, msg::HeartbeatPubSubType>> readers_;
  std::chrono::milliseconds bound_;
  std::function<void(const std::string&, bool)> on_change_;
  std::function<bool(const std::string&)> hears_;
  mutable std::mutex mutex_;
  struct State {
    Clock::time_point last;
    bool alive = true;
    bool heard = false;
    std::uint32_t pid = 0;  // of the process last heard
    int restarts = 0;
  };
  std::map<std::string, State> robots_;
  int pauses_ = 0;
  std::chrono::milliseconds last_pause_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace tasknet::comm
