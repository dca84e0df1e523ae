#include "tasknet/field_config/field_config.hpp"

#include <ode/precision.h>  // the precision ODE's headers give dReal: no link to ODE
#include <yaml-cpp/yaml.h>

#include <iterator>
#include <map>
#include <set>

#include "tasknet/analysis/yaml_input.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"

namespace tasknet::sim_ode {

using tasknet::InputError;
using tasknet::SourceLocation;

// ---------------------------------------------------------------------------------- config

namespace {

constexpr std::size_t kMaxObstacles = 1000;

// Bodies need a size and a mass (ODE aborts on a zero mass), and no value may be so large that
// the simulation's arithmetic overflows (a field 1e308 m long).
void check_field_value(const std::string& key, double value, const SourceLocation& where) {
  static const std::set<std::string> positive = {
      "length", "width", "goal_width", "ball_radius", "ball_mass", "robot_radius", "robot_mass"};
  static const std::set<std::string> lengths = {"length", "width", "goal_width", "goal_depth"};
  if (key == "aim_turn" && !(value >= 0 && value <= 3.15))
    throw InputError(where, "'aim_turn' must be in [0, 3.15] rad");
  if (positive.count(key) && !(value > 0))
    throw InputError(where, "'" + key + "' must be a finite number > 0");
  if (!(value >= 0)) throw InputError(where, "'" + key + "' must be a finite number ≥ 0");
  if (lengths.count(key) && value > 1000)
    throw InputError(where, "'" + key + "' must be at most 1000 m");
  if (value > 1e6) throw InputError(where, "'" + key + "' must be at most 1e6");
}

// The numeric settings by key, each with the field of `c` it sets.
std::map<std::string, double*> numeric_settings(FieldConfig& c) {
  return {{"length", &c.length},
          {"width", &c.width},
          {"goal_width", &c.goal_width},
          {"goal_depth", &c.goal_depth},
          {"step", &c.step},
          {"ball_radius", &c.ball_radius},
          {"ball_mass", &c.ball_mass},
          {"ball_rolling_friction", &c.ball_rolling_friction},
          {"ball_restitution", &c.ball_restitution},
          {"robot_radius", &c.robot_radius},
          {"robot_mass", &c.robot_mass},
          {"robot_speed", &c.robot_speed},
          {"dribble_speed", &c.dribble_speed},
          {"turn_rate", &c.turn_rate},
          {"motor_force", &c.motor_force},
          {"hold_force", &c.hold_force},
          {"hold_lost_distance", &c.hold_lost_distance},
          {"grab_distance", &c.grab_distance},
          {"kick_speed", &c.kick_speed},
          {"pass_speed", &c.pass_speed},
          {"kick_angle_noise", &c.kick_angle_noise},
          {"velocity_noise", &c.velocity_noise},
          {"aim_tolerance", &c.aim_tolerance},
          {"aim_turn", &c.aim_turn},
          {"shot_range", &c.shot_range},
          {"see_range", &c.see_range},
          {"see_half_angle", &c.see_half_angle},
          {"close_distance", &c.close_distance},
          {"near_distance", &c.near_distance},
          {"zone_near", &c.zone_near},
          {"fast_speed", &c.fast_speed},
          {"stopped_speed", &c.stopped_speed},
          {"moving_speed", &c.moving_speed}};
}

int read_quickstep_iterations(const std::string& path, const YAML::Node& value, int line) {
  const long long n = analysis::scalar_integer(path, value, "'quickstep_iterations'");
  if (n < 1 || n > 1000)
    throw InputError({path, line}, "'quickstep_iterations' must be in 1..1000");
  return static_cast<int>(n);
}

// The obstacles listed at `line`, appended to `obstacles` with the line of each to `lines`.
void read_obstacles(const std::string& path, const YAML::Node& value, int line,
                    std::vector<Vec2>& obstacles, std::vector<int>& lines) {
  if (!value.IsSequence()) throw InputError({path, line}, "'obstacles' must be a list of [x, y]");
  if (value.size() > kMaxObstacles)
    throw InputError({path, line}, "'obstacles' lists " + std::to_string(value.size()) +
                                       " obstacles; at most " + std::to_string(kMaxObstacles));
  for (const auto& o : value) {
    if (!o.IsSequence() || o.size() != 2)
      throw InputError(analysis::location_of(path, o), "an obstacle is [x, y] in metres");
    obstacles.push_back({analysis::scalar_double(path, o[0], "an obstacle's x"),
                         analysis::scalar_double(path, o[1], "an obstacle's y")});
    lines.push_back(analysis::location_of(path, o).line);
  }
}

InputError unknown_key(const std::string& path, int line, const std::string& key,
                       const std::map<std::string, double*>& numbers) {
  std::string known;
  for (const auto& [k, v] : numbers) known += k + ", ";
  return InputError({path, line}, "unknown key '" + key + "' in the field file; expected one of: " +
                                      known + "obstacles, quickstep_iterations");
}

// The checks between keys, once every setting is read. `lines`: the line of each numeric key
// read (a key not in the file reports line 0).
void check_field_limits(const FieldConfig& c, const std::string& path,
                        std::map<std::string, int>& lines, const std::vector<int>& obstacle_lines) {
  auto at = [&](const std::string& key) { return SourceLocation{path, lines[key]}; };
  // What ODE and the controllers can work with: a step that advances time, a field a robot and
  // the ball fit in, goals inside its width, obstacles on it.
  if (!(c.step >= 1e-5 && c.step <= 0.01))
    throw InputError(at("step"), "'step' must be in [1e-05, 0.01] s");
  // ODE loses every digit on bodies far lighter or smaller than these (a ball of 1e-300 kg
  // aborts it in collide()): a gram and a millimetre at least, ten tonnes at most.
  for (const auto& [key, mass] :
       {std::pair{"ball_mass", c.ball_mass}, std::pair{"robot_mass", c.robot_mass}})
    if (!(mass >= 1e-3 && mass <= 1e4))
      throw InputError(at(key), "'" + std::string(key) + "' must be in [0.001, 10000] kg");
  for (const auto& [key, size] :
       {std::pair{"ball_radius", c.ball_radius}, std::pair{"robot_radius", c.robot_radius}})
    if (!(size >= 1e-3))
      throw InputError(at(key), "'" + std::string(key) + "' must be at least 0.001 m");
  if (c.length < 1) throw InputError(at("length"), "'length' must be at least 1 m");
  if (c.width < 1) throw InputError(at("width"), "'width' must be at least 1 m");
  if (!(c.goal_width < c.width))
    throw InputError(at("goal_width"), "'goal_width' must be less than the field's width (" +
                                           tasknet::format_double(c.width) + " m)");
  for (const auto& [key, size] :
       {std::pair{"robot_radius", c.robot_radius}, std::pair{"ball_radius", c.ball_radius}})
    if (!(4 * size < std::min(c.length, c.width)))
      throw InputError(at(key), "'" + std::string(key) +
                                    "' must be less than a quarter of the field's width and "
                                    "length");
  for (std::size_t i = 0; i < c.obstacles.size(); ++i) {
    const Vec2& o = c.obstacles[i];
    if (!(std::fabs(o.x) <= c.length / 2 && std::fabs(o.y) <= c.width / 2))
      throw InputError({path, obstacle_lines[i]},
                       "an obstacle at [" + tasknet::format_double(o.x) + ", " +
                           tasknet::format_double(o.y) + "] lies outside the field (" +
                           tasknet::format_double(c.length) + " m × " +
                           tasknet::format_double(c.width) + " m, centred on 0)");
  }
  if (!(c.zone_near > 0 && c.zone_near < c.length / 2))
    throw InputError(at("zone_near"), "'zone_near' must be in (0, length/2)");
}

}  // namespace

FieldConfig load_field_config(const std::string& path) {
  FieldConfig c;
  std::map<std::string, int> lines;  // key → its line, for the checks between keys
  std::vector<int> obstacle_lines;
  const YAML::Node root = analysis::load_yaml_file(path).root;
  if (!root.IsMap())
    throw InputError({path, 1}, "a field file is a mapping of settings (docs/world.md)");
  const std::map<std::string, double*> numbers = numeric_settings(c);
  for (const auto& kv : root) {
    const std::string key = analysis::scalar_string(path, kv.first, "a key");
    const int line = kv.first.Mark().line + 1;
    if (key == "format") continue;
    if (key == "quickstep_iterations") {
      c.quickstep_iterations = read_quickstep_iterations(path, kv.second, line);
      continue;
    }
    if (key == "obstacles") {
      read_obstacles(path, kv.second, line, c.obstacles, obstacle_lines);
      continue;
    }
    const auto it = numbers.find(key);
    if (it == numbers.end()) throw unknown_key(path, line, key, numbers);
    // An empty value's node is placed at the next token by yaml-cpp: name the key's own line.
    if (kv.second.IsNull())
      throw InputError({path, line}, "'" + key + "' has no value; expected a number");
    *it->second = analysis::scalar_double(path, kv.second, "'" + key + "'");
    lines[key] = line;
    check_field_value(key, *it->second, {path, line});
  }
  check_field_limits(c, path, lines, obstacle_lines);
  return c;
}

namespace {
const char* const kBallPredicates[] = {
    "BallOwnGoal",         "BallNearOwnGoal",     "BallMidField", "BallNearOppGoal", "BallOppGoal",
    "BallMovingToOwnGoal", "BallMovingToOppGoal", "BallFast",     "BallStopped"};
const char* const kZones[] = {"NearOwnGoal", "MidField", "NearOppGoal"};
const char* const kRobotPredicates[] = {"SeeBall",       "CloseToBall",    "NearBall",
                                        "HasBall",       "IsBehindBall",   "RobotStopped",
                                        "Aimable2Score", "GoalOpportunity"};
}  // namespace

std::set<std::string> field_predicate_names(const std::vector<std::string>& robots, bool single) {
  std::set<std::string> out(std::begin(kBallPredicates), std::end(kBallPredicates));
  for (const std::string& r : robots) {
    for (const char* z : kZones) {
      out.insert(r + z);
      if (single) out.insert({std::string("Robot") + z, z});
    }
    for (const char* p : kRobotPredicates) {
      out.insert(r + p);
      if (single) out.insert(p);
    }
  }
  return out;
}

std::string ode_version() {
#ifdef dDOUBLE
  return std::string(TASKNET_ODE_VERSION) + " (double precision)";
#else
  return std::string(TASKNET_ODE_VERSION) + " (single precision)";
#endif
}

}  // namespace tasknet::sim_ode
