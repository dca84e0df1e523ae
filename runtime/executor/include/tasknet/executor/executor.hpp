#pragma once
// The plan executor of one robot (thesis ch. 6): on every predicate change it fires its enabled
// immediate transitions — highest priority first, weighted choice within a level, exactly the
// analyser's GSPN rule restricted to the robot's own transitions — until none is enabled. Every
// marked action place is an active action; an active action whose running-conditions hold is
// commanded. Perception filters run the robot's observation models in simulated time.
//
// The executor does no I/O: a send or a change of listening is returned as an effect, and the
// robot process hands it to the comm library; observers (traces, logs) see every step.
//
//   const analysis::Scenario s = analysis::load_scenario("configs/thesis/pass.yaml");
//   const analysis::ScenarioNet sn = analysis::build_scenario(s);
//   const analysis::PlanProgram program = analysis::PlanProgram::build(s, sn.expanded, "R2");
//   Executor executor(program, /*seed=*/1);
//   executor.set_world(0.0, {{"R2SeeBall", true}});
//   const Effects effects = executor.settle(0.0);  // fired transitions, messages to send
//   for (const std::string& a : executor.commanded_actions()) ...;  // what the robot now does

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "tasknet/framework/plan.hpp"

namespace tasknet::runtime {

using analysis::ActionPlace;
using analysis::Link;
using analysis::Marking;
using analysis::PlaceIndex;
using analysis::PlanProgram;
using analysis::PredicatePlaces;
using analysis::TransitionIndex;

struct PredicateChange {
  std::string name;
  bool value = false;
  enum class Source { kWorld, kObservation, kComm, kLiveness } source = Source::kWorld;
};

struct Effects {
  std::vector<TransitionIndex> fired;  // in firing order
  // Send_<msg> handed one message to the network; with a rendezvous the message waits in the
  // Send until end_send()
  std::vector<const Link*> sends;
  std::vector<std::pair<const Link*, bool>> listening;  // Recv_<msg> started (true) or stopped
  bool changed() const { return !fired.empty(); }
};

class ExecutorObserver {
 public:
  virtual ~ExecutorObserver() = default;
  virtual void on_predicates(double /*time*/, const std::vector<PredicateChange>& /*changes*/) {}
  virtual void on_fired(double /*time*/, TransitionIndex /*t*/) {}
  virtual void on_settled(double /*time*/, const Effects& /*effects*/) {}
  virtual void on_actions(double /*time*/, const std::vector<std::string>& /*active*/,
                          const std::vector<std::string>& /*commanded*/) {}
};

// Counters kept by the executor: firings per transition and simulated time per active action.
struct ExecutorCounters {
  std::vector<std::uint64_t> fired;  // per net transition (only the robot's are non-zero)
  std::vector<double> action_time;   // per PlanProgram::actions() entry
  std::uint64_t settles = 0;
};

class Executor {
 public:
  // The program must outlive the executor. `seed` seeds the weighted choices and the filters.
  Executor(const PlanProgram& program, std::uint64_t seed);

  void add_observer(ExecutorObserver* observer) { observers_.push_back(observer); }

  // Back to the initial marking (a new episode); counters are kept.
  void reset(double time);

  // Sets world predicates (others unchanged). Names not in the plan are ignored; returns the
  // changes that touched the marking.
  std::vector<PredicateChange> set_world(double time,
                                         const std::vector<std::pair<std::string, bool>>& values);
  // A message of `link` (a receive link) arrived while listening: Got becomes true.
  void deliver(double time, const Link& link);
  // The network's outcome for the oldest message waiting in the rendezvous Send `link`: it was
  // delivered (Sent becomes true) or lost; either way the Send's action goes on. Observers see
  // the network transition that says so. Returns false when no message of `link` waits.
  bool end_send(double time, const Link& link, bool delivered);
  // The liveness monitor's view of `peer`: <robot>Lost<peer> becomes `lost` (a predicate the
  // plan does not read is ignored). Returns whether the marking changed.
  bool set_peer(double time, const std::string& peer, bool lost);

  // Perception filters: fires the observation events due up to `time` (world predicates as last
  // set), then draws the next one. Returns the changes.
  std::vector<PredicateChange> advance_perception(double time);
  std::optional<double> next_perception_event() const { return next_filter_time_; }

  // Fires own transitions until none is enabled.
  Effects settle(double time);

  std::vector<std::string> active_actions() const;
  std::vector<std::string> commanded_actions() const;
  // Place ids of the marked action places (unique even when two tasks run the same action).
  std::vector<std::string> active_action_places() const;
  // The robot's own predicates that hold (PlanProgram::owned_predicates), by name.
  std::vector<std::string> held_predicates() const;

  const Marking& marking() const { return marking_; }
  const ExecutorCounters& counters() const { return counters_; }
  const PlanProgram& program() const { return program_; }
  double time() const { return time_; }

  // Sets any place (tests and harnesses that play the world); no observers are told.
  void set_tokens(PlaceIndex p, analysis::Tokens tokens) { marking_[p] = tokens; }

 private:
  bool set_predicate(const PredicatePlaces& p, bool value);
  void account_time(double time);
  void draw_filter_event();
  void notify_actions();

  const PlanProgram& program_;
  std::vector<analysis::PredicatePlaces> owned_;  // program_.owned_predicates(), once
  Marking marking_;
  std::mt19937_64 rng_;
  double time_ = 0;
  std::optional<double> next_filter_time_;
  std::optional<TransitionIndex> next_filter_transition_;
  ExecutorCounters counters_;
  // Per program_.sends() entry: the messages of a rendezvous Send already handed to the network
  // (they wait in its stages until end_send()).
  std::vector<analysis::Tokens> waiting_;
  std::vector<std::string> last_active_, last_commanded_;
  std::vector<ExecutorObserver*> observers_;
};

}  // namespace tasknet::runtime
