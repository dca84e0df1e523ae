// The thesis framework: model rules (exact messages), templates (Alg. 4.2.1), complement,
// active reachability sets, expansion with the guiding principles of §5.1.4 checked over the
// reachability sets of the expanded nets, communication models and the thesis scenarios.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "support/expect_error.hpp"
#include "support/process.hpp"
#include "tasknet/framework/expansion.hpp"
#include "tasknet/framework/scenario.hpp"
#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

std::string thesis(const std::string& file) {
  return testing::source_dir() + "/configs/thesis/" + file;
}

void expect_model_error(const std::string& yaml, const std::string& message) {
  tasknet::testing::expect_input_error([&] { read_model_text(yaml, "m.yaml"); }, message, yaml);
}

// ---------------------------------------------------------------------------- rules

TEST(ModelRules, EnvironmentHasOnlyPredicateAndMemoryPlaces) {
  expect_model_error("name: Ball\nkind: environment\nplaces:\n  p.BallStopped: 0\n  a.Kick: 0\n",
                     "m.yaml:5: error: environment model 'Ball': place 'a.Kick' is an action "
                     "place; an environment "
                     "model has only predicate and memory places (Def. 3.2.1)");
}

TEST(ModelRules, ActionHasOnlyPredicatePlaces) {
  expect_model_error("name: Kick\nkind: action\nplaces:\n  p.e.BallOppGoal: 0\n  counted: 0\n",
                     "m.yaml:5: error: action model 'Kick': place 'counted' is a memory place; an "
                     "action model has "
                     "only predicate places (Def. 3.3.1, rule 1)");
}

TEST(ModelRules, ActionNeedsADesiredEffect) {
  expect_model_error(
      "name: Kick\nkind: action\nplaces: {p.r.HasBall: 0, p.BallOppGoal: 0}\n"
      "transitions:\n  s1: {rate: 1, test: [p.r.HasBall], out: [p.BallOppGoal]}\n",
      "m.yaml:1: error: action model 'Kick': no place marks a desired effect; label at least one "
      "predicate 'p.e.…' "
      "(Def. 3.3.1, rule 5)");
}

TEST(ModelRules, ActionTransitionsAreSuccessOrFailure) {
  expect_model_error(
      "name: Kick\nkind: action\nplaces: {p.e.BallOppGoal: 0}\n"
      "transitions:\n  shoot: {rate: 1, out: [p.e.BallOppGoal]}\n",
      "m.yaml:5: error: action model 'Kick': transition 'shoot' must be named s_j or success_j "
      "(success) or f_j or "
      "failure_j (failure) (Def. 3.3.1, rules 9–10)");
}

TEST(ModelRules, ActionTransitionsReadEveryRunningCondition) {
  expect_model_error(
      "name: Catch\nkind: action\nplaces: {p.r.SeeBall: 0, p.r.CloseToBall: 0, p.e.HasBall: 0}\n"
      "transitions:\n  s1: {rate: 1, test: [p.r.SeeBall], out: [p.e.HasBall]}\n",
      "m.yaml:5: error: action model 'Catch': transition 's1' has no arc from running-condition "
      "'p.r.CloseToBall' "
      "(Def. 3.3.1, rule 8)");
}

TEST(ModelRules, ActionKeepsPredicatesConsistent) {
  expect_model_error(
      "name: Kick\nkind: action\nplaces: {p.HasBall: 0, p.NOT_HasBall: 0, p.e.BallOppGoal: 0}\n"
      "transitions:\n  s1: {rate: 1, in: [p.HasBall], out: [p.e.BallOppGoal]}\n",
      "m.yaml:5: error: action model 'Kick': transition 's1' takes predicate 'p.HasBall' but "
      "neither returns it nor "
      "marks its negation (Def. 3.3.1, rule 7)");
}

TEST(ModelRules, TaskPlansOnlyReadPredicates) {
  expect_model_error(
      "name: Plan\nkind: task\nplaces: {a.Kick: 1, a.Wait: 0, p.HasBall: 0}\n"
      "transitions:\n  t1: {in: [a.Kick, p.HasBall], out: [a.Wait]}\n",
      "m.yaml:5: error: task model 'Plan': transition 't1' changes predicate 'p.HasBall'; a task "
      "plan only reads "
      "predicates (Def. 3.4.1, rule 2)");
  expect_model_error(
      "name: Plan\nkind: task\nplaces: {a.Kick: 1, a.Wait: 0, p.HasBall: 0}\n"
      "transitions:\n  t1: {in: [a.Kick], inhibit: [p.HasBall], out: [a.Wait]}\n",
      "m.yaml:5: error: task model 'Plan': transition 't1' has an inhibitor arc from predicate "
      "'p.HasBall'; test its "
      "negation instead (Def. 3.4.1, rule 2)");
}

TEST(ModelRules, TaskPlansAreOrdinaryPetriNets) {
  expect_model_error(
      "name: Plan\nkind: task\nplaces: {a.Kick: 1, a.Wait: 0}\n"
      "transitions:\n  t1: {rate: 2, in: [a.Kick], out: [a.Wait]}\n",
      "m.yaml:5: error: task model 'Plan': transition 't1' has a rate; a task plan is an ordinary "
      "Petri net of immediate transitions (Def. 3.4.1)");
  expect_model_error(
      "name: Plan\nkind: task\nplaces: {a.Kick: 1, a.Wait: 0}\n"
      "transitions:\n  t1: {priority: 3, in: [a.Kick], out: [a.Wait]}\n",
      "m.yaml:5: error: task model 'Plan': transition 't1' has a priority; priorities come from "
      "the "
      "task's layer in the expansion (§5.1.4)");
}

TEST(ModelRules, CountersBelongToCommunicationActions) {
  expect_model_error(
      "name: Plan\nkind: task\nplaces: {a.Kick: 1, c.Listeners: 0}\n",
      "m.yaml:3: error: task model 'Plan': place 'c.Listeners' is a counter place; counter places "
      "belong to communication actions only (§2.4.5)");
}

TEST(ModelRules, TemplateTagRemarks) {
  expect_model_error(
      "name: RxPlan\nkind: task\nplaces:\n  a.RxKick: 1\n  p.(&all)(|all)HasBall: 0\n",
      "m.yaml:5: error: task model 'RxPlan': place 'p.(&all)(|all)HasBall' has more than one "
      "template "
      "tag (Remark 4.2.1)");
  expect_model_error(
      "name: Plan\nkind: task\nplaces:\n  a.Kick: 1\n  p.(&!Rx)HasBall: 0\n",
      "m.yaml:5: error: task model 'Plan': place 'p.(&!Rx)HasBall' uses a robot tag but the model "
      "name 'Plan' is not a template; name it with 'Rx' (Remark 4.2.4)");
}

TEST(ModelRules, ModelKindIsChecked) {
  expect_model_error(
      "name: Plan\nkind: plan\nplaces: {a.Kick: 1}\n",
      "m.yaml:2: error: model 'Plan' has kind 'plan'; expected environment, action, task or "
      "joint");
}

TEST(ModelRules, AJointEventIsTimedAndOnlyReadsTheActionsOfTwoRobots) {
  const std::string places =
      "name: J\nkind: joint\nplaces: {a.R1Go: 0, a.R2Go: 0, p.R1Near: 0, p.NOT_R1Near: 0}\n"
      "transitions:\n";
  expect_model_error(places + "  j1: {weight: 1, test: [a.R1Go, a.R2Go]}\n",
                     "m.yaml:5: error: joint model 'J': transition 'j1' is immediate; a joint "
                     "event has a rate");
  expect_model_error(places + "  j1: {rate: 1, in: [a.R1Go], test: [a.R2Go]}\n",
                     "m.yaml:5: error: joint model 'J': transition 'j1' changes action place "
                     "'a.R1Go'; a joint event only reads (test arc) the actions it needs");
  expect_model_error(places + "  j1: {rate: 1, test: [a.R1Go]}\n",
                     "m.yaml:5: error: joint model 'J': transition 'j1' reads 1 action place(s); "
                     "a joint event reads the places of at least two actions");
  expect_model_error(
      places + "  j1: {rate: 1, in: [p.NOT_R1Near], test: [a.R1Go, a.R2Go]}\n",
      "m.yaml:5: error: joint model 'J': transition 'j1' takes predicate 'p.NOT_R1Near' but does "
      "not mark its negation (a joint model draws both places)");
  expect_model_error("name: J\nkind: joint\nplaces: {t.R1Play: 0}\n",
                     "m.yaml:3: error: joint model 'J': place 't.R1Play' is a task place; a joint "
                     "model has only predicate and action places");
}

// ---------------------------------------------------------------------------- templates

Model template_model(const std::string& yaml) {
  return read_model_text(yaml, "t.yaml").front();
}

const char* kRoleSupporter = R"(
name: RxRole_Supporter
kind: task
places: {t.RxMove_To_Empty_Spot: 1, t.RxGet_Ball: 0, p.NOT_(&!Rx)CloseToBall: 0, p.(|!Rx)CloseToBall: 0}
transitions:
  go: {in: [t.RxMove_To_Empty_Spot], test: [p.NOT_(&!Rx)CloseToBall], out: [t.RxGet_Ball]}
  back: {in: [t.RxGet_Ball], test: [p.(|!Rx)CloseToBall], out: [t.RxMove_To_Empty_Spot]}
)";

std::set<std::string> place_labels(const Net& net) {
  std::set<std::string> out;
  for (const Place& p : net.places()) out.insert(p.label);
  return out;
}

std::map<std::string, std::pair<std::set<std::string>, std::set<std::string>>> transitions_of(
    const Net& net) {
  std::map<std::string, std::pair<std::set<std::string>, std::set<std::string>>> out;
  for (const Transition& t : net.transitions()) {
    auto& [in, read] = out[t.id];
    for (const Arc& a : t.inputs) in.insert(net.place(a.place).label);
    for (const Arc& a : t.tests) read.insert(net.place(a.place).label);
  }
  return out;
}

TEST(Templates, RoleSupporterForThreeRobotsIsFig4_8) {
  const auto models = instantiate(template_model(kRoleSupporter), {"R1", "R2", "R3"});
  ASSERT_EQ(models.size(), 3u);
  const Model& r1 = models[0];
  EXPECT_EQ(r1.name, "R1Role_Supporter");
  EXPECT_EQ(place_labels(r1.net),
            (std::set<std::string>{"t.R1Move_To_Empty_Spot", "t.R1Get_Ball", "p.NOT_R2CloseToBall",
                                   "p.NOT_R3CloseToBall", "p.R2CloseToBall", "p.R3CloseToBall"}));
  using Arcs = std::pair<std::set<std::string>, std::set<std::string>>;
  const std::map<std::string, Arcs> expected = {
      {"go", {{"t.R1Move_To_Empty_Spot"}, {"p.NOT_R2CloseToBall", "p.NOT_R3CloseToBall"}}},
      {"back_R2", {{"t.R1Get_Ball"}, {"p.R2CloseToBall"}}},
      {"back_R3", {{"t.R1Get_Ball"}, {"p.R3CloseToBall"}}},
  };
  EXPECT_EQ(transitions_of(r1.net), expected);
  EXPECT_EQ(r1.net.place(*r1.net.find_place("t.R1Move_To_Empty_Spot")).initial, 1u);
  EXPECT_EQ(models[2].name, "R3Role_Supporter");
  EXPECT_TRUE(models[2].net.find_place("p.NOT_R1CloseToBall"));
}

TEST(Templates, AnyNumberOfRobots) {
  for (std::size_t n = 1; n <= 5; ++n) {
    std::vector<std::string> robots;
    for (std::size_t i = 1; i <= n; ++i) robots.push_back("R" + std::to_string(i));
    const auto models = instantiate(template_model(kRoleSupporter), robots);
    ASSERT_EQ(models.size(), n);
    for (const Model& m : models) {
      // Two task places, one place per other robot for each tag; "go" reads every other robot,
      // "back" has one alternative per other robot (none when alone).
      EXPECT_EQ(m.net.place_count(), 2 + 2 * (n - 1)) << "n=" << n;
      EXPECT_EQ(m.net.transition_count(), 1 + (n - 1)) << "n=" << n;
      const Transition& go = m.net.transition(*m.net.find_transition("go"));
      EXPECT_EQ(go.tests.size(), n - 1);
    }
  }
}

// Seven robots' soccer tasks read up to 14 predicates of the others: their active sets are found
// on the tasks' own places, and are the sets that visiting every predicate combination gives.
TEST(Expansion, ActiveSetsOfTasksThatReadManyPredicatesAreTheEnumeratedOnes) {
  const Scenario s =
      load_scenario(std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml",
                    {"case=B", "robots=7"});
  int projected = 0;
  for (const Model& m : s.request.models) {
    if (m.kind != ModelKind::kTask) continue;
    const Net c = complement(m);
    const ActiveSet fast = active_reachability_set(c);
    const ActiveSet every = active_reachability_set(c, 200000, true);
    EXPECT_EQ(fast.places, every.places) << m.name;
    const std::set<std::vector<Tokens>> a(fast.markings.begin(), fast.markings.end());
    const std::set<std::vector<Tokens>> b(every.markings.begin(), every.markings.end());
    EXPECT_EQ(a, b) << m.name;
    EXPECT_EQ(fast.markings.front(), every.markings.front()) << m.name << ": the initial one first";
    std::size_t predicates = 0;
    for (const Place& p : c.places()) predicates += p.parsed.kind == PlaceKind::kPredicate;
    projected += predicates > 24;
  }
  EXPECT_GE(projected, 7);  // Move_To_Empty_Spot of every robot at least
}

TEST(Templates, AllTagsAndExtendedTemplates) {
  const Model any = template_model(R"(
name: RxAnyone
kind: task
places: {a.RxWait: 1, a.RxGo: 0, p.(|all)HasBall: 0, p.(&all)SeeBall: 0}
transitions:
  t: {in: [a.RxWait], test: [p.(|all)HasBall, p.(&all)SeeBall], out: [a.RxGo]}
)");
  const auto r = instantiate(any, {"R1", "R2", "R3"});
  const Net& n = r[1].net;  // R2
  EXPECT_EQ(place_labels(n),
            (std::set<std::string>{"a.R2Wait", "a.R2Go", "p.R1HasBall", "p.R2HasBall",
                                   "p.R3HasBall", "p.R1SeeBall", "p.R2SeeBall", "p.R3SeeBall"}));
  EXPECT_EQ(n.transition_count(), 3u);  // one per robot that may have the ball
  for (const Transition& t : n.transitions())
    EXPECT_EQ(t.tests.size(), 4u);  // HasBall of one + SeeBall of all
  const Model pair = template_model(R"(
name: RxTells!Rx.News
kind: environment
places: {p.RxKnows: 0, p.!RxHeard: 0, p.NOT_!RxHeard: 0}
transitions:
  tell: {rate: 1, test: [p.RxKnows], in: [p.NOT_!RxHeard], out: [p.!RxHeard]}
)");
  const auto pairs = instantiate(pair, {"R1", "R2", "R3"});
  std::set<std::string> names;
  for (const Model& m : pairs) names.insert(m.name);
  EXPECT_EQ(names, (std::set<std::string>{"R1TellsR2News", "R1TellsR3News", "R2TellsR1News",
                                          "R2TellsR3News", "R3TellsR1News", "R3TellsR2News"}));
  EXPECT_EQ(place_labels(pairs[0].net),
            (std::set<std::string>{"p.R1Knows", "p.R2Heard", "p.NOT_R2Heard"}));
}

// ---------------------------------------------------------------------------- complement, active
// sets

TEST(Complement, CompletesACompactRollingBall) {
  // Fig. 3.3 drawn compactly; Alg. 5.1.1 adds the negations and their arcs (Fig. 3.2).
  const Model ball = template_model(R"(
name: FreeBall
kind: environment
places: {p.BallMovingFast: 0, p.BallMovingSlow: 0, p.BallStopped: 0}
transitions:
  t1: {rate: 0.1, in: [p.BallMovingFast], out: [p.BallMovingSlow]}
  t2: {rate: 0.1, in: [p.BallMovingSlow], out: [p.BallStopped]}
)");
  const Net c = complement(ball);
  EXPECT_EQ(c.place_count(), 6u);
  const auto arcs = transitions_of(c);
  EXPECT_EQ(arcs.at("t1").first,
            (std::set<std::string>{"p.BallMovingFast", "p.NOT_BallMovingSlow"}));
  const Transition& t1 = c.transition(*c.find_transition("t1"));
  std::set<std::string> out;
  for (const Arc& a : t1.outputs) out.insert(c.place(a.place).label);
  EXPECT_EQ(out, (std::set<std::string>{"p.NOT_BallMovingFast", "p.BallMovingSlow"}));
}

TEST(Complement, TaskPlacesGetComplementsAndUnsafeModelsAreRejected) {
  const Model get_ball = template_model(R"(
name: Get_Ball
kind: task
places: {a.Move2Ball: 1, a.CatchBall: 0, p.CloseToBall: 0, p.NOT_CloseToBall: 0}
transitions:
  t1: {in: [a.Move2Ball], test: [p.CloseToBall], out: [a.CatchBall]}
  t2: {in: [a.CatchBall], test: [p.NOT_CloseToBall], out: [a.Move2Ball]}
)");
  const Net c = complement(get_ball);
  EXPECT_EQ(c.place(*c.find_place("NOT_a.Move2Ball")).initial, 0u);
  EXPECT_EQ(c.place(*c.find_place("NOT_a.CatchBall")).initial, 1u);
  // Fig. 5.2: the active reachability set of Get_Ball is {Move2Ball}, {CatchBall}.
  const ActiveSet active = active_reachability_set(c);
  ASSERT_EQ(active.markings.size(), 2u);
  std::vector<std::string> names;
  for (PlaceIndex p : active.places) names.push_back(c.place(p).id);
  EXPECT_EQ(names, (std::vector<std::string>{"a.Move2Ball", "a.CatchBall", "NOT_a.Move2Ball",
                                             "NOT_a.CatchBall"}));
  EXPECT_EQ(active.markings[0], (std::vector<Tokens>{1, 0, 0, 1}));
  EXPECT_EQ(active.markings[1], (std::vector<Tokens>{0, 1, 1, 0}));
  tasknet::testing::expect_input_error(
      [&] { complement(template_model("name: T\nkind: task\nplaces: {a.Kick: 2}\n")); },
      "t.yaml:3: error: task model 'T': place 'a.Kick' starts with 2 tokens; the expansion "
      "needs safe models (§5.1)");
}

// ---------------------------------------------------------------------------- expansion principles

// §5.1.4: (1) a task starts in its initial reduced marking; (2) a disabled task holds no token;
// (3) everything is interruptible in zero time — every reduced marking of an active task is one of
// its active markings, for which a stopping variant exists.
void check_guiding_principles(const std::string& scenario, const std::vector<std::string>& sets) {
  const ScenarioNet sn = build_scenario(load_scenario(scenario, sets));
  const ExpandedNet& e = sn.expanded;
  const ExplorationResult r = explore(e.net);
  ASSERT_EQ(r.status, ExplorationStatus::kComplete);
  std::size_t tasks = 0;
  for (const auto& inst : e.instances) {
    if (!inst.macro) continue;
    ++tasks;
    std::set<std::vector<Tokens>> active(inst.active.begin(), inst.active.end());
    std::vector<Tokens> empty;
    for (PlaceIndex p : inst.places)
      empty.push_back(e.net.place(p).label.rfind("NOT_", 0) == 0 ? 1 : 0);
    auto reduced = [&](StateIndex s) {
      std::vector<Tokens> v;
      for (PlaceIndex p : inst.places) {
        Tokens tokens = r.graph.tokens(s, p);
        if (auto it = e.comm_stages.find(p); it != e.comm_stages.end())
          for (PlaceIndex stage : it->second) tokens += r.graph.tokens(s, stage);
        v.push_back(tokens);
      }
      return v;
    };
    for (StateIndex s = 0; s < r.graph.size(); ++s) {
      const bool enabled = r.graph.tokens(s, *inst.macro) > 0;
      if (enabled) {
        EXPECT_TRUE(active.count(reduced(s)))
            << inst.name << ": reduced marking outside the active set";
      } else {
        EXPECT_EQ(reduced(s), empty) << inst.name << ": disabled task holds tokens";
      }
      if (!enabled) {
        for (StateIndex t : r.graph.successors(s))
          if (r.graph.tokens(t, *inst.macro) > 0)
            EXPECT_EQ(reduced(t), inst.active[0])
                << inst.name << ": not started in its initial reduced marking";
      }
    }
  }
  EXPECT_GT(tasks, 0u);
}

TEST(Expansion, GuidingPrinciplesHoldForScoreGoal) {
  for (const char* task : {"task=Shoot_First", "task=Shoot_50_50", "task=Shoot_Later"})
    check_guiding_principles(thesis("score_goal_uncontrolled_ball.yaml"), {task});
}

TEST(Expansion, GuidingPrinciplesHoldForThePass) {
  check_guiding_principles(thesis("pass_probabilistic.yaml"), {});
}

TEST(Expansion, GuidingPrinciplesHoldForCoordinatedSoccer) {
  check_guiding_principles(thesis("coordinated_soccer.yaml"), {"case=A"});
}

TEST(Expansion, PrioritiesFollowTheLayers) {
  const ScenarioNet sn = build_scenario(load_scenario(thesis("score_goal.yaml")));
  std::map<std::string, int> priority;
  for (const auto& i : sn.expanded.instances) priority[i.name] = i.priority;
  EXPECT_EQ(priority.at("CloseToBall"), 0);
  EXPECT_EQ(priority.at("Score_Goal"), -1);
  EXPECT_EQ(priority.at("Get_Ball"), -2);
  EXPECT_EQ(priority.at("Kick2Goal"), -2);
  EXPECT_EQ(priority.at("CatchBall"), -3);
  const Net& net = sn.expanded.net;
  EXPECT_EQ(net.transition(*net.find_transition("CloseToBall.apart_1")).priority, 0);
  EXPECT_EQ(net.transition(*net.find_transition("Score_Goal.t3")).priority, -1);
  EXPECT_EQ(net.transition(*net.find_transition("Get_Ball.t1")).priority, -2);
  // Transition names keep their model prefix (§5.1.4).
  EXPECT_TRUE(net.find_transition("Kick2Goal.s1"));
}

// ---------------------------------------------------------------------------- communication

TEST(Communication, FaultLawAndRatesAreOneModel) {
  const CommRates r = rates_from_faults(0.3, 2.0);
  EXPECT_DOUBLE_EQ(r.success, 1.4);
  EXPECT_DOUBLE_EQ(r.failure, 0.6);
  const FaultLaw f = faults_from_rates(r);
  EXPECT_DOUBLE_EQ(f.loss, 0.3);
  EXPECT_DOUBLE_EQ(f.delay_rate, 2.0);
  EXPECT_DOUBLE_EQ(r.success / (r.success + r.failure), 1 - 0.3);
}

double pass_success(std::vector<std::string> sets, const std::string& file = "pass.yaml") {
  const ScenarioNet sn = build_scenario(load_scenario(thesis(file), sets));
  AnalysisRequest request;
  request.measures = sn.measures;
  request.semiflows = false;
  const AnalysisResult r = analyse(sn.expanded.net, request);
  EXPECT_TRUE(r.steady && r.steady->converged());
  return testing::measure(r, "pass_success").steady.at(0);
}

TEST(Communication, DeterministicPassSucceedsWithTheMessage) {
  // Table 6.2 and any other (λs, λf): P(plan success) = λs / (λs + λf).
  for (int row = 1; row <= 5; ++row) {
    const double s[] = {1, 1, 10, 10, 10}, f[] = {1, 10, 1, 10, 10};
    EXPECT_NEAR(pass_success({"row=" + std::to_string(row)}),
                s[row - 1] / (s[row - 1] + f[row - 1]), 1e-9)
        << row;
  }
  for (const auto& [s, f] :
       std::vector<std::pair<double, double>>{{0.3, 2.7}, {5, 0.01}, {123.4, 56.7}})
    EXPECT_NEAR(pass_success({"comm.success_rate=" + format_double(s),
                              "comm.failure_rate=" + format_double(f)}),
                s / (s + f), 1e-9);
  // The fault-injector form converts the scenario's rates: the loss alone keeps the delay.
  EXPECT_NEAR(pass_success({"comm.loss=0.3"}), 0.7, 1e-9);
  EXPECT_NEAR(pass_success({"comm.loss=0.3", "comm.delay_rate=4"}), 0.7, 1e-9);
  EXPECT_NEAR(pass_success({"comm.loss=0.3", "comm.success_rate=3"}), 3 / (3 + 0.3 * 2), 1e-9);
}

// Bursty loss (comm.burst = MEAN_LOSS:MEAN_BURST_LENGTH) is the injector's Gilbert chain: it starts
// each episode in its stationary law and steps once per message. The PASS, decided by one
// message, keeps P = 1 − mean loss; the PASS whose receiver announces twice fails only when both
// messages are lost: p² with independent loss, π·P(bad → bad) = π·(1 − 1/L) with bursts.
TEST(Communication, BurstyLossIsTheInjectorsGilbertChain) {
  const std::string twice = "../network/pass_twice.yaml";
  EXPECT_NEAR(pass_success({"comm.burst=0.3:3"}), 0.7, 1e-9);
  EXPECT_NEAR(pass_success({"comm.loss=0.3"}, twice), 1 - 0.3 * 0.3, 1e-9);
  for (const auto& [loss, length] :
       std::vector<std::pair<double, double>>{{0.3, 3}, {0.2, 1}, {0.5, 4}, {0.05, 12.5}})
    EXPECT_NEAR(
        pass_success({"comm.burst=" + format_double(loss) + ":" + format_double(length)}, twice),
        1 - loss * (1 - 1 / length), 1e-9)
        << loss << ":" << length;
  // A later loss ends the burst; the delay rate is kept by both forms.
  EXPECT_NEAR(pass_success({"comm.burst=0.3:3", "comm.loss=0.3"}, twice), 0.91, 1e-9);
  EXPECT_NEAR(pass_success({"comm.burst=0.3:3", "comm.delay_rate=0.5"}, twice), 0.8, 1e-9);
  // The Gilbert–Elliott form, losses in both states: with the same loss p in both it is
  // independent loss again, whatever the chain does; with 0.1 and 0.6 the second message is lost
  // with the loss of the state the first one left the chain in.
  auto gilbert_elliott = [&](double to_bad, double to_good, double good, double bad) {
    Scenario sc = load_scenario(thesis(twice));
    sc.request.comm.defaults.burst = {to_bad, to_good, good, bad};
    const ScenarioNet sn = build_scenario(sc);
    AnalysisRequest request;
    request.measures = sn.measures;
    request.semiflows = false;
    return testing::measure(analyse(sn.expanded.net, request), "pass_success").steady.at(0);
  };
  EXPECT_NEAR(gilbert_elliott(0.2, 0.4, 0.3, 0.3), 0.91, 1e-9);
  const double pi_bad = 0.2 / 0.6, l[] = {0.1, 0.6};
  const double step[2][2] = {{0.8, 0.2}, {0.4, 0.6}};
  double both_lost = 0;
  for (int s = 0; s < 2; ++s)
    for (int next = 0; next < 2; ++next)
      both_lost += (s ? pi_bad : 1 - pi_bad) * l[s] * step[s][next] * l[next];
  EXPECT_NEAR(gilbert_elliott(0.2, 0.4, 0.1, 0.6), 1 - both_lost, 1e-9);
}

// comm.delay_stages = k makes the delay Erlang-k with the same mean: k − 1 stages in flight at
// rate k·μ, then delivery at k·λs or loss at k·λf from the last; the loss keeps its probability
// (the PASS still succeeds with 1 − loss), also with bursts.
TEST(Communication, DelayStagesKeepTheMeanAndTheLoss) {
  const ScenarioNet sn = build_scenario(load_scenario(
      thesis("pass.yaml"), {"comm.loss=0.3", "comm.delay_rate=2", "comm.delay_stages=4"}));
  const Net& net = sn.expanded.net;
  const std::string link = "Network.R2ToR1_Ready2ReceiveBall";
  for (int i = 1; i <= 3; ++i) {
    const auto t = net.find_transition(link + ".delay_" + std::to_string(i));
    ASSERT_TRUE(t) << i;
    EXPECT_DOUBLE_EQ(net.transition(*t).rate, 4 * 2.0);
  }
  EXPECT_FALSE(net.find_transition(link + ".delay_4"));
  EXPECT_DOUBLE_EQ(net.transition(*net.find_transition(link + ".success")).rate, 4 * 1.4);
  EXPECT_DOUBLE_EQ(net.transition(*net.find_transition(link + ".failure")).rate, 4 * 0.6);
  for (const int k : {1, 3, 20})
    EXPECT_NEAR(pass_success({"comm.loss=0.3", "comm.delay_stages=" + std::to_string(k)}), 0.7,
                1e-9)
        << k;
  EXPECT_NEAR(
      pass_success({"comm.burst=0.3:3", "comm.delay_stages=5"}, "../network/pass_twice.yaml"),
      1 - 0.3 * (1 - 1.0 / 3), 1e-9);
}

TEST(Communication, InstantaneousAndDelayModelsNeverLose) {
  EXPECT_NEAR(pass_success({"comm.model=instantaneous", "comm.failure_rate=0"}), 1.0, 1e-9);
  EXPECT_NEAR(pass_success({"comm.model=delay", "comm.failure_rate=0"}), 1.0, 1e-9);
}

TEST(Communication, ProbabilisticPassMatchesTable6_3) {
  // The thesis prints two digits; the reconstruction reproduces them (docs/thesis-results.md).
  const double thesis_values[] = {0.32, 0.06, 0.62, 0.34, 0.69, 0.69, 0.96};
  std::vector<double> v;
  for (int row = 1; row <= 7; ++row) {
    v.push_back(pass_success({"row=" + std::to_string(row)}, "pass_probabilistic.yaml"));
    EXPECT_NEAR(v.back(), thesis_values[row - 1], 0.005) << "row " << row;
    // And the closed form of docs/thesis-results.md: the kicker keeps the ball (lost at h = 0.2)
    // through two actions of rate a and the message's flight, P = (a/(a+h))² · λs/(λs+λf+h).
    const double a = row == 7 ? 10 : 1, h = 0.2;
    const double ls[] = {1, 1, 10, 10, 100, 10000, 10000}, lf[] = {1, 10, 1, 10, 0.1, 1e-4, 1e-4};
    EXPECT_NEAR(v.back(), std::pow(a / (a + h), 2) * ls[row - 1] / (ls[row - 1] + lf[row - 1] + h),
                1e-9)
        << "row " << row;
  }
  // Success rises with the communication success rate and plateaus; faster actions go further.
  EXPECT_LT(v[1], v[0]);
  EXPECT_LT(v[0], v[2]);
  EXPECT_LT(v[3], v[2]);
  EXPECT_LT(v[2], v[4]);
  EXPECT_LT(v[5] - v[4], 0.01);
  EXPECT_GT(v[6], v[5]);
}

// ---------------------------------------------------------------------------- thesis scenarios

AnalysisResult run_scenario(const std::string& file, const std::vector<std::string>& sets,
                            std::vector<double> times = {}) {
  const ScenarioNet sn = build_scenario(load_scenario(thesis(file), sets));
  AnalysisRequest request;
  request.measures = sn.measures;
  request.times = std::move(times);
  return analyse(sn.expanded.net, request);
}

// The PASS holds its own checks: R2's Send is one of its actions (nothing else runs while it
// sends), R1's Recv runs beside its dribble. Counting neither, or both, breaks one robot.
TEST(ThesisScenarios, ThePassHoldsItsOwnChecks) {
  const ScenarioNet sn = build_scenario(load_scenario(thesis("pass.yaml")));
  AnalysisRequest request;
  request.measures = sn.measures;
  const AnalysisResult r = analyse(sn.expanded.net, request);
  ASSERT_TRUE(r.logic);
  std::map<std::string, std::string> details;
  for (const Verdict& v : thesis_checks(sn.expanded, &*r.logic)) {
    EXPECT_TRUE(v.holds) << v.name << " " << v.detail;
    details[v.name] = v.detail;
  }
  EXPECT_EQ(details["the actions of R1 form a P-invariant"],
            "R1CoordinatedKick:m.R1RecvR2_Ready2ReceiveBall runs beside its actions");
  EXPECT_EQ(details["the actions of R2 form a P-invariant"],
            "R2CoordinatedReceive:m.R2SendR1_Ready2ReceiveBall is one of its actions");
}

TEST(ThesisScenarios, SingleRobotBaseSetup) {
  std::map<std::string, std::vector<double>> goal;
  for (const char* task : {"Shoot_First", "Shoot_50_50", "Shoot_Later"}) {
    const ScenarioNet sn =
        build_scenario(load_scenario(thesis("score_goal.yaml"), {std::string("task=") + task}));
    AnalysisRequest request;
    request.measures = sn.measures;
    request.times = {1, 20};
    const AnalysisResult r = analyse(sn.expanded.net, request);
    ASSERT_TRUE(r.logic);
    EXPECT_TRUE(r.logic->safe()) << task;
    for (const Verdict& v : thesis_checks(sn.expanded, &*r.logic))
      EXPECT_TRUE(v.holds) << task << ": " << v.name << " " << v.detail;
    // Every deadlock is a goal in the opponent goal.
    const PlaceIndex scored = *sn.expanded.net.find_place("p.BallOppGoal");
    std::size_t deadlocks = 0;
    for (StateIndex s = 0; s < r.graph.size(); ++s) {
      if (r.graph.kind(s) != StateKind::kDeadlock) continue;
      ++deadlocks;
      EXPECT_EQ(r.graph.tokens(s, scored), 1u) << task;
    }
    EXPECT_GT(deadlocks, 0u);
    EXPECT_NEAR(testing::measure(r, "goal").steady[0], 1.0, 1e-9);
    goal[task] = testing::measure(r, "goal").transient[0];
  }
  // Fig. 6.4: shooting first is ahead early, shooting later ahead late.
  EXPECT_GT(goal["Shoot_First"][0], goal["Shoot_50_50"][0]);
  EXPECT_GT(goal["Shoot_50_50"][0], goal["Shoot_Later"][0]);
  EXPECT_LT(goal["Shoot_First"][1], goal["Shoot_50_50"][1]);
  EXPECT_LT(goal["Shoot_50_50"][1], goal["Shoot_Later"][1]);
}

TEST(ThesisScenarios, UncontrolledBallAllowsOwnGoals) {
  std::map<std::string, double> own, opp;
  for (const char* task : {"Shoot_First", "Shoot_50_50", "Shoot_Later"}) {
    const AnalysisResult r =
        run_scenario("score_goal_uncontrolled_ball.yaml", {std::string("task=") + task});
    own[task] = testing::measure(r, "own_goal").steady[0];
    opp[task] = testing::measure(r, "goal").steady[0];
    EXPECT_NEAR(own[task] + opp[task], 1.0, 1e-9);
  }
  // Fig. 6.6: shooting first gives more own goals, shooting later more goals.
  EXPECT_GT(own["Shoot_Later"], 0.0);
  EXPECT_GT(own["Shoot_First"], own["Shoot_50_50"]);
  EXPECT_GT(own["Shoot_50_50"], own["Shoot_Later"]);
  EXPECT_GT(opp["Shoot_Later"], opp["Shoot_First"]);
}

TEST(ThesisScenarios, ObservationFailuresLowerTheScore) {
  std::map<std::string, double> goal;
  for (const char* o : {"none", "delay", "larger_delay", "errors", "larger_errors"})
    goal[o] =
        testing::measure(
            run_scenario("score_goal_observation.yaml", {std::string("observation=") + o}), "goal")
            .steady[0];
  // Fig. 6.10: a small delay barely matters; larger delays and larger errors do.
  EXPECT_LT(goal["none"] - goal["delay"], 0.02);
  EXPECT_GT(goal["delay"], goal["larger_delay"]);
  EXPECT_GT(goal["errors"], goal["larger_errors"]);
  EXPECT_GT(goal["none"], goal["larger_errors"] + 0.05);
}

TEST(ThesisScenarios, CoordinatedSoccerTable6_4) {
  std::map<std::string, double> two, three;
  for (const char* c : {"A", "B", "C"}) {
    const AnalysisResult r = run_scenario("coordinated_soccer.yaml", {std::string("case=") + c});
    ASSERT_TRUE(r.logic);
    EXPECT_EQ(r.logic->deadlocks, 0u) << c;  // the ball reset keeps the game going
    two[c] = testing::measure(r, "catchers_2").steady[0];
    three[c] = testing::measure(r, "catchers_3").steady[0];
    const double sum = testing::measure(r, "catchers_0").steady[0] +
                       testing::measure(r, "catchers_1").steady[0] + two[c] + three[c];
    EXPECT_NEAR(sum, 1.0, 1e-9) << c;
  }
  EXPECT_EQ(two["A"], 0.0);
  EXPECT_EQ(three["A"], 0.0);
  for (const char* c : {"B", "C"}) {
    EXPECT_GT(two[c], 0.0) << c;
    EXPECT_GT(three[c], 0.0) << c;
    EXPECT_LT(two[c] + three[c], 0.05) << c;
  }
  EXPECT_GE(two["C"] + three["C"], two["B"] + three["B"]);
}

// The literal reading (docs/thesis-results.md): every value of the thesis's Table 6.4 within a
// factor 1.3 (the largest ratio of this reading is 1.27, C's three catchers; the reconstruction
// as written is 4-10 times off), the 0- and 1-robot columns to the thesis's two digits (0.01),
// C >= B in both unwanted columns, and no deadlock.
TEST(ThesisScenarios, CoordinatedSoccerTable6_4LiteralReading) {
  const std::map<std::string, std::array<double, 4>> thesis = {
      {"A", {0.73, 0.27, 0, 0}},
      {"B", {0.74, 0.26, 9.28e-4, 1.47e-5}},
      {"C", {0.75, 0.25, 1.11e-3, 1.69e-5}}};
  std::map<std::string, std::array<double, 4>> got;
  for (const auto& [c, row] : thesis) {
    const AnalysisResult r = run_scenario("coordinated_soccer.yaml", {"case=" + c + "_literal"});
    ASSERT_TRUE(r.logic);
    EXPECT_EQ(r.logic->deadlocks, 0u) << c;
    for (int k = 0; k < 4; ++k)
      got[c][k] = testing::measure(r, "catchers_" + std::to_string(k)).steady[0];
    EXPECT_NEAR(got[c][0], row[0], 0.01) << c;
    EXPECT_NEAR(got[c][1], row[1], 0.01) << c;
    for (int k = 2; k < 4; ++k) {
      if (row[k] == 0) {
        EXPECT_EQ(got[c][k], 0.0) << c << k;
        continue;
      }
      EXPECT_LT(got[c][k], row[k] * 1.3) << c << k;
      EXPECT_GT(got[c][k], row[k] / 1.3) << c << k;
    }
  }
  EXPECT_GE(got["C"][2], got["B"][2]);
  EXPECT_GE(got["C"][3], got["B"][3]);
}

// ---------------------------------------------------------------------------- scenario errors

void expect_scenario_error(const std::string& file, const std::vector<std::string>& sets,
                           const std::string& message) {
  tasknet::testing::expect_input_error([&] { build_scenario(load_scenario(file, sets)); }, message,
                                       file);
}

TEST(ScenarioErrors, OverridesAreChecked) {
  expect_scenario_error(thesis("pass.yaml"), {"row=9"},
                        "--set: error: no variant '9' of 'row'; expected one of: 1, 2, 3, 4, 5");
  expect_scenario_error(
      thesis("pass.yaml"), {"speed=3"},
      "--set: error: unknown key 'speed'; documented keys: comm.model, comm.success_rate, "
      "comm.failure_rate, comm.loss, comm.delay_rate, comm.delay_stages, comm.burst, "
      "comm.semantics, rates.<model>.<transition>, "
      "weights.<model>.<transition>, robots, times, measures.<name>, or a variant group");
  expect_scenario_error(thesis("pass.yaml"), {"rowthree"},
                        "--set: error: 'rowthree' must be KEY=VALUE");
  expect_scenario_error(thesis("pass.yaml"), {"comm.loss=1.5"},
                        "--set: error: loss 1.5 must be in [0, 1]");
  expect_scenario_error(thesis("pass.yaml"), {"comm.delay_stages=0"},
                        "--set: error: delay_stages 0 must be in [1, 100]");
  expect_scenario_error(thesis("pass.yaml"), {"comm.delay_stages=2.5"},
                        "--set: error: 'delay_stages' in 'comm' must be a whole number, got '2.5'");
  expect_scenario_error(thesis("pass.yaml"), {"initial=[Raining]"},
                        "--set: error: initial predicate 'Raining' is not used by any model");
  // An override is the command line's: said as --set, with the nearest transition.
  expect_scenario_error(thesis("pass.yaml"), {"rates.RxKick.s9=2"},
                        "--set: error: 'rates.RxKick.s9' names no transition of any model "
                        "(expected rates.MODEL.TRANSITION)");
  expect_scenario_error(thesis("pass.yaml"), {"rates.R1PassBallToR2.s9=2"},
                        "--set: error: 'rates.R1PassBallToR2.s9' names no transition of any "
                        "model (expected rates.MODEL.TRANSITION) (did you mean "
                        "R1PassBallToR2.s1?)");
  expect_scenario_error(thesis("pass.yaml"), {"comm.burst=0.3:0.5"},
                        "--set: error: '0.3:0.5': the mean burst length must be ≥ 1 message");
  expect_scenario_error(thesis("pass.yaml"), {"comm.burst=0.3:3", "comm.model=delay"},
                        "--set: error: a burst needs model delay_loss in 'comm'");
  expect_scenario_error(thesis("pass.yaml"), {"comm.model=telepathy"},
                        "--set: error: communication model 'telepathy'; expected instantaneous, "
                        "delay or delay_loss");
  expect_scenario_error(thesis("pass.yaml"), {"comm.semantics=handshake"},
                        "--set: error: communication semantics 'handshake'; expected hand_over "
                        "or rendezvous");
  expect_scenario_error(thesis("pass.yaml"), {"comm.semantics=rendezvous", "comm.burst=0.3:3"},
                        "--set: error: a burst needs semantics hand_over in 'comm' (a rendezvous "
                        "keeps no per-link chain)");
}

}  // namespace
}  // namespace tasknet::analysis

namespace tasknet::analysis {
namespace {

// A scenario written to a temporary directory, with its model file next to it.
std::string write_scenario(const std::string& name, const std::string& models,
                           const std::string& scenario) {
  static const auto dir = tasknet::testing::fresh_directory("framework");
  std::ofstream(dir / (name + "-models.yaml")) << models;
  std::ofstream(dir / (name + ".yaml"))
      << "format: tasknet-scenario/1\nmodels: [" << name << "-models.yaml]\n"
      << scenario;
  return (dir / (name + ".yaml")).string();
}

const char* kTalk = R"(
format: tasknet-models/1
models:
  - name: R1Talk
    kind: task
    places: {m.R1SendR2_Hello: 1}
  - name: R2Listen
    kind: task
    places: {m.R2RecvR1_Hello: 1}
  - name: Both
    kind: task
    places: {t.R1Talk: 1, t.R2Listen: 1}
)";

TEST(CommunicationRules, MessagePlacesNameSenderReceiverAndMessage) {
  const std::string file = write_scenario("badname", R"(
format: tasknet-models/1
models:
  - name: R1Talk
    kind: task
    places: {m.Hello: 1}
)",
                                          "robots: [R1, R2]\nbase: R1Talk\n");
  const std::string models = std::filesystem::path(file).parent_path() / "badname-models.yaml";
  expect_scenario_error(
      file, {},
      models +
          ":6: error: communication action place 'm.Hello' in 'R1Talk' must be named "
          "m.<Rs>Send<Rr>_<message> or m.<Rr>Recv<Rs>_<message> with robots of the scenario "
          "(§4.3)");
}

TEST(CommunicationRules, ABurstGivesTheLossItself) {
  const std::string file = write_scenario(
      "burstloss", kTalk, "robots: [R1, R2]\nbase: Both\ncomm:\n  burst: 0.3:3\n  loss: 0.2\n");
  expect_scenario_error(file, {},
                        file +
                            ":6: error: a burst gives the loss itself: give it with delay_rate "
                            "only in 'comm' (not with loss)");
  const std::string bad =
      write_scenario("burstbad", kTalk, "robots: [R1, R2]\nbase: Both\ncomm: {burst: 3:0.3}\n");
  expect_scenario_error(bad, {}, bad + ":5: error: '3:0.3': the mean loss must be in (0, 1)");
}

// A message kind's own entry overrides the defaults for that kind; one for a kind that no action
// sends would change nothing and is refused where it is written.
TEST(CommunicationRules, AMessageKindsEntryIsItsOwnChannel) {
  const std::string file = write_scenario(
      "perkind", kTalk,
      "robots: [R1, R2]\nbase: Both\ncomm:\n  model: delay_loss\n  loss: 0.5\n  delay_rate: 3\n"
      "  messages:\n    Hello: {loss: 0.25}\nmeasures: {heard: R2GotR1_Hello}\n");
  const ScenarioNet sn = build_scenario(load_scenario(file));
  AnalysisRequest request;
  request.measures = sn.measures;
  EXPECT_NEAR(testing::measure(analyse(sn.expanded.net, request), "heard").steady[0], 0.75, 1e-12);
  const std::string typo = write_scenario(
      "perkindtypo", kTalk,
      "robots: [R1, R2]\nbase: Both\ncomm:\n  model: delay_loss\n  loss: 0.5\n  delay_rate: 3\n"
      "  messages:\n    Helo: {loss: 0.25}\n");
  expect_scenario_error(typo, {},
                        typo +
                            ":10: error: 'comm.messages.Helo': no communication action sends "
                            "'Helo' (message kinds: Hello)");
  // An entry's errors name its line, also those of what it and the defaults give together.
  const std::string bad = write_scenario(
      "perkindbad", kTalk,
      "robots: [R1, R2]\nbase: Both\ncomm:\n  model: delay_loss\n  loss: 0.5\n  delay_rate: 3\n"
      "  messages:\n    Hello:\n      loss: 1.5\n");
  expect_scenario_error(bad, {}, bad + ":11: error: loss 1.5 must be in [0, 1]");
  const std::string both = write_scenario(
      "perkindboth", kTalk,
      "robots: [R1, R2]\nbase: Both\ncomm:\n  model: delay_loss\n  loss: 0.5\n  delay_rate: 3\n"
      "  messages:\n    Hello: {success_rate: 2}\n");
  expect_scenario_error(both, {},
                        both +
                            ":10: error: give either success_rate/failure_rate or loss/delay_rate "
                            "in 'comm.messages.Hello', not both");
}

// A variant's values are read where the variant writes them.
TEST(ScenarioErrors, AVariantsErrorNamesItsLine) {
  const std::string file = write_scenario(
      "variantline", kTalk,
      "robots: [R1, R2]\nbase: Both\nvariants:\n  channel:\n    slow:\n      comm: {model: "
      "delay, success_rate: fast}\n");
  expect_scenario_error(file, {"channel=slow"},
                        file + ":8: error: 'success_rate' in 'comm' must be a number, got 'fast'");
  // A file's own tag that looks like the program's line tag is no line number.
  const std::string tagged = write_scenario(
      "taggedline", kTalk,
      "robots: [R1, R2]\nbase: Both\ncomm: {model: delay, success_rate: !tasknet-line:x fast}\n");
  expect_scenario_error(
      tagged, {}, tagged + ":5: error: 'success_rate' in 'comm' must be a number, got 'fast'");
}

TEST(CommunicationRules, ARobotRunsOnlyItsOwnCommunicationActions) {
  const std::string file = write_scenario("badrobot", R"(
format: tasknet-models/1
models:
  - name: R2Talk
    kind: task
    places: {m.R1SendR2_Hello: 1}
)",
                                          "robots: [R1, R2]\nbase: R2Talk\n");
  const std::string models = std::filesystem::path(file).parent_path() / "badrobot-models.yaml";
  expect_scenario_error(
      file, {},
      models +
          ":6: error: communication action place 'm.R1SendR2_Hello' is in a task of robot R2; "
          "only R1 can run it (§4.3)");
}

TEST(CommunicationRules, AMessageReachesAListeningReceiver) {
  const std::string file = write_scenario(
      "talk", kTalk,
      "robots: [R1, R2]\nbase: Both\ncomm: {model: delay_loss, loss: 0.25, delay_rate: 3}\n"
      "measures: {heard: R2GotR1_Hello}\n");
  const ScenarioNet sn = build_scenario(load_scenario(file));
  AnalysisRequest request;
  request.measures = sn.measures;
  request.times = {0.5};
  const AnalysisResult r = analyse(sn.expanded.net, request);
  // Delivered with probability 1 − p after Exp(μ): P(heard by t) = (1 − p)(1 − e^{−μt}).
  EXPECT_NEAR(testing::measure(r, "heard").steady[0], 0.75, 1e-12);
  EXPECT_NEAR(testing::measure(r, "heard").transient[0][0], 0.75 * (1 - std::exp(-3 * 0.5)), 1e-10);
  // The sender's Sent predicate is true at once; the receiver's counter holds one token.
  const Net& net = sn.expanded.net;
  const StateIndex last = static_cast<StateIndex>(r.graph.size() - 1);
  (void)last;
  EXPECT_TRUE(net.find_place("p.R1SentR2_Hello"));
  EXPECT_TRUE(net.find_place("c.R2RecvR1_Hello"));
  EXPECT_EQ(r.logic->place_bounds[*net.find_place("c.R2RecvR1_Hello")], 1u);
}

// With the thesis's rendezvous the message stays in R1's Send until it is delivered or lost:
// Sent becomes true with the delivery, so P(Sent by t) = P(heard by t), where with hand_over it
// is true at once. The delivery itself is the same race under both: with delay_stages 3, heard
// by t with (1 − p) · P(Erlang(3, 3μ) ≤ t).
TEST(CommunicationRules, ARendezvousKeepsTheMessageInTheSendUntilItArrives) {
  const std::string file = write_scenario(
      "rendezvous", kTalk,
      "robots: [R1, R2]\nbase: Both\ncomm: {model: delay_loss, loss: 0.25, delay_rate: 3, "
      "delay_stages: 3}\nmeasures: {heard: R2GotR1_Hello, sent: R1SentR2_Hello}\n");
  const double t = 0.5, x = 3 * 3 * t;
  const double heard = 0.75 * (1 - std::exp(-x) * (1 + x + x * x / 2));
  for (const std::string semantics : {"hand_over", "rendezvous"}) {
    const ScenarioNet sn = build_scenario(load_scenario(file, {"comm.semantics=" + semantics}));
    AnalysisRequest request;
    request.measures = sn.measures;
    request.times = {t};
    const AnalysisResult r = analyse(sn.expanded.net, request);
    EXPECT_NEAR(testing::measure(r, "heard").transient[0][0], heard, 1e-10) << semantics;
    EXPECT_NEAR(testing::measure(r, "heard").steady[0], 0.75, 1e-12) << semantics;
    const bool rendezvous = semantics == "rendezvous";
    EXPECT_NEAR(testing::measure(r, "sent").transient[0][0], rendezvous ? heard : 1, 1e-10)
        << semantics;
    EXPECT_NEAR(testing::measure(r, "sent").steady[0], rendezvous ? 0.75 : 1, 1e-12) << semantics;
    // No message in flight outside the sender: the network's counter exists only for hand_over.
    EXPECT_EQ(sn.expanded.net.find_place("c.R1ToR2_Hello").has_value(), !rendezvous) << semantics;
  }
}

// Nobody listens: with hand_over the instantaneous message waits in the network and R1's Sent is
// true at once (its plan moves on); with a rendezvous R1 stays in its Send for ever, Sent false.
TEST(CommunicationRules, ARendezvousWithoutAReceiverNeverEndsTheSend) {
  const std::string file = write_scenario("nobody", R"(
format: tasknet-models/1
models:
  - name: R1Talk
    kind: task
    places: {m.R1SendR2_Hello: 1}
)",
                                          "robots: [R1, R2]\nbase: R1Talk\ncomm: {model: "
                                          "instantaneous}\nmeasures: {sent: R1SentR2_Hello}\n");
  for (const std::string semantics : {"hand_over", "rendezvous"}) {
    const ScenarioNet sn = build_scenario(load_scenario(file, {"comm.semantics=" + semantics}));
    AnalysisRequest request;
    request.measures = sn.measures;
    const AnalysisResult r = analyse(sn.expanded.net, request);
    EXPECT_NEAR(testing::measure(r, "sent").steady[0], semantics == "rendezvous" ? 0 : 1, 1e-12)
        << semantics;
  }
}

// Queries written in the scenario beside its measures; R{"heard"} names one of them. The message
// arrives with probability 0.75 after Exp(3): P(heard by t) = 0.75 (1 - e^(-3t)), whose integral
// over [0, 0.5] is 0.75 (0.5 - (1 - e^(-1.5)) / 3).
TEST(ScenarioQueries, QueriesAreReadBesideTheMeasures) {
  const std::string file = write_scenario(
      "asked", kTalk,
      "robots: [R1, R2]\nbase: Both\ncomm: {model: delay_loss, loss: 0.25, delay_rate: 3}\n"
      "measures: {heard: R2GotR1_Hello}\nqueries:\n  - P=? [F<=0.5 R2GotR1_Hello]\n"
      "  - R{\"heard\"}=? [C<=0.5]\n");
  const ScenarioNet sn = build_scenario(load_scenario(file));
  ASSERT_EQ(sn.queries.size(), 2u);
  const AnalysisResult r = analyse(sn.expanded.net, AnalysisRequest{});
  TransientOptions t;
  t.epsilon = 1e-13;
  EXPECT_NEAR(evaluate_query(sn.queries[0], r.graph, *r.chain, {}, t).value,
              0.75 * (1 - std::exp(-1.5)), 1e-9);
  EXPECT_NEAR(evaluate_query(sn.queries[1], r.graph, *r.chain, {}, t).value,
              0.75 * (0.5 - (1 - std::exp(-1.5)) / 3), 1e-9);
  const std::string bad =
      write_scenario("badquery", kTalk,
                     "robots: [R1, R2]\nbase: Both\nmeasures: {heard: R2GotR1_Hello}\nqueries:\n"
                     "  - P=? [F<=1 R2GotR1_Hello]\n  - R{\"said\"}=? [C<=1]\n");
  expect_scenario_error(bad, {},
                        bad +
                            ":8: error: in query 'R{\"said\"}=? [C<=1]': no reward structure or "
                            "measure named "
                            "'said' (one of heard)");
  const std::string comment = write_scenario(
      "commentquery", kTalk,
      "robots: [R1, R2]\nbase: Both\nqueries:\n  - P=? [F<=1 #p.R2GotR1_Hello > 0]\n");
  expect_scenario_error(comment, {},
                        comment +
                            ":6: error: query 'P=? [F<=1' ends before its ']': in YAML ' #' "
                            "starts a comment; quote the query");
  const std::string notalist = write_scenario(
      "notalist", kTalk, "robots: [R1, R2]\nbase: Both\nqueries: P=? [F R2GotR1_Hello]\n");
  expect_scenario_error(notalist, {},
                        notalist +
                            ":5: error: 'queries' must be a list of CSL queries, e.g. - "
                            "P=? [F<=5 pass_success]");
}

// The coordinated soccer written once for any team size: RxSeeBall in 'initial' and
// sum(Rx: #action.RxCatchBall) in the measures stand for every robot; three robots give exactly
// the sums written out, four robots a fourth term.
TEST(ScenarioTemplates, InitialPredicatesAndMeasuresCoverEveryRobot) {
  const std::string soccer = testing::source_dir() + "/configs/thesis/coordinated_soccer.yaml";
  const Scenario three = load_scenario(soccer);
  ASSERT_EQ(three.measures.at(4).first, "catchers_ge2");
  EXPECT_EQ(three.measures.at(4).second,
            "((#action.R1CatchBall) + (#action.R2CatchBall) + (#action.R3CatchBall)) >= 2");
  const Scenario four = load_scenario(soccer, {"robots=4"});
  EXPECT_EQ(four.measures.at(0).second,
            "((#action.R1CatchBall) + (#action.R2CatchBall) + (#action.R3CatchBall) + "
            "(#action.R4CatchBall)) == 0");
  for (const char* p : {"R4MidField", "R4SeeBall", "R1SeeBall", "BallMidField"})
    EXPECT_TRUE(four.request.true_predicates.count(p)) << p;
  EXPECT_EQ(four.request.true_predicates.size(), 9u);  // the ball's and two per robot
  // all(...) and any(...) join conditions.
  const std::string file = write_scenario(
      "forms", kTalk,
      "robots: [R1, R2]\nbase: Both\nmeasures:\n  both: \"all(Rx: #t.RxTalk + #t.RxListen >= 0)\"\n"
      "  either: \"any(Rx: #t.RxTalk > 0)\"\n  open: \"sum(Rx: #t.RxTalk\"\n");
  const Scenario joined = load_scenario(write_scenario(
      "joined", kTalk,
      "robots: [R1, R2]\nbase: Both\nmeasures:\n  both: \"all(Rx: #t.RxTalk >= 0)\"\n"
      "  either: \"any(Rx: #t.RxTalk > 0)\"\n"));
  EXPECT_EQ(joined.measures.at(0).second, "((#t.R1Talk >= 0) && (#t.R2Talk >= 0))");
  EXPECT_EQ(joined.measures.at(1).second, "((#t.R1Talk > 0) || (#t.R2Talk > 0))");
  tasknet::testing::expect_input_error(
      [&] { load_scenario(file); },
      file + ":8: error: in measure 'sum(Rx: #t.RxTalk': 'sum(Rx: ...)' is not closed");
}

TEST(ScenarioErrors, UnknownModelsAndPredicates) {
  const std::string file = write_scenario("unknown", kTalk, "robots: [R1, R2]\nbase: Nobody\n");
  expect_scenario_error(file, {}, file + ":4: error: no model named 'Nobody'");
  const std::string pred =
      write_scenario("pred", kTalk, "robots: [R1, R2]\nbase: Both\ninitial: [Raining]\n");
  expect_scenario_error(pred, {},
                        pred + ":5: error: initial predicate 'Raining' is not used by any model");
  const std::string notp =
      write_scenario("notp", kTalk, "robots: [R1, R2]\nbase: Both\ninitial: [NOT_Raining]\n");
  expect_scenario_error(
      notp, {},
      notp +
          ":5: error: initial predicate 'NOT_Raining': list the true predicates only; "
          "NOT_ places are completed");
  const std::string key =
      write_scenario("key", kTalk, "robots: [R1, R2]\nbase: Both\nweather: sunny\n");
  expect_scenario_error(key, {},
                        key +
                            ":5: error: unknown key 'weather' in the scenario; expected one of: "
                            "assumptions, base, comm, description, environment, episodes, format, "
                            "initial, labels, measures, models, name, queries, rates, "
                            "replaced_rates, rewards, robots, "
                            "selected_variants, source, times, variants, weights");
}

// A task containing itself, directly or through another, is refused at the place that closes
// the cycle, naming it (the expansion used to run for ever).
// A joint event is one transition per combination of the places its actions run in: R1's and
// R2's Move2Ball each run in two tasks (attacking and getting the ball as a supporter).
TEST(Expansion, AJointEventReadsEveryPlaceItsActionsRunIn) {
  Scenario s = load_scenario(thesis("coordinated_soccer.yaml"), {"robots=2"});
  s.request.models.push_back(
      read_model_text(
          "name: Both\nkind: joint\nplaces: {a.R1Move2Ball: 0, a.R2Move2Ball: 0, "
          "p.R1CloseToBall: 0, p.NOT_R1CloseToBall: 0, p.R2CloseToBall: 0, p.NOT_R2CloseToBall: "
          "0}\n"
          "transitions:\n  j1: {rate: 4, in: [p.NOT_R1CloseToBall, p.NOT_R2CloseToBall], out: "
          "[p.R1CloseToBall, p.R2CloseToBall], test: [a.R1Move2Ball, a.R2Move2Ball]}\n",
          "j.yaml")
          .front());
  s.request.environment.push_back("Both");
  const ExpandedNet e = expand(s.request);
  const Net& net = e.net;
  std::map<std::string, std::set<PlaceIndex>> runs_in;  // action → its places
  for (PlaceIndex p = 0; p < net.place_count(); ++p)
    if (net.place(p).parsed.kind == PlaceKind::kAction && !net.place(p).parsed.negated &&
        e.place_origin[p].role == Role::kTask)
      runs_in[net.place(p).parsed.name].insert(p);
  ASSERT_EQ(runs_in["R1Move2Ball"].size(), 2u);
  ASSERT_EQ(runs_in["R2Move2Ball"].size(), 2u);
  std::set<std::pair<PlaceIndex, PlaceIndex>> combinations;
  for (TransitionIndex t = 0; t < net.transition_count(); ++t) {
    if (e.transition_origin[t].model != "Both") continue;
    const Transition& tr = net.transition(t);
    EXPECT_EQ(tr.rate, 4.0);
    std::vector<PlaceIndex> r1, r2;
    for (const Arc& a : tr.tests) {
      if (runs_in["R1Move2Ball"].count(a.place)) r1.push_back(a.place);
      if (runs_in["R2Move2Ball"].count(a.place)) r2.push_back(a.place);
    }
    ASSERT_EQ(r1.size(), 1u);
    ASSERT_EQ(r2.size(), 1u);
    combinations.insert({r1[0], r2[0]});
    std::set<std::string> in, out;
    for (const Arc& a : tr.inputs) in.insert(net.place(a.place).id);
    for (const Arc& a : tr.outputs) out.insert(net.place(a.place).id);
    EXPECT_EQ(in, (std::set<std::string>{"p.NOT_R1CloseToBall", "p.NOT_R2CloseToBall"}));
    EXPECT_EQ(out, (std::set<std::string>{"p.R1CloseToBall", "p.R2CloseToBall"}));
  }
  EXPECT_EQ(combinations.size(), 4u);
}

TEST(Expansion, ATaskContainingItselfIsRefused) {
  const char* const models = R"(format: tasknet-models/1
models:
  - name: Loop
    kind: task
    places: {t.Inner: 1}
  - name: Inner
    kind: task
    places: {t.Loop: 1}
  - name: Self
    kind: task
    places: {t.Self: 1}
)";
  for (const auto& [base, message] : std::vector<std::pair<std::string, std::string>>{
           {"Loop",
            ":8: error: task 'Loop' contains itself: Loop → Inner → Loop (a task hierarchy is a "
            "tree, §5.1)"},
           {"Self",
            ":11: error: task 'Self' contains itself: Self → Self (a task hierarchy is a tree, "
            "§5.1)"}}) {
    const std::string file =
        write_scenario("cycle" + base, models, "name: cycle\nbase: " + base + "\n");
    std::string error;
    try {
      build_scenario(load_scenario(file, {}));
    } catch (const InputError& e) {
      error = format_diagnostic(e.where(), e.message());
    }
    EXPECT_EQ(error, file.substr(0, file.size() - 5) + "-models.yaml" + message) << base;
  }
}

}  // namespace
}  // namespace tasknet::analysis
