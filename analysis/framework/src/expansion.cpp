#include "tasknet/framework/expansion.hpp"

#include <algorithm>
#include <array>
#include <deque>
#include <map>
#include <regex>

#include "net_draft.hpp"
#include "tasknet/analysis/state_space.hpp"

namespace tasknet::analysis {
namespace {

using detail::DraftPlace;
using detail::DraftTransition;
using detail::NetDraft;

Tokens arc(const std::vector<Arc>& arcs, PlaceIndex p) {
  for (const Arc& a : arcs)
    if (a.place == p) return a.multiplicity;
  return 0;
}

void remove_arc(std::vector<Arc>& arcs, PlaceIndex p) {
  std::erase_if(arcs, [p](const Arc& a) { return a.place == p; });
}

// Pairs of an input and an output arc of the same multiplicity on one place are a read: a test arc.
void reads_as_tests(DraftTransition& t) {
  for (std::size_t k = 0; k < t.in.size();) {
    const PlaceIndex p = t.in[k].place;
    const Tokens m = t.in[k].multiplicity;
    if (arc(t.out, p) == m) {
      remove_arc(t.out, p);
      t.in.erase(t.in.begin() + static_cast<std::ptrdiff_t>(k));
      if (arc(t.test, p) < m) {
        remove_arc(t.test, p);
        t.test.push_back({p, m});
      }
    } else {
      ++k;
    }
  }
}

std::string predicate_label(const PlaceLabel& l, bool negated) {
  return "p." + std::string(negated ? "NOT_" : "") + l.name;
}

// Alg. 5.1.1 on a draft; is_complement marks the NOT_ places added for non-predicate places.
NetDraft complement_draft(const Model& model, std::vector<bool>& is_complement) {
  NetDraft d = NetDraft::from(model.net);
  // Merge duplicate predicate places (p.r.X and p.X are one predicate).
  std::map<std::string, PlaceIndex> by_key;
  for (PlaceIndex p = 0; p < d.places.size(); ++p) {
    const PlaceLabel l = parse_place_label(d.places[p].label);
    if (l.kind != PlaceKind::kPredicate) continue;
    auto [it, inserted] = by_key.emplace(l.merge_key(), p);
    if (inserted) continue;
    for (DraftTransition& t : d.transitions) {
      for (auto* arcs : {&t.in, &t.out, &t.inhibit, &t.test}) {
        std::vector<Arc> merged;
        for (const Arc& a : *arcs)
          detail::add_arc(merged, a.place == p ? it->second : a.place, a.multiplicity);
        *arcs = std::move(merged);
      }
    }
    d.places[p].removed = true;
  }
  const std::size_t original = d.places.size();
  is_complement.assign(original, false);
  auto is_input_of = [](const DraftTransition& t, PlaceIndex p) {
    return arc(t.out, p) || arc(t.test, p);
  };
  auto is_output_of = [](const DraftTransition& t, PlaceIndex p) {
    return arc(t.in, p) || arc(t.test, p);
  };
  for (PlaceIndex p = 0; p < original; ++p) {
    if (d.places[p].removed) continue;
    const PlaceLabel l = parse_place_label(d.places[p].label);
    if (l.kind == PlaceKind::kCounter) continue;  // communication structure: not complemented
    PlaceIndex negation;
    if (l.kind == PlaceKind::kPredicate) {
      const std::string key = complement(l).merge_key();
      auto it = by_key.find(key);
      if (it != by_key.end()) {
        negation = it->second;
      } else {
        DraftPlace np;
        np.label = predicate_label(l, !l.negated);
        np.id = np.label;
        np.origin = d.places[p].origin;
        negation = d.add_place(np);
        is_complement.push_back(false);
        by_key.emplace(key, negation);
      }
    } else {
      if (d.places[p].initial > 1)
        throw InputError(d.places[p].origin, std::string(to_string(model.kind)) + " model '" +
                                                 model.name + "': place '" + d.places[p].id +
                                                 "' starts with " +
                                                 std::to_string(d.places[p].initial) +
                                                 " tokens; the expansion needs safe models (§5.1)");
      DraftPlace np;
      np.label = "NOT_" + d.places[p].label;
      np.id = "NOT_" + d.places[p].id;
      np.initial = 1 - d.places[p].initial;
      np.origin = d.places[p].origin;
      negation = d.add_place(np);
      is_complement.push_back(true);
    }
    for (DraftTransition& t : d.transitions) {
      if (t.removed) continue;
      if (is_input_of(t, p) && !is_output_of(t, p) && !is_output_of(t, negation))
        detail::add_arc(t.in, negation);
      if (is_output_of(t, p) && !is_input_of(t, p) && !is_input_of(t, negation))
        detail::add_arc(t.out, negation);
    }
  }
  return d;
}

}  // namespace

std::string_view to_string(Role role) {
  switch (role) {
    case Role::kEnvironment:
      return "environment";
    case Role::kAction:
      return "action";
    case Role::kTask:
      return "task";
    case Role::kCommAction:
      return "communication action";
    case Role::kCommNetwork:
      return "communication network";
  }
  return "environment";
}

Net complement(const Model& model) {
  std::vector<bool> flags;
  return complement_draft(model, flags).build(model.name, model.origin);
}

namespace {

// Combinations of freely switching predicates beyond which the active reachability set is found
// on the task's own places instead of on every combination (2^12: up to six robots of the soccer
// keep the exact enumeration, and with it the order of their active markings).
constexpr std::size_t kMaxEnumeratedPredicates = 12;

// Whether every transition of the task only reads its predicates: tests, an input given back by an
// output of the same multiplicity, or inhibitors. Alg. 5.1.2 then leaves the predicates to switch
// on their own, and a transition's predicate arcs only ask for a combination of values.
bool reads_predicates_only(const Net& task) {
  for (const Transition& t : task.transitions())
    for (const Arc& a : t.inputs)
      if (task.place(a.place).parsed.kind == PlaceKind::kPredicate &&
          arc(t.outputs, a.place) != a.multiplicity)
        return false;
  for (const Transition& t : task.transitions())
    for (const Arc& a : t.outputs)
      if (task.place(a.place).parsed.kind == PlaceKind::kPredicate &&
          arc(t.inputs, a.place) != a.multiplicity)
        return false;
  return true;
}

std::string positive_key(const PlaceLabel& l) {
  return l.negated ? complement(l).merge_key() : l.merge_key();
}

// Alg. 5.1.2 for a task that only reads its predicates: every predicate whose two places the task
// has switches freely (the others stay false), so a non-predicate marking is active exactly when
// it is reachable by transitions whose predicate arcs ask for a consistent combination. Explores
// the task's non-predicate places alone: the same active markings, without 2^predicates states.

std::optional<ActiveSet> active_set_by_projection(const Net& task, std::size_t limit) {
  std::map<std::string, int> sides;  // the predicate's key → 1 positive, 2 negated, 3 both
  for (const Place& p : task.places())
    if (p.parsed.kind == PlaceKind::kPredicate)
      sides[positive_key(p.parsed)] |= p.parsed.negated ? 2 : 1;
  std::size_t free = 0;
  for (const auto& [key, s] : sides) free += s == 3 ? 1 : 0;
  if (free <= kMaxEnumeratedPredicates || !reads_predicates_only(task)) return std::nullopt;
  NetBuilder b(task.name() + "~active");
  ActiveSet out;
  std::vector<std::optional<PlaceIndex>> kept(task.place_count());
  for (PlaceIndex p = 0; p < task.place_count(); ++p) {
    if (task.place(p).parsed.kind == PlaceKind::kPredicate) continue;
    out.places.push_back(p);
    kept[p] = b.add_place(task.place(p).id, task.place(p).initial, task.place(p).origin);
  }
  for (const Transition& t : task.transitions()) {
    if (t.immediate() && t.weight == 0) continue;  // never fires
    std::map<std::string, bool> wanted;            // merge key → the value the arcs ask for
    bool satisfiable = true;
    auto want = [&](const Place& place, bool holds) {
      const std::string key = positive_key(place.parsed);
      const bool value = place.parsed.negated ? !holds : holds;
      if (sides[key] != 3 && value)
        satisfiable = false;  // a predicate that never switches is false
      const auto [it, fresh] = wanted.emplace(key, value);
      if (!fresh && it->second != value) satisfiable = false;
    };
    for (const auto* arcs : {&t.inputs, &t.tests})
      for (const Arc& a : *arcs) {
        const Place& place = task.place(a.place);
        if (place.parsed.kind != PlaceKind::kPredicate) continue;
        if (a.multiplicity > 1) satisfiable = false;  // a predicate place holds one token at most
        want(place, true);
      }
    for (const Arc& a : t.inhibitors) {
      const Place& place = task.place(a.place);
      if (place.parsed.kind == PlaceKind::kPredicate && a.multiplicity == 1) want(place, false);
    }
    if (!satisfiable) continue;
    Transition copy;
    copy.id = t.id;
    copy.timing = Timing::kImmediate;
    const TransitionIndex u = b.add_transition(copy);
    const auto add = [&](const std::vector<Arc>& arcs, NetBuilder::ArcKind kind) {
      for (const Arc& a : arcs)
        if (kept[a.place]) b.add_arc(u, kind, *kept[a.place], a.multiplicity, t.origin);
    };
    add(t.inputs, NetBuilder::ArcKind::kInput);
    add(t.outputs, NetBuilder::ArcKind::kOutput);
    add(t.tests, NetBuilder::ArcKind::kTest);
    add(t.inhibitors, NetBuilder::ArcKind::kInhibitor);
  }
  const Net projected = std::move(b).build_allow_empty();
  ExplorationOptions options;
  options.rule = FiringRule::kPlaceTransition;
  options.max_states = limit;
  const ExplorationResult r = explore(projected, options);
  if (r.status != ExplorationStatus::kComplete)
    throw InputError(
        task.place_count() ? task.place(0).origin : SourceLocation{},
        "task model '" + task.name() + "': its active reachability set (Alg. 5.1.2) is " +
            (r.status == ExplorationStatus::kUnbounded ? "unbounded"
                                                       : "larger than " + std::to_string(limit)) +
            "; the expansion needs bounded tasks (Prop. 5.1.2)");
  for (StateIndex s = 0; s < r.graph.size(); ++s) out.markings.push_back(r.graph.marking(s));
  return out;
}

}  // namespace

ActiveSet active_reachability_set(const Net& task, std::size_t limit, bool enumerate) {
  if (!enumerate)
    if (std::optional<ActiveSet> projected = active_set_by_projection(task, limit))
      return *projected;
  // Alg. 5.1.2: every predicate may switch in any state; all predicates start false.
  NetDraft d = NetDraft::from(task);
  std::map<std::string, PlaceIndex> predicates;
  for (PlaceIndex p = 0; p < d.places.size(); ++p) {
    const PlaceLabel l = parse_place_label(d.places[p].label);
    if (l.kind == PlaceKind::kPredicate) {
      predicates.emplace(l.merge_key(), p);
      d.places[p].initial = l.negated ? 1 : 0;
    }
  }
  for (const auto& [key, p] : predicates) {
    const PlaceLabel l = parse_place_label(d.places[p].label);
    if (l.negated) continue;
    auto neg = predicates.find(complement(l).merge_key());
    if (neg == predicates.end()) continue;
    for (int direction = 0; direction < 2; ++direction) {
      DraftTransition t;
      t.meta.id = (direction ? "~set:" : "~clear:") + d.places[p].id;
      t.meta.timing = Timing::kImmediate;
      t.in.push_back({direction ? neg->second : p, 1});
      t.out.push_back({direction ? p : neg->second, 1});
      d.add_transition(std::move(t));
    }
  }
  for (DraftTransition& t : d.transitions)
    if (t.meta.immediate() && t.meta.weight == 0) t.removed = true;  // never fires
  const Net extended = d.build(task.name() + "~extended");
  ExplorationOptions options;
  options.rule = FiringRule::kPlaceTransition;
  options.max_states = limit;
  const ExplorationResult r = explore(extended, options);
  if (r.status != ExplorationStatus::kComplete)
    throw InputError(
        task.place_count() ? task.place(0).origin : SourceLocation{},
        "task model '" + task.name() + "': its active reachability set (Alg. 5.1.2) is " +
            (r.status == ExplorationStatus::kUnbounded ? "unbounded"
                                                       : "larger than " + std::to_string(limit)) +
            "; the expansion needs bounded tasks (Prop. 5.1.2)");
  ActiveSet out;
  for (PlaceIndex p = 0; p < task.place_count(); ++p)
    if (task.place(p).parsed.kind != PlaceKind::kPredicate) out.places.push_back(p);
  std::map<std::vector<Tokens>, std::size_t> seen;
  for (StateIndex s = 0; s < r.graph.size(); ++s) {
    std::vector<Tokens> reduced;
    for (PlaceIndex p : out.places) reduced.push_back(r.graph.tokens(s, p));
    if (seen.emplace(reduced, out.markings.size()).second)
      out.markings.push_back(std::move(reduced));
  }
  return out;
}

namespace {

class Composer {
 public:
  explicit Composer(const ExpansionRequest& request) : request_(request) {
    for (const Model& m : request.models) {
      if (!models_.emplace(m.name, &m).second)
        throw InputError(m.origin, "two models are named '" + m.name + "'");
    }
  }

  ExpandedNet run() {
    std::vector<const Model*> environment, joint;
    if (request_.environment.empty()) {
      for (const Model& m : request_.models)
        if (m.kind == ModelKind::kEnvironment)
          environment.push_back(&m);
        else if (m.kind == ModelKind::kJoint)
          joint.push_back(&m);
    } else {
      for (const std::string& name : request_.environment) {
        const auto it = models_.find(name);
        if (it != models_.end() && it->second->kind == ModelKind::kJoint)
          joint.push_back(it->second);
        else
          environment.push_back(&model(name, ModelKind::kEnvironment, request_.origin));
      }
    }
    for (const Model* env : environment)
      add_model(*env, unique(env->name), 0, Role::kEnvironment, robot_of(env->name, ""));
    if (request_.base_tasks.empty()) throw InputError(request_.origin, "no base task to expand");
    for (const std::string& base : request_.base_tasks) {
      const Model& m = model(base, ModelKind::kTask, request_.origin);
      ancestry_.clear();
      add_model(m, unique(m.name), -1, Role::kTask, robot_of(m.name, ""), true);
    }
    while (!tasks_.empty()) {
      const Macro macro = tasks_.front();
      tasks_.pop_front();
      expand_task(macro);
    }
    while (!actions_.empty()) {
      const Macro macro = actions_.front();
      actions_.pop_front();
      const PlaceLabel l = parse_place_label(d_.places[macro.place].label);
      if (l.kind == PlaceKind::kMessage)
        expand_message(macro, l);
      else
        expand_action(macro, l);
    }
    add_contests();
    for (const Model* m : joint) add_joint(*m);
    set_initial_predicates();
    return finish();
  }

 private:
  struct Macro {
    PlaceIndex place;
    int parent_priority;
    std::string robot;
    std::string parent;
    std::vector<std::string> ancestry;  // the task models from the base task down to the parent
  };

  const Model& model(const std::string& name, ModelKind kind, const SourceLocation& where) const {
    auto it = models_.find(name);
    if (it == models_.end() || it->second->kind != kind)
      throw InputError(where, "no " + std::string(to_string(kind)) + " model named '" + name + "'");
    return *it->second;
  }

  std::string robot_of(const std::string& name, const std::string& inherited) const {
    std::string best;
    for (const std::string& r : request_.robots)
      if (name.rfind(r, 0) == 0 && r.size() > best.size() && name.size() > r.size() &&
          !std::isdigit(static_cast<unsigned char>(name[r.size()])))
        best = r;
    return best.empty() ? inherited : best;
  }

  std::string unique(const std::string& base) {
    std::string name = base;
    for (int k = 2; !instance_names_.insert(name).second; ++k)
      name = base + "#" + std::to_string(k);
    return name;
  }

  PlaceIndex shared_place(const PlaceLabel& l, const SourceLocation& origin) {
    const std::string key = l.merge_key();
    if (auto it = shared_.find(key); it != shared_.end()) return it->second;
    DraftPlace p;
    p.label = l.kind == PlaceKind::kPredicate ? predicate_label(l, l.negated) : "c." + l.name;
    p.id = p.label;
    p.origin = origin;
    const PlaceIndex index = d_.add_place(p);
    place_origin_.push_back(
        {l.kind == PlaceKind::kPredicate ? Role::kEnvironment : Role::kCommNetwork, "", "", ""});
    shared_.emplace(key, index);
    return index;
  }

  PlaceIndex shared_predicate(const std::string& name, bool negated) {
    PlaceLabel l;
    l.kind = PlaceKind::kPredicate;
    l.name = name;
    l.negated = negated;
    return shared_place(l, request_.origin);
  }

  PlaceIndex shared_counter(const std::string& name) {
    PlaceLabel l;
    l.kind = PlaceKind::kCounter;
    l.name = name;
    return shared_place(l, request_.origin);
  }

  PlaceIndex new_place(const std::string& id, const std::string& label, Tokens initial,
                       const SourceLocation& origin, const Origin& who) {
    const PlaceIndex p = d_.add_place({id, label, initial, origin, false});
    place_origin_.push_back(who);
    return p;
  }

  std::string unique_transition_id(const std::string& base) {
    std::string id = base;
    for (int k = 2; transition_ids_.count(id); ++k) id = base + "." + std::to_string(k);
    return id;
  }

  TransitionIndex new_transition(DraftTransition t, const Origin& who) {
    transition_ids_.insert(t.meta.id);
    const TransitionIndex index = d_.add_transition(std::move(t));
    transition_origin_.push_back(who);
    return index;
  }

  struct Added {
    std::vector<PlaceIndex> place;  // model place → composed place
    std::vector<bool> complement;   // per model place (of the complemented model)
    std::vector<TransitionIndex> transitions;
    Net complemented;
  };

  // A model's transition under a new id, its arcs left for the caller to map.
  static DraftTransition without_arcs(const Transition& t, const std::string& id) {
    DraftTransition dt;
    dt.meta = t;
    dt.meta.inputs.clear();
    dt.meta.outputs.clear();
    dt.meta.inhibitors.clear();
    dt.meta.tests.clear();
    dt.meta.id = id;
    dt.meta.label = id;
    return dt;
  }

  // Adds the complemented model; immediate transitions get `priority`.
  Added add_model(const Model& m, const std::string& instance, int priority, Role role,
                  const std::string& robot, bool base = false) {
    Added added;
    NetDraft c = complement_draft(m, added.complement);
    added.complemented = c.build(m.name, m.origin);
    // Map the built (compacted) places back: build() skips removed places, keeping order.
    std::vector<PlaceIndex> draft_to_built(c.places.size(), 0);
    std::vector<bool> built_complement;
    for (PlaceIndex p = 0, k = 0; p < c.places.size(); ++p) {
      if (c.places[p].removed) continue;
      draft_to_built[p] = k++;
      built_complement.push_back(added.complement[p]);
    }
    added.complement = built_complement;
    const Net& net = added.complemented;
    const Origin who{role, m.name, instance, robot};
    for (PlaceIndex p = 0; p < net.place_count(); ++p) {
      const Place& place = net.place(p);
      const PlaceKind kind = place.parsed.kind;
      if (kind == PlaceKind::kPredicate || kind == PlaceKind::kCounter) {
        added.place.push_back(shared_place(place.parsed, place.origin));
      } else {
        added.place.push_back(
            new_place(instance + ":" + place.id, place.label, place.initial, place.origin, who));
        if (!added.complement[p] && (kind == PlaceKind::kTask || kind == PlaceKind::kAction ||
                                     kind == PlaceKind::kMessage)) {
          // A task or action named for a robot belongs to it; a message place belongs to the robot
          // of the task that runs it (its name names both ends).
          const std::string owner =
              kind == PlaceKind::kMessage ? robot : robot_of(place.parsed.name, robot);
          Macro macro{added.place.back(), priority, owner, instance, ancestry_};
          macro.ancestry.push_back(m.name);
          (kind == PlaceKind::kTask ? tasks_ : actions_).push_back(macro);
        }
      }
    }
    (void)base;
    for (const Transition& t : net.transitions()) {
      DraftTransition dt = without_arcs(t, instance + "." + t.id);
      if (dt.meta.immediate()) dt.meta.priority = priority;
      // Each instance decides on its own: its decision is named after it, as its transitions are.
      if (!dt.meta.decision.empty()) dt.meta.decision = instance + "." + dt.meta.decision;
      for (const Arc& a : t.inputs) detail::add_arc(dt.in, added.place[a.place], a.multiplicity);
      for (const Arc& a : t.outputs) detail::add_arc(dt.out, added.place[a.place], a.multiplicity);
      for (const Arc& a : t.inhibitors)
        detail::add_arc(dt.inhibit, added.place[a.place], a.multiplicity);
      for (const Arc& a : t.tests) detail::add_arc(dt.test, added.place[a.place], a.multiplicity);
      added.transitions.push_back(new_transition(std::move(dt), who));
    }
    instances_.push_back({instance, m.name, robot, m.kind, 0, priority, std::nullopt, {}, {}});
    return added;
  }

  const std::string& where_text(PlaceIndex p) const { return d_.places[p].id; }

  void expand_task(const Macro& macro) {
    const PlaceLabel l = parse_place_label(d_.places[macro.place].label);
    const Model& m = model_for(macro, l, ModelKind::kTask);
    const int priority = macro.parent_priority - 1;
    const std::string instance = unique(m.name);
    // Which transitions of the parent start and stop the task, before the child is added.
    std::vector<TransitionIndex> starts, stops;
    for (TransitionIndex t = 0; t < d_.transitions.size(); ++t) {
      const DraftTransition& tr = d_.transitions[t];
      if (tr.removed) continue;
      const bool in = arc(tr.in, macro.place) > 0, out = arc(tr.out, macro.place) > 0;
      if (out && !in) starts.push_back(t);
      if (in && !out) stops.push_back(t);
    }
    // A task that contains itself, directly or through others, would expand for ever.
    if (std::find(macro.ancestry.begin(), macro.ancestry.end(), m.name) != macro.ancestry.end()) {
      std::string cycle;
      for (auto it = std::find(macro.ancestry.begin(), macro.ancestry.end(), m.name);
           it != macro.ancestry.end(); ++it)
        cycle += *it + " → ";
      throw InputError(d_.places[macro.place].origin, "task '" + m.name +
                                                          "' contains itself: " + cycle + m.name +
                                                          " (a task hierarchy is a tree, §5.1)");
    }
    ancestry_ = macro.ancestry;
    Added child = add_model(m, instance, priority, Role::kTask, robot_of(m.name, macro.robot));
    const ActiveSet active = active_reachability_set(child.complemented);
    {
      ExpandedNet::Instance& record = instances_.back();
      record.active_markings = active.markings.size();
      record.macro = macro.place;
      for (PlaceIndex p : active.places) record.places.push_back(child.place[p]);
      record.active = active.markings;
    }
    for (TransitionIndex t : child.transitions)
      detail::add_arc(d_.transitions[t].test, macro.place);
    std::vector<PlaceIndex> nots;
    for (PlaceIndex p : active.places)
      if (child.complement[p]) nots.push_back(child.place[p]);
    auto marked = [&](std::size_t j) {
      std::vector<PlaceIndex> out;
      for (std::size_t k = 0; k < active.places.size(); ++k)
        if (active.markings[j][k]) out.push_back(child.place[active.places[k]]);
      return out;
    };
    // Alg. 5.1.5: starting the task puts it in its initial reduced marking...
    const std::vector<PlaceIndex> initial = marked(0);
    for (TransitionIndex t : starts) {
      DraftTransition& tr = d_.transitions[t];
      for (PlaceIndex q : initial) detail::add_arc(tr.out, q);
      for (PlaceIndex q : nots) detail::add_arc(tr.in, q);
      reads_as_tests(tr);
    }
    // ...and stopping it empties it from whichever active marking it is in.
    for (TransitionIndex t : stops) {
      const DraftTransition original = d_.transitions[t];
      const Origin who = transition_origin_[t];
      for (std::size_t j = 0; j < active.markings.size(); ++j) {
        DraftTransition variant = original;
        if (j > 0)
          variant.meta.id = unique_transition_id(original.meta.id + "~" + std::to_string(j));
        variant.meta.label = variant.meta.id;
        for (PlaceIndex q : marked(j)) detail::add_arc(variant.in, q);
        for (PlaceIndex q : nots) detail::add_arc(variant.out, q);
        reads_as_tests(variant);
        if (j == 0)
          d_.transitions[t] = std::move(variant);
        else
          new_transition(std::move(variant), who);
      }
    }
    if (d_.places[macro.place].initial == 0) {
      for (PlaceIndex p : active.places)
        d_.places[child.place[p]].initial = child.complement[p] ? 1 : 0;
    }
  }

  const Model& model_for(const Macro& macro, const PlaceLabel& l, ModelKind kind) const {
    auto it = models_.find(l.name);
    if (it == models_.end() || it->second->kind != kind)
      throw InputError(d_.places[macro.place].origin,
                       std::string(to_string(kind)) + " place '" + d_.places[macro.place].label +
                           "' in '" + macro.parent + "' refers to no " +
                           std::string(to_string(kind)) + " model named '" + l.name + "'");
    return *it->second;
  }

  void expand_action(const Macro& macro, const PlaceLabel& l) {
    const Model& m = model_for(macro, l, ModelKind::kAction);
    const std::string instance = unique(m.name);
    const Added child = add_model(m, instance, macro.parent_priority - 1, Role::kAction,
                                  robot_of(m.name, macro.robot));
    for (TransitionIndex t : child.transitions)
      detail::add_arc(d_.transitions[t].test, macro.place);
    action_places_[m.name].push_back(macro.place);
    for (const auto& [t, contest] : m.contest)
      contests_.push_back({child.transitions[t], contest, m.name});
    if (!m.phases.empty())
      add_phase_chains(m, child, macro, instance,
                       {Role::kAction, m.name, instance, robot_of(m.name, macro.robot)});
  }

  // A transition that waits for a contest (Contest in model.hpp), or a reset that gives a chain
  // back to idle when its contest no longer holds; known once every action is in the net.
  struct PendingContest {
    TransitionIndex transition;
    Contest contest;
    std::string model;
  };

  // The places the contest's rivals run in (an action a robot runs in several tasks has one place
  // per task); none when no task runs them.
  std::vector<PlaceIndex> rival_places(const PendingContest& c) const {
    std::vector<PlaceIndex> out;
    for (const std::string& rival : c.contest.rivals) {
      const auto m = models_.find(rival);
      if (m == models_.end() || m->second->kind != ModelKind::kAction)
        throw InputError(c.contest.origin, "action model '" + c.model + "' competes with '" +
                                               rival + "', which is no action model");
      if (const auto it = action_places_.find(rival); it != action_places_.end())
        out.insert(out.end(), it->second.begin(), it->second.end());
    }
    return out;
  }

  // `alone`: the transition also needs every rival's place empty. Contested: it needs one marked —
  // one copy per rival place, each with the places before it empty, so that exactly one copy is
  // enabled while any rival runs (named .2, .3 … as joint events are); with no rival in the net
  // it can never fire and is left out.
  void add_contests() {
    for (const PendingContest& c : contests_) {
      const std::vector<PlaceIndex> rivals = rival_places(c);
      DraftTransition& t = d_.transitions[c.transition];
      if (c.contest.alone) {
        for (PlaceIndex p : rivals) detail::add_arc(t.inhibit, p);
        continue;
      }
      if (rivals.empty()) {
        t.removed = true;
        continue;
      }
      const DraftTransition original = t;
      const Origin who = transition_origin_[c.transition];
      for (std::size_t k = 0; k < rivals.size(); ++k) {
        DraftTransition variant = original;
        if (k > 0) {
          variant.meta.id = unique_transition_id(original.meta.id + "." + std::to_string(k + 1));
          variant.meta.label = variant.meta.id;
        }
        detail::add_arc(variant.test, rivals[k]);
        for (std::size_t j = 0; j < k; ++j) detail::add_arc(variant.inhibit, rivals[j]);
        if (k == 0)
          d_.transitions[c.transition] = std::move(variant);
        else
          new_transition(std::move(variant), who);
      }
    }
  }

  // A joint model's events, once every action is in the net: one transition per event and per
  // combination of the places its actions run in (an action a robot runs in several tasks has one
  // place per task), reading those places and changing the shared predicates as written. An event
  // whose action no task runs cannot happen and is left out.
  void add_joint(const Model& m) {
    const Net& net = m.net;
    const std::string instance = unique(m.name);
    const Origin who{Role::kEnvironment, m.name, instance, ""};
    std::vector<std::optional<PlaceIndex>> predicate(net.place_count());
    for (PlaceIndex p = 0; p < net.place_count(); ++p)
      if (net.place(p).parsed.kind == PlaceKind::kPredicate)
        predicate[p] = shared_place(net.place(p).parsed, net.place(p).origin);
    for (const Transition& t : net.transitions()) {
      std::vector<const std::vector<PlaceIndex>*> running;
      for (const Arc& a : t.tests) {
        if (predicate[a.place]) continue;
        const auto it = action_places_.find(net.place(a.place).parsed.name);
        running.push_back(it == action_places_.end() ? nullptr : &it->second);
      }
      if (std::find(running.begin(), running.end(), nullptr) != running.end()) continue;
      std::vector<std::size_t> pick(running.size(), 0);
      for (bool more = true; more;) {
        DraftTransition dt = without_arcs(t, unique_transition_id(instance + "." + t.id));
        for (const Arc& a : t.inputs) detail::add_arc(dt.in, *predicate[a.place], a.multiplicity);
        for (const Arc& a : t.outputs) detail::add_arc(dt.out, *predicate[a.place], a.multiplicity);
        for (const Arc& a : t.inhibitors)
          detail::add_arc(dt.inhibit, *predicate[a.place], a.multiplicity);
        for (const Arc& a : t.tests)
          if (predicate[a.place]) detail::add_arc(dt.test, *predicate[a.place], a.multiplicity);
        for (std::size_t k = 0; k < running.size(); ++k)
          detail::add_arc(dt.test, (*running[k])[pick[k]]);
        new_transition(std::move(dt), who);
        more = false;
        for (std::size_t k = 0; k < running.size() && !more; ++k) {
          if (++pick[k] < running[k]->size())
            more = true;
          else
            pick[k] = 0;
        }
      }
    }
    instances_.push_back({instance, m.name, "", m.kind, 0, 0, std::nullopt, {}, {}});
  }

  // The composed place of a predicate place of model `m` (before complementing), or of its
  // negation.
  PlaceIndex composed_predicate(const Model& m, const Added& child, PlaceIndex p,
                                bool negation) const {
    const PlaceLabel& l = m.net.place(p).parsed;
    const std::string key = negation ? complement(l).merge_key() : l.merge_key();
    for (PlaceIndex q = 0; q < child.complemented.place_count(); ++q)
      if (child.complemented.place(q).parsed.kind == PlaceKind::kPredicate &&
          child.complemented.place(q).parsed.merge_key() == key)
        return child.place[q];
    throw InputError(m.net.place(p).origin,
                     "action model '" + m.name + "': no place for '" + m.net.place(p).id + "'");
  }

  // Phase chains (docs/model-format.md): per chain an `idle` place holding its one token, per
  // branch a `start` place (several branches: an immediate chooses one by weight) and one place per
  // stage, and a `done` place; the stages move the token along while the action runs and the
  // chain's conditions hold; a transition after the chain takes it from `done` back to idle.
  // Immediates give it back to idle when a condition fails or the action stops, so a chain always
  // starts afresh (enabling memory). idle + the chain's other places = 1 is a P-semiflow: every
  // chain place is safe.
  void add_phase_chains(const Model& m, const Added& child, const Macro& macro,
                        const std::string& instance, const Origin& who) {
    std::vector<PlaceIndex> idle(m.phases.size()), done(m.phases.size());
    for (std::size_t c = 0; c < m.phases.size(); ++c) {
      const PhaseChain& chain = m.phases[c];
      ChainBuild b{chain, instance, macro, who, macro.parent_priority - 1, {}, {}};
      for (PlaceIndex p : chain.conditions) {
        b.conditions.push_back(composed_predicate(m, child, p, false));
        b.failures.push_back({m.net.place(p).parsed.name, composed_predicate(m, child, p, true)});
      }
      idle[c] = new_place(instance + ":" + chain.name + ".idle", chain.name + ".idle", 1,
                          chain.origin, who);
      done[c] = new_place(instance + ":" + chain.name + ".done", chain.name + ".done", 0,
                          chain.origin, who);
      for (std::size_t k = 0; k < chain.branches.size(); ++k) {
        const std::string branch =
            chain.branches.size() == 1 ? chain.name : chain.name + ".b" + std::to_string(k + 1);
        PlaceIndex from = idle[c];
        if (chain.branches.size() > 1) {
          const PlaceIndex start = new_place(instance + ":" + branch, branch, 0, chain.origin, who);
          DraftTransition choose = chain_transition(b, branch + ".start", from, start);
          choose.meta.timing = Timing::kImmediate;
          choose.meta.weight = chain.branches[k].weight;
          choose.meta.priority = b.priority;
          chain_contest(b, new_transition(std::move(choose), who));
          add_resets(b, start, idle[c], branch);
          from = start;
        }
        const std::vector<double>& rates = chain.branches[k].rates;
        for (std::size_t j = 0; j < rates.size(); ++j) {
          const std::string stage = branch + "." + std::to_string(j + 1);
          const bool last = j + 1 == rates.size();
          const PlaceIndex to =
              last ? done[c] : new_place(instance + ":" + stage, stage, 0, chain.origin, who);
          DraftTransition t = chain_transition(b, stage, from, to);
          t.meta.rate = rates[j];
          chain_contest(b, new_transition(std::move(t), who));
          if (!last) add_resets(b, to, idle[c], stage);
          from = to;
        }
      }
      add_resets(b, done[c], idle[c], chain.name + ".done");
    }
    for (const auto& [t, c] : m.after) {
      DraftTransition& outcome = d_.transitions[child.transitions[t]];
      detail::add_arc(outcome.in, done[c]);
      detail::add_arc(outcome.out, idle[c]);
    }
  }

  struct ChainBuild {
    const PhaseChain& chain;
    const std::string& instance;
    const Macro& macro;
    const Origin& who;
    int priority;
    std::vector<PlaceIndex> conditions;
    std::vector<std::pair<std::string, PlaceIndex>>
        failures;  // predicate name, its negation's place
  };

  // A step of a chain: from one of its places to the next while the conditions hold and the
  // action runs (exponential; the caller sets the rate or makes it immediate).
  DraftTransition chain_transition(const ChainBuild& b, const std::string& name, PlaceIndex from,
                                   PlaceIndex to) {
    DraftTransition t;
    t.meta.id = unique_transition_id(b.instance + "." + name);
    t.meta.label = t.meta.id;
    t.meta.timing = Timing::kExponential;
    t.meta.origin = b.chain.origin;
    t.in = {{from, 1}};
    t.out = {{to, 1}};
    for (PlaceIndex q : b.conditions) detail::add_arc(t.test, q);
    detail::add_arc(t.test, b.macro.place);
    return t;
  }

  // The immediates that give a chain's token back to idle from `place`: one per condition (its
  // negation marked) and one for the action stopping (its place empty).
  void add_resets(const ChainBuild& b, PlaceIndex place, PlaceIndex idle, const std::string& name) {
    auto reset = [&](const std::string& why) {
      DraftTransition r;
      r.meta.id = unique_transition_id(b.instance + "." + name + ".reset." + why);
      r.meta.label = r.meta.id;
      r.meta.timing = Timing::kImmediate;
      r.meta.priority = b.priority;
      r.meta.origin = b.chain.origin;
      r.in = {{place, 1}};
      r.out = {{idle, 1}};
      return r;
    };
    for (const auto& [predicate, negation] : b.failures) {
      DraftTransition r = reset(predicate);
      detail::add_arc(r.test, negation);
      new_transition(std::move(r), b.who);
    }
    DraftTransition stopped = reset("stopped");
    detail::add_arc(stopped.inhibit, b.macro.place);
    new_transition(std::move(stopped), b.who);
    // A contested chain goes back when no rival runs any more; one that runs alone when one starts.
    if (b.chain.contest) {
      Contest ended = *b.chain.contest;
      ended.alone = !ended.alone;
      contests_.push_back(
          {new_transition(reset(ended.alone ? "alone" : "contested"), b.who), ended, b.who.model});
    }
  }

  // A stage of a chain with a contest advances only while the contest holds.
  void chain_contest(const ChainBuild& b, TransitionIndex t) {
    if (b.chain.contest) contests_.push_back({t, *b.chain.contest, b.who.model});
  }

  void expand_message(const Macro& macro, const PlaceLabel& l) {
    // m.<Rs>Send<Rr>_<msg> or m.<Rr>Recv<Rs>_<msg>.
    std::string own, verb, peer, message;
    for (const std::string& a : request_.robots) {
      for (const char* v : {"Send", "Recv"}) {
        const std::string head = a + v;
        if (l.name.rfind(head, 0) != 0) continue;
        for (const std::string& b : request_.robots) {
          if (b == a || l.name.compare(head.size(), b.size() + 1, b + "_") != 0) continue;
          own = a;
          verb = v;
          peer = b;
          message = l.name.substr(head.size() + b.size() + 1);
        }
      }
    }
    const DraftPlace place = d_.places[macro.place];  // a copy: adding places reallocates
    if (own.empty() || message.empty())
      throw InputError(place.origin,
                       "communication action place '" + place.label + "' in '" + macro.parent +
                           "' must be named m.<Rs>Send<Rr>_<message> or m.<Rr>Recv<Rs>_<message> "
                           "with robots of the scenario (§4.3)");
    if (!macro.robot.empty() && macro.robot != own)
      throw InputError(place.origin, "communication action place '" + place.label +
                                         "' is in a task of robot " + macro.robot + "; only " +
                                         own + " can run it (§4.3)");
    message_kinds_.insert(message);
    const int priority = macro.parent_priority - 1;
    const std::string instance = macro.parent + "/" + l.name;
    const Origin who{Role::kCommAction, (verb == "Send" ? "Send_" : "Recv_") + message, instance,
                     own};
    const PlaceIndex running =
        new_place(place.id + "/running", place.label + "/running", 0, place.origin, who);
    stages_[macro.place].push_back(running);
    std::vector<TransitionIndex> created;
    auto immediate = [&](const std::string& id) {
      DraftTransition t;
      t.meta.id = instance + "." + id;
      t.meta.label = t.meta.id;
      t.meta.timing = Timing::kImmediate;
      t.meta.priority = priority;
      t.meta.origin = place.origin;
      return t;
    };
    if (verb == "Send" &&
        request_.comm.for_message(message).semantics == CommSemantics::kRendezvous) {
      created = add_rendezvous_send(macro, place, {own, peer, message, instance, who}, running,
                                    immediate);
    } else if (verb == "Send") {
      const PlaceIndex sent = shared_predicate(own + "Sent" + peer + "_" + message, false);
      const PlaceIndex not_sent = shared_predicate(own + "Sent" + peer + "_" + message, true);
      const PlaceIndex flight = shared_counter(own + "To" + peer + "_" + message);
      const PlaceIndex sending =
          new_place(place.id + "/sending", place.label + "/sending", 0, place.origin, who);
      stages_[macro.place].push_back(sending);
      // Activation resets Sent; then the message is handed to the network in zero time.
      created = reset_sent(macro.place, sent, not_sent, sending, who, immediate);
      DraftTransition c = immediate("hand_over");
      c.in = {{sending, 1}, {not_sent, 1}};
      c.out = {{running, 1}, {sent, 1}, {flight, 1}};
      created.push_back(new_transition(std::move(c), who));
      add_network(own, peer, message, flight);
    } else {
      const PlaceIndex got = shared_predicate(own + "Got" + peer + "_" + message, false);
      const PlaceIndex not_got = shared_predicate(own + "Got" + peer + "_" + message, true);
      const PlaceIndex counter = shared_counter(own + "Recv" + peer + "_" + message);
      // Activation resets Got; while the action runs the counter holds its token.
      DraftTransition a = immediate("reset_got");
      a.in = {{macro.place, 1}, {got, 1}};
      a.out = {{running, 1}, {not_got, 1}, {counter, 1}};
      DraftTransition b = immediate("reset_clear");
      b.in = {{macro.place, 1}};
      b.test = {{not_got, 1}};
      b.out = {{running, 1}, {counter, 1}};
      created = {new_transition(std::move(a), who), new_transition(std::move(b), who)};
      move_outputs(macro.place, running, created, counter);
      return;
    }
    move_outputs(macro.place, running, created, std::nullopt);
  }

  // A transition of the network: immediate (priority 0) for the instantaneous model, otherwise
  // exponential at `rate`.
  static DraftTransition network_transition(const std::string& id, const SourceLocation& origin,
                                            CommKind kind, double rate) {
    DraftTransition t;
    t.meta.id = id;
    t.meta.label = id;
    t.meta.origin = origin;
    if (kind == CommKind::kInstantaneous) {
      t.meta.timing = Timing::kImmediate;
      t.meta.priority = 0;
    } else {
      t.meta.timing = Timing::kExponential;
      t.meta.rate = rate;
    }
    return t;
  }

  // A Send's activation (both semantics): Sent is reset (or already false) and the token moves
  // on to `sending`.
  template <typename Immediate>
  std::vector<TransitionIndex> reset_sent(PlaceIndex macro, PlaceIndex sent, PlaceIndex not_sent,
                                          PlaceIndex sending, const Origin& who,
                                          Immediate immediate) {
    DraftTransition a = immediate("reset_sent");
    a.in = {{macro, 1}, {sent, 1}};
    a.out = {{sending, 1}, {not_sent, 1}};
    DraftTransition b = immediate("reset_clear");
    b.in = {{macro, 1}};
    b.test = {{not_sent, 1}};
    b.out = {{sending, 1}};
    return {new_transition(std::move(a), who), new_transition(std::move(b), who)};
  }

  struct SendAction {
    std::string sender, receiver, message;
    std::string instance;  // <task>/<m. place name>
    Origin who;
  };

  // The thesis's Send (§4.3.1): activation resets Sent and puts the message in `sending`, inside
  // the action; it is delivered from there (rate λs, only while the receiver's counter says it
  // listens: Sent and Got true) or lost (rate λf), and either way the action reaches `running`,
  // which the plan's transitions out of the Send now leave from (Alg. 5.1.4). With delay_stages
  // k, the first k − 1 stages of the Erlang delay are places of the action too.
  template <typename Immediate>
  std::vector<TransitionIndex> add_rendezvous_send(const Macro& macro, const DraftPlace& place,
                                                   const SendAction& s, PlaceIndex running,
                                                   Immediate immediate) {
    const std::string sent_name = s.sender + "Sent" + s.receiver + "_" + s.message;
    const PlaceIndex sent = shared_predicate(sent_name, false);
    const PlaceIndex not_sent = shared_predicate(sent_name, true);
    const PlaceIndex sending =
        new_place(place.id + "/sending", place.label + "/sending", 0, place.origin, s.who);
    stages_[macro.place].push_back(sending);
    std::vector<TransitionIndex> created =
        reset_sent(macro.place, sent, not_sent, sending, s.who, immediate);
    const CommModel& comm = request_.comm.for_message(s.message);
    const std::string link = "Network." + s.sender + "To" + s.receiver + "_" + s.message;
    const Origin network{Role::kCommNetwork, std::string(to_string(comm.kind)), link, ""};
    const int k = comm.kind == CommKind::kInstantaneous ? 1 : comm.delay_stages;
    const double mu = comm.rates.success + comm.rates.failure;
    auto transition = [&](const std::string& id, double rate) {
      return network_transition(s.instance + "." + id, place.origin, comm.kind, rate);
    };
    ExpandedNet::RendezvousSend record{s.sender, s.receiver, s.message, sending,
                                       running,  {sending},  "",        ""};
    PlaceIndex last = sending;
    for (int i = 1; i < k; ++i) {
      const std::string stage = "/delay_stage_" + std::to_string(i);
      const PlaceIndex next =
          new_place(place.id + stage, place.label + stage, 0, place.origin, s.who);
      stages_[macro.place].push_back(next);
      record.stages.push_back(next);
      DraftTransition t = transition("delay_" + std::to_string(i), k * mu);
      t.in = {{last, 1}};
      t.out = {{next, 1}};
      new_transition(std::move(t), network);
      last = next;
    }
    const std::string got_name = s.receiver + "Got" + s.sender + "_" + s.message;
    const PlaceIndex got = shared_predicate(got_name, false);
    const PlaceIndex not_got = shared_predicate(got_name, true);
    const PlaceIndex listening = shared_counter(s.receiver + "Recv" + s.sender + "_" + s.message);
    // Delivered: one transition per (Sent, Got) before it — another Send of the same link may
    // have set Sent, an earlier message Got.
    for (const bool sent_before : {false, true}) {
      for (const bool got_before : {false, true}) {
        DraftTransition t = transition(
            std::string("delivered") + (sent_before ? "_sent" : "") + (got_before ? "_again" : ""),
            k * comm.rates.success);
        t.in = {{last, 1}};
        t.test = {{listening, 1}};
        t.out = {{running, 1}};
        detail::add_arc(sent_before ? t.test : t.in, sent_before ? sent : not_sent);
        if (!sent_before) detail::add_arc(t.out, sent);
        detail::add_arc(got_before ? t.test : t.in, got_before ? got : not_got);
        if (!got_before) detail::add_arc(t.out, got);
        if (!sent_before && !got_before) record.delivered = t.meta.id;
        new_transition(std::move(t), network);
      }
    }
    if (comm.kind == CommKind::kDelayLoss && comm.rates.failure > 0) {
      DraftTransition lost = transition("lost", k * comm.rates.failure);
      lost.in = {{last, 1}};
      lost.out = {{running, 1}};
      record.lost = lost.meta.id;
      new_transition(std::move(lost), network);
    }
    rendezvous_.push_back(std::move(record));
    return created;
  }

  // Alg. 5.1.4: whatever ended the macro place now ends the running communication action (and,
  // for a receiver, gives back its counter token).
  void move_outputs(PlaceIndex macro, PlaceIndex running, const std::vector<TransitionIndex>& own,
                    std::optional<PlaceIndex> counter) {
    for (TransitionIndex t = 0; t < d_.transitions.size(); ++t) {
      if (std::find(own.begin(), own.end(), t) != own.end()) continue;
      DraftTransition& tr = d_.transitions[t];
      if (tr.removed) continue;
      const Tokens in = arc(tr.in, macro), test = arc(tr.test, macro);
      if (!in && !test) continue;
      if (in) {
        remove_arc(tr.in, macro);
        detail::add_arc(tr.in, running, in);
        if (counter) detail::add_arc(tr.in, *counter);
      }
      if (test) {
        remove_arc(tr.test, macro);
        detail::add_arc(tr.test, running, test);
      }
    }
  }

  struct NetworkLink {
    std::string instance;  // Network.<sender>To<receiver>_<message>
    Origin who;
    const CommModel& comm;
    PlaceIndex got, not_got, listening;
  };

  void add_network(const std::string& sender, const std::string& receiver,
                   const std::string& message, PlaceIndex flight) {
    if (!network_.insert(d_.places[flight].id).second) return;
    const CommModel& comm = request_.comm.for_message(message);
    const std::string instance = "Network." + sender + "To" + receiver + "_" + message;
    const NetworkLink link{instance,
                           {Role::kCommNetwork, std::string(to_string(comm.kind)), instance, ""},
                           comm,
                           shared_predicate(receiver + "Got" + sender + "_" + message, false),
                           shared_predicate(receiver + "Got" + sender + "_" + message, true),
                           shared_counter(receiver + "Recv" + sender + "_" + message)};
    if (comm.kind == CommKind::kDelayLoss && comm.burst.on())
      add_burst_channel(link, flight);
    else
      add_deliveries(link, "", delay_chain(link, "", flight), staged(comm.rates, comm));
  }

  // The rates out of a delay chain's last stage: k·λs and k·λf, so that the whole delay keeps
  // its mean 1/μ and the loss its probability λf/μ.
  static CommRates staged(const CommRates& rates, const CommModel& comm) {
    const double k = comm.kind == CommKind::kInstantaneous ? 1 : comm.delay_stages;
    return {k * rates.success, k * rates.failure};
  }

  // With delay_stages k > 1, the first k − 1 stages of an Erlang-k delay (rate k·μ each, in
  // flight whether or not the receiver listens): counters, as `flight` (several messages can be
  // on their way). Returns the place the deliveries take the message from.
  PlaceIndex delay_chain(const NetworkLink& link, const std::string& stage, PlaceIndex flight) {
    const int k = link.comm.kind == CommKind::kInstantaneous ? 1 : link.comm.delay_stages;
    const double mu = link.comm.rates.success + link.comm.rates.failure;
    const std::string base =
        stage.empty() ? link.instance : link.instance + "." + stage.substr(stage.rfind('.') + 1);
    PlaceIndex from = flight;
    for (int i = 1; i < k; ++i) {
      PlaceLabel l;
      l.kind = PlaceKind::kCounter;
      l.name = base + ".delay_stage_" + std::to_string(i);
      const PlaceIndex to = new_place(l.name, l.canonical(), 0, request_.origin, link.who);
      DraftTransition t;
      t.meta.id = base + ".delay_" + std::to_string(i);
      t.meta.label = t.meta.id;
      t.meta.origin = request_.origin;
      t.meta.timing = Timing::kExponential;
      t.meta.rate = k * mu;
      t.in = {{from, 1}};
      t.out = {{to, 1}};
      new_transition(std::move(t), link.who);
      from = to;
    }
    return from;
  }

  // The transitions that take a message out of `flight`: delivered (to a listening receiver, at
  // rate λs; the message is then consumed) or, for delay_loss, lost at rate λf.
  void add_deliveries(const NetworkLink& link, const std::string& stage, PlaceIndex flight,
                      const CommRates& rates) {
    auto transition = [&](const std::string& id, double rate) {
      return network_transition(link.instance + stage + "." + id, request_.origin, link.comm.kind,
                                rate);
    };
    if (link.comm.kind == CommKind::kInstantaneous || rates.success > 0) {
      DraftTransition first = transition("success", rates.success);
      first.in = {{flight, 1}, {link.not_got, 1}};
      first.test = {{link.listening, 1}};
      first.out = {{link.got, 1}};
      DraftTransition again = transition("success_again", rates.success);
      again.in = {{flight, 1}};
      again.test = {{link.listening, 1}, {link.got, 1}};
      new_transition(std::move(first), link.who);
      new_transition(std::move(again), link.who);
    }
    if (link.comm.kind == CommKind::kDelayLoss && rates.failure > 0) {
      DraftTransition lose = transition("failure", rates.failure);
      lose.in = {{flight, 1}};
      new_transition(std::move(lose), link.who);
    }
  }

  // Bursty loss: the link's Gilbert–Elliott chain as two places (good, bad) holding one token,
  // drawn from its stationary law when the episode starts. Each message handed over is stamped
  // with the chain's state (it moves to that state's flight place) while the chain steps on with
  // P(s → s'); a message sent in state s is then delivered at (1 − loss_s)·μ and lost at
  // loss_s·μ, μ = λs + λf — exactly the injector's per-message chain and Exp(μ) delay.
  void add_burst_channel(const NetworkLink& link, PlaceIndex flight) {
    const Burst& b = link.comm.burst;
    const double mu = link.comm.rates.success + link.comm.rates.failure;
    auto place = [&](const std::string& name, Tokens initial) {
      const std::string id = link.instance + "." + name;
      return new_place(id, id, initial, request_.origin, link.who);
    };
    const PlaceIndex start = place("chain_start", 1);
    const std::array<PlaceIndex, 2> state = {place("chain_good", 0), place("chain_bad", 0)};
    // The stamped messages in flight are counters (several can be on their way), as `flight`.
    auto counter = [&](const std::string& name) {
      PlaceLabel l;
      l.kind = PlaceKind::kCounter;
      l.name = link.instance + "." + name;
      return new_place(l.name, l.canonical(), 0, request_.origin, link.who);
    };
    const std::array<PlaceIndex, 2> stamped = {counter("in_flight_good"), counter("in_flight_bad")};
    const std::array<double, 2> stationary = {1 - b.bad_share(), b.bad_share()};
    const std::array<std::array<double, 2>, 2> step = {
        {{1 - b.to_bad, b.to_bad}, {b.to_good, 1 - b.to_good}}};
    const std::array<double, 2> loss = {b.loss_good, b.loss_bad};
    const char* names[] = {"good", "bad"};
    auto immediate = [&](const std::string& id, double weight) {
      DraftTransition t;
      t.meta.id = link.instance + "." + id;
      t.meta.label = t.meta.id;
      t.meta.origin = request_.origin;
      t.meta.timing = Timing::kImmediate;
      t.meta.priority = 0;
      t.meta.weight = weight;
      return t;
    };
    for (int s = 0; s < 2; ++s) {
      if (stationary[s] > 0) {
        DraftTransition init = immediate(std::string("chain_starts_") + names[s], stationary[s]);
        init.in = {{start, 1}};
        init.out = {{state[s], 1}};
        new_transition(std::move(init), link.who);
      }
      for (int next = 0; next < 2; ++next) {
        if (!(step[s][next] > 0)) continue;
        DraftTransition stamp =
            immediate(std::string("sent_") + names[s] + "_then_" + names[next], step[s][next]);
        stamp.in = {{flight, 1}, {state[s], 1}};
        stamp.out = {{stamped[s], 1}, {state[next], 1}};
        new_transition(std::move(stamp), link.who);
      }
      const std::string stage = std::string(".") + names[s];
      add_deliveries(link, stage, delay_chain(link, stage, stamped[s]),
                     staged({(1 - loss[s]) * mu, loss[s] * mu}, link.comm));
    }
  }

  void set_initial_predicates() {
    std::set<std::string> used;
    for (const auto& [key, p] : shared_) {
      const PlaceLabel l = parse_place_label(d_.places[p].label);
      if (l.kind != PlaceKind::kPredicate) continue;
      used.insert(l.name);
      const bool value = request_.true_predicates.count(l.name) > 0;
      d_.places[p].initial = (value != l.negated) ? 1 : 0;
    }
    for (const std::string& name : request_.true_predicates)
      if (!used.count(name)) {
        const auto at = request_.initial_at.find(name);
        throw InputError(at == request_.initial_at.end() ? request_.origin : at->second,
                         "initial predicate '" + name + "' is not used by any model");
      }
  }

  ExpandedNet finish() {
    for (const DraftPlace& p : d_.places)
      if (p.removed) throw std::logic_error("the composer never removes places");
    ExpandedNet out;
    out.robots = request_.robots;
    out.instances = std::move(instances_);
    out.comm_stages = std::move(stages_);
    out.rendezvous_sends = std::move(rendezvous_);
    out.message_kinds = std::move(message_kinds_);
    for (PlaceIndex p = 0; p < d_.places.size(); ++p)
      if (!d_.places[p].removed) out.place_origin.push_back(place_origin_[p]);
    for (TransitionIndex t = 0; t < d_.transitions.size(); ++t)
      if (!d_.transitions[t].removed) out.transition_origin.push_back(transition_origin_[t]);
    std::string name;
    for (const std::string& b : request_.base_tasks) name += (name.empty() ? "" : "+") + b;
    out.net = d_.build(name, request_.origin);
    return out;
  }

  const ExpansionRequest& request_;
  std::map<std::string, const Model*> models_;
  NetDraft d_;
  std::vector<Origin> place_origin_, transition_origin_;
  std::map<std::string, PlaceIndex> shared_;
  std::map<std::string, std::vector<PlaceIndex>> action_places_;  // action model → its places
  std::vector<PendingContest> contests_;
  std::deque<Macro> tasks_, actions_;
  std::vector<std::string> ancestry_;  // of the task model being added
  std::set<std::string> instance_names_;
  std::set<std::string> network_;
  std::set<std::string> transition_ids_;
  std::map<PlaceIndex, std::vector<PlaceIndex>> stages_;
  std::vector<ExpandedNet::RendezvousSend> rendezvous_;
  std::set<std::string> message_kinds_;
  std::vector<ExpandedNet::Instance> instances_;
};

}  // namespace

ExpandedNet expand(const ExpansionRequest& request) {
  return Composer(request).run();
}

}  // namespace tasknet::analysis
