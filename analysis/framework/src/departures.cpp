// The identified models against the hand-written ones (docs/identification.md): which
// hand-written transition an identified event is, and where the two differ most, in words.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "tasknet/framework/identification.hpp"

namespace tasknet::analysis {
namespace {

std::string literal(const std::string& p, bool value) {
  return (value ? "" : "NOT_") + p;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

std::string number(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// The value of scope predicate `p` in state `s` of the action, if it is one of its variables.
std::optional<bool> value_in(const IdentifiedAction& a, const std::vector<std::string>& predicates,
                             std::size_t s, std::uint32_t p) {
  const auto it = std::find(a.variables.begin(), a.variables.end(), predicates[p]);
  if (it == a.variables.end()) return std::nullopt;
  return a.states[s][static_cast<std::size_t>(it - a.variables.begin())];
}

bool enabled_in(const PredicateEffect& e, const IdentifiedAction& a,
                const std::vector<std::string>& predicates, std::size_t s) {
  if (a.contested && !a.companion && e.contested && *e.contested != a.states[s].back())
    return false;
  return std::all_of(e.needs.begin(), e.needs.end(), [&](const auto& n) {
    const auto v = value_in(a, predicates, s, n.first);
    return !v || *v == n.second;
  });
}

// The true predicates of a state, for a sentence.
std::string state_text(const IdentifiedAction& a, std::size_t s) {
  std::vector<std::string> on;
  for (std::size_t i = 0; i < a.variables.size(); ++i)
    if (a.states[s][i]) on.push_back(a.variables[i]);
  return on.empty() ? "no predicate true" : joined(on);
}

std::string changes_text(const IdentifiedAction& a, const IdentifiedEvent& e) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < a.variables.size(); ++i)
    if (a.states[e.from][i] != a.states[e.to][i])
      out.push_back(literal(a.variables[i], a.states[e.to][i]));
  return joined(out);
}

// Whether a hand-written transition enabled in the event's state makes one of its changes (a
// pass that lets go of the ball: the kick, landing somewhere else than the model says).
bool shares_a_change(const ActionScope& scope, const std::vector<std::string>& predicates,
                     const IdentifiedAction& a, const IdentifiedEvent& ev) {
  return std::any_of(
      scope.handwritten.begin(), scope.handwritten.end(), [&](const PredicateEffect& e) {
        if (!enabled_in(e, a, predicates, ev.from)) return false;
        for (std::size_t i = 0; i < a.variables.size(); ++i) {
          if (a.states[ev.from][i] == a.states[ev.to][i]) continue;
          const auto p = std::find(predicates.begin(), predicates.end(), a.variables[i]);
          const auto index = static_cast<std::uint32_t>(p - predicates.begin());
          if (std::find(e.sets.begin(), e.sets.end(), std::make_pair(index, a.states[ev.to][i])) !=
              e.sets.end())
            return true;
        }
        return false;
      });
}

// The state's most frequent event, if the hand-written model has it: then the stay's length is
// comparable with the hand-written model's.
bool ends_as_written(const ActionScope& scope, const std::vector<std::string>& predicates,
                     const IdentifiedAction& a, std::size_t s) {
  const IdentifiedEvent* top = nullptr;
  for (const IdentifiedEvent& e : a.events)
    if (e.from == s && (!top || e.count > top->count)) top = &e;
  return top && !handwritten_counterpart(scope, predicates, a, *top).transitions.empty();
}

}  // namespace

Counterpart handwritten_counterpart(const ActionScope& scope,
                                    const std::vector<std::string>& predicates,
                                    const IdentifiedAction& a, const IdentifiedEvent& event) {
  // The event's changes and each transition's, over the action's variables.
  std::vector<std::pair<std::uint32_t, bool>> changes;
  for (std::size_t i = 0; i < a.variables.size(); ++i)
    if (a.states[event.from][i] != a.states[event.to][i]) {
      const auto p = std::find(predicates.begin(), predicates.end(), a.variables[i]);
      changes.emplace_back(static_cast<std::uint32_t>(p - predicates.begin()),
                           a.states[event.to][i]);
    }
  auto within = [](const auto& small, const auto& large) {
    return std::all_of(small.begin(), small.end(), [&](const auto& x) {
      return std::find(large.begin(), large.end(), x) != large.end();
    });
  };
  Counterpart c;
  for (const PredicateEffect& e : scope.handwritten) {
    if (!enabled_in(e, a, predicates, event.from)) continue;
    std::vector<std::pair<std::uint32_t, bool>> sets;
    for (const auto& x : e.sets)
      if (value_in(a, predicates, event.from, x.first)) sets.push_back(x);
    // The same event up to side effects: all of its changes are the transition's, or all of the
    // transition's are among its changes (the world's immediates add consequences).
    if (sets.empty() || changes.empty() || !(within(changes, sets) || within(sets, changes)))
      continue;
    c.transitions.push_back(e.transition);
    c.rate += e.rate;
  }
  return c;
}

std::vector<Departure> departures(const TeamScope& scope, const Identification& id) {
  std::vector<Departure> out;
  for (const IdentifiedAction& a : id.actions) {
    const auto s =
        std::find_if(scope.actions.begin(), scope.actions.end(),
                     [&](const ActionScope& x) { return x.robot == a.robot && x.name == a.name; });
    if (s == scope.actions.end()) continue;
    // Outcomes the hand-written model does not have, per kind of change; those that lose a
    // running-condition are the action failing, what a user most needs to know.
    std::map<std::string, std::pair<std::uint64_t, std::string>>
        missing;  // change → count, condition lost
    for (const IdentifiedEvent& e : a.events) {
      if (!handwritten_counterpart(*s, scope.predicates, a, e).transitions.empty()) continue;
      auto& m = missing[changes_text(a, e)];
      m.first += e.count;
      // A failure loses a running-condition in a way no hand-written transition of the state
      // comes near (one that shares a change with it is the same outcome, ending differently).
      if (shares_a_change(*s, scope.predicates, a, e)) continue;
      for (std::size_t i = 0; i < a.variables.size(); ++i)
        for (const Condition& c : a.running)
          if (c.predicate == a.variables[i] && a.states[e.from][i] == c.value &&
              a.states[e.to][i] != c.value)
            m.second = literal(c.predicate, c.value);
    }
    const double runs = static_cast<double>(std::max<std::uint64_t>(1, a.selections));
    for (const auto& [change, m] : missing) {
      const double share = 100.0 * static_cast<double>(m.first) / runs;
      if (!m.second.empty())
        out.push_back({a.name + " fails in " + number(share, 1) + " % of its runs on the field (" +
                           change +
                           ": its "
                           "running-condition " +
                           m.second + " lost, " + std::to_string(m.first) + " of " +
                           std::to_string(a.selections) +
                           " runs); the hand-written model assumes it never does",
                       10.0 * static_cast<double>(m.first)});
      else
        out.push_back({a.name + ": " + change + " happens " + std::to_string(m.first) +
                           " times in " + std::to_string(a.selections) +
                           " runs, which the hand-written model never does",
                       0.5 * static_cast<double>(m.first)});
    }
    // Stays whose length differs most from the hand-written model's.
    for (std::size_t st = 0; st < a.states.size(); ++st) {
      const IdentifiedStay& stay = a.stays[st];
      if (stay.moments.completed < 10 || !(stay.moments.mean > 0) ||
          !ends_as_written(*s, scope.predicates, a, st))
        continue;
      double rate = 0;
      for (const PredicateEffect& e : s->handwritten)
        if (enabled_in(e, a, scope.predicates, st)) rate += e.rate;
      if (!(rate > 0)) continue;
      const double handwritten = 1 / rate, ratio = stay.moments.mean / handwritten;
      out.push_back({a.name + " stays " + number(stay.moments.mean, 2) + " s on average in {" +
                         state_text(a, st) + "} (c² = " + number(stay.moments.scv, 2) + ", " +
                         std::to_string(stay.moments.completed) +
                         " stays); the hand-written model says " + number(handwritten, 2) +
                         " s, exponential (c² = 1)",
                     static_cast<double>(stay.moments.completed) * std::abs(std::log(ratio))});
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Departure& x, const Departure& y) { return x.weight > y.weight; });
  return out;
}

}  // namespace tasknet::analysis
