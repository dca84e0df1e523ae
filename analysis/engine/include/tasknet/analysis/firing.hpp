#pragma once
// The GSPN firing rule one step at a time, drawn instead of enumerated: a weighted choice among the
// enabled immediate transitions of the highest priority, and the race of the enabled exponential
// ones. Enabling and intensities are the net's own (Net::locally_enabled, Net::intensity), the
// definition the state space uses; the statistical engine (simulate.hpp), the GSPN world and the
// executor draw every step through the functions here.
//
//   std::mt19937_64 rng(seed);
//   std::vector<TransitionIndex> mine = {...};  // the immediates a component owns
//   sort_by_priority(net, mine);
//   while (auto t = choose_immediate(net, mine, marking, rng)) net.fire_in_place(*t,
//   marking.data());

#include <optional>
#include <random>
#include <span>
#include <vector>

#include "tasknet/analysis/net.hpp"

namespace tasknet::analysis {

// Stable sort of immediate transitions, highest priority first (the order choose_immediate needs).
void sort_by_priority(const Net& net, std::vector<TransitionIndex>& transitions);

// The position in `intensities` (all > 0, summing to `total`) that a uniform draw u in [0, 1)
// selects: each with probability intensity / total. The one weighted choice of every engine.
std::size_t pick_weighted(std::span<const double> intensities, double total, double u);

// Among `by_priority` (sorted highest first), the enabled transitions of the highest enabled
// priority level, one chosen with probability proportional to its weight; none if nothing is
// enabled. A weight-0 transition never fires. Draws from `rng` only when there is a choice.
std::optional<TransitionIndex> choose_immediate(const Net& net,
                                                std::span<const TransitionIndex> by_priority,
                                                const Marking& marking, std::mt19937_64& rng);

struct RaceOutcome {
  double delay = 0;  // until the winner fires
  TransitionIndex transition = 0;
};
// The race of the enabled exponential `candidates` (single- or infinite-server rates): the time
// to the first firing and which one it is; none if nothing is enabled.
std::optional<RaceOutcome> race(const Net& net, std::span<const TransitionIndex> candidates,
                                const Marking& marking, std::mt19937_64& rng);

}  // namespace tasknet::analysis
