// The ODE field: real physics (no stand-ins), seeded. Shares of successful trials are asserted as
// lower bounds measured on the development machine with margin; the counts are printed.
#include "tasknet/sim_ode/field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

namespace tasknet::sim_ode {
namespace {

// ODE is initialised once for the test executable, as main() does for tasknet-sim.
const OdeLibrary& ode() {
  static const OdeLibrary library;
  return library;
}

double speed(Vec2 v) {
  return std::hypot(v.x, v.y);
}

// The names known without ODE are exactly the ones the field computes.
TEST(Field, PredicateNamesAreTheComputedOnes) {
  ode();
  const FieldConfig config;
  for (const bool single : {true, false}) {
    Field field(config, 1);
    FieldSetup setup;
    setup.robots = single ? std::vector<RobotSetup>{{"R1", {0, 0}, 0}}
                          : std::vector<RobotSetup>{{"R1", {0, 0}, 0}, {"R2", {2, 1}, 0}};
    field.reset(setup);
    std::set<std::string> computed;
    for (const auto& [name, value] : field.predicates(single)) computed.insert(name);
    EXPECT_EQ(computed, field_predicate_names(single ? std::vector<std::string>{"R1"}
                                                     : std::vector<std::string>{"R1", "R2"},
                                              single));
  }
}

TEST(Field, AKickedBallRollsAndStops) {
  ode();
  const FieldConfig config;
  Field field(config, 1);
  FieldSetup setup;
  setup.ball = {-6, 0};
  setup.ball_velocity = {3, 0};
  field.reset(setup);
  field.run_until(0.05);
  EXPECT_GT(speed(field.ball_velocity()), 2.5);  // it rolls
  double t = 0.05;
  while (speed(field.ball_velocity()) > 0.01 && t < 60) field.run_until(t += 0.05);
  const double distance = field.ball().x + 6;
  std::printf("ball kicked at 3 m/s stopped after %.2f m in %.2f s\n", distance, t);
  EXPECT_LT(t, 60) << "the ball never stops";
  // The ball starts sliding without spin; friction brings it to rolling at 5/7 of its speed
  // (angular momentum about the contact point is conserved). Rolling against a resisting torque
  // ρ·N then decelerates a solid sphere (I = 2/5·m·r²) at a = ρ·g / (1.4·r), so it stops after
  // d = (5/7·v)²·1.4·r / (2·ρ·g) = 1.80 m for the defaults (plus a few cm while sliding). The
  // ±20 % band covers the sliding phase and ODE's friction approximations.
  const double rolling = 5.0 / 7.0 * 3.0;
  const double predicted =
      rolling * rolling * 1.4 * config.ball_radius / (2 * config.ball_rolling_friction * 9.81);
  EXPECT_GT(distance, 0.8 * predicted);
  EXPECT_LT(distance, 1.2 * predicted);
  EXPECT_LT(std::abs(field.ball().y), 0.05);  // straight
}

struct Trial {
  FieldSetup setup;
  std::map<std::string, std::string> actions;  // robot → commanded action
  std::function<bool(const std::map<std::string, bool>&)> done;
  double limit = 10;
};

int successes(const std::function<Trial(int)>& make, int trials, const FieldConfig& config = {}) {
  ode();
  int ok = 0;
  for (int i = 0; i < trials; ++i) {
    const Trial trial = make(i);
    Field field(config, 1000 + static_cast<std::uint64_t>(i));
    field.reset(trial.setup);
    for (const auto& [robot, action] : trial.actions) field.command(robot, {action});
    for (double t = 0; t < trial.limit; t += 0.05) {
      field.run_until(t + 0.05);
      if (trial.done(field.predicates(false))) {
        ++ok;
        break;
      }
    }
  }
  return ok;
}

RobotSetup robot(const std::string& tag, double x, double y, double heading, bool ball = false) {
  RobotSetup r;
  r.tag = tag;
  r.position = {x, y};
  r.heading = heading;
  r.has_ball = ball;
  return r;
}

// A robot with the ball at (x, y), facing +x.
FieldSetup holding(double x, double y) {
  FieldSetup s;
  s.robots = {robot("R1", x, y, 0, true)};
  return s;
}

void expect_share(const char* what, int ok, int trials, double share) {
  std::printf("%s: %d of %d trials\n", what, ok, trials);
  EXPECT_GE(ok, static_cast<int>(std::ceil(share * trials))) << what;
}

TEST(Field, Move2BallGetsCloseToTheBall) {
  const int ok = successes(
      [](int i) {
        Trial t;
        t.setup.ball = {0, 0};
        t.setup.robots = {robot("R1", -3, 2 - 0.1 * i, -0.5)};
        t.actions = {{"R1", "R1Move2Ball"}};
        t.done = [](const auto& p) { return p.at("R1CloseToBall"); };
        return t;
      },
      20);
  expect_share("Move2Ball", ok, 20, 0.95);
}

TEST(Field, CatchBallTakesTheBall) {
  const int ok = successes(
      [](int i) {
        Trial t;
        t.setup.ball = {0, 0.05 * (i % 5)};
        t.setup.robots = {robot("R1", -0.6, 0, 0)};
        t.actions = {{"R1", "R1CatchBall"}};
        t.done = [](const auto& p) { return p.at("R1HasBall"); };
        t.limit = 5;
        return t;
      },
      20);
  expect_share("CatchBall", ok, 20, 0.9);
}

TEST(Field, Dribble2GoalTakesTheBallNearTheOpponentGoal) {
  const int ok = successes(
      [](int i) {
        Trial t;
        t.setup = holding(-0.4, -1 + 0.1 * i);
        t.setup.ball = {0, 0};
        t.actions = {{"R1", "R1Dribble2Goal"}};
        t.done = [](const auto& p) {
          return p.at("R1NearOppGoal") && p.at("BallNearOppGoal") && p.at("R1HasBall");
        };
        t.limit = 20;
        return t;
      },
      20);
  expect_share("Dribble2Goal", ok, 20, 0.8);
}

TEST(Field, Dribble2KickerPostureTakesTheBallNearTheOwnGoal) {
  const int ok = successes(
      [](int i) {
        Trial t;
        t.setup = holding(0, -1 + 0.1 * i);
        t.actions = {{"R1", "R1Dribble2KickerPosture"}};
        t.done = [](const auto& p) {
          return p.at("R1NearOwnGoal") && p.at("BallNearOwnGoal") && p.at("R1HasBall");
        };
        t.limit = 20;
        return t;
      },
      20);
  expect_share("Dribble2KickerPosture", ok, 20, 0.8);
}

TEST(Field, Kick2GoalScoresFromNearTheGoalAndCanMissFromAfar) {
  const int near = successes(
      [](int i) {
        Trial t;
        t.setup = holding(5, -1.5 + 0.15 * i);
        t.actions = {{"R1", "R1Kick2Goal"}};
        t.done = [](const auto& p) { return p.at("BallOppGoal"); };
        t.limit = 6;
        return t;
      },
      20);
  expect_share("Kick2Goal from x = 5", near, 20, 0.85);
  FieldConfig wild;
  wild.kick_angle_noise = 0.12;
  const int far = successes(
      [](int) {
        Trial t;
        t.setup = holding(3, 2);
        t.actions = {{"R1", "R1Kick2Goal"}};
        t.done = [](const auto& p) { return p.at("BallOppGoal"); };
        t.limit = 8;
        return t;
      },
      20, wild);
  std::printf("Kick2Goal from (3, 2) with 0.12 rad noise: %d of 20\n", far);
  EXPECT_LT(far, 20) << "a kick can miss";
  EXPECT_GT(far, 0) << "and still score sometimes";
}

TEST(Field, PassBallReachesTheReceiver) {
  const int ok = successes(
      [](int i) {
        Trial t;
        t.setup = holding(-0.4, 0);
        t.setup.ball = {0, 0};
        t.setup.robots.push_back(robot("R2", 5, 2 + 0.1 * i, 3.6));
        t.actions = {{"R1", "R1PassBallToR2"}, {"R2", "R2CatchBall"}};
        t.done = [](const auto& p) { return p.at("R2HasBall"); };
        t.limit = 10;
        return t;
      },
      20);
  expect_share("PassBallTo + CatchBall", ok, 20, 0.6);
}

TEST(Field, PostureAndZoneMovesReachTheirZones) {
  struct Case {
    const char* action;
    double x;
    const char* effect;
  };
  for (const Case& c :
       {Case{"R1Go2ReceiverPosture", 0, "R1NearOppGoal"},
        Case{"R1Move2NearOwnGoal", 0, "R1NearOwnGoal"}, Case{"R1Move2MidField", 6, "R1MidField"},
        Case{"R1Move2NearOppGoal", -6, "R1NearOppGoal"}}) {
    const int ok = successes(
        [&](int i) {
          Trial t;
          t.setup.ball = {0, -4};
          t.setup.robots = {robot("R1", c.x, -2 + 0.2 * i, 0)};
          t.actions = {{"R1", c.action}};
          t.done = [&](const auto& p) { return p.at(c.effect); };
          t.limit = 15;
          return t;
        },
        10);
    expect_share(c.action, ok, 10, 0.95);
  }
}

TEST(Field, MoveBehindBallAndAim2Score) {
  const int behind = successes(
      [](int i) {
        Trial t;
        t.setup.ball = {0, 0};
        t.setup.robots = {robot("R1", 2, 1.5 - 0.15 * i, 3.1)};
        t.actions = {{"R1", "R1MoveBehindBall"}};
        t.done = [](const auto& p) { return p.at("R1IsBehindBall"); };
        t.limit = 15;
        return t;
      },
      20);
  expect_share("MoveBehindBall", behind, 20, 0.9);
  const int aim = successes(
      [](int i) {
        Trial t;
        t.setup = holding(4, -3 + 0.3 * i);
        t.setup.robots[0].heading = 1.5;
        t.actions = {{"R1", "R1Aim2Score"}};
        t.done = [](const auto& p) { return p.at("R1Aimable2Score") && p.at("R1HasBall"); };
        t.limit = 5;
        return t;
      },
      20);
  expect_share("Aim2Score", aim, 20, 0.95);
}

// aim_turn and shot_range widen Aimable2Score and GoalOpportunity (configs/field/scoring.yaml);
// at 0 they keep the heading-ray and near-zone rules. A robot with the ball at midfield, 0.3 rad
// off the goal: its heading ray meets the goal line 2.8 m from the centre (mouth ±1 m).
TEST(Field, AimTurnAndShotRangeWidenTheScoringPredicates) {
  ode();
  auto predicates = [](const FieldConfig& config) {
    Field field(config, 1);
    FieldSetup setup = holding(0, 0);
    setup.robots[0].heading = 0.3;
    field.reset(setup);
    return field.predicates(false);
  };
  FieldConfig config;
  std::map<std::string, bool> p = predicates(config);
  EXPECT_TRUE(p.at("R1HasBall"));
  EXPECT_FALSE(p.at("R1Aimable2Score"));
  EXPECT_FALSE(p.at("R1GoalOpportunity"));  // 9 m from the goal: not near it
  config.aim_turn = 0.5;
  config.shot_range = 10;
  p = predicates(config);
  EXPECT_TRUE(p.at("R1Aimable2Score"));
  EXPECT_TRUE(p.at("R1GoalOpportunity"));
  config.aim_turn = 0.2;  // the turn needed is 0.3 rad
  config.shot_range = 8;  // the goal is 9 m away
  p = predicates(config);
  EXPECT_FALSE(p.at("R1Aimable2Score"));
  EXPECT_FALSE(p.at("R1GoalOpportunity"));
  config.aim_turn = 0.5;
  config.shot_range = 10;
  config.obstacles = {{4, 0}};  // on the shot line
  p = predicates(config);
  EXPECT_FALSE(p.at("R1Aimable2Score"));
  EXPECT_FALSE(p.at("R1GoalOpportunity"));
}

TEST(Field, ZonesAreExclusiveAndExhaustiveAtEveryStep) {
  ode();
  FieldConfig config;
  config.obstacles = {{2, 1}, {-3, -2}, {5, 0.5}};
  Field field(config, 77);
  FieldSetup setup;
  setup.ball = {0, 0};
  setup.robots = {robot("R1", -1, 0, 0), robot("R2", 2, 3, 3), robot("R3", -5, -3, 0.5)};
  field.reset(setup);
  const std::vector<std::string> actions = {"Move2Ball",          "CatchBall",
                                            "Dribble2Goal",       "Kick2Goal",
                                            "MoveBehindBall",     "Dribble2KickerPosture",
                                            "Go2ReceiverPosture", "Move2MidField",
                                            "Aim2Score",          "StandBy",
                                            "PassBallToR1"};
  std::mt19937_64 rng(5);
  std::size_t checked = 0;
  const std::vector<std::string> ball_zones = {"BallOwnGoal", "BallNearOwnGoal", "BallMidField",
                                               "BallNearOppGoal", "BallOppGoal"};
  for (int step = 0; step < 120000; ++step) {
    if (step % 3000 == 0)
      for (const char* r : {"R1", "R2", "R3"})
        field.command(r, {std::string(r) + actions[rng() % actions.size()]});
    if (step % 20000 == 0 && field.goal() != 0) {  // play on after a goal
      setup.ball = {0, 0};
      field.reset(setup);
    }
    field.run_until(field.time() + config.step);
    const auto p = field.predicates(false);
    int ball = 0;
    for (const auto& z : ball_zones) ball += p.at(z);
    ASSERT_EQ(ball, 1) << "step " << step << " ball at " << field.ball().x << ", "
                       << field.ball().y;
    for (const char* r : {"R1", "R2", "R3"}) {
      const std::string tag = r;
      const int zones =
          p.at(tag + "NearOwnGoal") + p.at(tag + "MidField") + p.at(tag + "NearOppGoal");
      ASSERT_EQ(zones, 1) << tag << " at step " << step;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 120000u);
}

TEST(Field, TheSameSeedGivesTheSameRun) {
  ode();
  auto run = [](std::uint64_t seed) {
    Field field(FieldConfig{}, seed);
    field.reset(holding(-2, 0.3));
    field.command("R1", {"R1Dribble2Goal"});
    field.run_until(6);
    field.command("R1", {"R1Kick2Goal"});
    field.run_until(9);
    return std::make_pair(field.ball().x, field.ball().y);
  };
  EXPECT_EQ(run(3), run(3));
  EXPECT_NE(run(3), run(4));
}

}  // namespace
}  // namespace tasknet::sim_ode
