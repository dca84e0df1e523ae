// Identification (thesis ch. 7): the collection actions of Table 7.1, the estimation of §7.2 on
// records whose rates are known, and the identified models and scenario.
#include "tasknet/framework/identification.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "support/process.hpp"
#include "tasknet/analysis/analyse.hpp"

namespace tasknet::analysis {
namespace {

const std::string kScenario =
    std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/identification.yaml";

std::vector<std::string> names(const std::vector<Condition>& cs) {
  std::vector<std::string> out;
  for (const Condition& c : cs) out.push_back((c.value ? "" : "NOT_") + c.predicate);
  return out;
}

TEST(Identification, CollectionActionsCarryTheConditionsOfTable71) {
  const std::vector<CollectionAction> actions = collection_actions(load_scenario(kScenario));
  ASSERT_EQ(actions.size(), 6u);
  EXPECT_EQ(actions[0].name, "Stop");
  EXPECT_TRUE(actions[0].running.empty());
  EXPECT_EQ(names(actions[0].desired), std::vector<std::string>{"RobotStopped"});
  EXPECT_EQ(actions[2].name, "CatchBall");
  EXPECT_EQ(names(actions[2].running), (std::vector<std::string>{"IsBehindBall", "SeeBall"}));
  EXPECT_EQ(names(actions[2].desired), std::vector<std::string>{"HasBall"});
  EXPECT_EQ(actions[3].name, "Dribble2Goal");
  EXPECT_EQ(names(actions[3].desired),
            (std::vector<std::string>{"NearOppGoal", "BallNearOppGoal", "Aimable2Score"}));
  EXPECT_EQ(names(actions[5].running), (std::vector<std::string>{"HasBall", "GoalOpportunity"}));
}

TEST(Identification, ThePredicatesAreTheScenariosListAndTheRunningConditions) {
  const Scenario s = load_scenario(kScenario);
  const std::vector<std::string> p = identification_predicates(s, build_scenario(s).expanded);
  EXPECT_EQ(p.size(), 16u);
  EXPECT_EQ(p.front(), "BallOwnGoal");
  EXPECT_NE(std::find(p.begin(), p.end(), "SeeBall"), p.end());
  EXPECT_EQ(std::find(p.begin(), p.end(), "RobotStopped"), p.end());
}

std::filesystem::path temp_dir(const std::string& name) {
  return testing::fresh_directory("identification_" + name);
}

TEST(Identification, AnUnknownPredicateIsAnErrorNamingIt) {
  const auto dir = temp_dir("unknown");
  std::string text;
  {
    std::ifstream in(kScenario);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  text.replace(text.find("predicates: [BallOwnGoal,"), 25, "predicates: [BallInOrbit,");
  text.replace(text.find("models: [models/"), 16,
               "models: [" + std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/models/");
  const int line =
      1 + static_cast<int>(std::count(
              text.begin(), text.begin() + static_cast<long>(text.find("[BallInOrbit")), '\n'));
  const auto file = dir / "s.yaml";
  std::ofstream(file) << text;
  const Scenario s = load_scenario(file.string());
  std::string error;
  try {
    identification_predicates(s, build_scenario(s).expanded);
  } catch (const InputError& e) {
    error = format_diagnostic(e.where(), e.message());
  }
  std::filesystem::remove_all(dir);
  EXPECT_EQ(error, file.string() + ":" + std::to_string(line) +
                       ": error: 'episodes.predicates': the scenario's net has no predicate named "
                       "'BallInOrbit'");
}

CollectedObservation at(double t, std::vector<std::string> state, std::string action,
                        bool selected = false) {
  return {t, std::move(state), std::move(action), selected};
}

TEST(Identification, RatesAreOccurrencesOverExposure) {
  const std::vector<CollectionAction> actions = {{"Go", {}, {{"B", true}}}, {"Wait", {}, {}}};
  // Episode 1: in {A} under Go for 2 s, then {A,B}; Wait for 1 s without change; back to {A} after
  // 0.5 s. Episode 2: {A} under Go for 1 s, then {A,B}; a change while nothing ran.
  const std::vector<CollectedEpisode> episodes = {
      {1,
       {at(0, {"A"}, "Go", true), at(2, {"A", "B"}, "Wait", true), at(3, {"A", "B"}, "Wait"),
        at(3.5, {"A"}, "Go", true), at(4, {"A"}, "Go")}},
      {2, {at(0, {"A"}, "Go", true), at(1, {"A", "B"}, ""), at(1.5, {}, "")}}};
  const Identification id = identify({"A", "B"}, actions, episodes);
  ASSERT_EQ(id.actions.size(), 2u);
  EXPECT_EQ(id.episodes, 2u);
  EXPECT_DOUBLE_EQ(id.seconds, 5.5);
  EXPECT_EQ(id.unattributed, 1u);
  EXPECT_EQ(id.initial, (std::vector<bool>{true, false}));
  EXPECT_EQ(id.initial_episodes, 2u);
  const IdentifiedAction& go = id.actions[0];
  EXPECT_EQ(go.selections, 3u);
  ASSERT_EQ(go.states.size(), 2u);
  EXPECT_DOUBLE_EQ(go.exposure[0], 2 + 0.5 + 1);  // {A}: 2 s, 0.5 s, 1 s
  ASSERT_EQ(go.events.size(), 1u);
  EXPECT_EQ(go.events[0].count, 2u);
  EXPECT_DOUBLE_EQ(go.events[0].rate, 2 / 3.5);
  const IdentifiedAction& wait = id.actions[1];
  EXPECT_EQ(wait.selections, 1u);
  EXPECT_DOUBLE_EQ(wait.exposure[0], 1.5);
  ASSERT_EQ(wait.events.size(), 1u);
  EXPECT_DOUBLE_EQ(wait.events[0].rate, 1 / 1.5);
  ASSERT_EQ(go.coverage.size(), 2u);
  EXPECT_EQ(go.coverage[0].fired, 1u);
  EXPECT_EQ(go.coverage[1].fired, 2u);
  EXPECT_EQ(go.coverage[1].distinct, 1u);
}

// A record drawn from a known chain: in state {} the action moves to {A} at rate 2 and to {B} at
// 0.5; from {A} back to {} at 1. The estimates must come back within four standard errors
// (a rate estimated from n events has relative standard error 1/√n).
TEST(Identification, RatesOfAKnownChainAreRecovered) {
  std::mt19937_64 rng(7);
  std::exponential_distribution<double> exp_rate(1.0);
  std::vector<CollectedEpisode> episodes;
  for (int e = 0; e < 2000; ++e) {
    CollectedEpisode ep{static_cast<std::uint64_t>(e), {}};
    double t = 0;
    std::vector<std::string> state;
    for (;;) {
      ep.observations.push_back(at(t, state, "Act", ep.observations.empty()));
      if (state.empty()) {
        t += exp_rate(rng) / 2.5;
        state = std::uniform_real_distribution<double>(0, 2.5)(rng) < 2
                    ? std::vector<std::string>{"A"}
                    : std::vector<std::string>{"B"};
      } else if (state == std::vector<std::string>{"A"}) {
        t += exp_rate(rng) / 1.0;
        state.clear();
      } else {
        ep.observations.push_back(at(t, state, "Act"));
        break;  // {B} ends the episode
      }
    }
    episodes.push_back(std::move(ep));
  }
  const Identification id = identify({"A", "B"}, {{"Act", {}, {}}}, episodes);
  const IdentifiedAction& a = id.actions[0];
  auto rate = [&](std::vector<bool> from, std::vector<bool> to) {
    for (const IdentifiedEvent& ev : a.events)
      if (a.states[ev.from] == from && a.states[ev.to] == to)
        return std::make_pair(ev.rate, ev.count);
    return std::make_pair(0.0, std::uint64_t{0});
  };
  for (const auto& [from, to, expected] :
       {std::make_tuple(std::vector<bool>{false, false}, std::vector<bool>{true, false}, 2.0),
        std::make_tuple(std::vector<bool>{false, false}, std::vector<bool>{false, true}, 0.5),
        std::make_tuple(std::vector<bool>{true, false}, std::vector<bool>{false, false}, 1.0)}) {
    const auto [r, n] = rate(from, to);
    ASSERT_GT(n, 100u);
    EXPECT_NEAR(r, expected, 4 * expected / std::sqrt(static_cast<double>(n)));
  }
  EXPECT_EQ(a.events.size(), 3u);
}

TEST(Identification, IdentifiedModelsFollowFigure72AndTheThesisRules) {
  const std::vector<CollectionAction> actions = {
      {"CatchBall", {{"SeeBall", true}}, {{"HasBall", true}}}};
  const std::vector<CollectedEpisode> episodes = {
      {1, {at(0, {"SeeBall"}, "CatchBall", true), at(1.25, {"SeeBall", "HasBall"}, "CatchBall")}}};
  const std::vector<Model> models =
      identified_action_models(identify({"SeeBall", "HasBall"}, actions, episodes));
  ASSERT_EQ(models.size(), 1u);
  const Net& net = models[0].net;
  ASSERT_EQ(net.transition_count(), 1u);
  const Transition& s1 = net.transition(0);
  EXPECT_EQ(s1.id, "s1");
  EXPECT_DOUBLE_EQ(s1.rate, 0.8);
  auto ids = [&](const std::vector<Arc>& arcs) {
    std::vector<std::string> out;
    for (const Arc& a : arcs) out.push_back(net.place(a.place).id);
    return out;
  };
  EXPECT_EQ(ids(s1.inputs), std::vector<std::string>{"p.NOT_HasBall"});
  EXPECT_EQ(ids(s1.outputs), std::vector<std::string>{"p.e.HasBall"});
  EXPECT_EQ(ids(s1.tests), std::vector<std::string>{"p.r.SeeBall"});
}

TEST(Identification, AChangeAfterNoTimeAtAllGetsNoTransition) {
  const std::vector<CollectionAction> actions = {{"Go", {}, {{"B", true}}}};
  const std::vector<CollectedEpisode> episodes = {{1, {at(0, {}, "Go", true), at(0, {"B"}, "Go")}}};
  const Identification id = identify({"B"}, actions, episodes);
  ASSERT_EQ(id.actions[0].events.size(), 1u);
  EXPECT_EQ(id.actions[0].events[0].rate, 0.0);
  EXPECT_EQ(identified_action_models(id).at(0).net.transition_count(), 0u);
}

TEST(Identification, TheIdentifiedScenarioAnalysesTheTaskWithoutTheEnvironmentsTransitions) {
  const Scenario original = load_scenario(kScenario, {"task=Shoot_Later"});
  const ScenarioNet net = build_scenario(original);
  const std::vector<CollectionAction> actions = collection_actions(original);
  const std::vector<std::string> predicates = identification_predicates(original, net.expanded);
  // One recorded episode: behind the ball, catch it, dribble, kick, goal.
  const std::vector<std::string> base = {"SeeBall", "BallMidField", "MidField", "NearBall"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> s = base;
    s.insert(s.end(), extra.begin(), extra.end());
    return s;
  };
  const std::vector<CollectedEpisode> episodes = {
      {1,
       {at(0, base, "MoveBehindBall", true), at(1, with({"IsBehindBall"}), "CatchBall", true),
        at(2, with({"IsBehindBall", "HasBall"}), "Dribble2Goal", true),
        at(4,
           {"SeeBall", "BallNearOppGoal", "NearOppGoal", "NearBall", "HasBall", "IsBehindBall",
            "GoalOpportunity", "Aimable2Score"},
           "Kick2Goal", true),
        at(4.5,
           {"SeeBall", "BallOppGoal", "NearOppGoal", "IsBehindBall", "GoalOpportunity",
            "Aimable2Score"},
           "MoveBehindBall", true)}}};
  const Identification id = identify(predicates, actions, episodes);
  const auto dir = temp_dir("scenario");
  const IdentifiedScenario files =
      identified_scenario(original, net.expanded, id, "identified-models.yaml");
  std::ofstream(dir / "identified-models.yaml") << files.models;
  std::ofstream(dir / "scenario.yaml") << files.scenario;
  const Scenario identified = load_scenario((dir / "scenario.yaml").string(), {"task=Shoot_Later"});
  EXPECT_EQ(identified.name, "identification_identified");
  EXPECT_TRUE(identified.request.true_predicates.count("NearBall"));
  EXPECT_FALSE(identified.request.true_predicates.count("NearOwnGoal"));
  const ScenarioNet identified_net = build_scenario(identified);
  bool environment_transition = false, identified_transition = false;
  for (const Origin& o : identified_net.expanded.transition_origin) {
    environment_transition = environment_transition || o.role == Role::kEnvironment;
    identified_transition =
        identified_transition || (o.role == Role::kAction && o.model == "Dribble2Goal");
  }
  EXPECT_FALSE(environment_transition);
  EXPECT_TRUE(identified_transition);
  // The recorded path is the only one: the goal is certain.
  AnalysisRequest request;
  request.measures = identified_net.measures;
  request.steady = true;
  const AnalysisResult r = analyse(identified_net.expanded.net, request);
  ASSERT_EQ(r.measures.front().measure.name, "goal");
  EXPECT_NEAR(r.measures.front().steady[0], 1.0, 1e-12);
  std::filesystem::remove_all(dir);
}

// A team identified with `--set robots=2` is a team of two: the identified scenario says so, and
// loads without the override (its file holds the action models of R1 and R2 only).
TEST(Identification, TheIdentifiedScenarioKeepsTheRunsTeam) {
  const Scenario original = load_scenario(
      std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml", {"robots=2"});
  ASSERT_EQ(original.robots.size(), 2u);
  const ScenarioNet net = build_scenario(original);
  Identification id;
  id.episodes = 1;
  const auto dir = temp_dir("team_of_two");
  const IdentifiedScenario files =
      identified_scenario(original, net.expanded, id, "identified-models.yaml");
  std::ofstream(dir / "identified-models.yaml") << files.models;
  std::ofstream(dir / "scenario.yaml") << files.scenario;
  const Scenario identified = load_scenario((dir / "scenario.yaml").string(), {});
  EXPECT_EQ(identified.robots, (std::vector<std::string>{"R1", "R2"}));
  EXPECT_NO_THROW(build_scenario(identified));
  std::filesystem::remove_all(dir);
}

// The PASS with a joint event of R1's and R2's actions: the identified scenario lists the joint
// model in its environment (the PASS has variants, which once made this throw), and the
// expanded net holds its transition, reading both actions' places.
TEST(Identification, TheIdentifiedScenarioKeepsTheJointEvents) {
  const Scenario original =
      load_scenario(std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml", {});
  const ScenarioNet net = build_scenario(original);
  auto action = [](const std::string& name, const std::string& from, const std::string& to) {
    IdentifiedAction a;
    a.robot = name.substr(0, 2);
    a.name = a.model = name;
    a.variables = {from, to};
    a.desired = {{to, true}};
    a.states = {{true, false}, {false, true}};
    a.exposure = {10, 0};
    a.stays.resize(2);
    return a;
  };
  Identification id;
  id.episodes = 1;
  id.predicates = {"R1MidField", "R1NearOwnGoal", "R2MidField", "R2NearOppGoal"};
  id.initial = {true, false, true, false};
  id.actions = {action("R1Dribble2KickerPosture", "R1MidField", "R1NearOwnGoal"),
                action("R2Go2ReceiverPosture", "R2MidField", "R2NearOppGoal")};
  IdentifiedJointEvent both;
  both.parts = {{0, 0, 1}, {1, 0, 1}};
  both.count = 3;
  both.exposure = 10;
  both.rate = 0.3;
  id.joint = {both};
  const auto dir = temp_dir("joint");
  const IdentifiedScenario files =
      identified_scenario(original, net.expanded, id, "identified-models.yaml");
  std::ofstream(dir / "identified-models.yaml") << files.models;
  std::ofstream(dir / "scenario.yaml") << files.scenario;
  const Scenario identified = load_scenario((dir / "scenario.yaml").string(), {});
  const ScenarioNet identified_net = build_scenario(identified);
  std::size_t joint = 0;
  for (TransitionIndex t = 0; t < identified_net.expanded.net.transition_count(); ++t) {
    if (identified_net.expanded.transition_origin[t].model != "JointEvents") continue;
    ++joint;
    const Transition& tr = identified_net.expanded.net.transition(t);
    EXPECT_DOUBLE_EQ(tr.rate, 0.3);
    std::size_t actions = 0;
    for (const Arc& a : tr.tests)
      actions += identified_net.expanded.net.place(a.place).parsed.kind == PlaceKind::kAction;
    EXPECT_EQ(actions, 2u);
  }
  EXPECT_GE(joint, 1u);
  std::filesystem::remove_all(dir);
}

// Every --set key of the original PASS, on an identified scenario where R1's dribble and R2's
// walk to the receiving posture are identified: a key that changes only what the identified
// scenario keeps (the channel, the catch nobody's runs replaced) changes the same transitions to
// the same rates in both nets; a key that changes an identified action's hand-written rates in
// the original is refused with the keys it needs (row=5 once silently gave row=4's answer).
TEST(Identification, EverySetKeyActsOnTheIdentifiedScenarioAsOnTheOriginal) {
  const std::string pass = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml";
  const Scenario original = load_scenario(pass, {});
  const ScenarioNet net = build_scenario(original);
  auto action = [](const std::string& name, const std::string& from, const std::string& to) {
    IdentifiedAction a;
    a.robot = name.substr(0, 2);
    a.name = a.model = name;
    a.variables = {from, to};
    a.desired = {{to, true}};
    a.states = {{true, false}, {false, true}};
    a.exposure = {10, 0};
    a.stays.resize(2);
    a.events = {{0, 1, 5, 0.5, 0.3, 0.8}};
    return a;
  };
  Identification id;
  id.episodes = 1;
  id.predicates = {"R1MidField", "R1NearOwnGoal", "R2MidField", "R2NearOppGoal"};
  id.initial = {true, false, true, false};
  id.actions = {action("R1Dribble2KickerPosture", "R1MidField", "R1NearOwnGoal"),
                action("R2Go2ReceiverPosture", "R2MidField", "R2NearOppGoal")};
  const std::set<std::string> identified = {"R1Dribble2KickerPosture", "R2Go2ReceiverPosture"};
  const auto dir = temp_dir("set_keys");
  const IdentifiedScenario files =
      identified_scenario(original, net.expanded, id, "identified-models.yaml");
  std::ofstream(dir / "identified-models.yaml") << files.models;
  std::ofstream(dir / "scenario.yaml") << files.scenario;
  const std::string copy = (dir / "scenario.yaml").string();
  // Transition id → (rate, its model) of a scenario's net under the overrides.
  using Rates = std::map<std::string, std::pair<double, std::string>>;
  auto rates = [](const std::string& file, const std::vector<std::string>& sets) {
    const ScenarioNet sn = build_scenario(load_scenario(file, sets));
    Rates out;
    for (TransitionIndex t = 0; t < sn.expanded.net.transition_count(); ++t)
      out[sn.expanded.net.transition(t).id] = {sn.expanded.net.transition(t).rate,
                                               sn.expanded.transition_origin[t].model};
    return out;
  };
  const Rates before = rates(pass, {}), identified_before = rates(copy, {});
  // Row 1 is the file's own communication; every key here changes something.
  const std::vector<std::string> keys = {"row=2",
                                         "row=3",
                                         "row=4",
                                         "row=5",
                                         "comm.loss=0.3",
                                         "comm.delay_rate=4",
                                         "comm.delay_stages=3",
                                         "comm.burst=0.3:3",
                                         "comm.success_rate=3",
                                         "rates.RxCatchBall.s1=7",
                                         "rates.RxDribble2KickerPosture.s1=7"};
  std::size_t refused = 0;
  for (const std::string& key : keys) {
    const Rates after = rates(pass, {key});
    std::vector<std::string> changed, of_identified;
    for (const auto& [t, value] : after) {
      const auto old = before.find(t);
      if (old != before.end() && old->second.first == value.first) continue;
      (identified.count(value.second) ? of_identified : changed).push_back(t);
    }
    EXPECT_FALSE(changed.empty() && of_identified.empty()) << key << " changes nothing";
    if (!of_identified.empty()) {
      ++refused;
      EXPECT_THROW(
          try { build_scenario(load_scenario(copy, {key})); } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("identified"), std::string::npos) << e.what();
            throw;
          },
          InputError)
          << key << " changes " << of_identified.front() << " of an identified action";
      continue;
    }
    const Rates identified_after = rates(copy, {key});
    for (const std::string& t : changed) {
      ASSERT_TRUE(identified_after.count(t)) << key << ": " << t;
      EXPECT_EQ(identified_after.at(t).first, after.at(t).first) << key << ": " << t;
    }
    // And nothing else moves in the identified net.
    for (const auto& [t, value] : identified_after)
      if (std::find(changed.begin(), changed.end(), t) == changed.end() &&
          identified_before.count(t))
        EXPECT_EQ(value.first, identified_before.at(t).first) << key << ": " << t;
  }
  EXPECT_EQ(refused, 2u);  // row=5 and the dribble's rate
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------- teams

namespace team {

// Two robots: R1 runs Push, whose hand-written model moves the shared Box from A to B; R2 runs
// Watch, about its own Alarm. Predicates: BoxA, BoxB (shared), R1Tired (R1's), R2Alarm (R2's).
TeamScope scope() {
  TeamScope s;
  s.robots = {"R1", "R2"};
  s.predicates = {"BoxA", "BoxB", "R1Tired", "R2Alarm"};
  s.owner = {-1, -1, 0, 1};
  ActionScope push;
  push.robot = "R1";
  push.name = push.model = "R1Push";
  push.variables = {0, 1, 2};
  push.desired = {{"BoxB", true}};
  push.handwritten = {{{{0, true}}, {{0, false}, {1, true}}}};  // needs BoxA; sets NOT_BoxA, BoxB
  ActionScope watch;
  watch.robot = "R2";
  watch.name = watch.model = "R2Watch";
  watch.variables = {3};
  watch.desired = {{"R2Alarm", true}};
  s.actions = {push, watch};
  return s;
}

RecordedStep step(double t, std::vector<std::uint32_t> changed,
                  std::vector<std::string> actions = {"R1Push", "R2Watch"}) {
  return {t, std::move(changed), std::move(actions), {false, false}};
}

}  // namespace team

// An action about one of the ball's zones is about all five: the ball kicked from the zone near
// the goal into the goal is one change of the partition, recorded in full (Move2Ball names three
// zones; the goal and the own goal come with them). Predicates a model only tests (a robot's
// zone in RxCloseToBall) make no such group: R2's zones stay out of R1's Move2Ball.
TEST(TeamIdentification, AnActionAboutOneZoneOfThePartitionIsAboutAll) {
  const Scenario s = load_scenario(
      std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml", {"robots=2"});
  const TeamScope scope = team_scope(s, build_scenario(s).expanded);
  const auto it = std::find_if(scope.actions.begin(), scope.actions.end(),
                               [](const ActionScope& a) { return a.name == "R1Move2Ball"; });
  ASSERT_NE(it, scope.actions.end());
  std::set<std::string> variables;
  for (std::uint32_t i : it->variables) variables.insert(scope.predicates[i]);
  for (const char* zone :
       {"BallOwnGoal", "BallNearOwnGoal", "BallMidField", "BallNearOppGoal", "BallOppGoal"})
    EXPECT_TRUE(variables.count(zone)) << zone;
  for (const char* other : {"R2NearOwnGoal", "R2MidField", "R2NearOppGoal"})
    EXPECT_FALSE(variables.count(other)) << other;
}

TEST(TeamIdentification, EachChangeIsTheRobotWhoseActionMadeIt) {
  TeamRecord record;
  record.robots = {"R1", "R2"};
  record.predicates = {"BoxA", "BoxB", "R1Tired", "R2Alarm"};
  // At 2 s the box moves (R1's hand-written Push explains both halves) and R2's alarm goes off
  // (R2's own); at 3 s R1 tires (its own); at 4 s the box goes back to A, which Push does not
  // explain: the shared predicates go to the robot whose action is about them (R1).
  RecordedEpisode e;
  e.initial = {true, false, false, false};
  e.steps = {team::step(0, {}), team::step(2, {0, 1, 3}), team::step(3, {2}),
             team::step(4, {0, 1})};
  e.steps[0].started = {true, true};
  e.end = 5;
  record.episodes = {e};
  IdentificationOptions separate;  // the box and the alarm at one update: each robot's own event
  separate.joint = false;
  const Identification id = identify_team(team::scope(), record, separate);
  ASSERT_EQ(id.actions.size(), 2u);
  EXPECT_TRUE(id.joint.empty());
  const IdentifiedAction& push = id.actions[0];
  ASSERT_EQ(push.events.size(), 3u);
  auto changes = [&](const IdentifiedEvent& ev) {
    std::vector<std::string> out;
    for (std::size_t i = 0; i < push.variables.size(); ++i)
      if (push.states[ev.from][i] != push.states[ev.to][i]) out.push_back(push.variables[i]);
    return out;
  };
  EXPECT_EQ(changes(push.events[0]), (std::vector<std::string>{"BoxA", "BoxB"}));
  EXPECT_DOUBLE_EQ(push.events[0].rate, 1 / 2.0);
  EXPECT_EQ(changes(push.events[1]), std::vector<std::string>{"R1Tired"});
  EXPECT_EQ(changes(push.events[2]), (std::vector<std::string>{"BoxA", "BoxB"}));
  const IdentifiedAction& watch = id.actions[1];
  ASSERT_EQ(watch.events.size(), 1u);
  EXPECT_DOUBLE_EQ(watch.events[0].rate, 1 / 2.0);
  EXPECT_EQ(watch.selections, 1u);
  // After its alarm R2's stay is cut at the end: 3 s in the alarm state, no event.
  EXPECT_DOUBLE_EQ(watch.exposure[watch.events[0].to], 3.0);
  EXPECT_EQ(id.unattributed, 0u);
  // The exact Poisson interval of one event in 2 s at 95 %: [0.0127, 2.786].
  EXPECT_NEAR(push.events[0].lower, 0.025318 / 2, 1e-5);
  EXPECT_NEAR(push.events[0].upper, 5.571643 / 2, 1e-5);
}

// R1 moves the box and R2's alarm goes off at the same world update (2 s): one joint event of
// R1Push and R2Watch, not an event of either; its exposure is the time both ran in those states
// at once — 2 s in the first episode; in the second R2 ran nothing until 1 s, so 1 s — and
// its rate 2 / 3 s. R1 tiring alone (3 s) stays an event of Push. The joint model reads both
// actions' places and both states, and sets what the two changed.
TEST(TeamIdentification, ChangesOfTwoRobotsAtOneUpdateAreOneJointEvent) {
  TeamRecord record;
  record.robots = {"R1", "R2"};
  record.predicates = {"BoxA", "BoxB", "R1Tired", "R2Alarm"};
  RecordedEpisode first;
  first.initial = {true, false, false, false};
  first.steps = {team::step(0, {}), team::step(2, {0, 1, 3}), team::step(3, {2})};
  first.steps[0].started = {true, true};
  first.end = 5;
  RecordedEpisode second = first;
  second.steps = {team::step(0, {}, {"R1Push", ""}), team::step(1, {}, {"R1Push", "R2Watch"}),
                  team::step(2, {0, 1, 3})};
  second.steps[1].started = {false, true};
  second.end = 4;
  record.episodes = {first, second};
  const Identification id = identify_team(team::scope(), record);
  ASSERT_EQ(id.joint.size(), 1u);
  const IdentifiedJointEvent& j = id.joint[0];
  EXPECT_EQ(j.count, 2u);
  EXPECT_DOUBLE_EQ(j.exposure, 3.0);
  EXPECT_DOUBLE_EQ(j.rate, 2 / 3.0);
  ASSERT_EQ(j.parts.size(), 2u);
  const IdentifiedAction& push = id.actions[j.parts[0].action];
  const IdentifiedAction& watch = id.actions[j.parts[1].action];
  EXPECT_EQ(push.name, "R1Push");
  EXPECT_EQ(watch.name, "R2Watch");
  EXPECT_EQ(push.states[j.parts[0].from], (std::vector<bool>{true, false, false}));
  EXPECT_EQ(push.states[j.parts[0].to], (std::vector<bool>{false, true, false}));
  EXPECT_EQ(watch.states[j.parts[1].to], std::vector<bool>{true});
  ASSERT_EQ(push.events.size(), 1u);  // R1 tiring
  EXPECT_TRUE(watch.events.empty());
  // The joint ends of Push's first stay are censored, not completed.
  EXPECT_EQ(push.stays[j.parts[0].from].samples.size(), 2u);
  for (const Sojourn& stay : push.stays[j.parts[0].from].samples) EXPECT_FALSE(stay.completed);

  // Seen fewer times than the options ask for, it is each robot's own event again.
  IdentificationOptions rare;
  rare.joint_min_count = 3;
  const Identification apart = identify_team(team::scope(), record, rare);
  EXPECT_TRUE(apart.joint.empty());
  ASSERT_EQ(apart.actions[0].events.size(), 2u);  // R1 tiring, then the box moving
  EXPECT_EQ(apart.actions[0].events[1].from, j.parts[0].from);
  EXPECT_EQ(apart.actions[0].events[1].count, 2u);
  EXPECT_DOUBLE_EQ(apart.actions[0].events[1].rate, 2 / 4.0);
  ASSERT_EQ(apart.actions[1].events.size(), 1u);
  EXPECT_DOUBLE_EQ(apart.actions[1].events[0].rate, 2 / 3.0);
  for (const Sojourn& stay : apart.actions[0].stays[j.parts[0].from].samples)
    EXPECT_TRUE(stay.completed);

  const std::optional<Model> model = identified_joint_model(id);
  ASSERT_TRUE(model);
  EXPECT_EQ(model->kind, ModelKind::kJoint);
  ASSERT_EQ(model->net.transition_count(), 1u);
  const Transition& t = model->net.transition(0);
  auto ids = [&](const std::vector<Arc>& arcs) {
    std::set<std::string> out;
    for (const Arc& a : arcs) out.insert(model->net.place(a.place).id);
    return out;
  };
  EXPECT_DOUBLE_EQ(t.rate, 2 / 3.0);
  EXPECT_EQ(ids(t.inputs), (std::set<std::string>{"p.BoxA", "p.NOT_BoxB", "p.NOT_R2Alarm"}));
  EXPECT_EQ(ids(t.outputs), (std::set<std::string>{"p.NOT_BoxA", "p.BoxB", "p.R2Alarm"}));
  EXPECT_EQ(ids(t.tests), (std::set<std::string>{"a.R1Push", "a.R2Watch", "p.NOT_R1Tired"}));
}

// A stay that takes an Erlang-8 time of mean 2 s: the fit finds a chain of about 8 stages (the
// number comes from the estimated c², ±1) with the stays' mean (within 4 standard errors, the
// Erlang's standard deviation being mean/√8); exponential stays get no chain.
TEST(TeamIdentification, AnErlangDurationIsRecovered) {
  std::mt19937_64 rng(3);
  for (const int k : {8, 1}) {
    std::gamma_distribution<double> erlang(k, 2.0 / k);
    std::vector<CollectedEpisode> episodes;
    const int n = 600;
    for (int e = 0; e < n; ++e)
      episodes.push_back(
          {static_cast<std::uint64_t>(e), {at(0, {}, "Go", true), at(erlang(rng), {"B"}, "Go")}});
    const Identification id = identify({"B"}, {{"Go", {}, {{"B", true}}}}, episodes);
    const IdentifiedStay& stay = id.actions[0].stays[0];
    if (k == 1) {
      EXPECT_TRUE(stay.fit.branches.empty());
      continue;
    }
    ASSERT_EQ(stay.fit.branches.size(), 1u);
    EXPECT_LE(std::abs(static_cast<int>(stay.fit.stages()) - k), 1) << stay.fit.stages();
    EXPECT_NEAR(stay.fit.mean(), 2.0, 4 * 2.0 / std::sqrt(8.0 * n));
    // The model file: a chain w1 and the event after it.
    const std::vector<Model> models = identified_action_models(id);
    ASSERT_EQ(models[0].phases.size(), 1u);
    EXPECT_EQ(models[0].after.size(), 1u);
  }
}

// Stays that fall into two groups (half caught at once after 0.3 s, half after a 2 s retry) get
// a two-branch chain with the groups' weights and means, within four standard errors (200 stays a
// group, each gamma of shape 20: the standard error of a mean is mean/√20/√200).
TEST(TeamIdentification, TwoGroupsOfStaysGetTwoBranches) {
  std::mt19937_64 rng(5);
  std::gamma_distribution<double> fast(20, 0.3 / 20), slow(20, 2.0 / 20);
  std::vector<CollectedEpisode> episodes;
  for (int e = 0; e < 400; ++e) {
    const double t = e % 2 ? fast(rng) : slow(rng);
    episodes.push_back(
        {static_cast<std::uint64_t>(e), {at(0, {}, "Go", true), at(t, {"B"}, "Go")}});
  }
  const Identification id = identify({"B"}, {{"Go", {}, {{"B", true}}}}, episodes);
  const PhaseType& fit = id.actions[0].stays[0].fit;
  ASSERT_EQ(fit.branches.size(), 2u);
  const double se = 1 / std::sqrt(20.0 * 200);
  EXPECT_NEAR(fit.branches[0].weight, 0.5, 4 * std::sqrt(0.25 / 400));
  EXPECT_NEAR(phases_mean(fit.branches[0].rates), 0.3, 4 * 0.3 * se);
  EXPECT_NEAR(phases_mean(fit.branches[1].rates), 2.0, 4 * 2.0 * se);
}

namespace team {

// Two robots made from one template, RxWork, each about its own Done; `rivals`: each knows the
// other's instance (as team_scope finds them), so contests are looked for.
TeamScope workers(bool rivals) {
  TeamScope s;
  s.robots = {"R1", "R2"};
  s.predicates = {"R1Done", "R2Done"};
  s.owner = {0, 1};
  for (int r = 0; r < 2; ++r) {
    ActionScope a;
    a.robot = s.robots[r];
    a.name = a.robot + "Work";
    a.model = "RxWork";
    a.variables = {static_cast<std::uint32_t>(r)};
    a.desired = {{a.robot + "Done", true}};
    if (rivals) a.rivals = {s.robots[1 - r] + "Work"};
    s.actions.push_back(a);
  }
  return s;
}

}  // namespace team

// Two instances of one template with the same rate are pooled (the likelihood-ratio test does
// not reject); with rates 1 and 3 they are kept apart.
TEST(TeamIdentification, TemplateInstancesArePooledUnlessTheTestRejects) {
  for (const double second : {1.0, 3.0}) {
    const TeamScope s = team::workers(false);
    TeamRecord record;
    record.robots = s.robots;
    record.predicates = s.predicates;
    std::mt19937_64 rng(11);
    std::exponential_distribution<double> one(1.0), other(second);
    for (int e = 0; e < 300; ++e) {
      const double t1 = one(rng), t2 = other(rng);
      RecordedEpisode ep;
      ep.initial = {false, false};
      ep.steps = {{0, {}, {"R1Work", "R2Work"}, {true, true}}};
      for (const auto& [t, p] :
           t1 < t2 ? std::vector<std::pair<double, std::uint32_t>>{{t1, 0}, {t2, 1}}
                   : std::vector<std::pair<double, std::uint32_t>>{{t2, 1}, {t1, 0}})
        ep.steps.push_back({t, {p}, {"R1Work", "R2Work"}, {false, false}});
      ep.end = std::max(t1, t2);
      record.episodes.push_back(ep);
    }
    IdentificationOptions o;
    o.phases = false;
    const Identification id = identify_team(s, record, o);
    ASSERT_EQ(id.pooling.size(), 1u);
    EXPECT_EQ(id.pooling[0].pooled, second == 1.0) << id.pooling[0].p_value;
    EXPECT_EQ(id.pooling[0].degrees, 1u);
    if (second == 1.0) EXPECT_DOUBLE_EQ(id.actions[0].events[0].rate, id.actions[1].events[0].rate);
  }
}

namespace team {

// Two robots made from one template (RxWork: the robot's Done set), each working once per
// episode: R1 from the start, R2 from an exponential time later. Each finishes at rate `alone`
// while the other does not work, at `contested` while it does (two robots in each other's way).
TeamRecord contest_record(double alone, double contested, int episodes, std::uint64_t seed) {
  TeamRecord record;
  record.robots = {"R1", "R2"};
  record.predicates = {"R1Done", "R2Done"};
  std::mt19937_64 rng(seed);
  std::exponential_distribution<double> unit(1.0);
  for (int e = 0; e < episodes; ++e) {
    RecordedEpisode ep;
    ep.initial = {false, false};
    std::vector<std::string> actions = {"R1Work", ""};
    ep.steps = {{0, {}, actions, {true, false}}};
    double t = 0, start = unit(rng);
    std::vector<bool> working = {true, false}, done = {false, false};
    while (!done[0] || !done[1]) {
      const bool both = working[0] && working[1];
      std::vector<double> rate(2, 0);
      for (int r = 0; r < 2; ++r) rate[r] = working[r] ? (both ? contested : alone) : 0;
      const double total = rate[0] + rate[1];
      const double next = total > 0 ? t + unit(rng) / total : start;
      if (!working[1] && !done[1] && start <= next) {
        t = start;
        working[1] = true;
        actions[1] = "R2Work";
        ep.steps.push_back({t, {}, actions, {false, true}});
        continue;
      }
      t = next;
      const std::size_t r = std::uniform_real_distribution<double>(0, total)(rng) < rate[0] ? 0 : 1;
      working[r] = false;
      done[r] = true;
      actions[r] = "";
      ep.steps.push_back({t, {static_cast<std::uint32_t>(r)}, actions, {false, false}});
    }
    ep.end = t;
    record.episodes.push_back(ep);
  }
  return record;
}

// The rate of the action's Done event from the state where it is (not) contested.
const IdentifiedEvent& done_event(const IdentifiedAction& a, bool contested) {
  for (const IdentifiedEvent& e : a.events)
    if (a.states[e.from] == std::vector<bool>{false, contested}) return e;
  throw std::logic_error("no event");
}

}  // namespace team

// A template whose instances finish at rate 1 alone and 0.25 while the other works too: the test
// rejects equal rates, each action's states say whether the rival works, and both rates are
// recovered within four standard errors (rate/√count). With the same rate both ways, the states
// stay as they were. The written model waits for the rival (`alone:` / `contested:`).
TEST(TeamIdentification, RatesThatDependOnARivalRunningTheSameTemplateAreSplit) {
  IdentificationOptions o;
  o.phases = false;
  const Identification split =
      identify_team(team::workers(true), team::contest_record(1.0, 0.25, 800, 21), o);
  ASSERT_EQ(split.contests.size(), 1u);
  EXPECT_EQ(split.contests[0].model, "RxWork");
  EXPECT_TRUE(split.contests[0].contested) << split.contests[0].p_value;
  for (const IdentifiedAction& a : split.actions) {
    ASSERT_TRUE(a.contested) << a.name;
    EXPECT_EQ(a.variables.back(), a.name + ".contested");
    for (const auto& [contested, rate] : {std::pair{false, 1.0}, std::pair{true, 0.25}}) {
      const IdentifiedEvent& e = team::done_event(a, contested);
      EXPECT_NEAR(e.rate, rate, 4 * rate / std::sqrt(static_cast<double>(e.count)))
          << a.name << (contested ? " contested" : " alone") << ", " << e.count << " events";
    }
  }
  const std::vector<Model> models = identified_action_models(split);
  ASSERT_EQ(models.size(), 2u);
  std::set<std::pair<bool, std::string>> waits;
  for (const auto& [t, c] : models[0].contest)
    for (const std::string& r : c.rivals) waits.insert({c.alone, r});
  EXPECT_EQ(waits, (std::set<std::pair<bool, std::string>>{{true, "R2Work"}, {false, "R2Work"}}));

  const Identification same =
      identify_team(team::workers(true), team::contest_record(1.0, 1.0, 800, 22), o);
  ASSERT_EQ(same.contests.size(), 1u);
  EXPECT_FALSE(same.contests[0].contested) << same.contests[0].p_value;
  for (const IdentifiedAction& a : same.actions) {
    EXPECT_FALSE(a.contested);
    EXPECT_EQ(a.variables, std::vector<std::string>{a.robot + "Done"});
  }
  EXPECT_TRUE(identified_action_models(same)[0].contest.empty());
}

namespace team {

// A kicker and a receiver: R1 carries the ball (R1Carry) from the start and stops to pass
// (R1Stop) an exponential time (mean 1 s) later; the receiver waits (R2Wait, about R1Held too, as a
// catch is about who holds the ball) and loses sight (R2Lost) at `carrying` while R1 carries,
// at `stopped` once it stops. Episodes end when R2 loses sight or at 5 s.
TeamScope kicker_and_receiver() {
  TeamScope s;
  s.robots = {"R1", "R2"};
  s.predicates = {"R1Held", "R2Lost"};
  s.owner = {0, 1};
  for (const char* name : {"R1Carry", "R1Stop"}) {
    ActionScope a;
    a.robot = "R1";
    a.name = a.model = name;
    a.variables = {0};
    s.actions.push_back(a);
  }
  ActionScope wait;
  wait.robot = "R2";
  wait.name = wait.model = "R2Wait";
  wait.variables = {0, 1};
  s.actions.push_back(wait);
  return s;
}

TeamRecord receiver_record(double carrying, double stopped, int episodes, std::uint64_t seed) {
  TeamRecord record;
  record.robots = {"R1", "R2"};
  record.predicates = {"R1Held", "R2Lost"};
  std::mt19937_64 rng(seed);
  std::exponential_distribution<double> unit(1.0);
  for (int e = 0; e < episodes; ++e) {
    RecordedEpisode ep;
    ep.initial = {true, false};
    ep.steps = {{0, {}, {"R1Carry", "R2Wait"}, {true, true}}};
    const double stop = unit(rng);
    double lost = unit(rng) / carrying;
    if (lost > stop) lost = stop + unit(rng) / stopped;
    if (stop < std::min(lost, 5.0))
      ep.steps.push_back({stop, {}, {"R1Stop", "R2Wait"}, {true, false}});
    if (lost < 5.0)
      ep.steps.push_back({lost, {1}, {stop < lost ? "R1Stop" : "R1Carry", ""}, {false, false}});
    ep.end = std::min(lost, 5.0);
    record.episodes.push_back(ep);
  }
  return record;
}

// The rate of R2Wait's loss of sight from the state where R1Carry runs (or does not).
double lost_rate(const IdentifiedAction& a, bool with) {
  for (const IdentifiedEvent& e : a.events)
    if (a.states[e.from] == std::vector<bool>{true, false, with}) return e.rate;
  throw std::logic_error("no event");
}

}  // namespace team

// The receiver loses sight at rate 1 while the kicker carries the ball away and at 0.1 once it
// stops: the test finds the kicker's action, R2Wait's states say whether R1Carry runs, both rates
// are recovered within four standard errors, and the written model waits for it (`alone:` /
// `contested:` naming R1Carry). With the same rate both ways, nothing is adopted. R1's actions
// are about no predicate of R2's: nothing is tried for them.
TEST(TeamIdentification, RatesThatDependOnATeammatesActionAreSplitByIt) {
  IdentificationOptions o;
  o.phases = false;
  const Identification split =
      identify_team(team::kicker_and_receiver(), team::receiver_record(1.0, 0.1, 600, 31), o);
  ASSERT_EQ(split.companions.size(), 1u);
  const CompanionTest& t = split.companions[0];
  EXPECT_EQ(t.action, "R2Wait");
  EXPECT_EQ(t.tried, 2u);
  EXPECT_TRUE(t.adopted) << t.p_value;
  const IdentifiedAction& wait = split.actions[2];
  ASSERT_TRUE(wait.companion);
  const bool carry = t.companion == "R1Carry";
  EXPECT_EQ(wait.variables.back(), "R2Wait.with." + t.companion);
  std::size_t with_count = 0, without_count = 0;
  for (const IdentifiedEvent& e : wait.events)
    (wait.states[e.from].back() ? with_count : without_count) += e.count;
  for (const auto& [with, rate] :
       {std::pair{true, carry ? 1.0 : 0.1}, std::pair{false, carry ? 0.1 : 1.0}}) {
    const double n = static_cast<double>(with ? with_count : without_count);
    EXPECT_NEAR(team::lost_rate(wait, with), rate, 4 * rate / std::sqrt(n)) << with;
  }
  const std::vector<Model> models = identified_action_models(split);
  std::set<std::pair<bool, std::string>> waits;
  for (const Model& m : models)
    for (const auto& [transition, c] : m.contest)
      for (const std::string& r : c.rivals) waits.insert({c.alone, r});
  EXPECT_EQ(waits,
            (std::set<std::pair<bool, std::string>>{{true, t.companion}, {false, t.companion}}));

  const Identification same =
      identify_team(team::kicker_and_receiver(), team::receiver_record(0.5, 0.5, 600, 32), o);
  ASSERT_EQ(same.companions.size(), 1u);
  EXPECT_FALSE(same.companions[0].adopted) << same.companions[0].p_value;
  EXPECT_FALSE(same.actions[2].companion);
  EXPECT_EQ(same.actions[2].variables, (std::vector<std::string>{"R1Held", "R2Lost"}));
}

// A teammate's predicate the action is not about (R1Far: the kicker far away) that changes its
// rates: R2Wait loses sight at 1.0 while R1Far holds and at 0.1 otherwise, R1 running one action
// throughout and going far at an exponential time. The test keeps the predicate, R2Wait's states
// hold it (a real predicate, read by the written model's transitions), both rates recovered.
TEST(TeamIdentification, ATeammatesPredicateThatChangesTheRatesJoinsTheState) {
  TeamScope s = team::kicker_and_receiver();
  s.predicates.push_back("R1Far");
  s.owner.push_back(0);
  s.actions.erase(s.actions.begin() + 1);  // R1 only carries
  TeamRecord record;
  record.robots = {"R1", "R2"};
  record.predicates = s.predicates;
  std::mt19937_64 rng(41);
  std::exponential_distribution<double> unit(1.0);
  for (int e = 0; e < 600; ++e) {
    RecordedEpisode ep;
    ep.initial = {true, false, false};
    ep.steps = {{0, {}, {"R1Carry", "R2Wait"}, {true, true}}};
    const double far = unit(rng);
    double lost = unit(rng) / 0.1;
    if (lost > far) lost = far + unit(rng) / 1.0;
    if (far < std::min(lost, 5.0))
      ep.steps.push_back({far, {2}, {"R1Carry", "R2Wait"}, {false, false}});
    if (lost < 5.0) ep.steps.push_back({lost, {1}, {"R1Carry", ""}, {false, false}});
    ep.end = std::min(lost, 5.0);
    record.episodes.push_back(ep);
  }
  IdentificationOptions o;
  o.phases = false;
  const Identification id = identify_team(s, record, o);
  ASSERT_FALSE(id.companions.empty());
  const CompanionTest& t = id.companions[0];
  EXPECT_EQ(t.action, "R2Wait");
  EXPECT_EQ(t.companion, "R1Far");
  EXPECT_TRUE(t.predicate);
  EXPECT_TRUE(t.adopted) << t.p_value;
  const IdentifiedAction& wait = id.actions[1];
  EXPECT_EQ(wait.variables, (std::vector<std::string>{"R1Held", "R2Lost", "R1Far"}));
  EXPECT_FALSE(wait.contested);
  for (const auto& [far, rate] : {std::pair{true, 1.0}, std::pair{false, 0.1}})
    for (const IdentifiedEvent& e : wait.events)
      if (wait.states[e.from] == std::vector<bool>{true, false, far})
        EXPECT_NEAR(e.rate, rate, 4 * rate / std::sqrt(static_cast<double>(e.count))) << far;
  std::size_t reads_far = 0;
  for (const Model& m : identified_action_models(id))
    if (m.name == "R2Wait")
      for (const Place& p : m.net.places()) reads_far += p.id.find("R1Far") != std::string::npos;
  EXPECT_EQ(reads_far, 2u);  // p.R1Far and p.NOT_R1Far
}

// A kept environment model's change (the ball put back: BoxA → BoxB, as a Reset transition
// writes it) with the robot's own change at the same update (R1Tired): the robot's change is a
// zero-time consequence from the state the world made, written as an immediate transition; the
// world's change is nobody's event.
TEST(TeamIdentification, ChangesAtTheWorldsUpdateAreItsConsequences) {
  TeamScope s = team::scope();
  s.environment = {
      {{{0, true}}, {{0, false}, {1, true}}, "reset", 1.0}};  // needs BoxA; sets NOT_BoxA, BoxB
  s.actions[0].handwritten.clear();
  TeamRecord record;
  record.robots = {"R1", "R2"};
  record.predicates = {"BoxA", "BoxB", "R1Tired", "R2Alarm"};
  RecordedEpisode e;
  e.initial = {true, false, false, false};
  e.steps = {team::step(0, {}), team::step(2, {0, 1, 2})};
  e.steps[0].started = {true, true};
  e.end = 3;
  record.episodes = {e};
  const Identification id = identify_team(s, record);
  EXPECT_EQ(id.environmental, 1u);
  const IdentifiedAction& push = id.actions[0];
  EXPECT_TRUE(push.events.empty());
  ASSERT_EQ(push.consequences.size(), 1u);
  const IdentifiedEvent& c = push.consequences[0];
  EXPECT_EQ(push.states[c.from],
            (std::vector<bool>{false, true, false}));  // after the world's change
  EXPECT_EQ(push.states[c.to], (std::vector<bool>{false, true, true}));
  const std::vector<Model> models = identified_action_models(id);
  ASSERT_EQ(models[0].net.transition_count(), 1u);
  EXPECT_TRUE(models[0].net.transition(0).immediate());
  EXPECT_DOUBLE_EQ(models[0].net.transition(0).weight, 1.0);
}

// The ball's five zones and each robot's three are exclusive (a place invariant of the net: one
// token among them in every marking); a robot's SeeBall, which no transition moves a token to or
// from a zone, is in no group.
TEST(TeamIdentification, ExclusivePredicatesAreThePlaceInvariantsOfTheNet) {
  const Scenario s = load_scenario(
      std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml", {"robots=2"});
  const TeamScope scope = team_scope(s, build_scenario(s).expanded);
  std::set<std::set<std::string>> groups;
  for (const auto& g : scope.exclusive) {
    std::set<std::string> names;
    for (std::uint32_t i : g) names.insert(scope.predicates[i]);
    groups.insert(names);
  }
  EXPECT_EQ(groups,
            (std::set<std::set<std::string>>{{"BallOwnGoal", "BallNearOwnGoal", "BallMidField",
                                              "BallNearOppGoal", "BallOppGoal"},
                                             {"R1NearOwnGoal", "R1MidField", "R1NearOppGoal"},
                                             {"R2NearOwnGoal", "R2MidField", "R2NearOppGoal"}}));
}

namespace team {

// The team of scope() with the box in A or in B (one of them), R1's Push at hand-written 0.5/s.
TeamScope push_scope() {
  TeamScope s = scope();
  s.exclusive = {{0, 1}};
  s.actions[0].handwritten[0].rate = 0.5;
  s.actions[0].handwritten[0].transition = "push";
  return s;
}

// R1 pushes the box from a state it starts in; how long it starts there decides what the data
// say.
Identification pushed_after(double stay_in_tired_state, const IdentificationOptions& options = {}) {
  const TeamScope s = push_scope();
  TeamRecord record;
  record.robots = {"R1", "R2"};
  record.predicates = s.predicates;
  // Episode 1: R1 pushes the box after 2 s, rested. Episode 2: R1 starts tired and nothing
  // happens for `stay_in_tired_state` seconds.
  RecordedEpisode pushed;
  pushed.initial = {true, false, false, false};
  pushed.steps = {step(0, {}), step(2, {0, 1})};
  pushed.steps[0].started = {true, true};
  pushed.end = 5;
  RecordedEpisode tired;
  tired.initial = {true, false, true, false};
  tired.steps = {step(0, {})};
  tired.steps[0].started = {true, true};
  tired.end = stay_in_tired_state;
  record.episodes = {pushed};
  if (stay_in_tired_state > 0) record.episodes.push_back(tired);
  return identify_team(s, record, options);
}

}  // namespace team

// Where the runs never showed R1 pushing while tired, its Push does there what it did rested
// (the most similar state seen): the box goes from A to B at the rate seen, 1 push in 2 s. Where
// the box is already in B no push seen can happen and the hand-written one cannot either:
// nothing is kept.
TEST(TeamIdentification, AnUnseenStateTakesTheEventsOfTheMostSimilarStateSeen) {
  const Identification id = team::pushed_after(0);
  const IdentifiedAction& push = id.actions[0];
  ASSERT_EQ(push.events.size(), 1u);
  ASSERT_EQ(push.kept.size(), 1u);
  EXPECT_EQ(push.kept_states, 1u);
  EXPECT_EQ(push.kept_transitions, std::vector<std::string>{"state 1"});
  const IdentifiedEvent& kept = push.kept[0];
  EXPECT_EQ(push.states[kept.from], (std::vector<bool>{true, false, true}));
  EXPECT_EQ(push.states[kept.to], (std::vector<bool>{false, true, true}));
  EXPECT_DOUBLE_EQ(kept.rate, 1 / 2.0);
  // The model has the identified event s1 and the kept one as s2, at their rates.
  const std::vector<Model> models = identified_action_models(id);
  ASSERT_EQ(models[0].net.transition_count(), 2u);
  EXPECT_EQ(models[0].net.transition(1).id, "s2");
  EXPECT_DOUBLE_EQ(models[0].net.transition(1).rate, 1 / 2.0);
  // R2's Watch saw no event and has no hand-written transition: nothing to keep.
  EXPECT_TRUE(id.actions[1].kept.empty());
}

// R1 only ever got tired (rested, box in A), and was tired for 0.1 s: tired with the box in A,
// getting tired cannot happen again, so Push keeps its hand-written transition (A → B at 0.5/s);
// rested with the box in B, it gets tired as it did in A.
TEST(TeamIdentification, WhereNoSeenEventCanHappenTheHandWrittenTransitionsAreKept) {
  const TeamScope s = team::push_scope();
  TeamRecord record;
  record.robots = {"R1", "R2"};
  record.predicates = s.predicates;
  RecordedEpisode e;
  e.initial = {true, false, false, false};
  e.steps = {team::step(0, {}), team::step(2, {2})};
  e.steps[0].started = {true, true};
  e.end = 2.1;
  record.episodes = {e};
  const IdentifiedAction push = identify_team(s, record).actions[0];
  std::map<std::vector<bool>, std::pair<std::vector<bool>, std::string>> kept;
  for (std::size_t k = 0; k < push.kept.size(); ++k)
    kept[push.states[push.kept[k].from]] = {push.states[push.kept[k].to], push.kept_transitions[k]};
  using Way = std::pair<std::vector<bool>, std::string>;
  EXPECT_EQ(kept, (std::map<std::vector<bool>, Way>{
                      {{true, false, true}, {{false, true, true}, "push"}},
                      {{false, true, false}, {{false, true, true}, "state 1"}}}));
}

// The ball's zones are moved by whoever holds the ball: every hand-written transition of a robot
// that sets a zone needs its RxHasBall, so the scope says so, and R1's Move2Ball is about both
// robots' HasBall.
TEST(TeamIdentification, TheRobotHoldingTheBallIsTheOneWhoMovesIt) {
  const Scenario s = load_scenario(
      std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml", {"robots=2"});
  const TeamScope scope = team_scope(s, build_scenario(s).expanded);
  auto index = [&](const std::string& name) {
    return static_cast<std::uint32_t>(
        std::find(scope.predicates.begin(), scope.predicates.end(), name) -
        scope.predicates.begin());
  };
  using Values = std::vector<std::pair<std::uint32_t, bool>>;
  ASSERT_EQ(scope.movers.size(), scope.predicates.size());
  EXPECT_EQ(scope.movers[index("BallMidField")],
            (std::vector<Values>{{{index("R1HasBall"), true}}, {{index("R2HasBall"), true}}}));
  EXPECT_TRUE(scope.movers[index("R1HasBall")][1].empty());  // R1's own: no mover
  const auto move = std::find_if(scope.actions.begin(), scope.actions.end(),
                                 [](const ActionScope& a) { return a.name == "R1Move2Ball"; });
  ASSERT_NE(move, scope.actions.end());
  for (const char* held : {"R1HasBall", "R2HasBall"})
    EXPECT_NE(std::find(move->variables.begin(), move->variables.end(), index(held)),
              move->variables.end())
        << held;
}

// The box goes back from B to A, which no hand-written transition does: it is R2's doing, who
// holds it (R2Hold), not R1's, whose action comes first.
TEST(TeamIdentification, AChangeNobodysTransitionExplainsIsTheMoversDoing) {
  TeamScope s;
  s.robots = {"R1", "R2"};
  s.predicates = {"BoxA", "BoxB", "R1Hold", "R2Hold"};
  s.owner = {-1, -1, 0, 1};
  for (int r = 0; r < 2; ++r) {
    ActionScope push;
    push.robot = s.robots[r];
    push.name = push.model = push.robot + "Push";
    push.variables = {0, 1, 2, 3};
    push.handwritten = {{{{0, true}, {2u + r, true}}, {{0, false}, {1, true}}, "s1", 1.0}};
    s.actions.push_back(push);
  }
  s.movers.assign(4, std::vector<std::vector<std::pair<std::uint32_t, bool>>>(2));
  for (std::uint32_t p : {0u, 1u}) s.movers[p] = {{{2, true}}, {{3, true}}};
  TeamRecord record;
  record.robots = s.robots;
  record.predicates = s.predicates;
  RecordedEpisode e;
  e.initial = {false, true, false, true};
  e.steps = {team::step(0, {}, {"R1Push", "R2Push"}), team::step(2, {0, 1}, {"R1Push", "R2Push"})};
  e.steps[0].started = {true, true};
  e.end = 3;
  record.episodes = {e};
  const Identification id = identify_team(s, record);
  EXPECT_TRUE(id.actions[0].events.empty());
  ASSERT_EQ(id.actions[1].events.size(), 1u);
  EXPECT_EQ(id.actions[1].events[0].count, 1u);
}

// A state seen without an event says something once the hand-written rate would most likely have
// fired: 2 s at 0.5/s (P(no push) = e^−1 = 0.37) keeps the transition, 10 s (e^−5 = 0.007) does
// not; with keep_unseen 0 nothing is ever kept.
TEST(TeamIdentification, AStateSeenLongWithoutAnEventKeepsNoHandWrittenTransition) {
  EXPECT_EQ(team::pushed_after(2).actions[0].kept.size(), 1u);
  EXPECT_EQ(team::pushed_after(10).actions[0].kept.size(), 0u);
  IdentificationOptions off;
  off.keep_unseen = 0;
  EXPECT_EQ(team::pushed_after(0, off).actions[0].kept.size(), 0u);
}

}  // namespace
}  // namespace tasknet::analysis
