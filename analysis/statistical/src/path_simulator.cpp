#include "path_simulator.hpp"

#include <cassert>

namespace tasknet::analysis::statistical {

PathSimulator::PathSimulator(const Net& net) : net_(&net) {
  const std::size_t n = net.transition_count();
  immediate_.assign(n, 0);
  never_.assign(n, 0);
  for (TransitionIndex t = 0; t < n; ++t) {
    if (!net.transition(t).immediate()) continue;
    (net.can_fire(t) ? immediate_ : never_)[t] = 1;
  }
  position_.assign(n, kOut);
  checked_.assign(n, 0);
  is_changed_.assign(net.place_count(), 0);
}

void PathSimulator::start(const PathStream& stream) {
  stream_ = stream;
  marking_ = net_->initial_marking();
  for (TransitionIndex t : timed_) position_[t] = kOut;
  for (TransitionIndex t : immediates_) position_[t] = kOut;
  timed_.clear();
  immediates_.clear();
  for (TransitionIndex t = 0; t < net_->transition_count(); ++t)
    if (!never_[t] && net_->locally_enabled(t, marking_.data()))
      insert(immediate_[t] ? immediates_ : timed_, t);
  clear_changed();
}

void PathSimulator::insert(std::vector<TransitionIndex>& list, TransitionIndex t) {
  position_[t] = static_cast<std::uint32_t>(list.size());
  list.push_back(t);
}

void PathSimulator::erase(std::vector<TransitionIndex>& list, TransitionIndex t) {
  const std::uint32_t at = position_[t];
  const TransitionIndex last = list.back();
  list[at] = last;
  position_[last] = at;
  list.pop_back();
  position_[t] = kOut;
}

void PathSimulator::check(TransitionIndex t) {
  if (never_[t]) return;
  const bool enabled = net_->locally_enabled(t, marking_.data());
  const bool listed = position_[t] != kOut;
  if (enabled == listed) return;
  auto& list = immediate_[t] ? immediates_ : timed_;
  if (enabled)
    insert(list, t);
  else
    erase(list, t);
}

void PathSimulator::fire(TransitionIndex t) {
  if (++firing_ == 0) {  // the stamps wrapped: start them again
    std::fill(checked_.begin(), checked_.end(), 0);
    firing_ = 1;
  }
  const Net::Compiled& c = net_->compiled(t);
  const auto places = net_->delta_places();
  const auto tokens = net_->delta_tokens();
  for (std::uint32_t i = c.first_delta; i < c.end_delta; ++i) {
    const PlaceIndex p = places[i];
    assert(static_cast<std::int64_t>(marking_[p]) + tokens[i] >= 0);
    marking_[p] = static_cast<Tokens>(static_cast<std::int64_t>(marking_[p]) + tokens[i]);
    if (!is_changed_[p]) {
      is_changed_[p] = 1;
      changed_.push_back(p);
    }
  }
  for (std::uint32_t i = c.first_delta; i < c.end_delta; ++i) {
    for (TransitionIndex u : net_->readers(places[i])) {
      if (checked_[u] == firing_) continue;
      checked_[u] = firing_;
      check(u);
    }
  }
}

TransitionIndex PathSimulator::fire_immediate() {
  assert(!immediates_.empty());
  int level = net_->transition(immediates_.front()).priority;
  for (TransitionIndex t : immediates_) level = std::max(level, net_->transition(t).priority);
  level_.clear();
  weights_.clear();
  double total = 0;
  for (TransitionIndex t : immediates_) {
    const Transition& tr = net_->transition(t);
    if (tr.priority != level) continue;
    level_.push_back(t);
    weights_.push_back(tr.weight);
    total += tr.weight;
  }
  const TransitionIndex chosen = level_.size() == 1
                                     ? level_.front()
                                     : level_[pick_weighted(weights_, total, stream_.uniform())];
  fire(chosen);
  return chosen;
}

double PathSimulator::exit_rate() {
  rates_.resize(timed_.size());
  double total = 0;
  for (std::size_t i = 0; i < timed_.size(); ++i) {
    rates_[i] = net_->intensity(timed_[i], marking_.data());
    total += rates_[i];
  }
  return total;
}

TransitionIndex PathSimulator::draw_exit(double total) {
  assert(!timed_.empty() && rates_.size() == timed_.size());
  if (timed_.size() == 1) return timed_.front();
  return timed_[pick_weighted(rates_, total, stream_.uniform())];
}

void PathSimulator::clear_changed() {
  for (PlaceIndex p : changed_) is_changed_[p] = 0;
  changed_.clear();
}

}  // namespace tasknet::analysis::statistical
