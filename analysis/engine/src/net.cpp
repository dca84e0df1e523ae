#include "tasknet/analysis/net.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "tasknet/core/text.hpp"

namespace tasknet::analysis {

std::optional<PlaceIndex> Net::find_place(std::string_view id) const {
  auto it = place_by_id_.find(std::string(id));
  if (it == place_by_id_.end()) return std::nullopt;
  return it->second;
}

std::optional<TransitionIndex> Net::find_transition(std::string_view id) const {
  auto it = transition_by_id_.find(std::string(id));
  if (it == transition_by_id_.end()) return std::nullopt;
  return it->second;
}

Marking Net::initial_marking() const {
  Marking m(places_.size());
  for (std::size_t p = 0; p < places_.size(); ++p) m[p] = places_[p].initial;
  return m;
}

bool Net::has_immediate_transitions() const {
  return std::any_of(transitions_.begin(), transitions_.end(),
                     [](const Transition& t) { return t.immediate(); });
}

bool Net::has_inhibitor_arcs() const {
  return std::any_of(transitions_.begin(), transitions_.end(),
                     [](const Transition& t) { return !t.inhibitors.empty(); });
}

bool Net::locally_enabled(TransitionIndex t, const Tokens* m) const {
  const Compiled& c = compiled_[t];
  for (std::uint32_t i = c.first_need; i < c.end_need; ++i)
    if (m[need_place_[i]] < need_tokens_[i]) return false;
  for (std::uint32_t i = c.first_inhibit; i < c.end_inhibit; ++i)
    if (m[inhibit_place_[i]] >= inhibit_tokens_[i]) return false;
  return true;
}

Tokens Net::enabling_degree(TransitionIndex t, const Tokens* m) const {
  if (!locally_enabled(t, m)) return 0;
  const Transition& tr = transitions_[t];
  if (tr.inputs.empty()) return 1;  // a source transition is enabled once
  Tokens degree = std::numeric_limits<Tokens>::max();
  for (const Arc& a : tr.inputs) degree = std::min(degree, m[a.place] / a.multiplicity);
  return degree;
}

double Net::intensity(TransitionIndex t, const Tokens* m) const {
  const Transition& tr = transitions_[t];
  if (tr.immediate()) return tr.weight;
  if (tr.server == Server::kSingle || tr.inputs.empty()) return tr.rate;
  Tokens degree = std::numeric_limits<Tokens>::max();
  for (const Arc& a : tr.inputs) degree = std::min(degree, m[a.place] / a.multiplicity);
  return tr.rate * degree;
}

Marking Net::fire(TransitionIndex t, const Marking& m) const {
  Marking next = m;
  fire_in_place(t, next.data());
  return next;
}

void Net::fire_in_place(TransitionIndex t, Tokens* m) const {
  const Compiled& c = compiled_[t];
  for (std::uint32_t i = c.first_delta; i < c.end_delta; ++i) {
    assert(static_cast<std::int64_t>(m[delta_place_[i]]) + delta_tokens_[i] >= 0);
    m[delta_place_[i]] =
        static_cast<Tokens>(static_cast<std::int64_t>(m[delta_place_[i]]) + delta_tokens_[i]);
  }
}

// Inputs and tests of one place merge into one need (the larger multiplicity); inputs and outputs
// of one place into one change.
void Net::compile() {
  compiled_.assign(transitions_.size(), {});
  need_place_.clear();
  need_tokens_.clear();
  inhibit_place_.clear();
  inhibit_tokens_.clear();
  delta_place_.clear();
  delta_tokens_.clear();
  immediates_by_priority_.clear();
  std::vector<std::vector<Condition>> by_place(places_.size());
  std::map<PlaceIndex, Tokens> need;
  std::map<PlaceIndex, std::int64_t> delta;
  for (TransitionIndex t = 0; t < transitions_.size(); ++t) {
    const Transition& tr = transitions_[t];
    Compiled& c = compiled_[t];
    need.clear();
    delta.clear();
    for (const Arc& a : tr.inputs) need[a.place] = std::max(need[a.place], a.multiplicity);
    for (const Arc& a : tr.tests) need[a.place] = std::max(need[a.place], a.multiplicity);
    c.first_need = static_cast<std::uint32_t>(need_place_.size());
    for (const auto& [p, n] : need) {
      need_place_.push_back(p);
      need_tokens_.push_back(n);
      by_place[p].push_back({t, n, false});
    }
    c.end_need = static_cast<std::uint32_t>(need_place_.size());
    c.first_inhibit = static_cast<std::uint32_t>(inhibit_place_.size());
    for (const Arc& a : tr.inhibitors) {
      inhibit_place_.push_back(a.place);
      inhibit_tokens_.push_back(a.multiplicity);
      by_place[a.place].push_back({t, a.multiplicity, true});
    }
    c.end_inhibit = static_cast<std::uint32_t>(inhibit_place_.size());
    for (const Arc& a : tr.inputs) delta[a.place] -= a.multiplicity;
    for (const Arc& a : tr.outputs) delta[a.place] += a.multiplicity;
    c.first_delta = static_cast<std::uint32_t>(delta_place_.size());
    for (const auto& [p, d] : delta) {
      if (d == 0) continue;
      delta_place_.push_back(p);
      delta_tokens_.push_back(d);
    }
    c.end_delta = static_cast<std::uint32_t>(delta_place_.size());
    if (tr.immediate() && tr.weight > 0) immediates_by_priority_.push_back(t);
  }
  std::stable_sort(immediates_by_priority_.begin(), immediates_by_priority_.end(),
                   [&](TransitionIndex a, TransitionIndex b) {
                     return transitions_[a].priority > transitions_[b].priority;
                   });
  condition_start_.assign(places_.size() + 1, 0);
  conditions_.clear();
  for (PlaceIndex p = 0; p < places_.size(); ++p) {
    condition_start_[p] = static_cast<std::uint32_t>(conditions_.size());
    conditions_.insert(conditions_.end(), by_place[p].begin(), by_place[p].end());
  }
  condition_start_[places_.size()] = static_cast<std::uint32_t>(conditions_.size());
}

NetBuilder::NetBuilder(std::string name, SourceLocation origin) : origin_(std::move(origin)) {
  net_.name_ = std::move(name);
}

PlaceIndex NetBuilder::add_place(std::string id, Tokens initial, SourceLocation origin,
                                 std::optional<std::string> label) {
  if (id.empty()) throw InputError(origin, "place id must not be empty");
  if (net_.place_by_id_.count(id)) throw InputError(origin, "duplicate place id '" + id + "'");
  if (net_.transition_by_id_.count(id))
    throw InputError(origin, "place id '" + id + "' is already the id of a transition");
  Place place;
  place.id = id;
  place.label = label.value_or(id);
  place.parsed = parse_place_label(place.label);
  place.initial = initial;
  place.origin = std::move(origin);
  const auto index = static_cast<PlaceIndex>(net_.places_.size());
  net_.place_by_id_.emplace(std::move(id), index);
  net_.places_.push_back(std::move(place));
  return index;
}

TransitionIndex NetBuilder::add_transition(Transition transition) {
  if (transition.id.empty()) throw InputError(transition.origin, "transition id must not be empty");
  if (net_.transition_by_id_.count(transition.id))
    throw InputError(transition.origin, "duplicate transition id '" + transition.id + "'");
  if (net_.place_by_id_.count(transition.id))
    throw InputError(transition.origin,
                     "transition id '" + transition.id + "' is already the id of a place");
  if (transition.label.empty()) transition.label = transition.id;
  const auto index = static_cast<TransitionIndex>(net_.transitions_.size());
  net_.transition_by_id_.emplace(transition.id, index);
  net_.transitions_.push_back(std::move(transition));
  return index;
}

std::optional<PlaceIndex> NetBuilder::find_place(std::string_view id) const {
  return net_.find_place(id);
}

std::optional<TransitionIndex> NetBuilder::find_transition(std::string_view id) const {
  return net_.find_transition(id);
}

void NetBuilder::add_arc(TransitionIndex t, ArcKind kind, PlaceIndex p, Tokens multiplicity,
                         const SourceLocation& origin) {
  assert(t < net_.transitions_.size() && p < net_.places_.size());
  Transition& tr = net_.transitions_[t];
  if (multiplicity == 0)
    throw InputError(origin, "arc between '" + net_.places_[p].id + "' and '" + tr.id +
                                 "' has multiplicity 0; it must be at least 1");
  std::vector<Arc>* arcs = nullptr;
  switch (kind) {
    case ArcKind::kInput:
      arcs = &tr.inputs;
      break;
    case ArcKind::kOutput:
      arcs = &tr.outputs;
      break;
    case ArcKind::kInhibitor:
      arcs = &tr.inhibitors;
      break;
    case ArcKind::kTest:
      arcs = &tr.tests;
      break;
  }
  auto same = std::find_if(arcs->begin(), arcs->end(), [p](const Arc& a) { return a.place == p; });
  if (same != arcs->end()) {
    // Parallel arcs of one kind add up (PNML allows them); an inhibitor keeps the stricter bound.
    if (kind == ArcKind::kInhibitor) {
      same->multiplicity = std::min(same->multiplicity, multiplicity);
    } else if (kind == ArcKind::kTest) {
      same->multiplicity = std::max(same->multiplicity, multiplicity);
    } else {
      same->multiplicity += multiplicity;
    }
    return;
  }
  arcs->push_back(Arc{p, multiplicity});
}

Net NetBuilder::build() && {
  return finish(false);
}
Net NetBuilder::build_allow_empty() && {
  return finish(true);
}

Net NetBuilder::finish(bool allow_empty) {
  for (Transition& t : net_.transitions_) {
    if (t.timing == Timing::kExponential) {
      if (!(t.rate > 0.0) || !std::isfinite(t.rate))
        throw InputError(t.origin, "transition '" + t.id + "' has rate " + format_double(t.rate) +
                                       "; a rate must be a finite number > 0");
    } else {
      if (!(t.weight >= 0.0) || !std::isfinite(t.weight))
        throw InputError(t.origin, "transition '" + t.id + "' has weight " +
                                       format_double(t.weight) +
                                       "; a weight must be a finite number >= 0");
    }
    std::sort(t.inputs.begin(), t.inputs.end(),
              [](const Arc& a, const Arc& b) { return a.place < b.place; });
    std::sort(t.outputs.begin(), t.outputs.end(),
              [](const Arc& a, const Arc& b) { return a.place < b.place; });
  }
  if (net_.places_.empty() && !allow_empty) throw InputError(origin_, "the net has no places");
  net_.compile();
  return std::move(net_);
}

bool is_decision_name(std::string_view name) {
  const bool control = std::any_of(name.begin(), name.end(), [](char c) {
    return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
  });
  return !name.empty() && !control && name.find_first_of(" \t,=~") == std::string_view::npos;
}

void check_decisions(const Net& net, const std::string& context) {
  std::map<std::string, std::vector<TransitionIndex>> decisions;
  for (TransitionIndex t = 0; t < net.transition_count(); ++t)
    if (!net.transition(t).decision.empty()) decisions[net.transition(t).decision].push_back(t);
  for (const auto& [name, alternatives] : decisions) {
    const Transition& first = net.transition(alternatives.front());
    if (alternatives.size() < 2)
      throw InputError(first.origin, context + "decision '" + name + "' has one alternative ('" +
                                         first.id +
                                         "'); a decision chooses among two or more transitions");
    std::set<PlaceIndex> shared;
    for (const Arc& a : first.inputs) shared.insert(a.place);
    for (TransitionIndex t : alternatives) {
      const Transition& other = net.transition(t);
      if (other.priority != first.priority)
        throw InputError(other.origin, context + "decision '" + name + "': '" + first.id +
                                           "' has priority " + std::to_string(first.priority) +
                                           " and '" + other.id + "' priority " +
                                           std::to_string(other.priority) +
                                           "; a decision's alternatives share one priority");
      std::set<PlaceIndex> kept;
      for (const Arc& a : net.transition(t).inputs)
        if (shared.count(a.place)) kept.insert(a.place);
      if (kept.empty())
        throw InputError(net.transition(t).origin,
                         context + "decision '" + name + "': '" + first.id + "' and '" +
                             net.transition(t).id +
                             "' take no token from a common place: they are not in conflict, so "
                             "there is no choice between them to decide");
      shared = std::move(kept);
    }
  }
}

}  // namespace tasknet::analysis
