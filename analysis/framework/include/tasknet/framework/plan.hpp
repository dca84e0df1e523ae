#pragma once
// What one robot executes of a scenario's expanded net (thesis ch. 6; docs/execution.md): the same
// net the analyser solves, with each element given an owner.
//   - the robot's own immediate transitions: those of its tasks and communication actions, and
//     those of team-level tasks (tasks named for no robot, replicated in every robot);
//   - world predicates, owned by the world (simulator), seen as published;
//   - observation predicates (§3.2.1, §4.1: R1CloseToBall, R1R2CloseToBall), owned by the robot's
//     perception filters, which run the exponential transitions of the observation models;
//   - communication predicates (Sent/Got of the robot's links), owned by the comm library;
//   - peer predicates (<robot>Lost<peer>), owned by the robot's liveness monitor: true while no
//     heartbeat of the peer comes over the link (the peer died, froze, or a partition cuts it);
//   - the robot's places: task, action, memory and communication-stage places and the counters
//     that say it is listening. A message in flight is the network's, not the robot's.
// Environment and action-model transitions are the world's, network transitions the comm
// library's. A PlanProgram is immutable; the executor's state is a separate value.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tasknet/framework/expansion.hpp"
#include "tasknet/framework/scenario.hpp"

namespace tasknet::analysis {

// A predicate as two places: X and NOT_X.
struct PredicatePlaces {
  std::string name;
  PlaceIndex positive = 0;
  std::optional<PlaceIndex> negative;
};

struct ActionPlace {
  PlaceIndex place = 0;
  std::string name;                            // the action, e.g. R1Dribble2KickerPosture
  std::vector<PlaceIndex> running_conditions;  // predicate places that must be marked (`r.`)
};

// One direction of a communication link of this robot for one message kind.
struct Link {
  std::string message;  // e.g. Ready2ReceiveBall
  std::string peer;     // the other robot
  // sender: the in-flight counter (hand_over) or the Send's `sending` stage (rendezvous);
  // receiver: the listening counter
  PlaceIndex place = 0;
  PlaceIndex predicate = 0;           // sender: Sent; receiver: Got
  std::optional<PlaceIndex> negated;  // NOT_Sent / NOT_Got
  // A Send with rendezvous semantics: the message waits in one of `stages` (`place` first) until
  // the network says it was delivered or lost; the action then goes on in `done`. The network's
  // transitions that say so, for traces.
  bool rendezvous = false;
  std::vector<PlaceIndex> stages;
  PlaceIndex done = 0;
  std::optional<TransitionIndex> delivered, lost;
};

// The end of a rendezvous Send as its robot sees it: the message leaves its stage for the
// action's output place, and Sent becomes true if it was delivered. False (nothing changed) when
// no message of the link waits.
bool end_rendezvous(Marking& marking, const Link& link, bool delivered);

// A peer's reachability as this robot sees it: the predicate <robot>Lost<peer>.
struct PeerPredicate {
  std::string peer;
  PredicatePlaces places;
};

class PlanProgram {
 public:
  PlanProgram() = default;
  // Throws InputError naming the scenario when `robot` is not one of its robots. A scenario
  // without robots has one, called R1.
  static PlanProgram build(const Scenario& scenario, const ExpandedNet& expanded,
                           const std::string& robot);
  // The same over a net shared with the team's other programs (a copy of the net each is
  // gigabytes for sixty robots).
  static PlanProgram build(const Scenario& scenario, std::shared_ptr<const ExpandedNet> expanded,
                           const std::string& robot);

  const ExpandedNet& expanded() const { return *expanded_; }
  const Net& net() const { return expanded_->net; }
  const std::string& robot() const { return robot_; }
  const std::vector<std::string>& team() const { return team_; }

  // Own immediate transitions, highest priority first (index order within a level).
  const std::vector<TransitionIndex>& transitions() const { return transitions_; }
  bool owns(TransitionIndex t) const { return owned_[t]; }
  const std::vector<PredicatePlaces>& world_predicates() const { return world_predicates_; }
  const std::vector<PredicatePlaces>& observation_predicates() const {
    return observation_predicates_;
  }
  // Exponential transitions of this robot's observation models (its perception filters).
  const std::vector<TransitionIndex>& perception_transitions() const { return perception_; }
  const std::vector<ActionPlace>& actions() const { return actions_; }
  const std::vector<Link>& sends() const { return sends_; }
  const std::vector<Link>& receives() const { return receives_; }
  // The <robot>Lost<peer> predicates of this robot that the net reads.
  const std::vector<PeerPredicate>& peers() const { return peers_; }
  // The places whose tokens are the robot's plan state (sorted).
  const std::vector<PlaceIndex>& robot_places() const { return robot_places_; }
  // The message kinds the robot sends or receives.
  std::vector<std::string> messages() const;
  // The predicates only this robot knows: its observations, the Sent/Got of its communication
  // actions and its peers' reachability. The world learns them from the robot (ActionCommand)
  // to score measures that read them.
  std::vector<PredicatePlaces> owned_predicates() const;

 private:
  using PredicatesByName = std::map<std::string, const PredicatePlaces*>;
  // The stages of build(), in order; `single`: a one-robot team, whose untagged names are its.
  void own_transitions(bool single);
  std::set<PlaceIndex> find_links(const PredicatesByName& predicates);  // returns their places
  std::set<PlaceIndex> find_perception(const PredicatesByName& predicates);
  std::set<PlaceIndex> find_peers(const std::vector<PredicatePlaces>& predicates);  // every robot's
  void sort_predicates(const std::vector<PredicatePlaces>& predicates,
                       const std::set<PlaceIndex>& comm, const std::set<PlaceIndex>& observed);
  void find_actions(const Scenario& scenario, const PredicatesByName& predicates, bool single);
  void collect_robot_places();

  std::shared_ptr<const ExpandedNet> expanded_;
  std::string robot_;
  std::vector<std::string> team_;
  std::vector<TransitionIndex> transitions_;
  std::vector<bool> owned_;
  std::vector<PredicatePlaces> world_predicates_, observation_predicates_;
  std::vector<TransitionIndex> perception_;
  std::vector<ActionPlace> actions_;
  std::vector<Link> sends_, receives_;
  std::vector<PeerPredicate> peers_;
  std::vector<PlaceIndex> robot_places_;
};

// The robot whose liveness monitor owns the predicate `name` (<robot>Lost<peer>, two robots of
// `team`) and the peer, or nothing.
std::optional<std::pair<std::string, std::string>> peer_predicate(
    const std::string& name, const std::vector<std::string>& team);

// Predicates of a net by name (positive and negative place), in place order.
std::vector<PredicatePlaces> predicates_of(const Net& net);

// The robot an element name belongs to: the longest robot tag it starts with (not followed by a
// digit), or `inherited`.
std::string robot_of_name(const std::string& name, const std::vector<std::string>& robots,
                          const std::string& inherited = {});

}  // namespace tasknet::analysis
