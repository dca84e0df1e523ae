#include "tasknet/analysis/identification.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "tasknet/analysis/plan.hpp"
#include "tasknet/analysis/text.hpp"

namespace tasknet::analysis {
namespace {

const Model* find_model(const Scenario& s, const std::string& name) {
  for (const Model& m : s.request.models)
    if (m.name == name) return &m;
  return nullptr;
}

bool has_condition(const std::vector<Condition>& conditions, const std::string& predicate, bool value) {
  return std::any_of(conditions.begin(), conditions.end(),
                     [&](const Condition& c) { return c.predicate == predicate && c.value == value; });
}

// The place label of predicate `name` at `value` in the model of `action`.
std::string predicate_label(const CollectionAction& action, const std::string& name, bool value) {
  const std::string core = value ? name : "NOT_" + name;
  if (has_condition(action.running, name, value)) return "p.r." + core;
  if (has_condition(action.desired, name, value)) return "p.e." + core;
  return "p." + core;
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

std::string list(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + quoted(items[i]);
  return out + "]";
}

}  // namespace

std::vector<CollectionAction> collection_actions(const Scenario& s) {
  if (s.episodes.actions.empty())
    throw InputError(s.request.origin,
                     "the scenario lists no 'episodes.actions' for the data collection experiment (§7.1)");
  std::vector<CollectionAction> out;
  for (const std::string& name : s.episodes.actions) {
    const Model* m = find_model(s, name);
    if (!m || m->kind != ModelKind::kAction)
      throw InputError(s.request.origin, "'episodes.actions': no action model named '" + name + "'");
    CollectionAction a{name, {}, {}};
    for (const Place& p : m->net.places()) {
      if (p.parsed.kind != PlaceKind::kPredicate) continue;
      if (p.parsed.running_condition) a.running.push_back({p.parsed.name, !p.parsed.negated});
      if (p.parsed.desired_effect) a.desired.push_back({p.parsed.name, !p.parsed.negated});
    }
    out.push_back(std::move(a));
  }
  return out;
}

std::vector<std::string> identification_predicates(const Scenario& s, const ExpandedNet& expanded) {
  std::vector<std::string> out;
  auto add = [&](const std::string& name) {
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  };
  if (!s.episodes.predicates.empty()) {
    for (const std::string& p : s.episodes.predicates) add(p);
  } else {
    for (const Model& m : s.request.models) {
      if (m.kind != ModelKind::kEnvironment) continue;
      if (!s.request.environment.empty() &&
          std::find(s.request.environment.begin(), s.request.environment.end(), m.name) == s.request.environment.end())
        continue;
      for (const Place& p : m.net.places())
        if (p.parsed.kind == PlaceKind::kPredicate) add(p.parsed.name);
    }
  }
  for (const CollectionAction& a : collection_actions(s))
    for (const Condition& c : a.running) add(c.predicate);
  std::set<std::string> known;
  for (const PredicatePlaces& p : predicates_of(expanded.net)) known.insert(p.name);
  for (std::size_t i = 0; i < out.size(); ++i)
    if (!known.count(out[i]))
      throw InputError(i < s.episodes.predicate_locations.size() ? s.episodes.predicate_locations[i] : s.request.origin,
                       "'episodes.predicates': the scenario's net has no predicate named '" + out[i] + "'");
  return out;
}

Identification identify(const std::vector<std::string>& predicates, const std::vector<CollectionAction>& actions,
                        const std::vector<CollectedEpisode>& episodes) {
  Identification id;
  id.predicates = predicates;
  std::map<std::string, std::size_t> position, action_index;
  for (std::size_t i = 0; i < predicates.size(); ++i) position[predicates[i]] = i;
  for (const CollectionAction& a : actions) {
    action_index[a.name] = id.actions.size();
    id.actions.push_back({a.name, {}, {}, {}, 0, 0, {}});
  }
  std::vector<std::map<std::vector<bool>, std::size_t>> state_index(actions.size());
  std::vector<std::map<std::pair<std::size_t, std::size_t>, std::size_t>> event_index(actions.size());
  std::map<std::vector<bool>, std::size_t> initial_count;
  auto state_of = [&](const CollectedObservation& o) {
    std::vector<bool> v(predicates.size(), false);
    for (const std::string& p : o.true_predicates)
      if (auto it = position.find(p); it != position.end()) v[it->second] = true;
    return v;
  };
  auto state_in = [&](std::size_t a, const std::vector<bool>& v) {
    auto [it, added] = state_index[a].emplace(v, id.actions[a].states.size());
    if (added) {
      id.actions[a].states.push_back(v);
      id.actions[a].exposure.push_back(0);
    }
    return it->second;
  };
  for (const CollectedEpisode& e : episodes) {
    const auto& obs = e.observations;
    if (obs.empty()) continue;
    ++id.episodes;
    ++initial_count[state_of(obs.front())];
    id.seconds += std::max(0.0, obs.back().time - obs.front().time);
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const auto a = action_index.find(obs[i].action);
      if (obs[i].selected && a != action_index.end()) ++id.actions[a->second].selections;
      if (i + 1 == obs.size()) break;
      const std::vector<bool> from = state_of(obs[i]), to = state_of(obs[i + 1]);
      if (a == action_index.end()) {
        id.unattributed += from != to;
        continue;
      }
      IdentifiedAction& action = id.actions[a->second];
      const std::size_t s = state_in(a->second, from);
      action.exposure[s] += std::max(0.0, obs[i + 1].time - obs[i].time);
      if (from == to) continue;
      const std::size_t s2 = state_in(a->second, to);
      ++action.fired;
      auto [it, added] = event_index[a->second].emplace(std::make_pair(s, s2), action.events.size());
      if (added) action.events.push_back({s, s2, 0, 0});
      ++action.events[it->second].count;
    }
    for (IdentifiedAction& action : id.actions)
      action.coverage.push_back({id.episodes, action.selections, action.fired, action.events.size()});
  }
  for (IdentifiedAction& action : id.actions)
    for (IdentifiedEvent& ev : action.events)
      ev.rate = action.exposure[ev.from] > 0 ? static_cast<double>(ev.count) / action.exposure[ev.from] : 0;
  for (const auto& [state, count] : initial_count)
    if (count > id.initial_episodes) {
      id.initial = state;
      id.initial_episodes = count;
    }
  if (id.initial.empty()) id.initial.assign(predicates.size(), false);
  return id;
}

std::vector<Model> identified_action_models(const Identification& id, const std::vector<CollectionAction>& actions) {
  std::ostringstream text;
  text << "format: tasknet-models/1\nmodels:\n";
  for (std::size_t a = 0; a < id.actions.size(); ++a) {
    const IdentifiedAction& action = id.actions[a];
    const CollectionAction& conditions = actions.at(a);
    text << "  - name: " << quoted(action.name) << "\n    kind: action\n";
    text << "    description: " << quoted("identified (§7.2): " + std::to_string(action.events.size()) + " events over " +
                                          std::to_string(action.states.size()) + " states, " +
                                          std::to_string(action.fired) + " changes in " +
                                          std::to_string(action.selections) + " selections")
         << "\n";
    text << "    places: {";
    bool first = true;
    auto place = [&](const std::string& label) {
      text << (first ? "" : ", ") << quoted(label) << ": 0";
      first = false;
    };
    for (const std::string& p : id.predicates) {
      place(predicate_label(conditions, p, true));
      place(predicate_label(conditions, p, false));
    }
    // A desired effect outside the identification predicates still names what the action is for.
    for (const Condition& c : conditions.desired)
      if (std::find(id.predicates.begin(), id.predicates.end(), c.predicate) == id.predicates.end())
        place("p.e." + std::string(c.value ? "" : "NOT_") + c.predicate);
    text << "}\n";
    // An event seen only from states observed for no time at all has no rate to estimate.
    if (std::none_of(action.events.begin(), action.events.end(), [](const IdentifiedEvent& e) { return e.rate > 0; }))
      continue;
    text << "    transitions:\n";
    for (std::size_t k = 0; k < action.events.size(); ++k) {
      const IdentifiedEvent& ev = action.events[k];
      if (ev.rate <= 0) continue;
      const auto& from = action.states[ev.from];
      const auto& to = action.states[ev.to];
      std::vector<std::string> in, out, test;
      for (std::size_t i = 0; i < id.predicates.size(); ++i) {
        const std::string before = predicate_label(conditions, id.predicates[i], from[i]);
        if (from[i] == to[i]) {
          test.push_back(before);
        } else {
          in.push_back(before);
          out.push_back(predicate_label(conditions, id.predicates[i], to[i]));
        }
      }
      text << "      s" << k + 1 << ": {rate: " << format_double(ev.rate) << ", in: " << list(in) << ", out: " << list(out);
      if (!test.empty()) text << ", test: " << list(test);
      text << "}\n";
    }
  }
  return read_model_text(text.str(), "identified models");
}

IdentifiedScenario identified_scenario(const Scenario& original, const Identification& id,
                                       const std::vector<CollectionAction>& actions, const std::string& models_file) {
  std::vector<Model> models;
  std::set<std::string> identified;
  for (const CollectionAction& a : actions) identified.insert(a.name);
  for (const Model& m : original.request.models) {
    if (m.kind == ModelKind::kEnvironment) {
      NetBuilder b(m.net.name(), m.origin);
      for (const Place& p : m.net.places()) b.add_place(p.id, p.initial, p.origin, p.label);
      Model reduced = m;
      reduced.net = std::move(b).build_allow_empty();
      reduced.description = "places of the environment model " + m.name +
                            "; its changes are part of the identified action models (§7.2)";
      models.push_back(std::move(reduced));
    } else if (m.kind == ModelKind::kTask) {
      models.push_back(m);
    }
  }
  for (Model& m : identified_action_models(id, actions)) models.push_back(std::move(m));
  // Actions the tasks use that were not identified keep their hand-written models.
  for (const Model& m : original.request.models)
    if (m.kind == ModelKind::kAction && !identified.count(m.name)) models.push_back(m);
  IdentifiedScenario out;
  out.models = write_model_file(models, "Models identified from " + std::to_string(id.episodes) +
                                            " episodes of the data collection experiment (thesis §7.1–7.2)\n"
                                            "for the scenario " + original.file + "; written by tasknet identify.");

  YAML::Node root = YAML::LoadFile(original.file);
  root["name"] = original.name + "_identified";
  YAML::Node files(YAML::NodeType::Sequence);
  files.push_back(models_file);
  root["models"] = files;
  root["source"] = original.source + " — action models identified (§7.2)";
  root["description"] = "The scenario " + original.file + " analysed with action models identified from " +
                        std::to_string(id.episodes) + " episodes of the data collection experiment (thesis §7.1–7.2).";
  YAML::Node assumptions(YAML::NodeType::Sequence);
  assumptions.push_back("The actions " + [&] {
    std::string names;
    for (const CollectionAction& a : actions) names += (names.empty() ? "" : ", ") + a.name;
    return names;
  }() + " are identified from " + std::to_string(id.episodes) + " episodes; the environment's changes are part of them.");
  root["assumptions"] = assumptions;
  // The identification starts where the collected episodes started.
  YAML::Node initial(YAML::NodeType::Sequence);
  std::set<std::string> in_state(id.predicates.begin(), id.predicates.end());
  for (const std::string& p : original.request.true_predicates)
    if (!in_state.count(p)) initial.push_back(p);
  for (std::size_t i = 0; i < id.predicates.size(); ++i)
    if (id.initial[i]) initial.push_back(id.predicates[i]);
  root["initial"] = initial;
  // Rates of hand-written action models no longer name anything.
  auto drop_rates = [&](YAML::Node node) {
    if (!node.IsMap() || !node["rates"].IsMap()) return;
    YAML::Node kept(YAML::NodeType::Map);
    for (const auto& kv : node["rates"]) {
      const std::string key = kv.first.as<std::string>();
      if (!identified.count(key.substr(0, key.find('.')))) kept[key] = kv.second;
    }
    if (kept.size() == 0) node.remove("rates");
    else node["rates"] = kept;
  };
  drop_rates(root);
  if (root["variants"].IsMap())
    for (const auto& group : root["variants"])
      if (group.second.IsMap())
        for (const auto& variant : group.second) drop_rates(variant.second);
  YAML::Emitter emitter;
  emitter << root;
  out.scenario = "# Written by tasknet identify: " + original.file + " with identified action models.\n" +
                 std::string(emitter.c_str()) + "\n";
  return out;
}

}  // namespace tasknet::analysis
