// Identification: the scope (who runs what and reads what), the record of the §7.1 collection,
// and the estimation of §7.2 robot by robot (docs/identification.md).
#include "tasknet/framework/identification.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <exception>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <thread>
#include <tuple>

#include "tasknet/analysis/invariants.hpp"
#include "tasknet/framework/plan.hpp"

namespace tasknet::analysis {
namespace {

const Model* find_model(const Scenario& s, const std::string& name) {
  for (const Model& m : s.request.models)
    if (m.name == name) return &m;
  return nullptr;
}

// The predicates an environment model moves between (the ball's five zones, a robot's three):
// an action about one of them is about all, so that a change crossing the group — the ball
// leaving the zone near the goal for the goal itself — is recorded in full, not as a zone left
// for nowhere.
std::map<std::string, std::set<std::string>> predicate_groups(const Scenario& s) {
  std::map<std::string, std::set<std::string>> group_of;
  for (const Model& m : s.request.models) {
    if (m.kind != ModelKind::kEnvironment) continue;
    // The predicates its transitions move a token between (not those they only test).
    std::set<std::string> group;
    for (const Transition& t : m.net.transitions())
      for (const auto* arcs : {&t.inputs, &t.outputs})
        for (const Arc& a : *arcs)
          if (const Place& p = m.net.place(a.place); p.parsed.kind == PlaceKind::kPredicate)
            group.insert(p.parsed.name);
    if (group.size() < 2) continue;
    for (const std::string& name : group) group_of[name].insert(group.begin(), group.end());
  }
  return group_of;
}

// Running-conditions and desired effects of an action model (Table 7.1).
void conditions_of(const Model& m, std::vector<Condition>& running,
                   std::vector<Condition>& desired) {
  for (const Place& p : m.net.places()) {
    if (p.parsed.kind != PlaceKind::kPredicate) continue;
    if (p.parsed.running_condition) running.push_back({p.parsed.name, !p.parsed.negated});
    if (p.parsed.desired_effect) desired.push_back({p.parsed.name, !p.parsed.negated});
  }
}

}  // namespace

std::vector<CollectionAction> collection_actions(const Scenario& s) {
  if (s.episodes.actions.empty())
    throw InputError(
        s.request.origin,
        "the scenario lists no 'episodes.actions' for the data collection experiment (§7.1)");
  std::vector<CollectionAction> out;
  for (const std::string& name : s.episodes.actions) {
    const Model* m = find_model(s, name);
    if (!m || m->kind != ModelKind::kAction)
      throw InputError(s.request.origin,
                       "'episodes.actions': no action model named '" + name + "'");
    CollectionAction a{name, {}, {}};
    conditions_of(*m, a.running, a.desired);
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
          std::find(s.request.environment.begin(), s.request.environment.end(), m.name) ==
              s.request.environment.end())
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
      throw InputError(
          i < s.episodes.predicate_locations.size() ? s.episodes.predicate_locations[i]
                                                    : s.request.origin,
          "'episodes.predicates': the scenario's net has no predicate named '" + out[i] + "'");
  return out;
}

// ---------------------------------------------------------------------------- record and scope

TeamRecord collection_record(const std::vector<std::string>& predicates,
                             const std::vector<CollectedEpisode>& episodes,
                             const std::string& robot) {
  TeamRecord record;
  record.robots = {robot};
  record.predicates = predicates;
  std::map<std::string, std::uint32_t> position;
  for (std::uint32_t i = 0; i < predicates.size(); ++i) position[predicates[i]] = i;
  auto values_of = [&](const CollectedObservation& o) {
    std::vector<bool> v(predicates.size(), false);
    for (const std::string& p : o.true_predicates)
      if (auto it = position.find(p); it != position.end()) v[it->second] = true;
    return v;
  };
  for (const CollectedEpisode& e : episodes) {
    if (e.observations.empty()) continue;
    RecordedEpisode r;
    r.episode = e.episode;
    r.initial = values_of(e.observations.front());
    std::vector<bool> last = r.initial;
    for (const CollectedObservation& o : e.observations) {
      RecordedStep step;
      step.time = o.time;
      const std::vector<bool> now = values_of(o);
      for (std::uint32_t i = 0; i < now.size(); ++i)
        if (now[i] != last[i]) step.changed.push_back(i);
      step.actions = {o.action};
      step.started = {o.selected};
      r.steps.push_back(std::move(step));
      last = now;
    }
    r.end = e.observations.back().time;
    record.episodes.push_back(std::move(r));
  }
  return record;
}

namespace {
std::vector<PredicateEffect> effects_of(const Model& m,
                                        const std::map<std::string, std::uint32_t>& position);
}  // namespace

TeamScope collection_scope(const std::vector<std::string>& predicates,
                           const std::vector<CollectionAction>& actions, const std::string& robot,
                           const Scenario* scenario) {
  std::map<std::string, std::uint32_t> position;
  for (std::uint32_t i = 0; i < predicates.size(); ++i) position[predicates[i]] = i;
  TeamScope scope;
  scope.robots = {robot};
  scope.predicates = predicates;
  scope.owner.assign(predicates.size(), 0);
  scope.attribute_all = true;
  for (const CollectionAction& a : actions) {
    ActionScope as;
    as.robot = robot;
    as.name = a.name;
    as.model = a.name;
    for (std::uint32_t i = 0; i < predicates.size(); ++i) as.variables.push_back(i);
    as.running = a.running;
    as.desired = a.desired;
    if (scenario)
      if (const Model* m = find_model(*scenario, a.name)) as.handwritten = effects_of(*m, position);
    scope.actions.push_back(std::move(as));
  }
  if (scenario)
    for (const std::string& name : scenario->episodes.environment)
      if (const Model* m = find_model(*scenario, name))
        for (PredicateEffect& e : effects_of(*m, position))
          scope.environment.push_back(std::move(e));
  return scope;
}

namespace {

// A hand-written transition as needs and sets over the scope's predicates (on the complemented
// model, so compact models count with the arcs Alg. 5.1.1 adds).
std::vector<PredicateEffect> effects_of(const Model& m,
                                        const std::map<std::string, std::uint32_t>& position) {
  const Net net = complement(m);
  std::vector<PredicateEffect> out;
  for (TransitionIndex k = 0; k < net.transition_count(); ++k) {
    const Transition& t = net.transition(k);
    PredicateEffect e;
    e.transition = t.id;
    e.rate = t.immediate() ? 0 : t.rate;
    if (const auto c = m.contest.find(k); c != m.contest.end()) e.contested = !c->second.alone;
    auto predicate = [&](const Arc& a) -> std::optional<std::pair<std::uint32_t, bool>> {
      const PlaceLabel& l = net.place(a.place).parsed;
      if (l.kind != PlaceKind::kPredicate) return std::nullopt;
      const auto it = position.find(l.name);
      if (it == position.end()) return std::nullopt;
      return std::make_pair(it->second, !l.negated);
    };
    for (const auto* arcs : {&t.inputs, &t.tests})
      for (const Arc& a : *arcs)
        if (auto p = predicate(a)) e.needs.push_back(*p);
    for (const Arc& a : t.outputs) {
      const auto p = predicate(a);
      if (p && std::find(e.needs.begin(), e.needs.end(), *p) == e.needs.end()) e.sets.push_back(*p);
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace

namespace {

// Sets of world predicates of which exactly one holds in every reachable marking (the ball's
// zones, a robot's zones): the P-semiflows of the net over the predicates' positive places alone
// whose weights are all 1 and whose initial marking holds one token. Checked on the expanded net,
// so a plan that moves a token out of the group breaks it.
std::vector<std::vector<std::uint32_t>> exclusive_groups(
    const Net& net, const std::map<std::string, std::uint32_t>& position) {
  // The net's transitions seen through the positive places only: a semiflow of this projection
  // is one of the net whose other weights are 0.
  NetBuilder b("predicates");
  std::map<PlaceIndex, PlaceIndex> projected;
  std::vector<std::uint32_t> predicate;  // per projected place
  for (const PredicatePlaces& p : predicates_of(net))
    if (const auto it = position.find(p.name); it != position.end()) {
      projected[p.positive] =
          b.add_place("p" + std::to_string(predicate.size()), net.place(p.positive).initial, {});
      predicate.push_back(it->second);
    }
  for (const Transition& t : net.transitions()) {
    const TransitionIndex k = b.add_transition(Transition{.id = t.id});
    for (const auto& [arcs, kind] : {std::pair{&t.inputs, NetBuilder::ArcKind::kInput},
                                     std::pair{&t.outputs, NetBuilder::ArcKind::kOutput}})
      for (const Arc& a : *arcs)
        if (const auto it = projected.find(a.place); it != projected.end())
          b.add_arc(k, kind, it->second, a.multiplicity, {});
  }
  const Net small = std::move(b).build_allow_empty();
  std::vector<std::vector<std::uint32_t>> out;
  for (const Semiflow& flow : p_semiflows(small).flows) {
    std::int64_t initial = 0;
    for (const auto& [place, weight] : flow)
      initial += weight * static_cast<std::int64_t>(small.place(place).initial);
    const bool ones =
        std::all_of(flow.begin(), flow.end(), [](const auto& w) { return w.second == 1; });
    if (!ones || initial != 1 || flow.size() < 2) continue;
    std::vector<std::uint32_t> group;
    for (const auto& [place, weight] : flow) group.push_back(predicate[place]);
    std::sort(group.begin(), group.end());
    out.push_back(std::move(group));
  }
  return out;
}

// TeamScope::movers from the actions' hand-written transitions.
std::vector<std::vector<std::vector<std::pair<std::uint32_t, bool>>>> movers_of(
    const TeamScope& scope) {
  using Values = std::vector<std::pair<std::uint32_t, bool>>;
  std::vector<std::vector<std::optional<Values>>> common(
      scope.predicates.size(), std::vector<std::optional<Values>>(scope.robots.size()));
  for (const ActionScope& a : scope.actions) {
    const int r = static_cast<int>(std::find(scope.robots.begin(), scope.robots.end(), a.robot) -
                                   scope.robots.begin());
    for (const PredicateEffect& e : a.handwritten) {
      Values own;
      for (const auto& n : e.needs)
        if (scope.owner[n.first] == r) own.push_back(n);
      std::sort(own.begin(), own.end());
      for (const auto& set : e.sets) {
        if (scope.owner[set.first] != -1) continue;
        std::optional<Values>& c = common[set.first][static_cast<std::size_t>(r)];
        if (!c) {
          c = own;
          continue;
        }
        Values both;
        std::set_intersection(c->begin(), c->end(), own.begin(), own.end(),
                              std::back_inserter(both));
        c = std::move(both);
      }
    }
  }
  std::vector<std::vector<Values>> out(scope.predicates.size(),
                                       std::vector<Values>(scope.robots.size()));
  for (std::size_t p = 0; p < common.size(); ++p)
    for (std::size_t r = 0; r < scope.robots.size(); ++r)
      if (common[p][r]) out[p][r] = *common[p][r];
  return out;
}

// Every action about a shared predicate is also about the values that say who moves it.
void add_movers(TeamScope& scope) {
  for (ActionScope& a : scope.actions) {
    std::set<std::uint32_t> variables(a.variables.begin(), a.variables.end());
    for (std::uint32_t p : a.variables)
      for (const auto& values : scope.movers[p])
        for (const auto& v : values) variables.insert(v.first);
    a.variables.assign(variables.begin(), variables.end());
  }
}

}  // namespace

TeamScope team_scope(const Scenario& s, const ExpandedNet& expanded) {
  TeamScope scope;
  scope.robots = s.robots.empty() ? std::vector<std::string>{"R1"} : s.robots;
  std::vector<PlanProgram> programs;
  const auto shared = std::make_shared<const ExpandedNet>(expanded);
  for (const std::string& r : scope.robots) programs.push_back(PlanProgram::build(s, shared, r));
  // The world's predicates: those every robot gets from the world (not anyone's observations or
  // communication).
  std::map<std::string, std::size_t> seen_by;
  for (const PlanProgram& program : programs)
    for (const PredicatePlaces& p : program.world_predicates()) ++seen_by[p.name];
  std::set<std::string> world;
  for (const auto& [name, n] : seen_by)
    if (n == programs.size()) world.insert(name);
  std::map<std::string, std::uint32_t> position;
  for (const PredicatePlaces& p : predicates_of(expanded.net)) {
    if (!world.count(p.name)) continue;
    position[p.name] = static_cast<std::uint32_t>(scope.predicates.size());
    scope.predicates.push_back(p.name);
    const std::string who =
        scope.robots.size() == 1 ? scope.robots.front() : robot_of_name(p.name, scope.robots);
    const auto it = std::find(scope.robots.begin(), scope.robots.end(), who);
    scope.owner.push_back(it == scope.robots.end() ? -1
                                                   : static_cast<int>(it - scope.robots.begin()));
  }
  for (const std::string& name : s.episodes.environment)
    if (const Model* m = find_model(s, name))
      for (PredicateEffect& e : effects_of(*m, position)) scope.environment.push_back(std::move(e));
  scope.exclusive = exclusive_groups(expanded.net, position);
  const std::set<std::string> listed(s.episodes.predicates.begin(), s.episodes.predicates.end());
  const auto groups = predicate_groups(s);
  for (std::size_t r = 0; r < scope.robots.size(); ++r) {
    std::set<std::string> seen;
    for (const ActionPlace& a : programs[r].actions()) {
      if (!seen.insert(a.name).second) continue;
      const Model* m = find_model(s, a.name);
      if (!m || m->kind != ModelKind::kAction) continue;
      ActionScope as;
      as.robot = scope.robots[r];
      as.name = a.name;
      const auto t = s.template_of.find(a.name);
      as.model = t == s.template_of.end() ? a.name : t->second;
      conditions_of(*m, as.running, as.desired);
      std::set<std::string> named;
      for (const Place& p : m->net.places()) {
        if (p.parsed.kind != PlaceKind::kPredicate) continue;
        named.insert(p.parsed.name);
        if (auto g = groups.find(p.parsed.name); g != groups.end())
          named.insert(g->second.begin(), g->second.end());
      }
      std::set<std::string> essential;
      for (const auto* cs : {&as.running, &as.desired})
        for (const Condition& c : *cs) essential.insert(c.predicate);
      for (std::uint32_t i = 0; i < scope.predicates.size(); ++i) {
        const std::string& name = scope.predicates[i];
        const bool about = scope.owner[i] == static_cast<int>(r) || named.count(name);
        if (about && (listed.empty() || listed.count(name) || essential.count(name)))
          as.variables.push_back(i);
      }
      as.handwritten = effects_of(*m, position);
      scope.actions.push_back(std::move(as));
    }
  }
  scope.movers = movers_of(scope);
  add_movers(scope);
  for (ActionScope& a : scope.actions)
    if (a.model != a.name)
      for (const ActionScope& other : scope.actions)
        if (other.model == a.model && other.robot != a.robot) a.rivals.push_back(other.name);
  return scope;
}

// ---------------------------------------------------------------------------- estimation

namespace {

// Exact (Garwood) interval of a Poisson rate: count events over `exposure` seconds.
std::pair<double, double> rate_interval(std::uint64_t count, double exposure, double confidence) {
  if (!(exposure > 0)) return {0, 0};
  const double alpha = 1 - confidence;
  const double c = static_cast<double>(count);
  const double lower =
      count == 0
          ? 0
          : boost::math::quantile(boost::math::chi_squared(2 * c), alpha / 2) / (2 * exposure);
  const double upper =
      boost::math::quantile(boost::math::chi_squared(2 * c + 2), 1 - alpha / 2) / (2 * exposure);
  return {lower, upper};
}

// The estimation of one (robot, action) while the record is read.
struct Work {
  const ActionScope* scope = nullptr;
  std::size_t robot = 0;
  // The values its states are made of: the scope's variables and, for a contested action, its
  // contest slot (in the values after the predicates) last.
  std::vector<std::uint32_t> variables;
  std::optional<std::uint32_t> contest_slot;
  std::vector<const Work*> rivals;
  bool companion = false;  // the slot says whether a teammate's action runs, not a rival
  bool own = false;        // it has companions (of either kind): it is not pooled
  IdentifiedAction out;
  std::map<std::vector<bool>, std::size_t> state_index;
  std::map<std::pair<std::size_t, std::vector<bool>>, std::size_t>
      event_index;  // (from, to) → event
  std::map<std::pair<std::size_t, std::vector<bool>>, std::size_t> consequence_index;

  // The state of the scope's predicate values.
  std::size_t state(const std::vector<bool>& values) {
    std::vector<bool> v;
    v.reserve(variables.size());
    for (std::uint32_t i : variables) v.push_back(values[i]);
    return state_of_variables(std::move(v));
  }

  // The same state with the contest left out (as if no rival ran): joint events do not depend
  // on it.
  std::size_t without_contest(std::size_t s) {
    if (!contest_slot || !out.states[s].back()) return s;
    std::vector<bool> v = out.states[s];
    v.back() = false;
    return state_of_variables(std::move(v));
  }

  // The state of the variables' values.
  std::size_t state_of_variables(std::vector<bool> v) {
    auto [it, added] = state_index.emplace(v, out.states.size());
    if (added) {
      out.states.push_back(std::move(v));
      out.exposure.push_back(0);
      out.stays.emplace_back();
    }
    return it->second;
  }
};

// Every combination of the variables' values the exclusive groups allow: one predicate of a group
// whose members are all variables, at most one of a group only partly among them, any value for
// the rest. None when there are more than kMaxStates (the action's unseen states then get no
// way out).
std::vector<std::vector<bool>> possible_states(
    const std::vector<std::uint32_t>& variables,
    const std::vector<std::vector<std::uint32_t>>& groups) {
  constexpr std::size_t kMaxStates = 1 << 14;
  // Choices: per group its variables' slots (a choice is one of them, or none when partial), then
  // every free variable as a group of one that may be off.
  std::vector<std::pair<std::vector<std::size_t>, bool>> choices;  // (slots, may be all off)
  std::vector<bool> grouped(variables.size(), false);
  for (const std::vector<std::uint32_t>& g : groups) {
    std::vector<std::size_t> slots;
    for (std::size_t i = 0; i < variables.size(); ++i)
      if (std::binary_search(g.begin(), g.end(), variables[i])) slots.push_back(i);
    if (slots.empty()) continue;
    for (std::size_t i : slots) grouped[i] = true;
    choices.emplace_back(slots, slots.size() < g.size());
  }
  for (std::size_t i = 0; i < variables.size(); ++i)
    if (!grouped[i]) choices.push_back({{i}, true});
  std::size_t total = 1;
  for (const auto& [slots, off] : choices) {
    total *= slots.size() + (off ? 1 : 0);
    if (total > kMaxStates) return {};
  }
  std::vector<std::vector<bool>> out;
  out.reserve(total);
  for (std::size_t n = 0; n < total; ++n) {
    std::vector<bool> values(variables.size(), false);
    std::size_t rest = n;
    for (const auto& [slots, off] : choices) {
      const std::size_t radix = slots.size() + (off ? 1 : 0), pick = rest % radix;
      rest /= radix;
      if (pick < slots.size()) values[slots[pick]] = true;
    }
    out.push_back(std::move(values));
  }
  return out;
}

// What a robot is doing while the record is read: its action and the stay it is in.
struct Running {
  Work* work = nullptr;
  std::size_t state = 0;
  double since = 0;
};

// Per action (robot, name): the teammate's predicates its states also hold, and the teammate's
// action whose running they say (empty: none).
struct CompanionChoice {
  std::vector<std::string> predicates;
  std::string action;
};
using Companions = std::map<std::pair<std::string, std::string>, CompanionChoice>;

class Estimator {
 public:
  // `contested`: the templates whose actions' states say whether a rival runs too; `companions`:
  // the other actions whose states say whether a teammate's action runs.
  Estimator(const TeamScope& scope, const TeamRecord& record, const IdentificationOptions& options,
            const std::set<std::string>& contested = {}, const Companions& companions = {})
      : scope_(scope), record_(record), options_(options) {
    position_.resize(record.predicates.size());
    std::map<std::string, std::uint32_t> in_scope;
    for (std::uint32_t i = 0; i < scope.predicates.size(); ++i) in_scope[scope.predicates[i]] = i;
    for (std::uint32_t i = 0; i < record.predicates.size(); ++i) {
      const auto it = in_scope.find(record.predicates[i]);
      position_[i] = it == in_scope.end() ? -1 : static_cast<int>(it->second);
    }
    for (std::size_t r = 0; r < record.robots.size(); ++r) {
      const auto it = std::find(scope.robots.begin(), scope.robots.end(), record.robots[r]);
      robot_of_record_.push_back(
          it == scope.robots.end() ? -1 : static_cast<int>(it - scope.robots.begin()));
    }
    work_.resize(scope.actions.size());
    for (std::size_t a = 0; a < scope.actions.size(); ++a) {
      const ActionScope& as = scope.actions[a];
      Work& w = work_[a];
      w.scope = &as;
      w.robot = static_cast<std::size_t>(
          std::find(scope.robots.begin(), scope.robots.end(), as.robot) - scope.robots.begin());
      w.out.robot = as.robot;
      w.out.name = as.name;
      w.out.model = as.model;
      w.out.running = as.running;
      w.out.desired = as.desired;
      for (std::uint32_t i : as.variables) w.out.variables.push_back(scope.predicates[i]);
      w.variables = as.variables;
      by_name_[{w.robot, as.name}] = &w;
    }
    value_count_ = scope.predicates.size();
    // A teammate's predicates are predicates like the action's own, before any slot.
    std::map<std::string, std::uint32_t> predicate_index;
    for (std::uint32_t i = 0; i < scope.predicates.size(); ++i)
      predicate_index[scope.predicates[i]] = i;
    for (Work& w : work_) {
      const auto it = companions.find({w.out.robot, w.out.name});
      if (it == companions.end()) continue;
      for (const std::string& p : it->second.predicates) {
        const auto at = predicate_index.find(p);
        if (at == predicate_index.end() ||
            std::find(w.variables.begin(), w.variables.end(), at->second) != w.variables.end())
          continue;
        w.variables.push_back(at->second);
        w.out.variables.push_back(p);
        w.own = true;
      }
    }
    for (Work& w : work_) {
      if (!contested.count(w.scope->model) || w.scope->rivals.empty()) continue;
      for (const std::string& rival : w.scope->rivals)
        for (const Work& other : work_)
          if (other.scope->name == rival) w.rivals.push_back(&other);
      w.contest_slot = static_cast<std::uint32_t>(value_count_++);
      w.variables.push_back(*w.contest_slot);
      w.out.variables.push_back(w.out.name + ".contested");
      w.out.rivals = w.scope->rivals;
      w.out.contested = true;
    }
    for (Work& w : work_) {
      const auto it = companions.find({w.out.robot, w.out.name});
      if (w.contest_slot || it == companions.end() || it->second.action.empty()) continue;
      const std::string& action = it->second.action;
      for (const Work& other : work_)
        if (other.robot != w.robot && other.scope->name == action) w.rivals.push_back(&other);
      if (w.rivals.empty()) continue;
      w.companion = w.own = true;
      w.contest_slot = static_cast<std::uint32_t>(value_count_++);
      w.variables.push_back(*w.contest_slot);
      w.out.variables.push_back(w.out.name + ".with." + action);
      w.out.rivals = {action};
      w.out.contested = w.out.companion = true;
    }
    id_.predicates = scope.predicates;
    id_.options = options;
  }

  Identification run() {
    std::map<std::vector<bool>, std::size_t> initial_count;
    for (const RecordedEpisode& e : record_.episodes) {
      if (e.steps.empty()) continue;
      ++id_.episodes;
      episode(e);
      ++initial_count[std::vector<bool>(
          values_.begin(),
          values_.begin() + static_cast<std::ptrdiff_t>(scope_.predicates.size()))];
      for (Work& w : work_)
        w.out.coverage.push_back(
            {id_.episodes, w.out.selections, w.out.fired, w.out.events.size()});
    }
    for (const auto& [state, count] : initial_count)
      if (count > id_.initial_episodes) {
        id_.initial = state;
        id_.initial_episodes = count;
      }
    if (id_.initial.empty()) id_.initial.assign(scope_.predicates.size(), false);
    finish_joint();
    for (Work& w : work_) finish(w);
    pool();
    for (Work& w : work_) keep_unseen(w);
    for (Work& w : work_) id_.actions.push_back(std::move(w.out));
    return std::move(id_);
  }

 private:
  // The episode's first step: initial values (the first state of the episode), then every step.
  void episode(const RecordedEpisode& e) {
    values_.assign(value_count_, false);
    for (std::uint32_t i = 0; i < e.initial.size() && i < position_.size(); ++i)
      if (position_[i] >= 0) values_[static_cast<std::size_t>(position_[i])] = e.initial[i];
    const std::vector<bool> first = values_;
    running_.assign(scope_.robots.size(), {});
    double last = e.steps.front().time;
    id_.seconds += std::max(0.0, e.end - last);
    for (std::size_t k = 0; k < e.steps.size(); ++k) {
      const RecordedStep& step = e.steps[k];
      if (k > 0)
        changes(step, step.time - last);
      else
        for (std::size_t r = 0; r < running_.size(); ++r) running_[r].since = step.time;
      switch_actions(step);
      last = step.time;
    }
    co_exposure_[running_key()] += std::max(0.0, e.end - last);
    for (Running& run : running_) {
      if (!run.work) continue;
      run.work->out.exposure[run.state] += std::max(0.0, e.end - last);
      cut(run, e.end);
    }
    values_ = first;  // for the count of first states
  }

  // Which robot made each change of a step (index into robots; −1: nobody; kWorld: a kept
  // environment model).
  std::vector<int> attribute(const std::vector<std::uint32_t>& changed) const {
    std::vector<int> who;
    const std::set<std::uint32_t> by_world = world_changes(changed);
    for (std::uint32_t p : changed) {
      if (by_world.count(p)) {
        who.push_back(kWorld);
        continue;
      }
      if (scope_.attribute_all) {
        who.push_back(running_[0].work ? 0 : -1);
        continue;
      }
      const bool value = !values_[p];
      std::vector<int> explainers;
      for (std::size_t r = 0; r < running_.size(); ++r)
        if (running_[r].work && explains(running_[r].work->scope->handwritten, p, value))
          explainers.push_back(static_cast<int>(r));
      const int owner = scope_.owner[p];
      if (!explainers.empty()) {
        who.push_back(std::find(explainers.begin(), explainers.end(), owner) != explainers.end()
                          ? owner
                          : explainers.front());
      } else if (owner >= 0) {
        who.push_back(running_[static_cast<std::size_t>(owner)].work ? owner : -1);
      } else if (const int mover = mover_of(p); mover >= 0) {
        who.push_back(mover);
      } else {
        who.push_back(holder_of(p, value));
      }
    }
    return who;
  }

  static constexpr int kWorld = -2;

  // The changes a kept environment model made: those of its transitions enabled before the step
  // whose every change happened in it (a ball put back in the midfield leaves the goal and
  // enters the midfield at once; a ball bouncing out of the goal is not that).
  std::set<std::uint32_t> world_changes(const std::vector<std::uint32_t>& changed) const {
    std::set<std::uint32_t> out;
    auto happened = [&](const std::pair<std::uint32_t, bool>& c) {
      return std::find(changed.begin(), changed.end(), c.first) != changed.end() &&
             values_[c.first] != c.second;
    };
    for (const PredicateEffect& e : scope_.environment) {
      const bool enabled = std::all_of(e.needs.begin(), e.needs.end(),
                                       [&](const auto& n) { return values_[n.first] == n.second; });
      if (enabled && !e.sets.empty() && std::all_of(e.sets.begin(), e.sets.end(), happened))
        for (const auto& c : e.sets) out.insert(c.first);
    }
    return out;
  }

  // Whether one of the transitions, enabled before the change, sets predicate p to `value`.
  bool explains(const std::vector<PredicateEffect>& transitions, std::uint32_t p,
                bool value) const {
    return std::any_of(transitions.begin(), transitions.end(), [&](const PredicateEffect& e) {
      return std::find(e.sets.begin(), e.sets.end(), std::make_pair(p, value)) != e.sets.end() &&
             std::all_of(e.needs.begin(), e.needs.end(),
                         [&](const auto& n) { return values_[n.first] == n.second; });
    });
  }

  // The robot, running an action, whose values of TeamScope::movers for shared predicate p hold
  // (the one holding the ball); −1: none.
  int mover_of(std::uint32_t p) const {
    if (p >= scope_.movers.size()) return -1;
    for (std::size_t r = 0; r < running_.size(); ++r) {
      const auto& values = scope_.movers[p][r];
      if (running_[r].work && !values.empty() &&
          std::all_of(values.begin(), values.end(),
                      [&](const auto& v) { return values_[v.first] == v.second; }))
        return static_cast<int>(r);
    }
    return -1;
  }

  // A shared predicate no hand-written transition explains (the ball's zone while a robot
  // dribbles): the robot whose running action is about it, one whose model sets it first.
  int holder_of(std::uint32_t p, bool value) const {
    int holder = -1;
    for (std::size_t r = 0; r < running_.size(); ++r) {
      const Work* w = running_[r].work;
      if (!w || std::find(w->scope->variables.begin(), w->scope->variables.end(), p) ==
                    w->scope->variables.end())
        continue;
      const bool writes = std::any_of(w->scope->handwritten.begin(), w->scope->handwritten.end(),
                                      [&](const PredicateEffect& e) {
                                        return std::find(e.sets.begin(), e.sets.end(),
                                                         std::make_pair(p, value)) != e.sets.end();
                                      });
      if (writes) return static_cast<int>(r);
      if (holder < 0) holder = static_cast<int>(r);
    }
    return holder;
  }

  void changes(const RecordedStep& step, double dt) {
    std::vector<std::uint32_t> changed;
    for (std::uint32_t i : step.changed)
      if (i < position_.size() && position_[i] >= 0)
        changed.push_back(static_cast<std::uint32_t>(position_[i]));
    const std::vector<int> who = attribute(changed);
    std::vector<bool> next = values_;
    for (std::uint32_t p : changed) next[p] = !next[p];
    // The world's own changes first: what a robot's action changes at the same update is then a
    // consequence of them, in zero time (the ball put back in the midfield: the robot is no longer
    // behind it).
    std::vector<bool> world = values_;
    for (std::size_t k = 0; k < changed.size(); ++k)
      if (who[k] == kWorld) world[changed[k]] = !world[changed[k]];
    co_exposure_[running_key()] += std::max(0.0, dt);
    const std::vector<Share> shares = shares_of(changed, who);
    // Several robots' own changes at once: one joint event of their actions, made of all of them.
    std::vector<bool> joint_after = values_;
    std::size_t parts = 0;
    for (const Share& share : shares) parts += share.own && !share.by_world;
    const bool joint = options_.joint && parts >= 2;
    if (joint)
      for (const Share& share : shares)
        if (share.own && !share.by_world)
          for (std::size_t i = 0; i < values_.size(); ++i)
            if (share.after[i] != values_[i]) joint_after[i] = share.after[i];
    JointKey key;
    std::vector<OwnShare> own_shares;
    for (std::size_t r = 0; r < running_.size(); ++r) {
      Running& run = running_[r];
      if (!run.work) continue;
      Work& w = *run.work;
      w.out.exposure[run.state] += std::max(0.0, dt);
      const auto& [after, own, touched, by_world] = shares[r];
      if (joint && own && !by_world) {
        // The stay ends in the joint event, not in one of its own (unless the joint event turns
        // out too rare to keep: then it is the robot's own event after all).
        key.push_back(
            {work_index(w), w.without_contest(run.state), w.without_contest(w.state(joint_after))});
        ++w.out.fired;
        own_shares.push_back(
            {work_index(w), run.state, w.state(after), w.out.stays[run.state].samples.size()});
        w.out.stays[run.state].samples.push_back({step.time - run.since, false});
      } else if (by_world) {
        consequence(w, run, world, next, own, step.time);
      } else if (own) {
        const std::size_t to = w.state(after);
        auto [it, added] =
            w.event_index.emplace(std::make_pair(run.state, w.out.states[to]), w.out.events.size());
        if (added) w.out.events.push_back({run.state, to, 0, 0, 0, 0});
        ++w.out.events[it->second].count;
        ++w.out.fired;
        w.out.stays[run.state].samples.push_back({step.time - run.since, true});
      } else if (touched) {
        cut(run, step.time);
      }
      if (touched) {
        run.state = w.state(next);
        run.since = step.time;
      }
    }
    if (joint) {
      JointSeen& seen = joint_seen_[key];
      ++seen.count;
      seen.shares.insert(seen.shares.end(), own_shares.begin(), own_shares.end());
    }
    id_.unattributed += std::any_of(who.begin(), who.end(), [](int w) { return w == -1; });
    id_.environmental += std::any_of(who.begin(), who.end(), [](int w) { return w == kWorld; });
    values_ = std::move(next);
  }

  // What a step's changes are to one robot's running action: its values after its own changes
  // (those attributed to it), whether it made any, whether any of its variables changed, and
  // whether a kept environment model changed one.
  struct Share {
    std::vector<bool> after;
    bool own = false, touched = false, by_world = false;
  };

  std::vector<Share> shares_of(const std::vector<std::uint32_t>& changed,
                               const std::vector<int>& who) const {
    std::vector<Share> out(running_.size());
    for (std::size_t r = 0; r < running_.size(); ++r) {
      if (!running_[r].work) continue;
      // The action's variables, a teammate's predicates among them (a slot never changes here).
      const std::vector<std::uint32_t>& variables = running_[r].work->variables;
      Share& share = out[r];
      share.after = values_;
      for (std::size_t k = 0; k < changed.size(); ++k) {
        const std::uint32_t p = changed[k];
        if (std::find(variables.begin(), variables.end(), p) == variables.end()) continue;
        share.touched = true;
        share.by_world = share.by_world || who[k] == kWorld;
        if (who[k] == static_cast<int>(r)) {
          share.after[p] = !share.after[p];
          share.own = true;
        }
      }
    }
    return out;
  }

  std::size_t work_index(const Work& w) const {
    return static_cast<std::size_t>(&w - work_.data());
  }

  // Per robot, the action it runs (its index in work_, −1: none) and that action's state.
  using RunningKey = std::vector<std::pair<std::int64_t, std::size_t>>;
  RunningKey running_key() const {
    RunningKey key;
    key.reserve(running_.size());
    for (const Running& run : running_)
      key.emplace_back(run.work ? static_cast<std::int64_t>(work_index(*run.work)) : -1,
                       run.work ? run.state : 0);
    return key;
  }

  // A joint event: per part (in robot order) its action, the state it left and the one it reached.
  using JointKey = std::vector<std::tuple<std::size_t, std::size_t, std::size_t>>;

  // A part of a joint event as the robot's own event: its action, the states it left and
  // reached with its own changes only, and the stay the joint event ended.
  struct OwnShare {
    std::size_t action, from, to, stay;
  };
  struct JointSeen {
    std::uint64_t count = 0;
    std::vector<OwnShare> shares;
  };

  // The part of a joint event too rare to keep, as the robot's own event.
  void own_event(Work& w, const OwnShare& share) {
    auto [it, added] = w.event_index.emplace(std::make_pair(share.from, w.out.states[share.to]),
                                             w.out.events.size());
    if (added) w.out.events.push_back({share.from, share.to, 0, 0, 0, 0});
    ++w.out.events[it->second].count;
    w.out.stays[share.from].samples[share.stay].completed = true;
  }

  // Rates of the joint events: count over the time every part ran in its state at once. One seen
  // fewer than IdentificationOptions::joint_min_count times is instead each part's own event (a
  // coincidence, or too rare to tell from one).
  void finish_joint() {
    for (const auto& [key, seen] : joint_seen_) {
      const std::uint64_t count = seen.count;
      if (count < options_.joint_min_count) {
        for (const OwnShare& share : seen.shares) own_event(work_[share.action], share);
        continue;
      }
      IdentifiedJointEvent e;
      e.count = count;
      for (const auto& [action, from, to] : key) e.parts.push_back({action, from, to});
      for (const auto& [running, seconds] : co_exposure_) {
        const bool matches = std::all_of(key.begin(), key.end(), [&](const auto& part) {
          const auto& [action, from, to] = part;
          const std::pair<std::int64_t, std::size_t>& r = running[work_[action].robot];
          return r.first == static_cast<std::int64_t>(action) &&
                 work_[action].without_contest(r.second) == from;
        });
        if (matches) e.exposure += seconds;
      }
      e.rate = e.exposure > 0 ? static_cast<double>(count) / e.exposure : 0;
      std::tie(e.lower, e.upper) = rate_interval(count, e.exposure, options_.confidence);
      id_.joint.push_back(std::move(e));
    }
  }

  // A world change touched the robot's state: its stay is cut there, and what the robot's action
  // changed at the same update is a consequence seen from the state the world made (or none).
  void consequence(Work& w, Running& run, const std::vector<bool>& world,
                   const std::vector<bool>& next, bool own, double t) {
    cut(run, t);
    const std::size_t from = w.state(world);
    const std::size_t to = own ? w.state(next) : from;
    if (w.out.quiet.size() < w.out.states.size()) w.out.quiet.resize(w.out.states.size(), 0);
    if (!own) {
      ++w.out.quiet[from];
      return;
    }
    auto [it, added] = w.consequence_index.emplace(std::make_pair(from, w.out.states[to]),
                                                   w.out.consequences.size());
    if (added) w.out.consequences.push_back({from, to, 0, 0, 0, 0});
    ++w.out.consequences[it->second].count;
    ++w.out.fired;
  }

  // The stay ends without its event (a stay of no time says nothing).
  void cut(Running& run, double t) {
    if (run.work && t > run.since)
      run.work->out.stays[run.state].samples.push_back({t - run.since, false});
  }

  void switch_actions(const RecordedStep& step) {
    for (std::size_t i = 0; i < step.actions.size() && i < robot_of_record_.size(); ++i) {
      if (robot_of_record_[i] < 0) continue;
      const std::size_t r = static_cast<std::size_t>(robot_of_record_[i]);
      const auto it = by_name_.find({r, step.actions[i]});
      Work* next = it == by_name_.end() ? nullptr : it->second;
      const bool started = i < step.started.size() && step.started[i];
      Running& run = running_[r];
      if (next && started) ++next->out.selections;
      // The same action chosen again starts a new stay; one that goes on keeps its stay.
      if (next == run.work && !started) continue;
      if (run.work) cut(run, step.time);
      run.work = next;
      run.since = step.time;
      if (next) run.state = next->state(values_);
    }
    update_contests(step.time);
  }

  // A rival starting or stopping changes the state of a contested action: its stay is cut there
  // (one that starts at this step just starts in its contested or uncontested state).
  void update_contests(double t) {
    for (Work& w : work_)
      if (w.contest_slot)
        values_[*w.contest_slot] =
            std::any_of(w.rivals.begin(), w.rivals.end(),
                        [&](const Work* rival) { return running_[rival->robot].work == rival; });
    for (Running& run : running_) {
      if (!run.work || !run.work->contest_slot) continue;
      const std::size_t now = run.work->state(values_);
      if (now == run.state) continue;
      cut(run, t);
      run.state = now;
      run.since = t;
    }
  }

  // Rates, intervals and chains of one action.
  void finish(Work& w) {
    for (IdentifiedEvent& ev : w.out.events) {
      const double e = w.out.exposure[ev.from];
      ev.rate = e > 0 ? static_cast<double>(ev.count) / e : 0;
      std::tie(ev.lower, ev.upper) = rate_interval(ev.count, e, options_.confidence);
    }
    for (IdentifiedStay& stay : w.out.stays) fit(stay);
  }

  // Where the runs did not show the action long enough to tell what it does — no event, and
  // what it would do there would most likely have happened in the time seen —, it does what it
  // did in the most similar state it was seen in (fewest predicates differ; then the longest
  // seen) or, where none of those events can happen, what its hand-written model says: the
  // composed team reaches combinations of states no run showed one robot in (an attacker near its
  // own goal with the ball far ahead), and an action with no way out there would end the chain.
  void keep_unseen(Work& w) {
    if (!(options_.keep_unseen > 0) || scope_.exclusive.empty()) return;
    const std::vector<std::uint32_t>& vars = w.variables;
    std::map<std::uint32_t, std::size_t> slot;
    for (std::size_t i = 0; i < vars.size(); ++i) slot[vars[i]] = i;
    // λ·exposure at which rate λ fires at least once with probability keep_unseen.
    const double enough = -std::log(1 - std::min(options_.keep_unseen, 1 - 1e-12));
    std::vector<std::size_t> seen_states;
    for (std::size_t k = 0; k < w.out.states.size(); ++k)
      if (has_data(w.out, k)) seen_states.push_back(k);
    for (const std::vector<bool>& values : possible_states(vars, scope_.exclusive)) {
      const auto seen = w.state_index.find(values);
      const double exposure = seen == w.state_index.end() ? 0 : w.out.exposure[seen->second];
      if (seen != w.state_index.end() && has_data(w.out, seen->second)) continue;
      std::vector<Outcome> outcomes = borrowed(w.out, seen_states, values);
      if (outcomes.empty()) outcomes = handwritten(w, values, slot);
      double rate = 0;
      bool immediate = false;
      for (const Outcome& o : outcomes) {
        rate += o.rate;
        immediate = immediate || o.rate == 0;
      }
      if (outcomes.empty() || (exposure > 0 && (immediate || rate * exposure >= enough))) continue;
      const std::size_t from = w.state_of_variables(values);
      for (Outcome& o : outcomes) {
        const std::size_t target = w.state_of_variables(std::move(o.to));
        w.out.kept.push_back({from, target, 0, o.rate, o.rate, o.rate});
        w.out.kept_transitions.push_back(o.source);
      }
      ++w.out.kept_states;
    }
  }

  // A way out of an unseen state: where it goes, at what rate (0: immediate), and from what.
  struct Outcome {
    std::vector<bool> to;
    double rate = 0;
    std::string source;  // a hand-written transition, or "state N" of the identified ones
  };

  // The events of the most similar seen state whose changes can happen in `values` (the
  // predicates they change have there the values they had).
  static std::vector<Outcome> borrowed(const IdentifiedAction& a,
                                       const std::vector<std::size_t>& seen,
                                       const std::vector<bool>& values) {
    std::vector<std::tuple<std::size_t, double, std::size_t>> order;  // (distance, −exposure, k)
    for (std::size_t k : seen) {
      std::size_t distance = 0;
      for (std::size_t i = 0; i < values.size(); ++i) distance += values[i] != a.states[k][i];
      order.emplace_back(distance, -a.exposure[k], k);
    }
    std::sort(order.begin(), order.end());
    for (const auto& [distance, exposure, k] : order) {
      std::vector<Outcome> out;
      for (const IdentifiedEvent& e : a.events) {
        if (e.from != k || !(e.rate > 0)) continue;
        std::vector<bool> to = values;
        bool applies = true;
        for (std::size_t i = 0; i < values.size() && applies; ++i) {
          if (a.states[e.from][i] == a.states[e.to][i]) continue;
          applies = values[i] == a.states[e.from][i];
          to[i] = a.states[e.to][i];
        }
        if (applies) out.push_back({std::move(to), e.rate, "state " + std::to_string(k + 1)});
      }
      if (!out.empty()) return out;
    }
    return {};
  }

  // The action's hand-written transitions enabled in `values` (in a contested action's state,
  // those written for its contest or for none).
  static std::vector<Outcome> handwritten(const Work& w, const std::vector<bool>& values,
                                          const std::map<std::uint32_t, std::size_t>& slot) {
    std::vector<Outcome> out;
    for (const PredicateEffect& e : w.scope->handwritten) {
      if (w.contest_slot && !w.companion && e.contested && *e.contested != values.back()) continue;
      if (std::optional<std::vector<bool>> to = apply(e, values, slot))
        out.push_back({std::move(*to), e.rate, e.transition});
    }
    return out;
  }

  static bool has_data(const IdentifiedAction& a, std::size_t state) {
    auto from = [&](const IdentifiedEvent& e) { return e.from == state && e.count > 0; };
    return std::any_of(a.events.begin(), a.events.end(), from) ||
           std::any_of(a.consequences.begin(), a.consequences.end(), from);
  }

  // The variables' values after hand-written transition `e` fires from `values`; none when it is
  // not enabled there, changes nothing, or reads or sets a predicate the state does not hold.
  static std::optional<std::vector<bool>> apply(const PredicateEffect& e,
                                                const std::vector<bool>& values,
                                                const std::map<std::uint32_t, std::size_t>& slot) {
    for (const auto& [p, value] : e.needs) {
      const auto it = slot.find(p);
      if (it == slot.end() || values[it->second] != value) return std::nullopt;
    }
    std::vector<bool> to = values;
    for (const auto& [p, value] : e.sets) {
      const auto it = slot.find(p);
      if (it == slot.end()) return std::nullopt;
      to[it->second] = value;
    }
    if (to == values) return std::nullopt;
    return to;
  }

  void fit(IdentifiedStay& stay) const {
    stay.moments = sojourn_moments(stay.samples);
    stay.fit = options_.phases ? fit_stays(stay.samples, options_.fit) : PhaseType{};
    if (stay.fit.branches.size() == 1 && stay.fit.stages() < 2)
      stay.fit = {};  // an exponential: the events' rates
  }

  void pool();

  const TeamScope& scope_;
  const TeamRecord& record_;
  const IdentificationOptions& options_;
  std::vector<int> position_;         // record predicate → scope predicate (−1: not in scope)
  std::vector<int> robot_of_record_;  // record robot → scope robot
  std::vector<Work> work_;
  std::map<std::pair<std::size_t, std::string>, Work*> by_name_;
  std::vector<Running> running_;
  std::vector<bool> values_;  // the scope's predicates, then the contest slots
  std::size_t value_count_ = 0;
  std::map<RunningKey, double> co_exposure_;  // seconds the team ran each combination
  std::map<JointKey, JointSeen> joint_seen_;
  Identification id_;
};

// ---------------------------------------------------------------------------- pooling

// A variable seen from the robot that runs the action: its own tag becomes "Rx", any other
// robot's "!Rx" — so R1's and R2's CatchBall can be compared.
std::string relative_name(const std::string& name, const std::string& robot,
                          const std::vector<std::string>& robots) {
  const std::string who = robot_of_name(name, robots);
  if (who.empty()) return name;
  return (who == robot ? "Rx" : "!Rx") + name.substr(who.size());
}

using Key = std::vector<std::string>;

Key state_key(const IdentifiedAction& a, std::size_t s, const std::vector<std::string>& robots) {
  Key k;
  for (std::size_t i = 0; i < a.variables.size(); ++i)
    k.push_back(relative_name(a.variables[i], a.robot, robots) + (a.states[s][i] ? "=1" : "=0"));
  std::sort(k.begin(), k.end());
  return k;
}

Key event_key(const IdentifiedAction& a, const IdentifiedEvent& e,
              const std::vector<std::string>& robots) {
  Key k = state_key(a, e.from, robots);
  k.push_back("->");
  Key changes;
  for (std::size_t i = 0; i < a.variables.size(); ++i)
    if (a.states[e.from][i] != a.states[e.to][i])
      changes.push_back(relative_name(a.variables[i], a.robot, robots) +
                        (a.states[e.to][i] ? "=1" : "=0"));
  std::sort(changes.begin(), changes.end());
  k.insert(k.end(), changes.begin(), changes.end());
  return k;
}

}  // namespace

void Estimator::pool() {
  std::map<std::string, std::vector<Work*>> groups;
  for (Work& w : work_)
    if (!w.own) groups[w.out.model].push_back(&w);  // an action with companions is one robot's
  for (auto& [model, members] : groups) {
    if (members.size() < 2) continue;
    PoolingTest test;
    test.model = model;
    for (Work* w : members) test.instances.push_back(w->out.name);
    // Exposure of each relative state, per instance; counts of each relative event.
    std::map<Key, std::vector<double>> exposure;
    std::map<Key, std::pair<Key, std::vector<std::uint64_t>>>
        counts;  // event → (its state, counts)
    for (std::size_t i = 0; i < members.size(); ++i) {
      const IdentifiedAction& a = members[i]->out;
      for (std::size_t s = 0; s < a.states.size(); ++s) {
        auto& e = exposure[state_key(a, s, scope_.robots)];
        e.resize(members.size(), 0);
        e[i] += a.exposure[s];
      }
      for (const IdentifiedEvent& ev : a.events) {
        auto& c = counts[event_key(a, ev, scope_.robots)];
        c.first = state_key(a, ev.from, scope_.robots);
        c.second.resize(members.size(), 0);
        c.second[i] += ev.count;
      }
    }
    for (const auto& [event, entry] : counts) {
      const std::vector<double>& e = exposure[entry.first];
      double total_c = 0, total_e = 0;
      std::size_t seen = 0;
      for (std::size_t i = 0; i < members.size(); ++i) {
        if (!(e[i] > 0)) continue;
        ++seen;
        total_c += static_cast<double>(entry.second[i]);
        total_e += e[i];
      }
      if (seen < 2 || !(total_e > 0)) continue;
      const double rate = total_c / total_e;
      for (std::size_t i = 0; i < members.size(); ++i) {
        if (!(e[i] > 0)) continue;
        const double c = static_cast<double>(entry.second[i]), expected = e[i] * rate;
        test.statistic += 2 * ((c > 0 ? c * std::log(c / expected) : 0) - (c - expected));
      }
      test.degrees += seen - 1;
    }
    if (test.degrees == 0) {
      id_.pooling.push_back(test);
      continue;
    }
    test.p_value = 1 - boost::math::cdf(boost::math::chi_squared(static_cast<double>(test.degrees)),
                                        std::max(0.0, test.statistic));
    test.pooled = test.p_value >= options_.pooling_level;
    id_.pooling.push_back(test);
    if (!test.pooled) continue;
    // Every instance takes the pooled rate of each relative event, and the pooled stays of each
    // relative state.
    std::map<Key, std::vector<Sojourn>> stays;
    for (Work* w : members)
      for (std::size_t s = 0; s < w->out.states.size(); ++s) {
        auto& all = stays[state_key(w->out, s, scope_.robots)];
        all.insert(all.end(), w->out.stays[s].samples.begin(), w->out.stays[s].samples.end());
      }
    for (Work* w : members) {
      IdentifiedAction& a = w->out;
      a.pooled = model;
      for (IdentifiedEvent& ev : a.events) {
        const auto& entry = counts[event_key(a, ev, scope_.robots)];
        const std::vector<double>& e = exposure[entry.first];
        double total_c = 0, total_e = 0;
        for (std::size_t i = 0; i < members.size(); ++i) {
          total_c += static_cast<double>(entry.second[i]);
          total_e += e[i];
        }
        ev.rate = total_e > 0 ? total_c / total_e : 0;
        std::tie(ev.lower, ev.upper) =
            rate_interval(static_cast<std::uint64_t>(total_c), total_e, options_.confidence);
      }
      for (std::size_t s = 0; s < a.states.size(); ++s) {
        IdentifiedStay pooled;
        pooled.samples = stays[state_key(a, s, scope_.robots)];
        fit(pooled);
        a.stays[s].moments = pooled.moments;
        a.stays[s].fit = pooled.fit;
      }
    }
  }
}

namespace {

// The templates with more than one instance, each of which has a rival.
std::set<std::string> contest_candidates(const TeamScope& scope,
                                         const IdentificationOptions& options) {
  std::set<std::string> out;
  if (!(options.contest_level > 0)) return out;
  for (const ActionScope& a : scope.actions)
    if (!a.rivals.empty()) out.insert(a.model);
  return out;
}

// The likelihood-ratio test of equal rates with and without one of an action's variables (`slot`:
// a contest, a companion, a teammate's predicate): for every event seen from a state, the same
// change from the state that differs only in that variable, where both were seen for some time.
// G = 2 Σ [c ln(c/e) − (c − e)], e the state's exposure times the rate of both together; one
// degree of freedom per event. Adds to `statistic` and `degrees`.
void add_split_statistic(const IdentifiedAction& a, std::size_t slot, double& statistic,
                         std::size_t& degrees) {
  std::map<std::vector<bool>, std::size_t> state_of;
  for (std::size_t s = 0; s < a.states.size(); ++s) state_of[a.states[s]] = s;
  // (state without, target without) → counts and exposures, without then with.
  std::map<std::pair<std::size_t, std::vector<bool>>,
           std::pair<std::array<double, 2>, std::array<double, 2>>>
      pairs;
  for (const IdentifiedEvent& e : a.events) {
    const bool with = a.states[e.from][slot];
    std::vector<bool> from = a.states[e.from], to = a.states[e.to];
    from[slot] = to[slot] = false;
    std::vector<bool> other = from;
    other[slot] = !with;
    const auto twin = state_of.find(other);
    if (twin == state_of.end()) continue;
    const std::size_t without_state = with ? twin->second : e.from;
    const std::size_t with_state = with ? e.from : twin->second;
    auto& [counts, exposure] = pairs[{without_state, to}];
    counts[with] += static_cast<double>(e.count);
    exposure = {a.exposure[without_state], a.exposure[with_state]};
  }
  for (const auto& [key, entry] : pairs) {
    const auto& [counts, exposure] = entry;
    if (!(exposure[0] > 0) || !(exposure[1] > 0)) continue;
    const double rate = (counts[0] + counts[1]) / (exposure[0] + exposure[1]);
    for (int k = 0; k < 2; ++k) {
      const double c = counts[k], expected = exposure[k] * rate;
      statistic += 2 * ((c > 0 ? c * std::log(c / expected) : 0) - (c - expected));
    }
    ++degrees;
  }
}

double chi_squared_tail(double statistic, std::size_t degrees) {
  return 1 - boost::math::cdf(boost::math::chi_squared(static_cast<double>(degrees)),
                              std::max(0.0, statistic));
}

// Per template, the test of equal rates alone and contested over all of its actions.
std::vector<ContestTest> contest_tests(const Identification& id,
                                       const std::set<std::string>& candidates, double level) {
  std::vector<ContestTest> out;
  for (const std::string& model : candidates) {
    ContestTest test;
    test.model = model;
    for (const IdentifiedAction& a : id.actions)
      if (a.model == model && a.contested && !a.companion)
        add_split_statistic(a, a.variables.size() - 1, test.statistic, test.degrees);
    if (test.degrees > 0) test.p_value = chi_squared_tail(test.statistic, test.degrees);
    test.contested = test.degrees > 0 && test.p_value < level;
    out.push_back(test);
  }
  return out;
}

// Per action of a team, what its states may also depend on: every other robot whose predicates
// the action is about (the kicker's for the receiver's catch: R1HasBall is part of its state),
// each of that robot's actions (does it run?) and its predicates the action is not about yet
// (where is it?). None for a contested template's actions' running (one slot per action).
struct Candidate {
  bool action = false;
  std::string name;
};
std::map<std::pair<std::string, std::string>, std::vector<Candidate>> companion_candidates(
    const TeamScope& scope, const std::set<std::string>& contested,
    const IdentificationOptions& options) {
  std::map<std::pair<std::string, std::string>, std::vector<Candidate>> out;
  if (!(options.companion_level > 0) || scope.attribute_all) return out;
  for (const ActionScope& a : scope.actions) {
    std::set<int> teammates;
    for (std::uint32_t p : a.variables)
      if (p < scope.owner.size() && scope.owner[p] >= 0 &&
          scope.robots[static_cast<std::size_t>(scope.owner[p])] != a.robot)
        teammates.insert(scope.owner[p]);
    std::vector<Candidate>& list = out[{a.robot, a.name}];
    if (!contested.count(a.model))
      for (const ActionScope& other : scope.actions)
        for (const int t : teammates)
          if (other.robot == scope.robots[static_cast<std::size_t>(t)])
            list.push_back({true, other.name});
    for (std::uint32_t p = 0; p < scope.owner.size(); ++p)
      if (teammates.count(scope.owner[p]) &&
          std::find(a.variables.begin(), a.variables.end(), p) == a.variables.end())
        list.push_back({false, scope.predicates[p]});
    if (list.empty()) out.erase({a.robot, a.name});
  }
  return out;
}

// The test of one candidate on an estimation that tried it.
CompanionTest candidate_test(const IdentifiedAction& a, const Candidate& c, std::size_t tried) {
  CompanionTest t;
  t.action = a.name;
  t.companion = c.name;
  t.predicate = !c.action;
  t.tried = tried;
  const std::string variable = c.action ? a.name + ".with." + c.name : c.name;
  const auto slot = std::find(a.variables.begin(), a.variables.end(), variable);
  if (slot == a.variables.end()) return t;  // the companion's action never ran
  add_split_statistic(a, static_cast<std::size_t>(slot - a.variables.begin()), t.statistic,
                      t.degrees);
  if (t.degrees > 0) t.p_value = chi_squared_tail(t.statistic, t.degrees);
  return t;
}

// The companions, chosen forward: in each step every action tries each remaining candidate on
// top of those it kept (one estimation per candidate index, every action at once), and keeps the
// one with the smallest p-value when it is below the level divided by the number tried
// (Bonferroni: trying many is no licence to find one); at most one action, at most
// kMaxCompanions in all — with three, the PASS's catch took a third (R1CloseToBall) whose
// states the runs barely filled, and fresh runs under unseen delays were predicted worse. Per
// action, every kept test and the best one not kept are listed.
std::pair<Companions, std::vector<CompanionTest>> companion_tests(
    const TeamScope& scope, const TeamRecord& record, const IdentificationOptions& options,
    const std::set<std::string>& contested) {
  constexpr std::size_t kMaxCompanions = 2;
  auto candidates = companion_candidates(scope, contested, options);
  Companions chosen;
  std::vector<CompanionTest> out;
  std::set<std::pair<std::string, std::string>> done;
  for (std::size_t step = 0; step < kMaxCompanions && done.size() < candidates.size(); ++step) {
    std::size_t rounds = 0;
    for (const auto& [action, list] : candidates)
      if (!done.count(action)) rounds = std::max(rounds, list.size());
    if (options.on_progress)
      options.on_progress("companions: step " + std::to_string(step + 1) + " of at most " +
                          std::to_string(kMaxCompanions) + ", " + std::to_string(rounds) +
                          " estimations of the team");
    // Round k: every action still searching tries its k-th candidate. The rounds are independent
    // estimations, run on several threads; their tests are read in round order.
    std::vector<std::map<std::pair<std::string, std::string>, const Candidate*>> tried(rounds);
    std::vector<Companions> trials(rounds, chosen);
    for (std::size_t k = 0; k < rounds; ++k)
      for (const auto& [action, list] : candidates) {
        if (done.count(action) || k >= list.size()) continue;
        const Candidate& c = list[k];
        CompanionChoice& choice = trials[k][action];
        if (c.action)
          choice.action = c.name;
        else
          choice.predicates.push_back(c.name);
        tried[k][action] = &c;
      }
    std::vector<Identification> splits(rounds);
    const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
    const std::size_t workers =
        std::min<std::size_t>(rounds, options.threads ? options.threads : hardware);
    std::vector<std::thread> pool;
    std::atomic<std::size_t> next{0};
    std::vector<std::exception_ptr> failed(workers);
    for (std::size_t w = 0; w < workers; ++w)
      pool.emplace_back([&, w] {
        try {
          for (std::size_t k; (k = next++) < rounds;)
            splits[k] = Estimator(scope, record, options, contested, trials[k]).run();
        } catch (...) {
          failed[w] = std::current_exception();
          next = rounds;
        }
      });
    for (std::thread& t : pool) t.join();
    for (const std::exception_ptr& e : failed)
      if (e) std::rethrow_exception(e);
    std::map<std::pair<std::string, std::string>, CompanionTest> best;
    for (std::size_t k = 0; k < rounds; ++k) {
      for (const IdentifiedAction& a : splits[k].actions) {
        const auto it = tried[k].find({a.robot, a.name});
        if (it == tried[k].end()) continue;
        const CompanionTest t = candidate_test(a, *it->second, candidates.at(it->first).size());
        auto [b, fresh] = best.emplace(it->first, t);
        if (!fresh && (t.p_value < b->second.p_value ||
                       (t.p_value == b->second.p_value && t.statistic > b->second.statistic)))
          b->second = t;
      }
    }
    for (auto& [action, t] : best) {
      t.adopted =
          t.degrees > 0 && t.p_value < options.companion_level / static_cast<double>(t.tried);
      out.push_back(t);
      if (!t.adopted) {
        done.insert(action);
        continue;
      }
      CompanionChoice& choice = chosen[action];
      std::vector<Candidate>& list = candidates.at(action);
      if (t.predicate) {
        choice.predicates.push_back(t.companion);
      } else {
        choice.action = t.companion;
        list.erase(
            std::remove_if(list.begin(), list.end(), [](const Candidate& c) { return c.action; }),
            list.end());
      }
      list.erase(std::remove_if(list.begin(), list.end(),
                                [&](const Candidate& c) { return c.name == t.companion; }),
                 list.end());
      if (list.empty()) done.insert(action);
    }
  }
  return {chosen, out};
}

}  // namespace

// Contests are found in two passes: every template with rivals split by whether one runs, the
// test per template, then the estimation again with the templates the test kept. Companions
// then: per action, rounds of estimation with one teammate's action each, the test, and the
// estimation with the companions the tests kept.
Identification identify_team(const TeamScope& scope, const TeamRecord& record,
                             const IdentificationOptions& options) {
  const std::set<std::string> candidates = contest_candidates(scope, options);
  std::set<std::string> kept;
  std::vector<ContestTest> tests;
  std::optional<Identification> split;
  if (!candidates.empty()) {
    split = Estimator(scope, record, options, candidates).run();
    tests = contest_tests(*split, candidates, options.contest_level);
    for (const ContestTest& t : tests)
      if (t.contested) kept.insert(t.model);
  }
  auto [adopted, companions] = companion_tests(scope, record, options, kept);
  Identification out = split && kept == candidates && adopted.empty()
                           ? std::move(*split)
                           : Estimator(scope, record, options, kept, adopted).run();
  out.contests = std::move(tests);
  out.companions = std::move(companions);
  return out;
}

Identification identify(const std::vector<std::string>& predicates,
                        const std::vector<CollectionAction>& actions,
                        const std::vector<CollectedEpisode>& episodes,
                        const IdentificationOptions& options) {
  return identify_team(collection_scope(predicates, actions),
                       collection_record(predicates, episodes), options);
}

}  // namespace tasknet::analysis
