#pragma once
// What the monitor shows, built from trace lines (docs/trace-format.md) whatever their source:
// the DDS feed of a running team, or the traces of a finished run replayed step by step.

#include <cstdint>
#include <deque>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "predicate_line.hpp"
#include "tasknet/framework/scenario.hpp"

namespace tasknet::runtime::monitor {

// One robot as its trace says it is.
struct RobotView {
  std::uint32_t episode = 0;
  std::uint64_t tick = 0;
  double time = 0;
  std::uint64_t line = 0;                      // the last line applied
  std::uint64_t marking_line = 0;              // the line after which the plan state is `marked`
  std::vector<std::string> marked;             // the robot's plan places holding tokens (ids)
  std::vector<std::string> active, commanded;  // action names; commanded: running
  std::vector<std::string> fired;              // the firings that led to the plan state shown
  std::vector<std::string> settling;           // fired since the last plan state
  std::map<std::string, bool> predicates;      // as the robot sees them
  std::uint64_t firings = 0;
  std::uint64_t wall_ns = 0;  // live: when the robot wrote its last plan state
  bool stopped = false;
  std::string stop_reason;
};

// The episodes and outcomes the world's trace reports.
struct WorldView {
  std::uint32_t episode = 0;
  bool running = false;
  std::uint64_t finished = 0, firings = 0, line = 0;
  double time = 0;
  std::map<std::string, std::uint64_t> ends;  // end kind → episodes
  std::map<std::string, std::uint64_t> held;  // probability measure → episodes it held at the end
  std::map<std::string, bool> predicates;     // the world's, as the robots report them
  bool stopped = false;
};

class TeamView {
 public:
  // `initial_marked`: each robot's plan places marked in the net's initial marking (an episode
  // starts there).
  TeamView(std::vector<std::string> robots,
           std::map<std::string, std::vector<std::string>> initial_marked);

  // One trace line of `process`. `replayed`: the robot's plan state after the line as the trace
  // replay computes it (replay); without it the robot's own `marking` lines are taken (live).
  void apply(const std::string& process, std::uint64_t number, const nlohmann::json& line,
             const std::vector<std::string>* replayed = nullptr, std::uint64_t wall_ns = 0);

  // A `predicates` line of a robot, read without a JSON document (the same as apply()).
  void apply_predicates(const std::string& process, std::uint64_t number,
                        const PredicateLine& line);

  // Live: a firing of the world counted without reading its line.
  void count_world_firing() { ++world_.firings; }
  // Live: a robot line that is not read (a `fired` one is counted; a `marking` one ends a settle).
  void skip_robot_line(const std::string& process, std::string_view ev);

  const std::vector<std::string>& robots() const { return robots_; }
  const std::map<std::string, RobotView>& robot_views() const { return views_; }
  const WorldView& world() const { return world_; }
  bool stopped() const;  // every robot and the world wrote their 'stop' line

  // The page's state: robots, world, last messages. `table`: the predicted-vs-measured rows.
  nlohmann::json to_json() const;

 private:
  void apply_robot(const std::string& robot, RobotView& v, std::uint64_t number,
                   const nlohmann::json& line, const std::vector<std::string>* replayed,
                   std::uint64_t wall_ns);
  void apply_world(const nlohmann::json& line, std::uint64_t number);
  void add_message(const std::string& process, const nlohmann::json& line);
  void set_predicate(RobotView& v, const std::string& name, bool value, const std::string& source);

  std::vector<std::string> robots_;
  std::map<std::string, std::vector<std::string>> initial_marked_;
  std::map<std::string, RobotView> views_;
  WorldView world_;
  std::deque<nlohmann::json> messages_;  // the last ones, newest last
  std::uint64_t messages_seen_ = 0;
};

}  // namespace tasknet::runtime::monitor
