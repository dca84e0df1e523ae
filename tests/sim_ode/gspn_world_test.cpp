// The GSPN world evolves by the scenario's environment and action models.
#include "tasknet/sim_ode/gspn_world.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "support/expect_error.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/framework/scenario.hpp"

namespace tasknet::sim_ode {
namespace {

struct Loaded {
  analysis::Scenario scenario;
  analysis::ScenarioNet net;
};

Loaded pass(const std::vector<std::string>& sets = {}) {
  Loaded l;
  l.scenario =
      analysis::load_scenario(std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml", sets);
  l.net = analysis::build_scenario(l.scenario);
  return l;
}

TEST(GspnWorld, ARobotsFixedActionFiresAtItsModelRate) {
  // R2 runs Go2ReceiverPosture from the midfield: s2 (rate 1 in row 1, 10 in row 5) moves it near
  // the opponent goal. Rate estimate: firings / time enabled; with N firings over exposure T the
  // 99 % interval is N/T ± 2.576·sqrt(N)/T (Poisson count).
  for (const auto& [row, rate] :
       std::vector<std::pair<std::string, double>>{{"row=1", 1.0}, {"row=5", 10.0}}) {
    const Loaded l = pass({row});
    GspnWorld world(l.scenario, l.net.expanded, 99);
    const auto s2 = l.net.expanded.net.find_transition("R2Go2ReceiverPosture.s2");
    ASSERT_TRUE(s2.has_value());
    for (int episode = 0; episode < 3000; ++episode) {
      world.reset();
      world.set_active("R2", {"R2CoordinatedReceive:a.R2Go2ReceiverPosture"});
      world.settle();
      for (;;) {
        const auto next = world.draw_next();
        if (!next) break;
        world.advance(next->time, next->transition);
        world.settle();
        if (next->transition == *s2) break;
      }
    }
    const double n = static_cast<double>(world.firings()[*s2]), exposure = world.exposure()[*s2];
    ASSERT_EQ(n, 3000);
    const double estimate = n / exposure, half = 2.576 * std::sqrt(n) / exposure;
    EXPECT_NEAR(estimate, rate, half) << row << ": " << estimate << " ± " << half;
  }
}

TEST(GspnWorld, ActionTransitionsNeedTheActionToBeActive) {
  const Loaded l = pass();
  GspnWorld world(l.scenario, l.net.expanded, 1);
  // The initial marking has the plans' initial actions; with nobody running anything no world
  // event can happen (the environment is deterministic).
  EXPECT_TRUE(world.draw_next().has_value());
  world.set_active("R1", {});
  world.set_active("R2", {});
  world.settle();
  EXPECT_FALSE(world.draw_next().has_value());
  world.set_active("R1", {"R1CoordinatedKick:a.R1Dribble2KickerPosture"});
  const auto next = world.draw_next();
  ASSERT_TRUE(next.has_value());
  EXPECT_EQ(l.net.expanded.net.transition(next->transition).id, "R1Dribble2KickerPosture.s1");
}

TEST(GspnWorld, AnActionPlaceOfAnotherRobotIsRefused) {
  const Loaded l = pass();
  GspnWorld world(l.scenario, l.net.expanded, 1);
  tasknet::testing::expect_input_error(
      [&] { world.set_active("R1", {"R2CoordinatedReceive:a.R2CatchBall"}); },
      "ActionCommand: error: 'R2CoordinatedReceive:a.R2CatchBall' is not an action place of R1");
}

TEST(GspnWorld, PublishesOnlyWorldPredicates) {
  const Loaded l = pass();
  GspnWorld world(l.scenario, l.net.expanded, 1);
  for (const auto& [name, value] : world.predicates()) {
    EXPECT_EQ(name.find("Sent"), std::string::npos) << name;
    EXPECT_EQ(name.find("Got"), std::string::npos) << name;
  }
  EXPECT_EQ(world.predicates().size(),
            17u);  // 5 ball zones + 2 × (3 zones, SeeBall, HasBall, CloseToBall)
}

// Phase chains are fired by the world exactly as the analyser sees them: in the Flip scenario
// (tests/data/phases) the Erlang-3 action restarts whenever Ready fails; the analyser's mean time
// to There is T = (E[attempt] + (1 − q)/ν)/q (tests/analysis/phases_test.cpp), the world's
// sample mean over 20 000 episodes must lie within 4 standard errors of it.
TEST(GspnWorld, FiresPhaseChainsAsTheAnalyserSeesThem) {
  Loaded l;
  l.scenario =
      analysis::load_scenario(std::string(TASKNET_SOURCE_DIR) + "/tests/data/phases/flip.yaml");
  l.net = analysis::build_scenario(l.scenario);
  GspnWorld world(l.scenario, l.net.expanded, 7);
  const auto there = l.net.expanded.net.find_place("p.There");
  ASSERT_TRUE(there.has_value());
  double sum = 0, squares = 0;
  const int n = 20000;
  for (int episode = 0; episode < n; ++episode) {
    world.reset();
    world.settle();
    while (world.marking()[*there] == 0) {
      const auto next = world.draw_next();
      ASSERT_TRUE(next.has_value());
      world.advance(next->time, next->transition);
      world.settle();
    }
    sum += world.time();
    squares += world.time() * world.time();
  }
  const double r = 3 / 3.5, q = r * r * r, attempt = (1 + r + r * r) / 3.5;
  const double expected = (attempt + (1 - q) / 2) / q;
  const double mean = sum / n, se = std::sqrt((squares / n - mean * mean) / n);
  EXPECT_NEAR(mean, expected, 4 * se) << mean << " ± " << se;
}

}  // namespace
}  // namespace tasknet::sim_ode
