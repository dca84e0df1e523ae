#include "tasknet/sim_ode/gspn_world.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "tasknet/analysis/diagnostic.hpp"

namespace tasknet::sim_ode {

using analysis::InputError;
using analysis::Role;

namespace {
// A cycle of world immediates would never settle; the analyser reports it as a vanishing loop.
constexpr std::size_t kMaxImmediateFirings = 100000;

template <class Weight>
TransitionIndex weighted_pick(const std::vector<TransitionIndex>& options, double total, Weight weight,
                              std::mt19937_64& rng) {
  double pick = std::uniform_real_distribution<double>(0, total)(rng);
  for (TransitionIndex t : options) {
    if (pick < weight(t)) return t;
    pick -= weight(t);
  }
  return options.back();
}
}  // namespace

GspnWorld::GspnWorld(const analysis::Scenario& scenario, const analysis::ExpandedNet& expanded, std::uint64_t seed)
    : net_(&expanded.net), rng_(seed) {
  robots_ = scenario.robots.empty() ? std::vector<std::string>{"R1"} : scenario.robots;
  const analysis::Net& net = *net_;
  // The robots' perception filters, observation and communication predicates are theirs.
  std::set<TransitionIndex> perception;
  std::set<PlaceIndex> robot_predicates;
  for (const std::string& r : robots_) {
    const analysis::PlanProgram program = analysis::PlanProgram::build(scenario, expanded, r);
    for (TransitionIndex t : program.perception_transitions()) perception.insert(t);
    for (const auto& p : program.observation_predicates()) robot_predicates.insert(p.positive);
    for (const auto& l : program.sends()) robot_predicates.insert(l.predicate);
    for (const auto& l : program.receives()) robot_predicates.insert(l.predicate);
    std::vector<PlaceIndex> places;
    for (const auto& a : program.actions()) places.push_back(a.place);
    action_places_.push_back(places);
  }
  owned_.assign(net.transition_count(), false);
  for (TransitionIndex t = 0; t < net.transition_count(); ++t) {
    const Role role = expanded.transition_origin[t].role;
    if ((role != Role::kEnvironment && role != Role::kAction) || perception.count(t)) continue;
    const auto& tr = net.transition(t);
    if (tr.immediate() && tr.weight <= 0) continue;
    owned_[t] = true;
    (tr.immediate() ? immediates_ : exponentials_).push_back(t);
  }
  std::stable_sort(immediates_.begin(), immediates_.end(), [&](TransitionIndex a, TransitionIndex b) {
    return net.transition(a).priority > net.transition(b).priority;
  });
  for (const auto& p : analysis::predicates_of(net))
    if (!robot_predicates.count(p.positive)) predicates_.push_back(p);
  firings_.assign(net.transition_count(), 0);
  exposure_.assign(net.transition_count(), 0.0);
  reset();
}

void GspnWorld::reset() {
  marking_ = net_->initial_marking();
  time_ = 0;
}

void GspnWorld::set_active(const std::string& robot, const std::vector<std::string>& places) {
  const auto it = std::find(robots_.begin(), robots_.end(), robot);
  if (it == robots_.end()) throw InputError({"ActionCommand", 0}, "unknown robot '" + robot + "'");
  const auto& mine = action_places_[static_cast<std::size_t>(it - robots_.begin())];
  std::vector<analysis::Tokens> next(mine.size(), 0);
  for (const std::string& id : places) {
    bool found = false;
    for (std::size_t k = 0; k < mine.size(); ++k) {
      if (net_->place(mine[k]).id != id) continue;
      next[k] = 1;
      found = true;
    }
    if (!found) throw InputError({"ActionCommand", 0}, "'" + id + "' is not an action place of " + robot);
  }
  for (std::size_t k = 0; k < mine.size(); ++k) marking_[mine[k]] = next[k];
}

std::vector<TransitionIndex> GspnWorld::settle() {
  std::vector<TransitionIndex> fired;
  std::vector<TransitionIndex> level;
  for (;;) {
    if (fired.size() == kMaxImmediateFirings)
      throw std::runtime_error("the world's immediate transitions do not settle (vanishing loop)");
    level.clear();
    int priority = 0;
    double total = 0;
    for (TransitionIndex t : immediates_) {
      const auto& tr = net_->transition(t);
      if (!level.empty() && tr.priority != priority) break;
      if (!net_->locally_enabled(t, marking_)) continue;
      priority = tr.priority;
      level.push_back(t);
      total += tr.weight;
    }
    if (level.empty()) return fired;
    const TransitionIndex chosen =
        weighted_pick(level, total, [&](TransitionIndex t) { return net_->transition(t).weight; }, rng_);
    marking_ = net_->fire(chosen, marking_);
    ++firings_[chosen];
    fired.push_back(chosen);
  }
}

std::optional<WorldEvent> GspnWorld::draw_next() {
  double total = 0;
  std::vector<TransitionIndex> enabled;
  std::vector<double> rates(net_->transition_count(), 0.0);
  for (TransitionIndex t : exponentials_) {
    const analysis::Tokens degree = net_->enabling_degree(t, marking_);
    if (!degree) continue;
    const auto& tr = net_->transition(t);
    rates[t] = tr.server == analysis::Server::kInfinite ? tr.rate * degree : tr.rate;
    enabled.push_back(t);
    total += rates[t];
  }
  if (total <= 0) return std::nullopt;
  WorldEvent e;
  e.time = time_ + std::exponential_distribution<double>(total)(rng_);
  e.transition = weighted_pick(enabled, total, [&](TransitionIndex t) { return rates[t]; }, rng_);
  return e;
}

void GspnWorld::advance(double time, std::optional<TransitionIndex> t) {
  if (time > time_) {
    for (TransitionIndex u : exponentials_)
      if (net_->locally_enabled(u, marking_)) exposure_[u] += time - time_;
    time_ = time;
  }
  if (t) {
    marking_ = net_->fire(*t, marking_);
    ++firings_[*t];
  }
}

std::vector<std::pair<std::string, bool>> GspnWorld::predicates() const {
  std::vector<std::pair<std::string, bool>> out;
  out.reserve(predicates_.size());
  for (const auto& p : predicates_) out.emplace_back(p.name, marking_[p.positive] > 0);
  return out;
}

}  // namespace tasknet::sim_ode
