#include "tasknet/framework/model.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "net_draft.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/analysis/yaml_input.hpp"
#include "tasknet/analysis/yaml_net_body.hpp"
#include "tasknet/core/text.hpp"

namespace tasknet::analysis {
namespace {

constexpr std::string_view kModelsFormat = "tasknet-models/1";

// The largest number of stages a chain may have: more would make state spaces explode for a
// duration that an Erlang-1000 already fixes to within 3 % of its mean.
constexpr std::size_t kMaxStages = 1000;

std::vector<double> read_rates(const std::string& file, const YAML::Node& rates,
                               const std::string& name) {
  if (!rates.IsSequence() || rates.size() == 0)
    throw InputError(location_of(file, rates),
                     "phase chain '" + name +
                         "': 'rates' must be a non-empty list of stage rates, got " +
                         describe_node(rates));
  if (rates.size() > kMaxStages)
    throw InputError(location_of(file, rates),
                     "phase chain '" + name + "' has " + std::to_string(rates.size()) +
                         " stages; at most " + std::to_string(kMaxStages) + " are allowed");
  std::vector<double> out;
  for (const auto& r : rates) {
    const double v = scalar_double(file, r, "a stage rate of phase chain '" + name + "'");
    if (!(v > 0) || !std::isfinite(v))
      throw InputError(
          location_of(file, r),
          "phase chain '" + name + "': a stage rate must be a number > 0, got " + describe_node(r));
    out.push_back(v);
  }
  return out;
}

std::vector<PhaseBranch> read_branches(const std::string& file, MapReader& chain,
                                       const std::string& name) {
  if (chain.has("rates") == chain.has("branches"))
    throw InputError(chain.where(), "phase chain '" + name +
                                        "' needs 'rates' (one chain of stages) or 'branches' "
                                        "(a list of {weight, rates}), not both");
  if (chain.has("rates")) return {{1, read_rates(file, chain.get("rates"), name)}};
  const YAML::Node list = chain.get("branches");
  if (!list.IsSequence() || list.size() == 0)
    throw InputError(location_of(file, list), "phase chain '" + name +
                                                  "': 'branches' must be a non-empty list, got " +
                                                  describe_node(list));
  std::vector<PhaseBranch> out;
  for (const auto& item : list) {
    MapReader b(file, item, "a branch of phase chain '" + name + "'");
    PhaseBranch branch;
    branch.weight = scalar_double(file, b.required("weight"),
                                  "the weight of a branch of phase chain '" + name + "'");
    if (!(branch.weight > 0) || !std::isfinite(branch.weight))
      throw InputError(location_of(file, b.get("weight")),
                       "phase chain '" + name + "': a branch weight must be a number > 0");
    branch.rates = read_rates(file, b.required("rates"), name);
    b.finish();
    out.push_back(std::move(branch));
  }
  return out;
}

// `alone: [ACTION…]` or `contested: [ACTION…]`: the other robots' actions it competes with.
Contest read_contest(const std::string& file, const std::string& key, const YAML::Node& node,
                     const std::string& what) {
  Contest c;
  c.alone = key == "alone";
  c.origin = location_of(file, node);
  if (!node.IsSequence() || node.size() == 0)
    throw InputError(c.origin, what + ": '" + key +
                                   "' must be a non-empty list of action models, got " +
                                   (node.IsSequence() ? "an empty list" : describe_node(node)));
  for (const auto& item : node) {
    const std::string name = scalar_string(file, item, "an action of '" + key + "' in " + what);
    if (std::find(c.rivals.begin(), c.rivals.end(), name) == c.rivals.end())
      c.rivals.push_back(name);
  }
  return c;
}

void read_phases(const std::string& file, const YAML::Node& node, Model& model) {
  MapReader chains(file, node, "'phases' of model '" + model.name + "'", "phase chain");
  for (const auto& [name, value] : chains.entries()) {
    MapReader chain(file, value, "phase chain '" + name + "'");
    PhaseChain c;
    c.name = name;
    c.origin = location_of(file, value);
    c.branches = read_branches(file, chain, name);
    const YAML::Node conditions = chain.required("while");
    if (!conditions.IsSequence())
      throw InputError(location_of(file, conditions),
                       "phase chain '" + name +
                           "': 'while' must be a list of predicate places, got " +
                           describe_node(conditions));
    for (const auto& item : conditions) {
      const std::string id = scalar_string(file, item, "a place of phase chain '" + name + "'");
      const auto p = model.net.find_place(id);
      if (!p)
        throw InputError(location_of(file, item),
                         "phase chain '" + name + "' refers to unknown place '" + id + "'");
      if (model.net.place(*p).parsed.kind != PlaceKind::kPredicate)
        throw InputError(location_of(file, item),
                         "phase chain '" + name + "': '" + id + "' is not a predicate place");
      if (model.net.place(*p).label.find("(|") != std::string::npos ||
          model.net.place(*p).label.find("(&") != std::string::npos)
        throw InputError(location_of(file, item),
                         "phase chain '" + name + "': place '" + id +
                             "' has a template tag; a chain runs on places of its own robots only");
      if (std::find(c.conditions.begin(), c.conditions.end(), *p) == c.conditions.end())
        c.conditions.push_back(*p);
    }
    if (chain.has("alone") && chain.has("contested"))
      throw InputError(c.origin,
                       "phase chain '" + name + "' has both 'alone' and 'contested'; give one");
    for (const char* key : {"alone", "contested"})
      if (const YAML::Node n = chain.get(key); n.IsDefined())
        c.contest = read_contest(file, key, n, "phase chain '" + name + "'");
    chain.finish();
    model.phases.push_back(std::move(c));
  }
}

void read_after(const std::string& file, const std::map<std::string, YAML::Node>& after,
                Model& model) {
  for (const auto& [id, node] : after) {
    const std::string chain =
        scalar_string(file, node, "the phase chain of transition '" + id + "'");
    const auto it = std::find_if(model.phases.begin(), model.phases.end(),
                                 [&](const PhaseChain& c) { return c.name == chain; });
    if (it == model.phases.end())
      throw InputError(location_of(file, node),
                       "transition '" + id + "' comes after phase chain '" + chain +
                           "', which model '" + model.name + "' does not declare in 'phases'");
    model.after[*model.net.find_transition(id)] =
        static_cast<std::size_t>(it - model.phases.begin());
  }
}

Model read_one(const std::string& file, const YAML::Node& node) {
  MapReader m(file, node, "a model");
  Model model;
  model.origin = location_of(file, node);
  model.name = scalar_string(file, m.required("name"), "the model name");
  const std::string kind =
      scalar_string(file, m.required("kind"), "the kind of model '" + model.name + "'");
  if (kind == "environment")
    model.kind = ModelKind::kEnvironment;
  else if (kind == "action")
    model.kind = ModelKind::kAction;
  else if (kind == "task")
    model.kind = ModelKind::kTask;
  else if (kind == "joint")
    model.kind = ModelKind::kJoint;
  else
    throw InputError(location_of(file, m.get("kind")),
                     "model '" + model.name + "' has kind '" + kind +
                         "'; expected environment, action, task or joint");
  model.description = m.optional_string("description").value_or("");
  model.identified = m.optional_bool("identified").value_or(false);
  if (model.identified && model.kind != ModelKind::kAction)
    throw InputError(location_of(file, m.get("identified")), "only action models are identified");
  NetBodyDefaults defaults;
  defaults.immediate_unless_rated = model.kind == ModelKind::kTask;
  defaults.allow_empty = true;
  std::map<std::string, YAML::Node> after;
  std::map<std::string, std::pair<std::string, YAML::Node>> contest;
  if (model.kind == ModelKind::kAction) {
    defaults.after = &after;
    defaults.contest = &contest;
  }
  if (!m.has("places")) {
    // An empty model (e.g. the StandBy action, §6.1.1.3).
    m.allow("transitions");
    if (m.has("transitions"))
      throw InputError(model.origin, "model '" + model.name + "' has transitions but no 'places'");
    NetBuilder b(model.name, model.origin);
    model.net = std::move(b).build_allow_empty();
  } else {
    model.net = read_net_body(file, m, model.name, defaults);
  }
  if (const YAML::Node phases = m.get("phases"); phases.IsDefined() && !phases.IsNull()) {
    if (model.kind != ModelKind::kAction)
      throw InputError(
          location_of(file, phases),
          "model '" + model.name + "' is a" + (model.kind == ModelKind::kEnvironment ? "n " : " ") +
              std::string(to_string(model.kind)) + " model; only action models have 'phases'");
    read_phases(file, phases, model);
  }
  read_after(file, after, model);
  for (const auto& [id, entry] : contest)
    model.contest[*model.net.find_transition(id)] =
        read_contest(file, entry.first, entry.second, "transition '" + id + "'");
  std::vector<const Contest*> contests;
  for (const auto& [t, c] : model.contest) contests.push_back(&c);
  for (const PhaseChain& c : model.phases)
    if (c.contest) contests.push_back(&*c.contest);
  for (const Contest* c : contests)
    if (std::find(c->rivals.begin(), c->rivals.end(), model.name) != c->rivals.end())
      throw InputError(c->origin, "action model '" + model.name +
                                      "' names itself as a rival; a contest is with other "
                                      "robots' actions");
  m.finish();
  check_model_rules(model);
  return model;
}

}  // namespace

std::string_view to_string(ModelKind kind) {
  switch (kind) {
    case ModelKind::kEnvironment:
      return "environment";
    case ModelKind::kAction:
      return "action";
    case ModelKind::kTask:
      return "task";
    case ModelKind::kJoint:
      return "joint";
  }
  return "environment";
}

std::vector<Model> read_model_text(const std::string& text, const std::string& file) {
  const YamlDocument doc = load_yaml_string(text, file);
  std::vector<Model> out;
  if (doc.root.IsMap() && doc.root["models"].IsDefined()) {
    MapReader top(file, doc.root, "the model file");
    if (auto format = top.optional_string("format"); format && *format != kModelsFormat)
      throw InputError(
          location_of(file, top.get("format")),
          "unsupported format '" + *format + "'; expected '" + std::string(kModelsFormat) + "'");
    top.optional_string("description");
    top.optional_string("source");
    const YAML::Node models = top.required("models");
    if (!models.IsSequence())
      throw InputError(location_of(file, models),
                       "'models' must be a list, got " + describe_node(models));
    top.finish();
    std::set<std::string> names;
    for (const auto& node : models) {
      Model m = read_one(file, node);
      if (!names.insert(m.name).second)
        throw InputError(m.origin, "duplicate model name '" + m.name + "'");
      out.push_back(std::move(m));
    }
  } else {
    out.push_back(read_one(file, doc.root));
  }
  return out;
}

std::vector<Model> read_model_file(const std::string& path) {
  return read_model_text(read_text_file(path), path);
}

namespace {

// s, s3, s_kick, success, success_2 (template copies append _R2 and the like).
const std::regex kSuccess(R"(^(s|success)[0-9]*(_\w+)?$)");
const std::regex kFailure(R"(^(f|failure)[0-9]*(_\w+)?$)");
const char* const kTags[] = {"(&all)", "(&!Rx)", "(|all)", "(|!Rx)"};

[[noreturn]] void fail(const Model& m, const SourceLocation& where, const std::string& what) {
  throw InputError(where.file.empty() ? m.origin : where,
                   std::string(to_string(m.kind)) + " model '" + m.name + "': " + what);
}

Tokens arc_to(const std::vector<Arc>& arcs, PlaceIndex p) {
  for (const Arc& a : arcs)
    if (a.place == p) return a.multiplicity;
  return 0;
}

// Whether transition t reads the negation of predicate place p.
bool reads_negation(const Net& net, const Transition& t, PlaceIndex p) {
  const std::string negation = complement(net.place(p).parsed).merge_key();
  for (const auto* arcs : {&t.inputs, &t.tests})
    for (const Arc& a : *arcs)
      if (net.place(a.place).parsed.merge_key() == negation) return true;
  return false;
}

// A chain belongs to an action; it must lead somewhere, and what comes after it must need
// every condition the chain runs on (otherwise a finished chain could wait for nothing).
void check_phase_rules(const Model& m) {
  if (m.phases.empty() && m.after.empty()) return;
  if (m.kind != ModelKind::kAction) fail(m, m.origin, "only action models have phase chains");
  std::vector<bool> used(m.phases.size(), false);
  for (const auto& [t, chain] : m.after) {
    const Transition& tr = m.net.transition(t);
    const PhaseChain& c = m.phases.at(chain);
    used[chain] = true;
    if (tr.immediate() && !(tr.weight > 0))
      fail(m, tr.origin,
           "transition '" + tr.id + "' comes after phase chain '" + c.name +
               "' and needs a weight > 0");
    for (PlaceIndex p : c.conditions)
      if (!arc_to(tr.inputs, p) && !arc_to(tr.tests, p))
        fail(m, tr.origin,
             "transition '" + tr.id + "' comes after phase chain '" + c.name +
                 "' but has no arc from '" + m.net.place(p).id + "', a place the chain runs on");
    for (const auto* arcs : {&tr.inputs, &tr.outputs, &tr.tests, &tr.inhibitors})
      for (const Arc& a : *arcs)
        if (m.net.place(a.place).label.find("(|") != std::string::npos)
          fail(m, tr.origin,
               "transition '" + tr.id + "' comes after a phase chain and touches the (|…) place '" +
                   m.net.place(a.place).id + "'; a chain runs on fixed places only");
  }
  for (std::size_t c = 0; c < m.phases.size(); ++c)
    if (!used[c])
      fail(m, m.phases[c].origin,
           "phase chain '" + m.phases[c].name +
               "' is followed by no transition (give one 'after: " + m.phases[c].name + "')");
}

// A joint event is timed, runs only while its actions run (it reads their places and never takes
// or marks them) and is about at least two actions.
void check_joint_rules(const Model& m) {
  const Net& net = m.net;
  for (const Transition& t : net.transitions()) {
    if (t.immediate())
      fail(m, t.origin, "transition '" + t.id + "' is immediate; a joint event has a rate");
    std::size_t actions = 0;
    for (PlaceIndex p = 0; p < net.place_count(); ++p) {
      if (net.place(p).parsed.kind != PlaceKind::kAction) continue;
      if (arc_to(t.inputs, p) || arc_to(t.outputs, p) || arc_to(t.inhibitors, p))
        fail(m, t.origin,
             "transition '" + t.id + "' changes action place '" + net.place(p).id +
                 "'; a joint event only reads (test arc) the actions it needs");
      actions += arc_to(t.tests, p) > 0;
    }
    for (const Arc& a : t.inputs) {
      const std::string negation = complement(net.place(a.place).parsed).merge_key();
      const bool marked = std::any_of(t.outputs.begin(), t.outputs.end(), [&](const Arc& o) {
        return net.place(o.place).parsed.merge_key() == negation;
      });
      if (!marked)
        fail(m, t.origin,
             "transition '" + t.id + "' takes predicate '" + net.place(a.place).id +
                 "' but does not mark its negation (a joint model draws both places)");
    }
    if (actions < 2)
      fail(m, t.origin,
           "transition '" + t.id + "' reads " + std::to_string(actions) +
               " action place(s); a joint event reads the places of at least two actions");
  }
}

// The template tags of place `p`: at most one, and a robot tag only in a template model.
void check_place_tags(const Model& m, const Place& p, bool templated_name) {
  int tags = 0;
  for (const char* tag : kTags) tags += p.label.find(tag) != std::string::npos;
  if (tags > 1)
    fail(m, p.origin, "place '" + p.id + "' has more than one template tag (Remark 4.2.1)");
  const bool robot_tag = p.label.find("(&!Rx)") != std::string::npos ||
                         p.label.find("(|!Rx)") != std::string::npos ||
                         p.label.find("Rx") != std::string::npos;
  const bool all_tag =
      p.label.find("(&all)") != std::string::npos || p.label.find("(|all)") != std::string::npos;
  if (robot_tag && !all_tag && !templated_name)
    fail(m, p.origin,
         "place '" + p.id + "' uses a robot tag but the model name '" + m.name +
             "' is not a template; name it with 'Rx' (Remark 4.2.4)");
}

// The kinds of place each kind of model may have.
void check_place_kind(const Model& m, const Place& p) {
  const PlaceKind kind = p.parsed.kind;
  switch (m.kind) {
    case ModelKind::kEnvironment:
      if (kind != PlaceKind::kPredicate && kind != PlaceKind::kMemory)
        fail(m, p.origin,
             "place '" + p.id + "' is a" + (kind == PlaceKind::kAction ? "n " : " ") +
                 std::string(to_string(kind)) +
                 " place; an environment model has only predicate and memory places (Def. 3.2.1)");
      break;
    case ModelKind::kAction:
      if (kind != PlaceKind::kPredicate)
        fail(m, p.origin,
             "place '" + p.id + "' is a" + (kind == PlaceKind::kAction ? "n " : " ") +
                 std::string(to_string(kind)) +
                 " place; an action model has only predicate places (Def. 3.3.1, rule 1)");
      break;
    case ModelKind::kJoint:
      if (kind != PlaceKind::kPredicate && kind != PlaceKind::kAction)
        fail(m, p.origin,
             "place '" + p.id + "' is a " + std::string(to_string(kind)) +
                 " place; a joint model has only predicate and action places");
      break;
    case ModelKind::kTask:
      break;
  }
}

// The rules on places that hold for every kind of model, place by place.
void check_place_rules(const Model& m) {
  const bool templated_name = m.name.find("Rx") != std::string::npos;
  for (const Place& p : m.net.places()) {
    if (p.parsed.kind == PlaceKind::kCounter)
      fail(
          m, p.origin,
          "place '" + p.id +
              "' is a counter place; counter places belong to communication actions only (§2.4.5)");
    check_place_tags(m, p, templated_name);
    check_place_kind(m, p);
  }
}

// Rule 7 of an action model: a predicate read is returned or its negation is marked. Places
// with the same predicate (p.r.X and p.X) count as one.
void check_predicates_returned(const Model& m, const Transition& t) {
  const Net& net = m.net;
  for (const Arc& a : t.inputs) {
    const PlaceLabel& in = net.place(a.place).parsed;
    const std::string same = in.merge_key(), negation = complement(in).merge_key();
    bool ok = false;
    for (const Arc& o : t.outputs) {
      const std::string key = net.place(o.place).parsed.merge_key();
      ok = ok || key == same || key == negation;
    }
    const bool compact =
        std::none_of(net.places().begin(), net.places().end(),
                     [&](const Place& p) { return p.parsed.merge_key() == negation; });
    // A compact model (negation not drawn) is completed by Alg. 5.1.1, which adds the arc.
    if (!ok && !compact)
      fail(m, t.origin,
           "transition '" + t.id + "' takes predicate '" + net.place(a.place).id +
               "' but neither returns it nor marks its negation (Def. 3.3.1, rule 7)");
  }
}

void check_action_rules(const Model& m) {
  const Net& net = m.net;
  bool desired = false;
  std::vector<PlaceIndex> running;
  for (PlaceIndex p = 0; p < net.place_count(); ++p) {
    if (net.place(p).parsed.desired_effect) desired = true;
    if (net.place(p).parsed.running_condition) running.push_back(p);
  }
  if (net.transition_count() > 0 && !desired)
    fail(m, m.origin,
         "no place marks a desired effect; label at least one predicate 'p.e.…' (Def. 3.3.1, "
         "rule 5)");
  for (const Transition& t : net.transitions()) {
    if (!std::regex_match(t.id, kSuccess) && !std::regex_match(t.id, kFailure))
      fail(m, t.origin,
           "transition '" + t.id +
               "' must be named s_j or success_j (success) or f_j or failure_j (failure) (Def. "
               "3.3.1, rules 9–10)");
    for (PlaceIndex r : running) {
      if (arc_to(t.inputs, r) || arc_to(t.tests, r)) continue;
      if (m.identified && reads_negation(net, t, r)) continue;
      fail(m, t.origin,
           "transition '" + t.id + "' has no arc from running-condition '" + net.place(r).id + "'" +
               (m.identified ? " or its negation" : "") + " (Def. 3.3.1, rule 8)");
    }
    check_predicates_returned(m, t);
  }
}

void check_task_rules(const Model& m) {
  const Net& net = m.net;
  for (const Place& p : net.places())
    if (p.parsed.kind == PlaceKind::kCounter)
      fail(m, p.origin, "place '" + p.id + "' is a counter place (Def. 3.4.1, rule 1)");
  for (const Transition& t : net.transitions()) {
    if (!t.immediate())
      fail(m, t.origin,
           "transition '" + t.id +
               "' has a rate; a task plan is an ordinary Petri net of immediate transitions "
               "(Def. 3.4.1)");
    if (t.priority != 0)
      fail(m, t.origin,
           "transition '" + t.id +
               "' has a priority; priorities come from the task's layer in the expansion "
               "(§5.1.4)");
    for (PlaceIndex p = 0; p < net.place_count(); ++p) {
      if (net.place(p).parsed.kind != PlaceKind::kPredicate) continue;
      if (arc_to(t.inputs, p) != arc_to(t.outputs, p))
        fail(m, t.origin,
             "transition '" + t.id + "' changes predicate '" + net.place(p).id +
                 "'; a task plan only reads predicates (Def. 3.4.1, rule 2)");
      if (arc_to(t.inhibitors, p))
        fail(m, t.origin,
             "transition '" + t.id + "' has an inhibitor arc from predicate '" + net.place(p).id +
                 "'; test its negation instead (Def. 3.4.1, rule 2)");
    }
  }
}

}  // namespace

// A decision is a choice among immediate transitions of one task that are in conflict.
void check_decision_rules(const Model& m) {
  for (const Transition& t : m.net.transitions())
    if (!t.decision.empty() && m.kind != ModelKind::kTask)
      fail(m, t.origin,
           "transition '" + t.id + "' is an alternative of decision '" + t.decision +
               "'; only task models make decisions");
  check_decisions(m.net, std::string(to_string(m.kind)) + " model '" + m.name + "': ");
}

void check_model_rules(const Model& m) {
  check_place_rules(m);
  if (m.kind == ModelKind::kJoint) check_joint_rules(m);
  if (m.kind == ModelKind::kAction) check_action_rules(m);
  check_phase_rules(m);
  if (m.kind == ModelKind::kTask) check_task_rules(m);
  check_decision_rules(m);
}

bool is_template(const Model& m) {
  if (m.name.find("Rx") != std::string::npos) return true;
  for (const Place& p : m.net.places())
    for (const char* tag : kTags)
      if (p.label.find(tag) != std::string::npos) return true;
  return false;
}

namespace {

std::string replace_all(std::string s, std::string_view what, std::string_view with) {
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + with.size()))
    s.replace(at, what.size(), with);
  return s;
}

// Substitutes the robot tags of one instance in a label or name: "!Rx." / "!Rx" → other,
// then "Rx" → own.
std::string substitute(std::string s, const std::string& own, const std::string& other) {
  if (!other.empty()) {
    s = replace_all(std::move(s), "!Rx.", other);
    s = replace_all(std::move(s), "!Rx", other);
  }
  return replace_all(std::move(s), "Rx", own);
}

const char* tag_of(const std::string& label) {
  for (const char* tag : kTags)
    if (label.find(tag) != std::string::npos) return tag;
  return nullptr;
}

// The template's phase chains and contests in one instance: the same chains on the instance's
// places (the chains' places carry no template tags, so each has exactly one counterpart), the
// rivals named for the instance's robots.
void copy_phases(const Model& model, Model& instance, const std::string& own,
                 const std::string& other, const std::vector<std::string>& others) {
  instance.phases.clear();
  instance.after.clear();
  for (const PhaseChain& c : model.phases) {
    PhaseChain copy = c;
    copy.conditions.clear();
    for (PlaceIndex p : c.conditions) {
      const std::string id = model.net.place(p).id;
      const auto q = instance.net.find_place(substitute(id, own, other));
      if (!q)
        throw InputError(c.origin, "phase chain '" + c.name + "': place '" + id +
                                       "' has no counterpart in '" + instance.name + "'");
      copy.conditions.push_back(*q);
    }
    instance.phases.push_back(std::move(copy));
  }
  for (const auto& [t, chain] : model.after) {
    const auto u = instance.net.find_transition(substitute(model.net.transition(t).id, own, other));
    if (u) instance.after[*u] = chain;
  }
  // A rival named with "!Rx" in a template that is not an extended one is every other robot's.
  auto rivals_of = [&](Contest c) {
    std::vector<std::string> named;
    for (const std::string& r : c.rivals) {
      if (other.empty() && r.find("!Rx") != std::string::npos)
        for (const std::string& o : others) named.push_back(substitute(r, own, o));
      else
        named.push_back(substitute(r, own, other));
    }
    c.rivals = std::move(named);
    return c;
  };
  instance.contest.clear();
  for (const auto& [t, c] : model.contest) {
    const auto u = instance.net.find_transition(substitute(model.net.transition(t).id, own, other));
    if (u) instance.contest[*u] = rivals_of(c);
  }
  for (PhaseChain& c : instance.phases)
    if (c.contest) c.contest = rivals_of(*c.contest);
}

}  // namespace

std::vector<Model> instantiate(const Model& model, const std::vector<std::string>& robots) {
  if (!is_template(model)) return {model};
  const bool per_robot = model.name.find("Rx") != std::string::npos;
  const bool extended = model.name.find("!Rx") != std::string::npos;
  std::vector<Model> out;
  const std::size_t n = robots.size();
  for (std::size_t i = 0; i < (per_robot ? n : 1); ++i) {
    const std::string own = per_robot ? robots[i] : std::string();
    std::vector<std::string> others;
    for (std::size_t k = 0; k < n; ++k)
      if (!per_robot || k != i) others.push_back(robots[k]);
    const std::size_t variants = extended ? others.size() : 1;
    for (std::size_t j = 0; j < variants; ++j) {
      const std::string other = extended ? others[j] : std::string();
      detail::NetDraft d = detail::NetDraft::from(model.net);
      const std::size_t original_places = d.places.size();
      for (PlaceIndex p = 0; p < original_places; ++p) {
        const char* tag = tag_of(d.places[p].label);
        if (!tag) continue;
        const std::string t(tag);
        const bool conjunction = t[1] == '&';
        const bool with_own = t.find("all") != std::string::npos;
        // "all" tags range over every robot, "!Rx" tags over the others.
        const std::vector<std::string>& range = with_own ? robots : others;
        std::vector<TransitionIndex> connected;
        for (TransitionIndex k = 0; k < d.transitions.size(); ++k)
          if (!d.transitions[k].removed && d.transitions[k].touches(p)) connected.push_back(k);
        const PlaceIndex keep = p;
        const std::string self = own.empty() ? robots.front() : own;
        for (const std::string& robot : range) {
          if (with_own && robot == self) continue;  // the place itself becomes self's below
          detail::DraftPlace copy = d.places[p];
          copy.label = replace_all(copy.label, t, robot);
          copy.id = copy.id.find(t) != std::string::npos ? replace_all(copy.id, t, robot)
                                                         : copy.id + "_" + robot;
          const PlaceIndex q = d.add_place(copy);
          if (conjunction) {
            // (&…): the new place joins every transition of the original.
            for (TransitionIndex k : connected) {
              detail::DraftTransition& tr = d.transitions[k];
              for (auto* arcs : {&tr.in, &tr.out, &tr.inhibit, &tr.test}) {
                const std::size_t count = arcs->size();
                for (std::size_t a = 0; a < count; ++a)
                  if ((*arcs)[a].place == p) arcs->push_back({q, (*arcs)[a].multiplicity});
              }
            }
          } else {
            // (|…): one alternative transition per robot.
            for (TransitionIndex k : connected) {
              detail::DraftTransition copy_t = d.transitions[k];
              copy_t.replace_place(p, q);
              const std::string suffix = "_" + robot;
              const auto& id = copy_t.meta.id;
              if (id.size() < suffix.size() ||
                  id.compare(id.size() - suffix.size(), suffix.size(), suffix) != 0) {
                copy_t.meta.id += suffix;
                copy_t.meta.label += suffix;
              }
              d.add_transition(std::move(copy_t));
            }
          }
        }
        if (with_own) {
          d.places[keep].label = replace_all(d.places[keep].label, t, self);
          d.places[keep].id = replace_all(d.places[keep].id, t, self);
        } else {
          d.places[keep].removed = true;
          // A disjunction over the others: the original transition is one of the alternatives
          // only through its copies.
          if (!conjunction)
            for (TransitionIndex k : connected) d.transitions[k].removed = true;
        }
      }
      Model instance;
      instance.kind = model.kind;
      instance.description = model.description;
      instance.origin = model.origin;
      instance.name = substitute(model.name, own, other);
      for (detail::DraftPlace& p : d.places) {
        p.id = substitute(p.id, own, other);
        p.label = substitute(p.label, own, other);
      }
      for (detail::DraftTransition& t : d.transitions) {
        t.meta.id = substitute(t.meta.id, own, other);
        t.meta.label = substitute(t.meta.label, own, other);
      }
      instance.net = d.build(instance.name, model.origin);
      copy_phases(model, instance, own, other, others);
      out.push_back(std::move(instance));
    }
  }
  return out;
}

namespace {

std::string contest_text(const std::optional<Contest>& c) {
  if (!c) return {};
  std::string out = c->alone ? ", alone: [" : ", contested: [";
  for (std::size_t i = 0; i < c->rivals.size(); ++i)
    out += (i ? ", " : "") + yaml_text(c->rivals[i]);
  return out + "]";
}

}  // namespace

std::string write_model_file(const std::vector<Model>& models, const std::string& header) {
  std::ostringstream out;
  std::istringstream comment(header);
  for (std::string line; std::getline(comment, line);) out << "# " << line << "\n";
  out << "format: tasknet-models/1\nmodels:\n";
  for (const Model& m : models) {
    out << "  - name: " << yaml_text(m.name) << "\n";
    out << "    kind: " << to_string(m.kind) << "\n";
    if (!m.description.empty()) out << "    description: " << yaml_text(m.description) << "\n";
    if (m.identified) out << "    identified: true\n";
    if (!m.phases.empty()) {
      out << "    phases:\n";
      for (const PhaseChain& c : m.phases) {
        auto rates = [&](const std::vector<double>& r) {
          out << "[";
          for (std::size_t i = 0; i < r.size(); ++i) out << (i ? ", " : "") << format_double(r[i]);
          out << "]";
        };
        out << "      " << yaml_text(c.name) << ": {";
        if (c.branches.size() == 1) {
          out << "rates: ";
          rates(c.branches[0].rates);
        } else {
          out << "branches: [";
          for (std::size_t b = 0; b < c.branches.size(); ++b) {
            out << (b ? ", " : "") << "{weight: " << format_double(c.branches[b].weight)
                << ", rates: ";
            rates(c.branches[b].rates);
            out << "}";
          }
          out << "]";
        }
        out << ", while: [";
        for (std::size_t i = 0; i < c.conditions.size(); ++i)
          out << (i ? ", " : "") << yaml_text(m.net.place(c.conditions[i]).id);
        out << "]" << contest_text(c.contest) << "}\n";
      }
    }
    write_net_body(out, m.net, "    ", false, [&](TransitionIndex t) {
      std::string extra;
      if (const auto it = m.after.find(t); it != m.after.end())
        extra += ", after: " + yaml_text(m.phases[it->second].name);
      if (const auto it = m.contest.find(t); it != m.contest.end())
        extra += contest_text(it->second);
      return extra;
    });
  }
  return out.str();
}

}  // namespace tasknet::analysis
