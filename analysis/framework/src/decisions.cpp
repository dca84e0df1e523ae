#include "tasknet/framework/decisions.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "tasknet/analysis/export.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/analysis/mdp.hpp"
#include "tasknet/analysis/net_io.hpp"
#include "tasknet/analysis/queries.hpp"
#include "tasknet/analysis/state_space.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/framework/scenario.hpp"
#include "tasknet/framework/switch_search.hpp"

namespace tasknet::analysis {

namespace {

// Two values are one where they differ by less than this (relative beyond 1): alternatives that
// tie with the best are all best. The values come from exact solves, good to about 1e-14.
constexpr double kTie = 1e-9;

// A decision alternative of a model as the scenario names it (weights.MODEL.TRANSITION).
struct Alternative {
  std::string model, transition, decision;
  double weight = 1;
  SourceLocation origin;
};

std::vector<Alternative> written_alternatives(const Scenario& s) {
  std::vector<Alternative> out;
  for (const Model& m : s.request.models)
    for (const Transition& t : m.net.transitions())
      if (!t.decision.empty()) out.push_back({m.name, t.id, t.decision, t.weight, t.origin});
  return out;
}

struct NetDecisions {
  std::vector<Decision> decisions;               // INSTANCE.NAME and its transitions
  std::vector<std::vector<std::string>> keys;    // per decision: its alternatives' weight keys
  std::vector<std::vector<std::size_t>> key_of;  // per decision and transition: into keys
  // Per decision: the places its robot sees — its own predicates and plan places, and the
  // predicates of the world — ascending.
  std::vector<std::vector<PlaceIndex>> view;
};

std::vector<PlaceIndex> view_of_robot(const ExpandedNet& x, const std::string& robot) {
  std::vector<PlaceIndex> out;
  for (PlaceIndex p = 0; p < x.net.place_count(); ++p) {
    const Origin& o = x.place_origin[p];
    const bool predicate = x.net.place(p).parsed.kind == PlaceKind::kPredicate;
    if (o.robot == robot || (predicate && o.robot.empty())) out.push_back(p);
  }
  return out;
}

// The decisions of the expanded net: its transitions that carry a decision, grouped by the task
// instance they belong to (a template's robots decide apart).
NetDecisions net_decisions(const ExpandedNet& x, const std::vector<Alternative>& written) {
  NetDecisions out;
  std::map<std::string, std::size_t> index;
  for (TransitionIndex t = 0; t < x.net.transition_count(); ++t) {
    const Transition& tr = x.net.transition(t);
    if (tr.decision.empty()) continue;
    const Origin& who = x.transition_origin[t];
    const std::string& name = tr.decision;  // INSTANCE.NAME: the expansion qualifies it
    // The model transition it comes from: its id after the instance's prefix, without the
    // suffix (~k, .k) the expansion gives to the copies of one transition.
    std::string key;
    for (const Alternative& a : written) {
      if (a.model != who.model || who.instance + "." + a.decision != name) continue;
      const std::string base = who.instance + "." + a.transition;
      if (tr.id == base || tr.id.rfind(base + "~", 0) == 0 || tr.id.rfind(base + ".", 0) == 0)
        if (a.transition.size() + a.model.size() + 1 > key.size())
          key = a.model + "." + a.transition;
    }
    if (key.empty()) key = tr.id;
    auto [it, fresh] = index.emplace(name, out.decisions.size());
    if (fresh) {
      out.decisions.push_back({name, {}});
      out.keys.emplace_back();
      out.key_of.emplace_back();
      out.view.push_back(view_of_robot(x, who.robot));
    }
    const std::size_t d = it->second;
    out.decisions[d].alternatives.push_back(t);
    auto& keys = out.keys[d];
    auto k = std::find(keys.begin(), keys.end(), key);
    out.key_of[d].push_back(static_cast<std::size_t>(k - keys.begin()));
    if (k == keys.end()) keys.push_back(key);
  }
  return out;
}

std::vector<std::uint8_t> condition_states(const StateSpace& g, const Expression& e) {
  std::vector<std::uint8_t> out(g.size(), 0);
  MarkingBuffer m(g.codec());
  for (StateIndex s = 0; s < g.size(); ++s) {
    if (g.kind(s) == StateKind::kVanishing) continue;  // conditions hold in tangible markings
    g.marking(s, m);
    out[s] = e.evaluate(m.data()) != 0;
  }
  return out;
}

const char kForms[] =
    "expected P=? [F psi], P=? [phi U psi], T=? [F psi], R{\"r\"}=? [F psi] or the name of a "
    "condition measure (the probability of reaching it)";

// The objective as an MDP reads it: a query of one of the forms it answers, or a measure.
// An unknown name is refused at the file's measures (where a measure would be added).
std::string objective_text(const std::vector<Measure>& measures, const SourceLocation& measures_at,
                           const DecisionSearch& d) {
  if (d.objective.find("=?") != std::string::npos || d.objective.find('[') != std::string::npos)
    return d.objective;  // a query (parsed and judged by the caller)
  for (const Measure& m : measures)
    if (m.name == d.objective) {
      if (m.kind != MeasureKind::kProbability)
        throw InputError({d.objective_option, 0},
                         "measure '" + d.objective + "' is not a condition; " + kForms);
      return "P=? [F \"" + m.name + "\"]";
    }
  std::string known;
  for (const Measure& m : measures) known += (known.empty() ? "" : ", ") + m.name;
  throw InputError(measures_at, d.objective_option + " '" + d.objective +
                                    "' is neither a query nor a measure of this file (" +
                                    (known.empty() ? "it has none" : "its measures: " + known) +
                                    "); " + kForms);
}

MdpObjective objective_of(const Query& q, const StateSpace& g, const Mdp& mdp,
                          const DecisionSearch& d) {
  const SourceLocation where{d.objective_option, 0};
  if (q.compare != Query::Compare::kNone || q.filter != Query::Filter::kNone)
    throw InputError(
        where, "give the value's query (=?), without a bound or filter; " + std::string(kForms));
  MdpObjective o;
  if (q.kind == Query::Kind::kReach && !q.globally && q.lower == 0 && !q.bounded()) {
    o.kind = MdpObjective::Kind::kReach;
    o.target = condition_states(g, *q.target);
    if (q.hold) {
      const std::vector<std::uint8_t> hold = condition_states(g, *q.hold);
      o.avoid.assign(g.size(), 0);
      for (StateIndex s = 0; s < g.size(); ++s)
        o.avoid[s] = g.kind(s) != StateKind::kVanishing && !hold[s] && !o.target[s];
    }
    return o;
  }
  const bool reward_reach =
      q.kind == Query::Kind::kReward && q.reward_path == Query::RewardPath::kReach && q.reward;
  if (q.kind != Query::Kind::kMeanTime && !reward_reach)
    throw InputError(where,
                     "'" + q.text +
                         "': an MDP here answers reachability and rewards until a target; time "
                         "bounds, long-run and next-step properties over decisions are not "
                         "computed (tasknet optimise --switch gives the best fixed weights for "
                         "any query); " +
                         kForms);
  o.kind = MdpObjective::Kind::kReward;
  o.target = condition_states(g, *q.target);
  o.state_reward.assign(g.size(), 0.0);
  if (q.kind == Query::Kind::kMeanTime) {
    o.state_reward = mdp.sojourn;
    return o;
  }
  MarkingBuffer m(g.codec());
  for (const auto& [measure, weight] : q.reward->terms) {
    if (measure.kind == MeasureKind::kThroughput) {
      o.impulse.resize(g.net().transition_count(), 0.0);
      o.impulse[measure.transition] += weight;
      continue;
    }
    if (measure.kind == MeasureKind::kDistribution)
      throw InputError(where,
                       "reward '" + q.reward->name + "': a distribution D[...] is no reward");
    for (StateIndex s = 0; s < g.size(); ++s) {
      if (mdp.sojourn[s] == 0) continue;
      g.marking(s, m);
      o.state_reward[s] += weight * measure.expression->evaluate(m.data()) * mdp.sojourn[s];
    }
  }
  return o;
}

ExplorationResult explore_for_decisions(const Net& net, const std::string& file,
                                        const DecisionSearch& d) {
  ExplorationOptions options;
  options.max_states = d.max_states;
  options.max_bytes = automatic_memory_budget();
  options.cancel = d.cancel;
  // Every order of simultaneous immediate transitions: a decision taken after another one sees
  // its outcome, so one order would give the policy information the other orders do not.
  options.interleavings = Interleavings::kAll;
  ExplorationResult r = explore(net, options);
  if (r.status == ExplorationStatus::kUnbounded) {
    const Place& p = net.place(r.unbounded->place);
    throw InputError(p.origin.file.empty() ? SourceLocation{file, 1} : p.origin,
                     "place '" + p.id +
                         "' grows without bound: the net has infinitely many markings, and a "
                         "decision process over them cannot be solved exactly");
  }
  if (r.status == ExplorationStatus::kLimitReached)
    throw std::runtime_error("more than " + std::to_string(d.max_states) +
                             " markings; raise --max-states");
  if (r.status == ExplorationStatus::kMemoryLimit)
    throw std::runtime_error("the state space passed its memory limit of " +
                             std::to_string(options.max_bytes >> 20) + " MiB");
  return r;
}

// The states the policy reaches from the initial marking.
std::vector<std::uint8_t> reached_by(const Mdp& mdp, const MdpSolution& sol) {
  std::vector<std::uint8_t> seen(mdp.states(), 0);
  std::deque<StateIndex> queue{0};
  seen[0] = 1;
  while (!queue.empty()) {
    const StateIndex s = queue.front();
    queue.pop_front();
    if (sol.choice[s] == Mdp::kNoChoice) continue;
    const std::uint64_t c = mdp.choice_start[s] + sol.choice[s];
    for (std::uint64_t e = mdp.entry_start[c]; e < mdp.entry_start[c + 1]; ++e) {
      const StateIndex t = mdp.entry_target[e];
      if (!seen[t]) seen[t] = 1, queue.push_back(t);
    }
  }
  return seen;
}

bool ties(double a, double b) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::abs(a - b) <= kTie * std::max(1.0, std::abs(b));
}

class PolicyReader {
 public:
  PolicyReader(const StateSpace& g, const Mdp& mdp, const MdpObjective& o, const NetDecisions& nd)
      : g_(g), mdp_(mdp), o_(o), nd_(nd) {}

  PolicySummary read(const MdpSolution& sol) const {
    PolicySummary out;
    out.value = sol.value[0];
    const std::size_t nd = nd_.decisions.size();
    out.decisions.resize(nd);
    for (std::size_t d = 0; d < nd; ++d) {
      out.decisions[d].decision = nd_.decisions[d].name;
      out.decisions[d].alternatives = nd_.keys[d];
      out.decisions[d].chosen.assign(nd_.keys[d].size(), 0);
    }
    // Per decision: the alternatives best everywhere, and per view of its task the same.
    std::vector<std::set<std::size_t>> everywhere(nd);
    std::vector<std::map<std::vector<Tokens>, std::set<std::size_t>>> by_view(nd);
    std::vector<bool> opened(nd, false);
    const std::vector<std::uint8_t> reached = reached_by(mdp_, sol);
    std::vector<Tokens> m(g_.net().place_count());
    for (StateIndex s = 0; s < mdp_.states(); ++s) {
      if (!reached[s] || mdp_.choices(s) < 2) continue;
      g_.marking(s, m.data());
      std::map<std::size_t, std::set<std::size_t>> best_here;  // decision → best alternatives
      std::map<std::size_t, std::size_t> taken;
      for (std::uint64_t c = mdp_.choice_start[s]; c < mdp_.choice_start[s + 1]; ++c) {
        const bool policy =
            sol.choice[s] != Mdp::kNoChoice && c == mdp_.choice_start[s] + sol.choice[s];
        // Where the value is infinite, a choice that ties with it need not keep it so (it may
        // lead back to a state that is infinite only because of another choice): the policy's
        // own choice is the witness, unless every policy is infinite there.
        const bool best = std::isinf(sol.value[s]) && sol.choice[s] != Mdp::kNoChoice
                              ? policy
                              : ties(choice_value(mdp_, o_, sol.value, c), sol.value[s]);
        for (std::uint64_t k = mdp_.pick_start[c]; k < mdp_.pick_start[c + 1]; ++k) {
          const auto [d, t] = mdp_.picks[k];
          const std::size_t key = key_of(d, t);
          best_here[d];  // the decision is open here
          if (best) best_here[d].insert(key);
          if (policy) taken[d] = key;
        }
      }
      for (auto& [d, keys] : best_here) {
        DecisionPolicy& p = out.decisions[d];
        ++p.markings;
        if (taken.count(d)) ++p.chosen[taken[d]];
        everywhere[d] = opened[d] ? intersection(everywhere[d], keys) : keys;
        opened[d] = true;
        const std::vector<Tokens> view = view_of(d, m);
        auto [it, fresh] = by_view[d].emplace(view, keys);
        if (!fresh) it->second = intersection(it->second, keys);
      }
    }
    out.view = PolicyView::kNone;
    bool constant = true, own = true;
    for (std::size_t d = 0; d < nd; ++d) {
      if (!opened[d]) continue;
      out.view = PolicyView::kConstant;
      if (!everywhere[d].empty()) {
        DecisionPolicy& p = out.decisions[d];
        // Prefer the alternative the policy takes most.
        std::size_t pick = *everywhere[d].begin();
        for (std::size_t k : everywhere[d])
          if (p.chosen[k] > p.chosen[pick]) pick = k;
        p.always = pick;
      } else {
        constant = false;
      }
      for (const auto& [view, keys] : by_view[d]) own = own && !keys.empty();
    }
    if (out.view != PolicyView::kNone && !constant)
      out.view = own ? PolicyView::kOwnView : PolicyView::kGlobal;
    return out;
  }

 private:
  std::size_t key_of(std::uint32_t d, TransitionIndex t) const {
    const auto& alts = nd_.decisions[d].alternatives;
    const std::size_t i =
        static_cast<std::size_t>(std::find(alts.begin(), alts.end(), t) - alts.begin());
    return nd_.key_of[d][i];
  }

  static std::set<std::size_t> intersection(const std::set<std::size_t>& a,
                                            const std::set<std::size_t>& b) {
    std::set<std::size_t> out;
    for (std::size_t k : a)
      if (b.count(k)) out.insert(k);
    return out;
  }

  std::vector<Tokens> view_of(std::size_t d, const std::vector<Tokens>& m) const {
    std::vector<Tokens> out;
    for (PlaceIndex p : nd_.view[d]) out.push_back(m[p]);
    return out;
  }

  const StateSpace& g_;
  const Mdp& mdp_;
  const MdpObjective& o_;
  const NetDecisions& nd_;
};

// The weights that carry out a constant policy, and the plan's exact value with them.
void write_weights(PolicySummary& p, const std::string& scenario,
                   const std::vector<std::string>& sets, const std::string& objective,
                   const std::string& option, const std::atomic<bool>* cancel) {
  if (p.view != PolicyView::kConstant && p.view != PolicyView::kNone) return;
  std::map<std::string, double> weights;
  for (const DecisionPolicy& d : p.decisions) {
    if (!d.always) continue;
    for (std::size_t k = 0; k < d.alternatives.size(); ++k) {
      const double w = k == *d.always ? 1.0 : 0.0;
      auto [it, fresh] = weights.emplace(d.alternatives[k], w);
      if (!fresh && it->second != w) {
        p.weights_error = "the instances of '" + d.alternatives[k] +
                          "' choose differently, and they share one weight";
        return;
      }
    }
  }
  if (weights.empty()) return;
  std::vector<std::string> with = sets;
  for (const auto& [key, w] : weights) {
    p.weights.emplace_back(key, w);
    with.push_back("weights." + key + "=" + format_double(w));
  }
  try {
    p.weights_value =
        exact_objective(build_scenario(load_scenario(scenario, with)), objective, option, cancel);
  } catch (const std::runtime_error& e) {
    p.weights_error = e.what();
  }
}

}  // namespace

std::string_view to_string(PolicyView view) {
  switch (view) {
    case PolicyView::kNone:
      return "none";
    case PolicyView::kConstant:
      return "constant";
    case PolicyView::kOwnView:
      return "own-view";
    case PolicyView::kGlobal:
      return "global";
  }
  return "?";
}

namespace {

// What is optimised: the net (a scenario's expanded net, or a net file's), its decisions, the
// measures and names its objective may use, and how to value the plan with other weights.
struct Problem {
  std::optional<ScenarioNet> scenario;
  std::optional<Net> plain;
  std::optional<Scenario> written;  // a scenario as written (its own weights)
  bool opened = false;              // weight-0 alternatives given weight 1 in `scenario`
  NetDecisions decisions;
  std::vector<Measure> measures;
  QueryNames names;
  const Net& net() const { return scenario ? scenario->expanded.net : *plain; }
  // Where the file's measures are written: its first measure's line, or the file's first line.
  SourceLocation measures_at(const std::string& file) const {
    SourceLocation at{file, 1};
    if (!written) return at;
    for (const auto& [key, where] : written->written_at)
      if (key.rfind("measures.", 0) == 0 && (at.line == 1 || where.line < at.line)) at = where;
    return at;
  }
};

Problem scenario_problem(const std::string& path, const std::vector<std::string>& sets) {
  Problem p;
  p.written = load_scenario(path, sets);
  const std::vector<Alternative> alternatives = written_alternatives(*p.written);
  if (alternatives.empty())
    throw InputError({path, 1},
                     "the scenario's tasks mark no decision: give the alternatives of a choice "
                     "`decision: NAME` (docs/model-format.md), or name two transitions with "
                     "--switch");
  // An alternative written with weight 0 never fires in the plan as written; as a decision it
  // is open like the others, so it is explored with weight 1.
  std::vector<std::string> open_sets = sets;
  for (const Alternative& a : alternatives)
    if (a.weight == 0) open_sets.push_back("weights." + a.model + "." + a.transition + "=1");
  p.opened = open_sets.size() > sets.size();
  p.scenario = build_scenario(load_scenario(path, open_sets));
  p.decisions = net_decisions(p.scenario->expanded, alternatives);
  p.measures = p.scenario->measures;
  p.names = p.scenario->names;
  return p;
}

// A net file: its transitions' decisions by name, every place in view.
Problem net_problem(const std::string& path) {
  Problem p;
  p.plain = read_net_file(path);
  const Net& net = *p.plain;
  std::map<std::string, std::size_t> index;
  for (TransitionIndex t = 0; t < net.transition_count(); ++t) {
    const Transition& tr = net.transition(t);
    if (tr.decision.empty()) continue;
    if (!(tr.weight > 0))
      throw InputError(tr.origin, "transition '" + tr.id + "', an alternative of decision '" +
                                      tr.decision +
                                      "', has weight 0 and never fires; give it a weight > 0");
    auto [it, fresh] = index.emplace(tr.decision, p.decisions.decisions.size());
    NetDecisions& nd = p.decisions;
    if (fresh) {
      nd.decisions.push_back({tr.decision, {}});
      nd.keys.emplace_back();
      nd.key_of.emplace_back();
      nd.view.emplace_back();
      for (PlaceIndex q = 0; q < net.place_count(); ++q) nd.view.back().push_back(q);
    }
    nd.decisions[it->second].alternatives.push_back(t);
    nd.key_of[it->second].push_back(nd.keys[it->second].size());
    nd.keys[it->second].push_back(tr.id);
  }
  if (p.decisions.decisions.empty())
    throw InputError({path, 1},
                     "the net marks no decision: give the alternatives of a choice `decision: "
                     "NAME` (docs/net-format.md)");
  return p;
}

// All of the PRISM files or none: a failed write removes those already written.
void export_prism(const std::string& base, const PrismMdpFiles& files) {
  std::vector<std::pair<std::string, const std::string*>> parts = {
      {base + ".tra", &files.model.tra},
      {base + ".sta", &files.model.sta},
      {base + ".lab", &files.model.lab}};
  if (!files.rewards.empty()) parts.emplace_back(base + ".srew", &files.rewards);
  std::vector<std::string> written;
  try {
    for (const auto& [path, text] : parts) {
      write_file_atomically(path, *text);
      written.push_back(path);
    }
  } catch (...) {
    for (const std::string& path : written) std::remove(path.c_str());
    throw;
  }
}

}  // namespace

DecisionResult optimise_decisions(const std::string& file, const std::vector<std::string>& sets,
                                  const DecisionSearch& d) {
  const auto start = std::chrono::steady_clock::now();
  DecisionResult r;
  if (!is_scenario_file(file) && !sets.empty())
    throw InputError({"--set", 0}, "applies to scenarios; " + file + " is a net file");
  const Problem p = is_scenario_file(file) ? scenario_problem(file, sets) : net_problem(file);
  const Net& net = p.net();
  r.objective = objective_text(p.measures, p.measures_at(file), d);
  const Query q = parse_query(r.objective, net, {d.objective_option, 0}, p.names);
  const ExplorationResult explored = explore_for_decisions(net, file, d);
  if (explored.status == ExplorationStatus::kCancelled) {
    r.cancelled = true;
    return r;
  }
  const StateSpace& g = explored.graph;
  MdpLimits limits;
  limits.max_bytes = automatic_memory_budget() / 2;
  limits.cancel = d.cancel;
  const Mdp mdp = build_mdp(g, p.decisions.decisions, limits);
  if (mdp.cancelled) {
    r.cancelled = true;
    return r;
  }
  const MdpObjective o = objective_of(q, g, mdp, d);
  r.states = mdp.states();
  r.decision_markings = mdp.decision_states;
  r.choices = mdp.entry_start.size() - 1;
  const MdpSolution best = solve_mdp(mdp, o, d.maximise, d.cancel, d.direct_limit);
  const MdpSolution worst = solve_mdp(mdp, o, !d.maximise, d.cancel, d.direct_limit);
  r.solve_seconds = best.seconds + worst.seconds;
  r.cancelled = best.cancelled || worst.cancelled || (d.cancel && d.cancel->load());
  r.rounds = best.rounds + worst.rounds;
  r.folded = best.eliminated;
  r.iterative = best.iterative || worst.iterative;
  r.sweeps = best.sweeps + worst.sweeps;
  if (r.cancelled) return r;
  if (!d.export_prism.empty()) export_prism(d.export_prism, write_prism_mdp(g, mdp, o));
  const PolicyReader reader(g, mdp, o, p.decisions);
  r.best = reader.read(best);
  r.worst = reader.read(worst);
  try {
    if (p.written) {
      write_weights(r.best, file, sets, r.objective, d.objective_option, d.cancel);
      write_weights(r.worst, file, sets, r.objective, d.objective_option, d.cancel);
      // Without weight-0 alternatives opened, the net solved is the plan as written.
      r.as_written = p.opened
                         ? exact_objective(build_scenario(*p.written), r.objective,
                                           d.objective_option, d.cancel)
                         : exact_objective(*p.scenario, r.objective, d.objective_option, d.cancel);
    } else {
      r.as_written =
          exact_objective(net, p.measures, p.names, r.objective, d.objective_option, d.cancel);
    }
  } catch (const std::runtime_error& e) {
    r.as_written_error = e.what();
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace tasknet::analysis
