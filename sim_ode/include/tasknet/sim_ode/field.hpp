#pragma once
// The ODE soccer field (docs/world.md): an RoboCup-MSL-like field with walls and two goals, a ball
// that rolls with rolling friction, robots as rigid bodies held in the plane by ODE's plane-2D
// joint and driven by its velocity motors, a grabber that holds the ball with a bounded force (so
// a dribble can lose it), a kicker, static obstacle robots, and a controller for every thesis
// action. Predicates are computed from the geometry, each with a stated definition. Fixed step
// with dWorldQuickStep; deterministic for a seed. One OdeLibrary (dInitODE2/dCloseODE) per
// process, owned by main().

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "tasknet/field_config/field_config.hpp"

namespace tasknet::sim_ode {

// The process's one ODE initialisation.
class OdeLibrary {
 public:
  OdeLibrary();
  ~OdeLibrary();
  OdeLibrary(const OdeLibrary&) = delete;
  OdeLibrary& operator=(const OdeLibrary&) = delete;
};

struct RobotSetup {
  std::string tag;
  Vec2 position;
  double heading = 0;
  bool has_ball = false;
};

struct FieldSetup {
  Vec2 ball;
  Vec2 ball_velocity;
  std::vector<RobotSetup> robots;
};

// Where an episode starts, from the scenario's initial predicates (zones, HasBall, CloseToBall,
// SeeBall) — see docs/world.md. `single` names the one-robot predicates without a tag.
FieldSetup setup_from_predicates(const FieldConfig& config, const std::vector<std::string>& robots,
                                 const std::set<std::string>& true_predicates, bool single);

class Field {
 public:
  Field(const FieldConfig& config, std::uint64_t seed);
  ~Field();
  Field(const Field&) = delete;
  Field& operator=(const Field&) = delete;

  void reset(const FieldSetup& setup);
  // Puts the ball, at rest, at `at` (the ball reset after a goal); every grabber lets go.
  void place_ball(Vec2 at);
  // The actions commanded to a robot (names with or without its tag); the last one wins when
  // several are commanded.
  void command(const std::string& robot, const std::vector<std::string>& actions);
  // Advances by whole steps until `time` (≥ now).
  void run_until(double time);
  double time() const { return time_; }
  std::uint64_t steps() const { return steps_; }

  // Predicates by name: tagged per robot (R1HasBall, R1MidField, ...) and, when `single`, also
  // untagged (HasBall, RobotMidField, ...) for one-robot scenarios.
  std::map<std::string, bool> predicates(bool single) const;

  Vec2 ball() const;
  Vec2 ball_velocity() const;
  Vec2 robot(const std::string& tag) const;
  double heading(const std::string& tag) const;
  bool holding(const std::string& tag) const;
  // Goals since the last reset: +1 opponent goal (scored), −1 own goal.
  int goal() const;
  const FieldConfig& config() const { return config_; }

  struct Impl;

 private:
  FieldConfig config_;
  std::unique_ptr<Impl> impl_;
  double time_ = 0;
  std::uint64_t steps_ = 0;
};

// The action kind of a commanded name: the tag stripped ("R1Dribble2Goal" → "Dribble2Goal",
// "R1PassBallToR2" → "PassBallTo" with target R2).
struct ActionKind {
  std::string kind;
  std::string target;  // PassBallTo: the receiver
};
ActionKind action_kind(const std::string& name, const std::string& robot);

}  // namespace tasknet::sim_ode
