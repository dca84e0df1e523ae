#include "path_simulator.hpp"

#include <algorithm>
#include <cassert>

namespace tasknet::analysis::statistical {

FiringIndex::FiringIndex(const Net& net) : net_(&net) {
  const std::size_t n = net.transition_count();
  immediate_.assign(n, 0);
  never_.assign(n, 0);
  for (TransitionIndex t = 0; t < n; ++t) {
    if (!net.transition(t).immediate()) continue;
    (net.can_fire(t) ? immediate_ : never_)[t] = 1;
  }
  choose_anchors();
  build_runs();
}

// The need place with the fewest conditions on it, leaving out predicates and complement places
// (marked most of the time).
void FiringIndex::choose_anchors() {
  const Net& net = *net_;
  anchor_.assign(net.transition_count(), kNoAnchor);
  anchor_need_.assign(net.transition_count(), 0);
  const auto need_places = net.need_places();
  const auto need_tokens = net.need_tokens();
  for (TransitionIndex t = 0; t < net.transition_count(); ++t) {
    const Net::Compiled& c = net.compiled(t);
    std::size_t fewest = std::numeric_limits<std::size_t>::max();
    for (std::uint32_t i = c.first_need; i < c.end_need; ++i) {
      const Place& place = net.place(need_places[i]);
      if (place.parsed.kind == PlaceKind::kPredicate || place.label.rfind("NOT_", 0) == 0) continue;
      const std::size_t readers = net.conditions_on(need_places[i]).size();
      if (readers >= fewest) continue;
      fewest = readers;
      anchor_[t] = need_places[i];
      anchor_need_[t] = need_tokens[i];
    }
  }
}

void FiringIndex::build_runs() {
  const Net& net = *net_;
  run_start_.assign(net.place_count() + 1, 0);
  std::vector<TransitionIndex> readers;
  for (PlaceIndex p = 0; p < net.place_count(); ++p) {
    run_start_[p] = static_cast<std::uint32_t>(runs_.size());
    readers.clear();
    for (const Net::Condition& k : net.conditions_on(p)) readers.push_back(k.transition);
    auto key = [&](TransitionIndex u) {
      return anchor_[u] == p ? std::pair{kNoAnchor, Tokens{0}}
                             : std::pair{anchor_[u], anchor_need_[u]};
    };
    std::stable_sort(readers.begin(), readers.end(),
                     [&](TransitionIndex a, TransitionIndex b) { return key(a) < key(b); });
    for (std::size_t i = 0; i < readers.size();) {
      std::size_t j = i;
      while (j < readers.size() && key(readers[j]) == key(readers[i])) ++j;
      const auto begin = static_cast<std::uint32_t>(run_transitions_.size());
      run_transitions_.insert(run_transitions_.end(),
                              readers.begin() + static_cast<std::ptrdiff_t>(i),
                              readers.begin() + static_cast<std::ptrdiff_t>(j));
      runs_.push_back({key(readers[i]).first, key(readers[i]).second, begin,
                       static_cast<std::uint32_t>(run_transitions_.size())});
      i = j;
    }
  }
  run_start_[net.place_count()] = static_cast<std::uint32_t>(runs_.size());
}

PathSimulator::PathSimulator(std::shared_ptr<const FiringIndex> index)
    : index_(std::move(index)), net_(&index_->net()) {
  const std::size_t n = net_->transition_count();
  position_.assign(n, kOut);
  checked_.assign(n, 0);
  is_changed_.assign(net_->place_count(), 0);
}

void PathSimulator::start(const PathStream& stream) {
  stream_ = stream;
  marking_ = net_->initial_marking();
  for (TransitionIndex t : timed_) position_[t] = kOut;
  for (TransitionIndex t : immediates_) position_[t] = kOut;
  timed_.clear();
  immediates_.clear();
  for (TransitionIndex t = 0; t < net_->transition_count(); ++t)
    if (!index_->never(t) && net_->locally_enabled(t, marking_.data()))
      insert(index_->immediate(t) ? immediates_ : timed_, t);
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
  if (index_->never(t)) return;
  const bool enabled = net_->locally_enabled(t, marking_.data());
  const bool listed = position_[t] != kOut;
  if (enabled == listed) return;
  auto& list = index_->immediate(t) ? immediates_ : timed_;
  if (enabled)
    insert(list, t);
  else
    erase(list, t);
}

// Only the transitions with a condition on a changed place can change, and of those only the
// ones whose anchor holds enough tokens now (or is itself a changed place): the others were
// disabled before the firing and still are.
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
    const PlaceIndex p = places[i];
    const auto transitions = index_->transitions();
    for (const FiringIndex::Run& run : index_->runs(p)) {
      if (run.anchor != FiringIndex::kNoAnchor && marking_[run.anchor] < run.need) continue;
      for (std::uint32_t k = run.begin; k < run.end; ++k) {
        const TransitionIndex u = transitions[k];
        if (checked_[u] == firing_) continue;
        checked_[u] = firing_;
        check(u);
      }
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
