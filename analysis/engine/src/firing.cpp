#include "tasknet/analysis/firing.hpp"

#include <algorithm>

namespace tasknet::analysis {

void sort_by_priority(const Net& net, std::vector<TransitionIndex>& transitions) {
  std::stable_sort(transitions.begin(), transitions.end(),
                   [&](TransitionIndex a, TransitionIndex b) {
                     return net.transition(a).priority > net.transition(b).priority;
                   });
}

std::size_t pick_weighted(std::span<const double> intensities, double total, double u) {
  double pick = u * total;
  for (std::size_t i = 0; i < intensities.size(); ++i) {
    if (pick < intensities[i]) return i;
    pick -= intensities[i];
  }
  return intensities.size() - 1;  // rounding left the pick past the end: the last one
}

namespace {
double uniform01(std::mt19937_64& rng) {
  return std::uniform_real_distribution<double>(0, 1)(rng);
}
}  // namespace

std::optional<TransitionIndex> choose_immediate(const Net& net,
                                                std::span<const TransitionIndex> by_priority,
                                                const Marking& marking, std::mt19937_64& rng) {
  // The enabled transitions of the highest enabled level (a handful: this runs for every firing
  // of a robot's plan).
  thread_local std::vector<TransitionIndex> level;
  thread_local std::vector<double> weights;
  level.clear();
  weights.clear();
  double total = 0;
  for (TransitionIndex t : by_priority) {
    const Transition& tr = net.transition(t);
    if (!level.empty() && tr.priority != net.transition(level.front()).priority) break;
    if (!net.can_fire(t) || !net.locally_enabled(t, marking.data())) continue;
    level.push_back(t);
    weights.push_back(tr.weight);
    total += tr.weight;
  }
  if (level.empty()) return std::nullopt;
  if (level.size() == 1) return level.front();
  return level[pick_weighted(weights, total, uniform01(rng))];
}

std::optional<RaceOutcome> race(const Net& net, std::span<const TransitionIndex> candidates,
                                const Marking& marking, std::mt19937_64& rng) {
  thread_local std::vector<TransitionIndex> enabled;
  thread_local std::vector<double> rates;
  enabled.clear();
  rates.clear();
  double total = 0;
  for (TransitionIndex t : candidates) {
    if (!net.locally_enabled(t, marking.data())) continue;
    const double r = net.intensity(t, marking.data());
    enabled.push_back(t);
    rates.push_back(r);
    total += r;
  }
  if (enabled.empty()) return std::nullopt;
  RaceOutcome out;
  out.delay = std::exponential_distribution<double>(total)(rng);
  out.transition = enabled[pick_weighted(rates, total, uniform01(rng))];
  return out;
}

}  // namespace tasknet::analysis
