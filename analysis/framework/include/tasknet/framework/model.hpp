#pragma once
// The thesis model kinds (ch. 3): environment models (Def. 3.2.1), action models (Def. 3.3.1) and
// task plans (Def. 3.4.1 / 3.5.1), read from model files and checked against their rules.
// Communication actions (§4.3) have a fixed structure and are generated, not written. A joint
// model (not in the thesis) holds events that change several robots' predicates at once, each
// while a named action of its robot runs: what identification finds where robots act in the
// same instant (docs/model-format.md).

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tasknet/analysis/net.hpp"
#include "tasknet/framework/phase_fit.hpp"

namespace tasknet::analysis {

enum class ModelKind { kEnvironment, kAction, kTask, kJoint };
std::string_view to_string(ModelKind kind);

// A phase chain of an action model (docs/model-format.md): a delay made of stages that fire in
// order, each after an exponential time, while the action runs and every place of `conditions`
// is marked. A transition `after` the chain can fire only once every stage has — an immediate
// one at once (a choice among the chain's outcomes), an exponential one after its own time —
// and firing it starts the chain again. When a condition fails or the action stops, the chain
// goes back to its start. With several branches, one is chosen (by weight) when the chain starts.
// k stages of equal rates are an Erlang-k duration: the way to model actions that take a nearly
// fixed time; two branches model stays that fall into two groups (caught at once, or after a
// retry).
// What a transition or a phase chain of an action model waits for besides its places: the
// actions of other robots it competes with (docs/model-format.md). `alone`: it runs only while
// none of `rivals` runs; otherwise only while at least one does (two robots catching the ball at
// once get in each other's way). Identification writes it for the instances of one template.
struct Contest {
  std::vector<std::string> rivals;  // action models (instances: R2CatchBall)
  bool alone = true;
  SourceLocation origin;
};

struct PhaseChain {
  std::string name;
  std::vector<PhaseBranch> branches;   // weight and stage rates, in order
  std::vector<PlaceIndex> conditions;  // predicate places of the model's net
  std::optional<Contest> contest;      // the stages also wait for it
  SourceLocation origin;
};

struct Model {
  std::string name;  // may be a template: "RxCatchBall", "RxSend!Rx._Msg"
  ModelKind kind = ModelKind::kEnvironment;
  Net net;
  std::string description;
  SourceLocation origin;
  std::vector<PhaseChain> phases;  // action models only
  // An identified action model (docs/identification.md) also holds what happened while the action
  // ran with a running-condition false (the robot waiting, the world going on): its transitions
  // read every running-condition or its negation, instead of the condition itself (rule 8).
  bool identified = false;
  std::map<TransitionIndex, std::size_t> after;  // transition of `net` → its chain in `phases`
  std::map<TransitionIndex, Contest> contest;    // action models: `alone:` / `contested:`
};

// A model file holds one model (name, kind, places, transitions) or a list under `models:`
// (format tasknet-models/1, docs/model-format.md). Models are checked (check_model_rules).
std::vector<Model> read_model_file(const std::string& path);
std::vector<Model> read_model_text(const std::string& text, const std::string& file);

// The models as a model file (read back by read_model_file); `header` becomes its comment.
std::string write_model_file(const std::vector<Model>& models, const std::string& header = {});

// Throws InputError naming the rule, the model and the offending place or transition.
void check_model_rules(const Model& model);

// Whether the name or a place label uses template tags (Alg. 4.2.1).
bool is_template(const Model& model);

// Alg. 4.2.1: the models a template generates for robots (R1..Rn). An ordinary model is returned
// unchanged; a template named with "Rx" gives one model per robot, an extended template ("Rx" and
// "!Rx") one per ordered pair of distinct robots.
std::vector<Model> instantiate(const Model& model, const std::vector<std::string>& robots);

}  // namespace tasknet::analysis
