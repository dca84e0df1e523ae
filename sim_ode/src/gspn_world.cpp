#include "tasknet/sim_ode/gspn_world.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "tasknet/analysis/firing.hpp"
#include "tasknet/core/diagnostic.hpp"

namespace tasknet::sim_ode {

using analysis::Role;
using tasknet::InputError;

namespace {
// A cycle of world immediates would never settle; the analyser reports it as a vanishing loop.
constexpr std::size_t kMaxImmediateFirings = 100000;
}  // namespace

GspnWorld::GspnWorld(const analysis::Scenario& scenario, const analysis::ExpandedNet& expanded,
                     std::uint64_t seed)
    : net_(&expanded.net), rng_(seed) {
  robots_ = scenario.robots.empty() ? std::vector<std::string>{"R1"} : scenario.robots;
  const analysis::Net& net = *net_;
  // The robots' perception filters, observation, communication and peer predicates are theirs.
  std::set<TransitionIndex> perception;
  std::set<PlaceIndex> robot_predicates;
  const auto shared = std::make_shared<const analysis::ExpandedNet>(expanded);
  for (const std::string& r : robots_) {
    const analysis::PlanProgram program = analysis::PlanProgram::build(scenario, shared, r);
    for (TransitionIndex t : program.perception_transitions()) perception.insert(t);
    for (const auto& p : program.observation_predicates()) robot_predicates.insert(p.positive);
    for (const auto& l : program.sends()) robot_predicates.insert(l.predicate);
    for (const auto& l : program.receives()) robot_predicates.insert(l.predicate);
    for (const auto& p : program.peers()) robot_predicates.insert(p.places.positive);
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
  analysis::sort_by_priority(net, immediates_);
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
    if (!found)
      throw InputError({"ActionCommand", 0}, "'" + id + "' is not an action place of " + robot);
  }
  for (std::size_t k = 0; k < mine.size(); ++k) marking_[mine[k]] = next[k];
}

std::vector<TransitionIndex> GspnWorld::settle() {
  std::vector<TransitionIndex> fired;
  while (const auto chosen = analysis::choose_immediate(*net_, immediates_, marking_, rng_)) {
    if (fired.size() == kMaxImmediateFirings)
      throw std::runtime_error("the world's immediate transitions do not settle (vanishing loop)");
    marking_ = net_->fire(*chosen, marking_);
    ++firings_[*chosen];
    fired.push_back(*chosen);
  }
  return fired;
}

std::optional<WorldEvent> GspnWorld::draw_next() {
  const auto next = analysis::race(*net_, exponentials_, marking_, rng_);
  if (!next) return std::nullopt;
  return WorldEvent{time_ + next->delay, next->transition};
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
