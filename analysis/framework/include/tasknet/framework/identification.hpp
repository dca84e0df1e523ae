#pragma once
// Model identification (thesis ch. 7, docs/identification.md), for one robot or a team.
//
//   const Scenario s = load_scenario("configs/thesis/pass.yaml");
//   const ScenarioNet net = build_scenario(s);
//   const TeamScope scope = team_scope(s, net.expanded);     // who runs what, and what it reads
//   TeamRecord record = ...;                                 // the robots' traces (runtime)
//   const Identification id = identify_team(scope, record, {});
//   const IdentifiedScenario files = identified_scenario(s, net.expanded, id,
//   "identified-models.yaml");
//
// A record is, per episode, the world updates at which something changed: which predicates
// changed and which action each robot ran from then on. Each change is the doing of one robot's
// running action (its own predicates, or a shared one its hand-written model sets) or of nobody.
// For every (robot, action), estimation (§7.2) turns the record into a Markov chain over the
// values of the predicates that action is about: an event is a state and the changes the action
// made there, its rate the number of times it happened over the time spent in the state while the
// action ran (the maximum-likelihood estimate for exponential stays). Where the stays in a state
// are far more regular than an exponential allows, the state gets a phase-type chain with the
// stays' mean and spread (phase_fit.hpp) and the events share its end. Instances of one template
// share their rates unless a likelihood-ratio test rejects it. The chains are written as action
// models (Fig. 7.2) and the scenario is the original one with them in place of the hand-written
// actions; the environment's changes are part of the actions that ran when they happened, as in
// the thesis, so the environment models keep their places but not their transitions (the robots'
// observation models stay: they are the robots' perception).

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tasknet/framework/phase_fit.hpp"
#include "tasknet/framework/scenario.hpp"

namespace tasknet::analysis {

struct Condition {
  std::string predicate;  // as the world names it (HasBall, R1HasBall)
  bool value = true;      // false for a NOT_ place
};

// An action of the data collection experiment with its running-conditions and desired effects
// (Table 7.1), read from the `p.r.`/`p.e.` places of its action model.
struct CollectionAction {
  std::string name;
  std::vector<Condition> running, desired;
};

// The scenario's `episodes.actions`. Throws InputError when it names none.
std::vector<CollectionAction> collection_actions(const Scenario& scenario);

// The predicates whose values make the identified states of the data collection experiment:
// `episodes.predicates`, or every predicate of the environment models, in both cases with the
// running-conditions of the collection actions added (every transition of an action model reads
// them, Def. 3.3.1 rule 8). Throws InputError naming a predicate the scenario's net does not have.
std::vector<std::string> identification_predicates(const Scenario& scenario,
                                                   const ExpandedNet& expanded);

// ---------------------------------------------------------------------------- the record

// One line of the §7.1 collection record: the predicates true after a world update and the
// action the robot runs from then on (empty: none could run). `selected`: the robot chose it here.
struct CollectedObservation {
  double time = 0;
  std::vector<std::string> true_predicates;
  std::string action;
  bool selected = false;
};

struct CollectedEpisode {
  std::uint64_t episode = 0;
  std::vector<CollectedObservation> observations;  // in time order; the last one is where it ended
};

// A world update at which something changed for the team.
struct RecordedStep {
  double time = 0;
  std::vector<std::uint32_t>
      changed;  // predicates (TeamRecord::predicates) that flipped since the last step
  std::vector<std::string> actions;  // per robot: the action it runs from here on ("" none)
  std::vector<bool> started;         // per robot: it chose its action here
};

struct RecordedEpisode {
  std::uint64_t episode = 0;
  std::vector<bool> initial;        // predicate values at the first step
  std::vector<RecordedStep> steps;  // the first at the episode's start, with nothing changed
  double end = 0;                   // when the episode ended (every stay still open is cut there)
};

struct TeamRecord {
  std::vector<std::string> robots;
  std::vector<std::string> predicates;
  std::vector<RecordedEpisode> episodes;
};

// The §7.1 collection record of one robot as a team record over `predicates`.
TeamRecord collection_record(const std::vector<std::string>& predicates,
                             const std::vector<CollectedEpisode>& episodes,
                             const std::string& robot = "R1");

// ---------------------------------------------------------------------------- what is identified

// A transition of a hand-written action model as conditions on predicates: what it needs and what
// it sets (used to tell which robot's action caused a change).
struct PredicateEffect {
  std::vector<std::pair<std::uint32_t, bool>> needs, sets;
  std::string transition;  // its id in the model
  double rate = 0;         // exponential: its rate; 0 for an immediate one
  // Written with a contest (Contest in model.hpp): it fires only while a rival runs (true) or
  // only while none does (false).
  std::optional<bool> contested;
};

struct ActionScope {
  std::string robot;  // who runs it
  std::string name;   // the action as the robot's trace names it (R2CatchBall)
  std::string model;  // its template (RxCatchBall); the name itself when it is not one
  std::vector<std::uint32_t>
      variables;  // predicates (TeamScope::predicates) its states are made of
  std::vector<Condition> running, desired;
  std::vector<PredicateEffect> handwritten;
  // The same template's actions of the other robots (R2CatchBall and R3CatchBall for
  // R1CatchBall): while one of them runs too, the action is contested (two robots fighting over
  // the ball) and its rates may differ.
  std::vector<std::string> rivals;
};

struct TeamScope {
  std::vector<std::string> robots;
  std::vector<std::string>
      predicates;          // the world's predicates (no communication or observation ones)
  std::vector<int> owner;  // per predicate: the robot it is about (index), or −1: the team's
  std::vector<ActionScope> actions;
  // The transitions of the environment models kept as written (`episodes.environment`): a change
  // one of them explains is the world's own, no action's.
  std::vector<PredicateEffect> environment;
  // One robot running the §7.1 collection: every change of a variable is its running action's.
  bool attribute_all = false;
  // Predicates of which exactly one holds in every reachable marking (the ball's zones, a robot's
  // zones): a place invariant of the net. They bound the states an action can be in.
  std::vector<std::vector<std::uint32_t>> exclusive;
  // Per shared predicate (owner −1), per robot: the robot's own predicate values every
  // hand-written transition of its that sets the predicate needs (RxHasBall for the ball's zones:
  // only the robot holding the ball moves it); empty where none of its transitions sets it. A
  // change of the predicate nobody's transition explains is the robot's whose values hold, and
  // every action about the predicate is also about them (who holds the ball is part of its state).
  std::vector<std::vector<std::vector<std::pair<std::uint32_t, bool>>>> movers;
};

// Every action a robot's plan can run, from the scenario's hand-written models. Its variables are
// the robot's own predicates and those its model names (limited to `episodes.predicates`, when
// the scenario lists them, plus the action's running-conditions and desired effects).
TeamScope team_scope(const Scenario& scenario, const ExpandedNet& expanded);
// The §7.1 collection: one robot, every action over the same predicates; with `scenario`, each
// action's hand-written transitions too (for the comparison with the hand-written models).
TeamScope collection_scope(const std::vector<std::string>& predicates,
                           const std::vector<CollectionAction>& actions,
                           const std::string& robot = "R1", const Scenario* scenario = nullptr);

struct IdentificationOptions {
  bool phases = true;        // fit phase-type chains to stays that are not exponential
  StayFitOptions fit;        // how (phase_fit.hpp)
  double confidence = 0.95;  // of each rate's interval
  double pooling_level =
      0.01;  // template instances are pooled unless the test rejects at this level
  // In a state the runs did not show an action in long enough to tell (no event, and what it
  // would do there would have happened with probability below this in the time seen), the action
  // does what it did in the most similar state seen or, where none of that can happen, what its
  // hand-written model says; 0 turns it off. Team scopes only (they know the exclusive predicates
  // that bound the states).
  double keep_unseen = 0.95;
  // Changes of several robots' running actions at the same world update become one joint event
  // of those actions (false: each robot's share is an event of its own action), where the same
  // joint event was seen at least joint_min_count times.
  bool joint = true;
  std::uint64_t joint_min_count = 2;
  // A template whose instances' rates differ, by a likelihood-ratio test at this level, while
  // another instance runs too (a contest) gets states that say whether one does; 0 turns it off.
  double contest_level = 0.01;
  // An action whose rates differ, by a likelihood-ratio test at this level (divided by the number
  // of candidates tried), with what a teammate whose predicates it is about does or where it is
  // (the receiver's catch while the kicker dribbles away, or once it is back in its own half)
  // gets states that say it: at most two such companions, a teammate's action or predicates;
  // 0 turns it off.
  double companion_level = 0.01;
  // The companion search estimates the team once per candidate: up to this many at once (0: one
  // per hardware thread). The answer does not depend on it.
  unsigned threads = 0;
  // Told what the search is doing (a team's search takes a while); none: quiet.
  std::function<void(const std::string&)> on_progress;
};

// ---------------------------------------------------------------------------- results

struct IdentifiedEvent {
  std::size_t from = 0, to = 0;  // states of the action
  std::uint64_t count = 0;
  double rate = 0;              // count / exposure of `from`
  double lower = 0, upper = 0;  // exact Poisson interval of the rate at the options' confidence
};

// The stays in one state of an action: how long they lasted and the chain fitted to them.
struct IdentifiedStay {
  SojournMoments moments;
  PhaseType fit;  // no branches: exponential (the events' rates); else the stay's duration, the
                  // events sharing its end in the proportions seen
  std::vector<Sojourn> samples;
};

// Fig. 7.5–7.6: after each episode, how often the action was selected, how many state changes it
// saw and how many of them were distinct.
struct CoveragePoint {
  std::size_t episodes = 0;
  std::uint64_t selections = 0, fired = 0, distinct = 0;
};

struct IdentifiedAction {
  std::string robot, name, model;
  std::vector<std::string> variables;  // the predicates its states are made of
  // With a contest (IdentificationOptions::contest_level), the last variable is not a predicate:
  // it holds while one of `rivals` runs too (named "<action>.contested"). With a companion
  // (IdentificationOptions::companion_level) instead, it holds while the teammate's action
  // `rivals[0]` runs (named "<action>.with.<teammate's action>").
  std::vector<std::string> rivals;
  bool contested = false;
  bool companion = false;
  std::vector<Condition> running, desired;  // labels of its places (p.r., p.e.)
  std::vector<std::vector<bool>> states;    // values of the variables
  std::vector<double> exposure;             // simulated seconds in each state while the action ran
  std::vector<IdentifiedStay> stays;        // per state
  std::vector<IdentifiedEvent> events;
  // What the action changed at the very update a kept environment model changed its state, from
  // the state the world made: zero-time consequences (count only), and per state how often the
  // world's change had no consequence.
  std::vector<IdentifiedEvent> consequences;
  std::vector<std::uint64_t> quiet;
  // What the states the runs did not show well enough do (count 0; rate: that of the borrowed
  // event or of the hand-written transition, 0 for an immediate one) and how many states they
  // leave from.
  std::vector<IdentifiedEvent> kept;
  std::vector<std::string> kept_transitions;  // per kept event: its hand-written transition, or
                                              // "state N", the seen state whose event it is
  std::size_t kept_states = 0;
  std::uint64_t selections = 0, fired = 0;
  std::vector<CoveragePoint> coverage;
  std::string pooled;  // the template whose instances share these rates; empty: its own
};

// Changes made by several robots' running actions at the same world update (two robots reaching
// the ball at once): one event over all of them, since the model's events never coincide. Its
// rate is its count over the time every part's action ran in the part's state at once.
struct IdentifiedJointEvent {
  struct Part {
    std::size_t action = 0;        // index in Identification::actions
    std::size_t from = 0, to = 0;  // states of that action (`to`: with every part's changes)
  };
  std::vector<Part> parts;  // in the order of the team's robots
  std::uint64_t count = 0;
  double exposure = 0;
  double rate = 0, lower = 0, upper = 0;
};

// The likelihood-ratio test of one template: do its instances' event rates differ?
struct PoolingTest {
  std::string model;
  std::vector<std::string> instances;
  double statistic = 0;  // G = 2 Σ [c ln(c/e) − (c − e)] over events seen in more than one instance
  std::size_t degrees = 0;
  double p_value = 1;
  bool pooled = false;
};

// The likelihood-ratio test of one template: do its actions' rates differ while another robot
// runs the same template's action (a contest)? Per event seen in a state both alone and contested.
struct ContestTest {
  std::string model;
  double statistic = 0;
  std::size_t degrees = 0;
  double p_value = 1;
  bool contested = false;  // its actions' states say whether a rival runs
};

// The likelihood-ratio test of one action against one teammate's action: do its rates differ
// while the teammate runs it? Per event seen in a state both with and without it.
struct CompanionTest {
  std::string action;      // R2CatchBall
  std::string companion;   // R1Dribble2KickerPosture (or a predicate: R1NearOwnGoal)
  bool predicate = false;  // the companion is a teammate's predicate, not its action
  double statistic = 0;
  std::size_t degrees = 0;
  double p_value = 1;
  std::size_t tried = 0;  // teammates' actions tried for the action (the level is divided by it)
  bool adopted = false;   // the action's states say whether the companion runs
};

struct Identification {
  std::vector<std::string> predicates;
  std::vector<IdentifiedAction> actions;
  std::vector<PoolingTest> pooling;
  std::vector<ContestTest> contests;
  // Per action tried, in the order chosen: every companion kept, then the best one not kept.
  std::vector<CompanionTest> companions;
  std::vector<IdentifiedJointEvent> joint;
  std::size_t episodes = 0;
  double seconds = 0;  // simulated time observed
  std::uint64_t unattributed =
      0;  // updates with a change no running action made (not in any model)
  std::uint64_t environmental = 0;   // updates with a change a kept environment model made
  std::vector<bool> initial;         // the most frequent first state of an episode
  std::size_t initial_episodes = 0;  // how many episodes started there
  IdentificationOptions options;
};

// §7.2 on a team record.
Identification identify_team(const TeamScope& scope, const TeamRecord& record,
                             const IdentificationOptions& options = {});

// §7.2 on the collected episodes of one robot (identify_team on
// collection_scope/collection_record).
Identification identify(const std::vector<std::string>& predicates,
                        const std::vector<CollectionAction>& actions,
                        const std::vector<CollectedEpisode>& episodes,
                        const IdentificationOptions& options = {});

// The predicates a joint event's parts are about, each with its value before and after the event
// (the parts' states agree on the predicates they share).
std::map<std::string, std::pair<bool, bool>> joint_values(const Identification& identification,
                                                          const IdentifiedJointEvent& event);

// One action model per identified action: for every event, a transition s<k> that takes the
// predicates the event changes, marks their negations and reads the others; running-conditions
// are labelled `p.r.`, desired effects `p.e.`. A state with a fitted chain gets a phase chain
// w<k> on its predicates, and its events come after it with the chain's last rate shared in the
// proportions they were seen. Every model passes the thesis rules (read back by the model reader).
std::vector<Model> identified_action_models(const Identification& identification);

// The joint events as one joint model (docs/model-format.md) named `name`: per event a transition
// j<k> at its rate that reads each part's action place and the parts' states and sets what the
// parts changed; none when the identification has no joint event with a rate.
std::optional<Model> identified_joint_model(const Identification& identification,
                                            const std::string& name = "JointEvents");

// ---------------------------------------------------------------------------- against the
// hand-written models

// The hand-written transitions an identified event corresponds to: those of the same action
// enabled in the event's state (as far as the state says) that make the same change up to side
// effects (all of the event's changes are the transition's, or the other way round); their
// summed rate (none: the hand-written model has no such outcome).
struct Counterpart {
  std::vector<std::string> transitions;
  double rate = 0;
};
Counterpart handwritten_counterpart(const ActionScope& scope,
                                    const std::vector<std::string>& predicates,
                                    const IdentifiedAction& action, const IdentifiedEvent& event);

// Where the identified models depart most from the hand-written ones, in words: outcomes the
// hand-written models do not have, and stays whose mean differs most from the hand-written one.
// Largest first (weight: occurrences, or stays × |log of the ratio of the means|).
struct Departure {
  std::string text;
  double weight = 0;
};
std::vector<Departure> departures(const TeamScope& scope, const Identification& identification);

// The files of a scenario that analyses the same tasks with the identified models: a model file
// (the environment models reduced to their places — observation models kept —, the identified
// actions, the hand-written actions nobody ran, the tasks as they are) and a scenario file that
// names it as its only model file, starts in the identification's initial state and otherwise
// keeps the original (robots, variants, measures, communication, episodes).
struct IdentifiedScenario {
  std::string models;
  std::string scenario;
};
IdentifiedScenario identified_scenario(const Scenario& original, const ExpandedNet& expanded,
                                       const Identification& identification,
                                       const std::string& models_file);

}  // namespace tasknet::analysis
