#pragma once
// From models to one GSPN (§5.1): complement (Alg. 5.1.1), extension and active reachability set
// (Alg. 5.1.2, Def. 5.1.2–5.1.3), single net generation (Alg. 5.1.3) with priorities —
// environment immediates at 0, the base tasks at −1, each child one lower — communication action
// insertion (Alg. 5.1.4) and task insertion (Alg. 5.1.5). The result is the one net that both the
// analyser and the robot executor use.

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "tasknet/core/communication.hpp"
#include "tasknet/framework/model.hpp"

namespace tasknet::analysis {

// Alg. 5.1.1. Predicate places get their negation where it is missing; every other place p gets a
// complementary place NOT_p with #NOT_p = 1 − #p. Throws InputError if a non-predicate place
// holds more than one token (the expansion requires safe task models).
Net complement(const Model& model);

// Alg. 5.1.2 + Def. 5.1.3: the reduced markings (non-predicate places, in the order of the
// complemented net's places) the task can reach with predicates switching freely; the first is
// the initial reduced marking.
struct ActiveSet {
  std::vector<PlaceIndex> places;  // the non-predicate places of the complemented net
  std::vector<std::vector<Tokens>> markings;
};
// Alg. 5.1.2. A task with many predicates that it only reads is explored on its own places, each
// transition kept where its predicate arcs ask for a consistent combination (the same set, found
// without visiting every combination); `enumerate` visits every combination always.
ActiveSet active_reachability_set(const Net& complemented_task, std::size_t limit = 200000,
                                  bool enumerate = false);

enum class Role { kEnvironment, kAction, kTask, kCommAction, kCommNetwork };
std::string_view to_string(Role role);

struct Origin {
  Role role = Role::kEnvironment;
  std::string model;     // the model the element comes from
  std::string instance;  // the instance in the expanded hierarchy (its transition-id prefix)
  std::string robot;     // empty for the world
};

struct ExpansionRequest {
  std::vector<Model> models;             // instantiated models (no templates left)
  std::vector<std::string> environment;  // environment models to include; empty: all
  std::vector<std::string> base_tasks;   // each added at priority −1, active from the start
  std::vector<std::string> robots;
  std::set<std::string> true_predicates;  // predicate names true initially; all others false
  CommSettings comm;
  SourceLocation origin;  // where errors about the request point (scenario)
  std::map<std::string, SourceLocation> initial_at;  // where each true predicate is written
};

struct ExpandedNet {
  Net net;
  std::vector<Origin> transition_origin;  // per transition of net
  std::vector<Origin> place_origin;       // per place of net
  std::vector<std::string> robots;
  struct Instance {
    std::string name, model, robot;
    ModelKind kind;
    std::size_t active_markings = 0;  // tasks
    int priority = 0;
    // Tasks inserted by Alg. 5.1.5: the macro place that enables them, their non-predicate places
    // (complements included) and the active markings over those places (the first is 𝔐0).
    std::optional<PlaceIndex> macro;
    std::vector<PlaceIndex> places;
    std::vector<std::vector<Tokens>> active;
  };
  std::vector<Instance> instances;
  // A communication action place hands its token on to its own stages (Alg. 5.1.4): while it
  // runs, the token is in one of these places instead of the macro place.
  std::map<PlaceIndex, std::vector<PlaceIndex>> comm_stages;
  // The Sends with rendezvous semantics: the message waits in `sending` (and its delay stages)
  // until the network delivers it (`delivered`, Sent true) or loses it (`lost`); either way the
  // action goes on in `done`.
  struct RendezvousSend {
    std::string sender, receiver, message;
    PlaceIndex sending = 0, done = 0;
    std::vector<PlaceIndex> stages;  // sending and the delay stages after it, in order
    std::string delivered;           // id of the first delivery transition (for traces)
    std::string lost;                // id of the loss transition; empty if it cannot be lost
  };
  std::vector<RendezvousSend> rendezvous_sends;
  // Every message kind a Send or Recv action of the net names (`Ready2ReceiveBall`).
  std::set<std::string> message_kinds;
};

ExpandedNet expand(const ExpansionRequest& request);

}  // namespace tasknet::analysis
