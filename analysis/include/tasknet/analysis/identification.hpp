#pragma once
// Model identification (thesis ch. 7). The data collection experiment (§7.1) runs one action at a
// time, chosen among those whose running-conditions hold; its record is, per episode, the world's
// predicates and the action running at every change. Estimation (§7.2) turns that record into one
// Markov chain per action over the values of the identification predicates: an event is a pair of
// states, its rate the number of times it happened divided by the time spent in its first state
// while the action ran. The chain is written as an action model with one exponential transition
// per event (Fig. 7.2), so that the analysis runs on identified models instead of hand-written
// ones. Changes the environment makes while an action runs are part of that action's model — the
// thesis's method cannot tell them apart — so the identified scenario keeps the environment
// models' predicates but not their transitions.

#include <cstdint>
#include <string>
#include <vector>

#include "tasknet/analysis/scenario.hpp"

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

// The predicates whose values make the identified states: `episodes.predicates`, or every
// predicate of the environment models, in both cases with the running-conditions of the
// collection actions added (every transition of an action model reads them, Def. 3.3.1 rule 8).
// Throws InputError naming a predicate the scenario's net does not have.
std::vector<std::string> identification_predicates(const Scenario& scenario, const ExpandedNet& expanded);

// One line of the collection record: the predicates true after a world update and the action the
// robot runs from then on (empty: none could run). `selected`: the robot chose an action here.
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

struct IdentifiedEvent {
  std::size_t from = 0, to = 0;  // states of the action
  std::uint64_t count = 0;
  double rate = 0;  // count / exposure of `from`
};

// Fig. 7.5–7.6: after each episode, how often the action was selected, how many state changes it
// saw and how many of them were distinct.
struct CoveragePoint {
  std::size_t episodes = 0;
  std::uint64_t selections = 0, fired = 0, distinct = 0;
};

struct IdentifiedAction {
  std::string name;
  std::vector<std::vector<bool>> states;  // values of the identification predicates
  std::vector<double> exposure;           // simulated seconds in each state while the action ran
  std::vector<IdentifiedEvent> events;
  std::uint64_t selections = 0, fired = 0;
  std::vector<CoveragePoint> coverage;
};

struct Identification {
  std::vector<std::string> predicates;
  std::vector<IdentifiedAction> actions;
  std::size_t episodes = 0;
  double seconds = 0;                // simulated time observed
  std::uint64_t unattributed = 0;    // state changes while no action ran (not in any model)
  std::vector<bool> initial;         // the most frequent first state of an episode
  std::size_t initial_episodes = 0;  // how many episodes started there
};

// §7.2 on the collected episodes.
Identification identify(const std::vector<std::string>& predicates, const std::vector<CollectionAction>& actions,
                        const std::vector<CollectedEpisode>& episodes);

// One action model per identified action: for every event, a transition s<k> with the event's rate
// that takes the predicates the event changes, marks their negations and reads the others;
// running-conditions are labelled `p.r.`, desired effects `p.e.`. Every model passes the thesis
// rules (read back through the model reader).
std::vector<Model> identified_action_models(const Identification& identification,
                                            const std::vector<CollectionAction>& actions);

// The files of a scenario that analyses the same tasks with the identified models: a model file
// (the environment models reduced to their places, the identified actions, the tasks as they are)
// and a scenario file that names it as its only model file, starts in the identification's
// initial state and otherwise keeps the original (variants, measures, episodes).
struct IdentifiedScenario {
  std::string models;
  std::string scenario;
};
IdentifiedScenario identified_scenario(const Scenario& original, const Identification& identification,
                                       const std::vector<CollectionAction>& actions, const std::string& models_file);

}  // namespace tasknet::analysis
