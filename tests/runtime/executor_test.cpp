// The plan executor on small hand-written plans and on the thesis PASS: priorities, weighted
// conflicts, read-only predicates, hierarchical tasks and zero-time interruption,
// running-condition gating, and a Send/Recv pair.
#include "tasknet/executor/executor.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "support/expect_error.hpp"
#include "support/process.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/framework/plan.hpp"
#include "tasknet/framework/scenario.hpp"

namespace tasknet::runtime {
namespace {

namespace fs = std::filesystem;

const char* kModels = R"(format: tasknet-models/1
models:
  - name: Look
    kind: action
    places: {p.r.SeeBall: 0}
  - name: Walk
    kind: action
  - name: Left
    kind: action
  - name: Right
    kind: action
  - name: Child
    kind: task
    places: {a.Walk: 1, a.Look: 0, p.Go: 0}
    transitions:
      go: {in: [a.Walk], test: [p.Go], out: [a.Look]}
  - name: Parent
    kind: task
    places: {t.Child: 1, a.Walk: 0, p.Go: 0, p.Stop: 0}
    transitions:
      stop: {in: [t.Child], test: [p.Stop], out: [a.Walk]}
  - name: Choose
    kind: task
    places: {a.Walk: 1, a.Left: 0, a.Right: 0, p.Go: 0, p.NOT_Go: 0}
    transitions:
      left: {weight: 1, in: [a.Walk], test: [p.Go], out: [a.Left]}
      right: {weight: 3, in: [a.Walk], test: [p.Go], out: [a.Right]}
      back_left: {in: [a.Left], test: [p.NOT_Go], out: [a.Walk]}
      back_right: {in: [a.Right], test: [p.NOT_Go], out: [a.Walk]}
)";

struct Plan {
  analysis::Scenario scenario;
  analysis::ScenarioNet net;
  PlanProgram program;
};

Plan plan_for(const std::string& base, const std::string& robot = "R1") {
  static const fs::path dir = testing::fresh_directory("executor");
  std::ofstream(dir / "models.yaml") << kModels;
  std::ofstream(dir / "s.yaml")
      << "format: tasknet-scenario/1\nname: unit\nmodels: [models.yaml]\nbase: " << base << "\n";
  Plan p;
  p.scenario = analysis::load_scenario((dir / "s.yaml").string());
  p.net = analysis::build_scenario(p.scenario);
  p.program = PlanProgram::build(p.scenario, p.net.expanded, robot);
  return p;
}

Plan thesis(const std::string& file, const std::string& robot,
            const std::vector<std::string>& sets = {}) {
  Plan p;
  p.scenario =
      analysis::load_scenario(std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/" + file, sets);
  p.net = analysis::build_scenario(p.scenario);
  p.program = PlanProgram::build(p.scenario, p.net.expanded, robot);
  return p;
}

std::string fired_ids(const Plan& p, const Effects& e) {
  std::string s;
  for (TransitionIndex t : e.fired)
    s += (s.empty() ? "" : " ") + p.net.expanded.net.transition(t).id;
  return s;
}

TEST(Executor, AParentTaskPreemptsItsChildAndStopsItInZeroTime) {
  const Plan p = plan_for("Parent");
  // Go enables the child's transition (priority −2) and Stop the parent's (−1): the parent wins
  // whatever the seed, and the child, switched off, fires nothing.
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    Executor ex(p.program, seed);
    EXPECT_EQ(fired_ids(p, ex.settle(0)), "");
    EXPECT_EQ(ex.active_actions(), std::vector<std::string>{"Walk"});
    ex.set_world(1, {{"Go", true}, {"Stop", true}});
    EXPECT_EQ(fired_ids(p, ex.settle(1)), "Parent.stop") << "seed " << seed;
    EXPECT_EQ(ex.active_action_places(), std::vector<std::string>{"Parent:a.Walk"});
  }
  Executor ex(p.program, 1);
  ex.settle(0);
  ex.set_world(1, {{"Go", true}, {"Stop", true}});
  ex.settle(1);
  // A disabled task holds no token (§5.1.4).
  for (PlaceIndex q : p.program.robot_places()) {
    const auto& place = p.net.expanded.net.place(q);
    if (place.id.rfind("Child:", 0) == 0 && place.id.find("NOT_") == std::string::npos) {
      EXPECT_EQ(ex.marking()[q], 0u) << place.id;
    }
  }
}

TEST(Executor, AChildTaskRunsWhileItsParentLetsIt) {
  const Plan p = plan_for("Parent");
  Executor ex(p.program, 1);
  ex.settle(0);
  ex.set_world(1, {{"Go", true}});
  EXPECT_EQ(fired_ids(p, ex.settle(1)), "Child.go");
  EXPECT_EQ(ex.active_actions(), std::vector<std::string>{"Look"});
  // Interrupting the child from its second active marking uses the variant of Alg. 5.1.5.
  ex.set_world(2, {{"Stop", true}});
  EXPECT_EQ(fired_ids(p, ex.settle(2)), "Parent.stop~1");
  EXPECT_EQ(ex.active_action_places(), std::vector<std::string>{"Parent:a.Walk"});
}

TEST(Executor, WeightedConflictsChooseByWeight) {
  const Plan p = plan_for("Choose");
  Executor ex(p.program, 42);
  ex.settle(0);
  const int n = 10000;
  int right = 0;
  for (int i = 0; i < n; ++i) {
    ex.set_world(2.0 * i + 1, {{"Go", true}});
    const std::string f = fired_ids(p, ex.settle(2.0 * i + 1));
    ASSERT_TRUE(f == "Choose.left" || f == "Choose.right") << f;
    right += f == "Choose.right";
    ex.set_world(2.0 * i + 2, {{"Go", false}});
    ex.settle(2.0 * i + 2);
  }
  // P(right) = 3/4; the 99.9 % binomial interval is n·p ± 3.29·sqrt(n·p·(1−p)).
  const double mean = n * 0.75, half = 3.29 * std::sqrt(n * 0.75 * 0.25);
  EXPECT_GT(right, mean - half);
  EXPECT_LT(right, mean + half);
  EXPECT_EQ(ex.counters().fired[*p.net.expanded.net.find_transition("Choose.right")],
            static_cast<unsigned>(right));
}

TEST(Executor, TheSameSeedMakesTheSameChoices) {
  const Plan p = plan_for("Choose");
  auto run = [&](std::uint64_t seed) {
    Executor ex(p.program, seed);
    std::string s;
    for (int i = 0; i < 200; ++i) {
      ex.set_world(i + 0.5, {{"Go", true}});
      s += fired_ids(p, ex.settle(i + 0.5));
      ex.set_world(i + 1.0, {{"Go", false}});
      ex.settle(i + 1.0);
    }
    return s;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

TEST(Executor, PredicatesAreReadOnlyForThePlan) {
  const Plan p = plan_for("Choose");
  Executor ex(p.program, 1);
  ex.settle(0);
  ex.set_world(1, {{"Go", true}});
  const Marking before = ex.marking();
  ex.settle(1);
  for (const auto& pred : p.program.world_predicates()) {
    EXPECT_EQ(ex.marking()[pred.positive], before[pred.positive]) << pred.name;
    if (pred.negative) {
      EXPECT_EQ(ex.marking()[*pred.negative], before[*pred.negative]) << pred.name;
    }
  }
}

TEST(Executor, RunningConditionsGateWhatIsCommanded) {
  const Plan p = plan_for("Parent");
  Executor ex(p.program, 1);
  ex.settle(0);
  ex.set_world(1, {{"Go", true}});
  ex.settle(1);
  EXPECT_EQ(ex.active_actions(), std::vector<std::string>{"Look"});
  EXPECT_TRUE(ex.commanded_actions().empty());  // Look needs r.SeeBall
  ex.set_world(2, {{"SeeBall", true}});
  ex.settle(2);
  EXPECT_EQ(ex.commanded_actions(), std::vector<std::string>{"Look"});
}

TEST(Executor, TimePerActionIsCounted) {
  const Plan p = plan_for("Parent");
  Executor ex(p.program, 1);
  ex.settle(0);
  ex.set_world(1.5, {{"Go", true}});
  ex.settle(1.5);
  ex.set_world(4.0, {{"SeeBall", true}});
  const auto& actions = p.program.actions();
  for (std::size_t i = 0; i < actions.size(); ++i) {
    const std::string id = p.net.expanded.net.place(actions[i].place).id;
    if (id == "Child:a.Walk") {
      EXPECT_DOUBLE_EQ(ex.counters().action_time[i], 1.5);
    } else if (id == "Child:a.Look") {
      EXPECT_DOUBLE_EQ(ex.counters().action_time[i], 2.5);
    }
  }
}

TEST(Executor, ASendAndReceivePairCompletesThePass) {
  const Plan kicker = thesis("pass.yaml", "R1"), receiver = thesis("pass.yaml", "R2");
  Executor r1(kicker.program, 1), r2(receiver.program, 2);
  const Effects start1 = r1.settle(0);
  ASSERT_EQ(start1.listening.size(), 1u);  // Recv_Ready2ReceiveBall starts listening at once
  EXPECT_TRUE(start1.listening[0].second);
  EXPECT_EQ(start1.listening[0].first->peer, "R2");
  EXPECT_TRUE(r2.settle(0).sends.empty());
  // R2 reaches the receiving posture: Send_Ready2ReceiveBall hands one message to the network,
  // Sent becomes true and R2 goes on to catch the ball.
  r2.set_world(1, {{"R2MidField", false}, {"R2NearOppGoal", true}});
  const Effects sent = r2.settle(1);
  ASSERT_EQ(sent.sends.size(), 1u);
  EXPECT_EQ(sent.sends[0]->message, "Ready2ReceiveBall");
  EXPECT_EQ(sent.sends[0]->peer, "R1");
  EXPECT_EQ(r2.active_actions(), std::vector<std::string>{"R2CatchBall"});
  // One message per activation: nothing more is sent.
  EXPECT_TRUE(r2.settle(1.5).sends.empty());
  // The message reaches R1 while it listens: Got becomes true, R1 passes and stops listening.
  r1.deliver(2, kicker.program.receives()[0]);
  const Effects passed = r1.settle(2);
  EXPECT_EQ(r1.active_actions(), std::vector<std::string>{"R1PassBallToR2"});
  ASSERT_EQ(passed.listening.size(), 1u);
  EXPECT_FALSE(passed.listening[0].second);
}

// R2LostR1 is R2's liveness monitor's: a peer predicate of R2 only, a world predicate of no
// robot; R2 waiting for the ball while R1 is lost takes the failure path, and once R1 is back
// announces again.
TEST(Executor, APeerPredicateIsTheRobotsAndOpensTheFailurePath) {
  const Plan kicker = thesis("../network/pass_partition.yaml", "R1");
  const Plan receiver = thesis("../network/pass_partition.yaml", "R2");
  ASSERT_EQ(receiver.program.peers().size(), 1u);
  EXPECT_EQ(receiver.program.peers()[0].peer, "R1");
  EXPECT_EQ(receiver.program.peers()[0].places.name, "R2LostR1");
  EXPECT_TRUE(kicker.program.peers().empty());
  for (const Plan* p : {&kicker, &receiver})
    for (const auto& w : p->program.world_predicates()) EXPECT_NE(w.name, "R2LostR1");
  Executor r2(receiver.program, 2);
  r2.settle(0);
  r2.set_world(1, {{"R2MidField", false}, {"R2NearOppGoal", true}});
  ASSERT_EQ(r2.settle(1).sends.size(), 1u);
  EXPECT_EQ(r2.active_actions(), std::vector<std::string>{"R2CatchBall"});
  EXPECT_FALSE(r2.set_peer(1.2, "R2", true));  // no such predicate: ignored
  EXPECT_TRUE(r2.set_peer(1.5, "R1", true));
  EXPECT_FALSE(r2.set_peer(1.5, "R1", true));  // no change
  EXPECT_TRUE(r2.settle(1.5).sends.empty());
  EXPECT_EQ(r2.active_actions(), std::vector<std::string>{"R2WaitForPeer"});
  EXPECT_TRUE(r2.set_peer(2.1, "R1", false));
  const Effects again = r2.settle(2.1);
  ASSERT_EQ(again.sends.size(), 1u);
  EXPECT_EQ(again.sends[0]->peer, "R1");
  EXPECT_EQ(r2.active_actions(), std::vector<std::string>{"R2CatchBall"});
}

TEST(Executor, UnknownRobotIsRejectedWithTheScenarioNamed) {
  tasknet::testing::expect_input_error([&] { thesis("pass.yaml", "R7"); },
                                       std::string(TASKNET_SOURCE_DIR) +
                                           "/configs/thesis/pass.yaml: error: no robot 'R7' in "
                                           "scenario 'pass'; its robots are R1, R2");
}

TEST(Executor, PerceptionFiltersFollowTheWorldAtTheirRate) {
  // Case B of §6.2.2: R1's view of R2CloseToBall follows it at rate 10 (an Exp(10) delay).
  const Plan p = thesis("coordinated_soccer.yaml", "R1", {"case=B"});
  ASSERT_FALSE(p.program.perception_transitions().empty());
  bool observes = false;
  for (const auto& o : p.program.observation_predicates())
    observes = observes || o.name == "R1R2CloseToBall";
  ASSERT_TRUE(observes);
  Executor ex(p.program, 5);
  ex.settle(0);
  const int n = 2000;
  double total = 0;
  double t = 0;
  for (int i = 0; i < n; ++i) {
    ex.set_world(t, {{"R2CloseToBall", true}});
    const double start = t;
    for (;;) {
      const auto next = ex.next_perception_event();
      ASSERT_TRUE(next.has_value());
      const auto changes = ex.advance_perception(*next);
      t = *next;
      bool seen = false;
      for (const auto& c : changes) seen = seen || (c.name == "R1R2CloseToBall" && c.value);
      if (seen) break;
    }
    total += t - start;
    ex.set_world(t, {{"R2CloseToBall", false}});
    for (;;) {  // let the view clear again
      const auto next = ex.next_perception_event();
      ASSERT_TRUE(next.has_value());
      const auto changes = ex.advance_perception(*next);
      t = *next;
      bool cleared = false;
      for (const auto& c : changes) cleared = cleared || (c.name == "R1R2CloseToBall" && !c.value);
      if (cleared) break;
    }
  }
  // Mean of n Exp(10) delays: 0.1 with standard error 0.1/sqrt(n); 4 standard errors.
  EXPECT_NEAR(total / n, 0.1, 4 * 0.1 / std::sqrt(n));
}

}  // namespace
}  // namespace tasknet::runtime
