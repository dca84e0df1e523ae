// The best and worst weights of a plan's random switch, against the exact analysis at those
// weights and at every share of a grid.
#include "tasknet/framework/switch_search.hpp"

#include <gtest/gtest.h>

#include <atomic>

#include "support/expect_error.hpp"
#include "tasknet/analysis/analyse.hpp"
#include "tasknet/analysis/queries.hpp"
#include "tasknet/framework/scenario.hpp"
#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

const std::string kScoreGoal = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/score_goal.yaml";

// T=? [F goal] of Score_Goal with weights (t3, t4), as `tasknet analyse --set` computes it.
double mean_time_to_goal(double t3, double t4) {
  const ScenarioNet sn =
      build_scenario(load_scenario(kScoreGoal, {"weights.Score_Goal.t3=" + std::to_string(t3),
                                                "weights.Score_Goal.t4=" + std::to_string(t4)}));
  AnalysisRequest request;
  request.qualitative = false;
  request.semiflows = false;
  const AnalysisResult r = analyse(sn.expanded.net, request);
  return evaluate_query(parse_query("T=? [F goal]", sn.expanded.net, {}, sn.names), r.graph,
                        *r.chain)
      .value;
}

SwitchSearch score_goal_search() {
  SwitchSearch s;
  s.alternatives = {"Score_Goal.t3", "Score_Goal.t4"};
  s.objective = "T=? [F goal]";
  s.maximise = false;
  s.grid = 10;
  return s;
}

// Shoot later (t3: dribble first) is the fastest, shoot first the slowest; each value is the
// exact analysis's at those weights to 1e-9, and no share of a finer sweep does better or worse.
TEST(SwitchSearch, ScoreGoalsBestAndWorstWeightsAreThoseOfADirectSweep) {
  const SwitchResult r = search_switch(kScoreGoal, {}, score_goal_search());
  EXPECT_EQ(r.best.share, 1.0);
  EXPECT_EQ(r.worst.share, 0.0);
  EXPECT_NEAR(r.best.value, mean_time_to_goal(1, 0), 1e-9);
  EXPECT_NEAR(r.worst.value, mean_time_to_goal(0, 1), 1e-9);
  EXPECT_NEAR(r.as_written.value, mean_time_to_goal(1, 1), 1e-9);
  EXPECT_EQ(r.as_written.share, 0.5);
  EXPECT_EQ(r.written, (std::vector<double>{1, 1}));
  for (int i = 0; i <= 40; ++i) {
    const double share = i / 40.0;
    const double v = mean_time_to_goal(share, 1 - share);
    EXPECT_GE(v, r.best.value - 1e-9) << share;
    EXPECT_LE(v, r.worst.value + 1e-9) << share;
  }
  ASSERT_EQ(r.grid.size(), 11u);
  EXPECT_GT(r.analyses, 11);
  // Maximising instead swaps them.
  SwitchSearch s = score_goal_search();
  s.maximise = true;
  const SwitchResult m = search_switch(kScoreGoal, {}, s);
  EXPECT_EQ(m.best.share, 0.0);
  EXPECT_EQ(m.worst.share, 1.0);
}

TEST(SwitchSearch, WhatIsNoSwitchOrNoObjectiveIsRefusedNamingTheOption) {
  auto refused = [](std::vector<std::string> alternatives, const std::string& objective,
                    const std::string& message) {
    SwitchSearch s = score_goal_search();
    s.alternatives = std::move(alternatives);
    s.objective = objective;
    s.objective_option = "--minimise";
    tasknet::testing::expect_input_error([&] { search_switch(kScoreGoal, {}, s); }, message);
  };
  refused({"Score_Goal.t3", "Score_Goal.t6"}, "T=? [F goal]",
          "--switch: error: 'Score_Goal.t3' and 'Score_Goal.t6' share no input place: they are "
          "never in conflict, so there is no choice between them to decide");
  refused({"Score_Goal.t3"}, "T=? [F goal]",
          "--switch: error: expected two transitions, MODEL.T1,MODEL.T2 (e.g. "
          "Score_Goal.t3,Score_Goal.t4); got 1");
  refused({"Score_Goal.t3", "Score_Goal.t99"}, "T=? [F goal]",
          "--switch: error: 'Score_Goal.t99' is no transition of the scenario's net");
  refused({"Score_Goal.t3", "Move2Ball.s1"}, "T=? [F goal]",
          "--switch: error: 'Move2Ball.s1' is timed: a switch is a choice between immediate "
          "transitions");
  refused({"Score_Goal.t3", "Score_Goal.t4"}, "nosuch",
          "--minimise: error: 'nosuch' is neither a query (P=? [...], T=? [...], ...) nor a "
          "measure of the scenario with one value");
}

// The exact analysis behind optimise's "as written" and the weights' values hears the cancel
// flag (Ctrl-C): its exploration, solves and sweeps stop, and it says so instead of a value.
TEST(ExactObjective, StopsWhenCancelled) {
  const Net net = testing::net_from_yaml(R"(format: tasknet-net/1
places: {start: 1, a: 0, b: 0, goal: 0, fail: 0}
transitions:
  go_a: {weight: 1, in: [start], out: [a]}
  go_b: {weight: 1, in: [start], out: [b]}
  a_goal: {rate: 3, in: [a], out: [goal]}
  a_fail: {rate: 1, in: [a], out: [fail]}
  b_goal: {rate: 1, in: [b], out: [goal]}
  b_fail: {rate: 1, in: [b], out: [fail]}
)");
  std::atomic<bool> cancel{false};
  EXPECT_NEAR(exact_objective(net, {}, {}, "P=? [F goal]", "--maximise", &cancel), 0.625, 1e-12);
  cancel = true;
  try {
    exact_objective(net, {}, {}, "P=? [F goal]", "--maximise", &cancel);
    ADD_FAILURE() << "a cancelled analysis gave a value";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "interrupted");
  }
}

}  // namespace
}  // namespace tasknet::analysis
