// The identified action models (Fig. 7.2, with phase chains for regular stays) and the scenario
// that uses them (docs/identification.md).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "tasknet/core/text.hpp"
#include "tasknet/framework/identification.hpp"
#include "tasknet/framework/plan.hpp"

namespace tasknet::analysis {
namespace {

bool has_condition(const std::vector<Condition>& conditions, const std::string& predicate,
                   bool value) {
  return std::any_of(conditions.begin(), conditions.end(), [&](const Condition& c) {
    return c.predicate == predicate && c.value == value;
  });
}

// The place label of predicate `name` at `value` in the model of `action`.
std::string predicate_label(const IdentifiedAction& action, const std::string& name, bool value) {
  const std::string core = value ? name : "NOT_" + name;
  if (has_condition(action.running, name, value)) return "p.r." + core;
  if (has_condition(action.desired, name, value)) return "p.e." + core;
  return "p." + core;
}

std::string quoted(const std::string& s) {
  return "\"" + s + "\"";
}

std::string list(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + quoted(items[i]);
  return out + "]";
}

std::string number_list(const std::vector<double>& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + format_double(values[i]);
  return out + "]";
}

std::uint64_t completed_events(const IdentifiedAction& a, std::size_t state) {
  std::uint64_t n = 0;
  for (const IdentifiedEvent& e : a.events) n += e.from == state ? e.count : 0;
  return n;
}

// Whether the world's changes into `state` were always followed by a consequence of the action
// (then it is an immediate transition; a state that sometimes had none is left as it is).
bool always_followed(const IdentifiedAction& a, std::size_t state) {
  return state >= a.quiet.size() || a.quiet[state] == 0;
}

// An action without desired effects (StandBy) that saw changes: Def. 3.3.1 rule 5 wants an
// effect, so what its events set is labelled as one (labels do not change how a net runs).
IdentifiedAction with_effects(IdentifiedAction action) {
  if (!action.desired.empty()) return action;
  for (const IdentifiedEvent& e : action.events) {
    if (!(e.rate > 0)) continue;
    for (std::size_t i = 0; i < action.variables.size(); ++i)
      if (action.states[e.from][i] != action.states[e.to][i] &&
          !has_condition(action.desired, action.variables[i], action.states[e.to][i]) &&
          !has_condition(action.running, action.variables[i], action.states[e.to][i]))
        action.desired.push_back({action.variables[i], action.states[e.to][i]});
  }
  return action;
}

// The variables that are predicates (a contested action's last one says whether a rival runs).
std::size_t predicate_count(const IdentifiedAction& a) {
  return a.variables.size() - (a.contested ? 1 : 0);
}

// In a contested action's state, what a transition or chain from it waits for.
std::string contest_keys(const IdentifiedAction& a, std::size_t state) {
  if (!a.contested) return {};
  return std::string(a.states[state].back() ? ", contested: " : ", alone: ") + list(a.rivals);
}

// The description of an action's identified model: what it was identified from.
std::string action_description(const IdentifiedAction& action) {
  std::size_t chains = 0;
  for (const IdentifiedStay& s : action.stays) chains += !s.fit.branches.empty();
  return "identified (§7.2): " + std::to_string(action.events.size()) + " events over " +
         std::to_string(action.states.size()) + " states, " + std::to_string(action.fired) +
         " changes in " + std::to_string(action.selections) + " selections" +
         (chains ? ", " + std::to_string(chains) + " phase-type stays" : std::string()) +
         (action.kept_states
              ? ", " + std::to_string(action.kept_states) +
                    " states the runs did not show do what the most similar state seen "
                    "did, or what the hand-written model says"
              : std::string()) +
         (action.pooled.empty() ? std::string()
                                : ", rates pooled over the instances of " + action.pooled);
}

// The places line: both places of each predicate, then the desired effects outside them.
void write_places(std::ostringstream& text, const IdentifiedAction& action,
                  std::size_t predicates) {
  text << "    places: {";
  bool first = true;
  auto place = [&](const std::string& label) {
    text << (first ? "" : ", ") << quoted(label) << ": 0";
    first = false;
  };
  for (std::size_t i = 0; i < predicates; ++i) {
    place(predicate_label(action, action.variables[i], true));
    place(predicate_label(action, action.variables[i], false));
  }
  // A desired effect outside the variables still names what the action is for.
  for (const Condition& c : action.desired)
    if (std::find(action.variables.begin(), action.variables.end(), c.predicate) ==
        action.variables.end())
      place("p.e." + std::string(c.value ? "" : "NOT_") + c.predicate);
  text << "}\n";
}

// An event seen only from states observed for no time at all has no rate to estimate.
bool usable(const IdentifiedEvent& e) {
  return e.rate > 0;
}

// The places that are marked in state `s` of the action.
std::vector<std::string> state_places(const IdentifiedAction& action, std::size_t predicates,
                                      std::size_t s) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < predicates; ++i)
    out.push_back(predicate_label(action, action.variables[i], action.states[s][i]));
  return out;
}

// The phase chains of the regular stays that completed events; returns the chain of each such
// state.
std::map<std::size_t, std::string> write_phases(std::ostringstream& text,
                                                const IdentifiedAction& action,
                                                std::size_t predicates) {
  std::map<std::size_t, std::string> chain_of;
  for (std::size_t s = 0; s < action.stays.size(); ++s) {
    const PhaseType& fit = action.stays[s].fit;
    if (fit.branches.empty() || completed_events(action, s) == 0) continue;
    if (chain_of.empty()) text << "    phases:\n";
    chain_of[s] = "w" + std::to_string(s + 1);
    text << "      " << chain_of[s] << ": {";
    if (fit.branches.size() == 1) {
      text << "rates: " << number_list(fit.branches[0].rates);
    } else {
      text << "branches: [";
      for (std::size_t b = 0; b < fit.branches.size(); ++b)
        text << (b ? ", " : "") << "{weight: " << format_double(fit.branches[b].weight)
             << ", rates: " << number_list(fit.branches[b].rates) << "}";
      text << "]";
    }
    text << ", while: " << list(state_places(action, predicates, s)) << contest_keys(action, s)
         << "}\n";
  }
  return chain_of;
}

// The arcs of a transition from state `from_state` to state `to_state`: a predicate that keeps
// its value is tested, one that changes is taken and its new value marked.
std::string transition_arcs(const IdentifiedAction& action, std::size_t predicates,
                            std::size_t from_state, std::size_t to_state) {
  const auto& from = action.states[from_state];
  const auto& to = action.states[to_state];
  std::vector<std::string> in, out, test;
  for (std::size_t i = 0; i < predicates; ++i) {
    const std::string before = predicate_label(action, action.variables[i], from[i]);
    if (from[i] == to[i]) {
      test.push_back(before);
    } else {
      in.push_back(before);
      out.push_back(predicate_label(action, action.variables[i], to[i]));
    }
  }
  std::string text = ", in: " + list(in) + ", out: " + list(out);
  if (!test.empty()) text += ", test: " + list(test);
  return text + contest_keys(action, from_state);
}

// The transitions: the events with a rate, the consequences, then the kept transitions.
void write_transitions(std::ostringstream& text, const IdentifiedAction& action,
                       std::size_t predicates, const std::map<std::size_t, std::string>& chain_of) {
  text << "    transitions:\n";
  for (std::size_t k = 0; k < action.events.size(); ++k) {
    const IdentifiedEvent& ev = action.events[k];
    if (!usable(ev)) continue;
    text << "      s" << k + 1 << ": {";
    // After a chain the events share its end in the proportions seen (an immediate choice).
    if (const auto chain = chain_of.find(ev.from); chain != chain_of.end())
      text << "weight: " << ev.count << ", after: " << chain->second;
    else
      text << "rate: " << format_double(ev.rate);
    text << transition_arcs(action, predicates, ev.from, ev.to) << "}\n";
  }
  // Zero-time consequences of the world's changes, where the world's change always had one.
  for (std::size_t k = 0; k < action.consequences.size(); ++k) {
    const IdentifiedEvent& c = action.consequences[k];
    if (!always_followed(action, c.from)) continue;
    text << "      s" << action.events.size() + k + 1 << ": {weight: " << c.count
         << transition_arcs(action, predicates, c.from, c.to) << "}\n";
  }
  // What the states the runs did not show do (borrowed events or hand-written transitions),
  // numbered on; a hand-written failure (f_j) stays one.
  for (std::size_t k = 0; k < action.kept.size(); ++k) {
    const IdentifiedEvent& h = action.kept[k];
    const std::string& written = action.kept_transitions[k];
    const bool failure = written.rfind("f", 0) == 0;
    text << "      " << (failure ? "f" : "s")
         << action.events.size() + action.consequences.size() + k + 1 << ": {";
    if (h.rate > 0)
      text << "rate: " << format_double(h.rate);
    else
      text << "weight: 1";
    text << transition_arcs(action, predicates, h.from, h.to) << "}\n";
  }
}

// One action's model text (Fig. 7.2): places, chains of the regular states, one transition per
// event.
void write_action(std::ostringstream& text, const IdentifiedAction& identified) {
  const IdentifiedAction action = with_effects(identified);
  const std::size_t predicates = predicate_count(action);
  text << "  - name: " << quoted(action.name) << "\n    kind: action\n    identified: true\n";
  text << "    description: " << quoted(action_description(action)) << "\n";
  write_places(text, action, predicates);
  const bool consequences =
      std::any_of(action.consequences.begin(), action.consequences.end(),
                  [&](const IdentifiedEvent& c) { return always_followed(action, c.from); });
  if (std::none_of(action.events.begin(), action.events.end(), usable) && !consequences &&
      action.kept.empty())
    return;
  const std::map<std::size_t, std::string> chain_of = write_phases(text, action, predicates);
  write_transitions(text, action, predicates, chain_of);
}

}  // namespace

std::vector<Model> identified_action_models(const Identification& id) {
  if (id.actions.empty()) return {};  // nothing ran: every action keeps its hand-written model
  std::ostringstream text;
  text << "format: tasknet-models/1\nmodels:\n";
  for (const IdentifiedAction& action : id.actions) write_action(text, action);
  return read_model_text(text.str(), "identified models");
}

std::map<std::string, std::pair<bool, bool>> joint_values(const Identification& id,
                                                          const IdentifiedJointEvent& e) {
  std::map<std::string, std::pair<bool, bool>> values;
  for (const IdentifiedJointEvent::Part& part : e.parts) {
    const IdentifiedAction& a = id.actions[part.action];
    for (std::size_t i = 0; i < predicate_count(a); ++i)
      values[a.variables[i]] = {a.states[part.from][i], a.states[part.to][i]};
  }
  return values;
}

std::optional<Model> identified_joint_model(const Identification& id, const std::string& name) {
  std::ostringstream transitions;
  std::set<std::string> places;
  std::size_t written = 0;
  for (std::size_t k = 0; k < id.joint.size(); ++k) {
    const IdentifiedJointEvent& e = id.joint[k];
    if (!(e.rate > 0)) continue;
    std::vector<std::string> actions, in, out, test;
    for (const IdentifiedJointEvent::Part& part : e.parts)
      actions.push_back("a." + id.actions[part.action].name);
    for (const auto& [predicate, change] : joint_values(id, e)) {
      const auto& [before, after] = change;
      const std::string from = (before ? "p." : "p.NOT_") + predicate;
      const std::string to = (after ? "p." : "p.NOT_") + predicate;
      places.insert(from);
      places.insert(to);
      if (before == after) {
        test.push_back(from);
      } else {
        in.push_back(from);
        out.push_back(to);
      }
    }
    places.insert(actions.begin(), actions.end());
    test.insert(test.end(), actions.begin(), actions.end());
    transitions << "      j" << k + 1 << ": {rate: " << format_double(e.rate)
                << ", in: " << list(in) << ", out: " << list(out) << ", test: " << list(test)
                << "}\n";
    ++written;
  }
  if (written == 0) return std::nullopt;
  std::ostringstream text;
  text << "format: tasknet-models/1\nmodels:\n  - name: " << quoted(name) << "\n    kind: joint\n"
       << "    description: "
       << quoted("identified (§7.2): " + std::to_string(written) +
                 " changes several robots made at the same world update")
       << "\n    places: {";
  bool first = true;
  for (const std::string& p : places) {
    text << (first ? "" : ", ") << quoted(p) << ": 0";
    first = false;
  }
  text << "}\n    transitions:\n" << transitions.str();
  return read_model_text(text.str(), "identified models").front();
}

namespace {

// Environment models the robots run as their perception (observation models) stay whole; so do
// those the scenario keeps (`episodes.environment`).
std::set<std::string> observation_models(const Scenario& s, const ExpandedNet& expanded) {
  std::set<std::string> out;
  for (const std::string& r : s.robots.empty() ? std::vector<std::string>{"R1"} : s.robots) {
    const PlanProgram program = PlanProgram::build(s, expanded, r);
    for (TransitionIndex t : program.perception_transitions())
      out.insert(expanded.transition_origin[t].model);
  }
  return out;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// The scenario's name, model file, source and description as the identified scenario's.
void name_identified_scenario(YAML::Node& root, const Scenario& original, const Identification& id,
                              const std::string& models_file) {
  root["name"] = original.name + "_identified";
  YAML::Node files(YAML::NodeType::Sequence);
  files.push_back(models_file);
  root["models"] = files;
  root["source"] = original.source + " — action models identified (§7.2)";
  root["description"] = "The scenario " + original.file +
                        " analysed with action models identified from " +
                        std::to_string(id.episodes) + " episodes (thesis §7.1–7.2).";
}

// The environment the runs had, with the joint events' model (if any).
void keep_runs_environment(YAML::Node& root, const Scenario& original, const std::string& joint) {
  if (!original.request.environment.empty()) {
    YAML::Node environment(YAML::NodeType::Sequence);
    for (const std::string& e : original.request.environment) environment.push_back(e);
    if (!joint.empty()) environment.push_back(joint);
    root["environment"] = environment;
  }
}

// Of each variant group that changes the model files only the runs' value is kept (as an empty
// variant), each such group said so in `assumptions`; `root["variants"]` is a map.
void keep_runs_model_variants(YAML::Node& root, const Scenario& original, YAML::Node& assumptions) {
  std::vector<std::string> dropped;
  for (const auto& group : root["variants"]) {
    bool changes_models = false;
    if (group.second.IsMap())
      for (const auto& variant : group.second)
        changes_models = changes_models || (variant.second.IsMap() && variant.second["models"]);
    if (changes_models) dropped.push_back(group.first.as<std::string>());
  }
  for (const std::string& g : dropped) {
    std::string chosen;
    for (const std::string& o : original.overrides)
      if (o.rfind(g + "=", 0) == 0) chosen = o.substr(g.size() + 1);
    root["variants"].remove(g);
    // The identified variant stays selectable (as it is: its models are these), the others go.
    if (!chosen.empty()) root["variants"][g][chosen] = YAML::Node(YAML::NodeType::Map);
    assumptions.push_back("The variant group '" + g +
                          "' chooses model files; the identified models are those of " +
                          (chosen.empty() ? "the scenario as written" : g + "=" + chosen) +
                          ", the only value of the group kept.");
  }
  if (root["variants"].size() == 0) root.remove("variants");
}

// A variant that chooses the environment keeps the joint events in it.
void add_joint_to_variant_environments(YAML::Node& root, const std::string& joint) {
  if (!joint.empty() && root["variants"].IsMap())
    for (const auto& group : root["variants"])
      if (group.second.IsMap())
        for (const auto& variant : group.second)
          if (variant.second.IsMap())
            if (YAML::Node environment = variant.second["environment"];
                environment && environment.IsSequence())
              environment.push_back(joint);
}

// The team is the runs' (`--set robots=N` included): the identified file holds the action
// models of these robots only.
void keep_runs_team(YAML::Node& root, const Scenario& original) {
  if (!original.robots.empty() && root["robots"].IsDefined()) {
    if (root["robots"].IsSequence()) {
      YAML::Node robots(YAML::NodeType::Sequence);
      for (const std::string& r : original.robots) robots.push_back(r);
      root["robots"] = robots;
    } else {
      root["robots"] = original.robots.size();
    }
  }
}

// The identification starts where the recorded episodes started.
YAML::Node identified_initial(const Scenario& original, const Identification& id,
                              const std::set<std::string>& world) {
  YAML::Node initial(YAML::NodeType::Sequence);
  for (const std::string& p : original.request.true_predicates)
    if (!world.count(p)) initial.push_back(p);
  for (std::size_t i = 0; i < id.predicates.size(); ++i)
    if (id.initial[i]) initial.push_back(id.predicates[i]);
  return initial;
}

// Rate overrides: only for the models kept as they were; a template's become its instances'
// (the identified file holds instances only). Those of identified actions have no transition
// left to set — the runs measured them —: they are listed as `replaced_rates`, so that a
// variant made of them is refused rather than silently the same as one without them.
void drop_rates(YAML::Node node, const Scenario& original, const std::set<std::string>& identified,
                const std::set<std::string>& unchanged) {
  if (!node.IsMap() || !node["rates"].IsMap()) return;
  YAML::Node kept(YAML::NodeType::Map);
  YAML::Node replaced(YAML::NodeType::Sequence);
  for (const auto& kv : node["rates"]) {
    const std::string key = kv.first.as<std::string>();
    bool identified_instance = false;
    for (const auto& [instance, from] : original.template_of) {
      for (const std::string& prefix : {instance, from}) {
        if (key.size() <= prefix.size() + 1 || key.compare(0, prefix.size() + 1, prefix + ".") != 0)
          continue;
        if (unchanged.count(instance)) kept[instance + key.substr(prefix.size())] = kv.second;
        identified_instance = identified_instance || identified.count(instance) > 0;
        break;
      }
    }
    if (identified_instance) replaced.push_back(key);
  }
  if (kept.size() == 0)
    node.remove("rates");
  else
    node["rates"] = kept;
  if (replaced.size() > 0) node["replaced_rates"] = replaced;
}

// `unchanged`: the models whose transitions the identified file keeps as they were.
std::string scenario_text(const Scenario& original, const Identification& id,
                          const std::string& models_file, const std::set<std::string>& identified,
                          const std::set<std::string>& unchanged,
                          const std::set<std::string>& world, const std::string& joint) {
  YAML::Node root = YAML::LoadFile(original.file);
  name_identified_scenario(root, original, id, models_file);
  YAML::Node assumptions(YAML::NodeType::Sequence);
  assumptions.push_back("The actions " + joined({identified.begin(), identified.end()}) +
                        " are identified from " + std::to_string(id.episodes) +
                        " episodes; the environment's changes are part of them.");
  // The models are those of the runs' variant: a variant group that changes the model files
  // would select models nobody identified, so only the runs' value of it is kept; the
  // environment is the one the runs had (variants may still change it: every environment model
  // of the files is in the identified file).
  keep_runs_environment(root, original, joint);
  if (!joint.empty())
    assumptions.push_back(
        "Changes several robots made at the same world update are the joint "
        "events of model " +
        joint + ".");
  if (root["variants"].IsMap()) keep_runs_model_variants(root, original, assumptions);
  add_joint_to_variant_environments(root, joint);
  keep_runs_team(root, original);
  root["assumptions"] = assumptions;
  root["initial"] = identified_initial(original, id, world);
  drop_rates(root, original, identified, unchanged);
  if (root["variants"].IsMap())
    for (const auto& group : root["variants"])
      if (group.second.IsMap())
        for (const auto& variant : group.second)
          drop_rates(variant.second, original, identified, unchanged);
  YAML::Emitter emitter;
  emitter << root;
  return "# Written by tasknet identify: " + original.file + " with identified action models.\n" +
         std::string(emitter.c_str()) + "\n";
}

}  // namespace

namespace {

// The models of the original scenario's files as written (templates not instantiated).
std::vector<Model> written_models(const Scenario& original) {
  std::vector<Model> out;
  for (const std::string& file : original.model_files)
    for (Model& m : read_model_file(file)) out.push_back(std::move(m));
  return out;
}

// `base`, or base2, base3 … when a model already has that name.
std::string unique_name(const std::vector<Model>& models, const std::string& base) {
  std::string name = base;
  for (int k = 2;
       std::any_of(models.begin(), models.end(), [&](const Model& m) { return m.name == name; });
       ++k)
    name = base + std::to_string(k);
  return name;
}

Model reduced_to_places(const Model& m) {
  NetBuilder b(m.net.name(), m.origin);
  for (const Place& p : m.net.places()) b.add_place(p.id, p.initial, p.origin, p.label);
  Model reduced = m;
  reduced.net = std::move(b).build_allow_empty();
  reduced.description = "places of the environment model " + m.name +
                        "; its changes are part of the identified action models (§7.2)";
  return reduced;
}

}  // namespace

IdentifiedScenario identified_scenario(const Scenario& original, const ExpandedNet& expanded,
                                       const Identification& id, const std::string& models_file) {
  std::set<std::string> identified, unchanged, observation_templates;
  for (const IdentifiedAction& a : id.actions)
    if (!a.states.empty()) identified.insert(a.name);
  std::set<std::string> observations = observation_models(original, expanded);
  observations.insert(original.episodes.environment.begin(), original.episodes.environment.end());
  for (const std::string& o : observations)
    if (auto it = original.template_of.find(o); it != original.template_of.end())
      observation_templates.insert(it->second);
  for (const Model& m : original.request.models)
    if ((m.kind == ModelKind::kEnvironment && observations.count(m.name)) ||
        m.kind == ModelKind::kTask || (m.kind == ModelKind::kAction && !identified.count(m.name)))
      unchanged.insert(m.name);
  // Environment and task models as the files write them (so `environment`, `base` and the variants
  // still name them); actions as instances, since one robot's may be identified and another's not.
  std::vector<Model> models;
  for (const Model& m : written_models(original)) {
    if (m.kind == ModelKind::kEnvironment)
      models.push_back(observation_templates.count(m.name) ? m : reduced_to_places(m));
    else if (m.kind == ModelKind::kTask)
      models.push_back(m);
  }
  Identification seen = id;
  std::erase_if(seen.actions, [](const IdentifiedAction& a) { return a.states.empty(); });
  for (Model& m : identified_action_models(seen)) models.push_back(std::move(m));
  // Actions nobody ran keep their hand-written models.
  for (const Model& m : original.request.models)
    if (m.kind == ModelKind::kAction && !identified.count(m.name)) models.push_back(m);
  std::optional<Model> joint = identified_joint_model(seen, unique_name(models, "JointEvents"));
  if (joint) models.push_back(*joint);
  IdentifiedScenario out;
  out.models = write_model_file(models, "Models identified from " + std::to_string(id.episodes) +
                                            " episodes (thesis §7.1–7.2) for the scenario " +
                                            original.file + ";\nwritten by tasknet identify.");
  const std::set<std::string> world(id.predicates.begin(), id.predicates.end());
  out.scenario = scenario_text(original, id, models_file, identified, unchanged, world,
                               joint ? joint->name : std::string());
  return out;
}

}  // namespace tasknet::analysis
