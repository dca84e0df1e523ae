#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "runners.hpp"

namespace tasknet::analysis::statistical {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}

TransientPath::TransientPath(const Plan& plan, std::optional<double> horizon,
                             std::uint64_t max_events)
    : plan_(plan), horizon_(horizon), max_events_(max_events), sim_(plan.index) {
  plan_.watched.reset(values_);
}

// Fires immediate transitions until the marking is tangible. `counted`: the firings are those of
// a passage that follows a timed event (they count in rates and rewards); the initial one at
// time 0 does not, as in the analyser's throughputs.
void TransientPath::settle(double time, bool counted) {
  const PathPlan& p = plan_.paths;
  for (std::uint64_t run = 0; sim_.vanishing(); ++run) {
    if (run == kMaxVanishingRun)
      throw SimulationStop("a path fired " + std::to_string(kMaxVanishingRun) +
                           " immediate transitions in a row without time passing: a vanishing "
                           "loop it does not leave (a timeless trap)");
    const TransitionIndex u = sim_.fire_immediate();
    ++events_;
    if (!counted) continue;
    for (Pending& s : pending_)
      if (s.transition == u) s.firings += 1;
    for (std::size_t i = 0; i < p.cumulative.size(); ++i)
      if (p.cumulative[i].watched < 0 && p.cumulative[i].transition == u &&
          time <= p.cumulative[i].bound)
        cumulative_[i] += 1;
    for (std::size_t i = 0; i < p.reward_until.size(); ++i) {
      if (until_[i] != kOpen) continue;
      for (const PathPlan::Term& t : p.reward_until[i].terms)
        if (t.watched < 0 && t.transition == u && sim_.net().transition(u).immediate())
          until_reward_[i] += t.weight;
    }
  }
}

constexpr std::uint64_t kReturnsForNoExit = 1000;

// The questions that the tangible marking entered at `time` and left at `next` decides: phi U
// [lower, upper] psi holds once psi holds in a sojourn that reaches into [lower, upper], phi having
// held in every sojourn before; it fails when phi does not hold first, or the interval passes.
void TransientPath::decide(double time, double next) {
  const PathPlan& p = plan_.paths;
  const std::vector<double>& v = values_.value;
  for (std::size_t i = 0; i < p.reach.size(); ++i) {
    if (reach_[i] != kOpen) continue;
    const PathPlan::Reach& r = p.reach[i];
    const bool target = (v[static_cast<std::size_t>(r.target)] != 0) != r.negate_target;
    const bool hold = r.hold < 0 || v[static_cast<std::size_t>(r.hold)] != 0;
    // psi counts from max(time, lower) on; before lower, phi must hold in this sojourn too.
    if (time > r.upper)
      reach_[i] = kFalse;
    else if (target && next > r.lower && (time >= r.lower || hold))
      reach_[i] = kTrue;
    else if (!hold)
      reach_[i] = kFalse;
  }
  for (std::size_t i = 0; i < p.nexts.size(); ++i)
    // A marking left only through firings that return to it has no other next marking: like
    // an absorbing one, its own (the exact analysis's jump chain without self-loops). After
    // kReturnsForNoExit returns in a row it is taken as such; a marking with another exit, of
    // probability q per firing, keeps a path there that long with probability (1 − q)^1000.
    if (next_[i] == kOpen && (jumps_ > 0 || next == kInfinity || events_ >= kReturnsForNoExit))
      next_[i] = v[static_cast<std::size_t>(p.nexts[i].target)] != 0 ? kTrue : kFalse;
  for (std::size_t i = 0; i < p.reward_until.size(); ++i)
    if (until_[i] == kOpen && v[static_cast<std::size_t>(p.reward_until[i].target)] != 0)
      until_[i] = kTrue;
  for (std::size_t i = 0; i < p.mean_times.size(); ++i) {
    if (reached_[i] != kOpen) continue;
    if (v[static_cast<std::size_t>(p.mean_times[i].target)] != 0) {
      reached_[i] = kTrue;
      reach_time_[i] = time;
    }
  }
}

void TransientPath::sample(std::size_t grid, double exit_rate, Accumulator& acc) {
  using Kind = PathPlan::Sample::Kind;
  for (const PathPlan::Sample& s : plan_.paths.at[grid]) {
    const auto slot = static_cast<std::size_t>(s.slot);
    switch (s.kind) {
      case Kind::kValue:
        value_[slot] = values_.value[static_cast<std::size_t>(s.watched)];
        break;
      case Kind::kRate:
        value_[slot] = sim_.rate_of(s.transition);
        break;
      case Kind::kImmediateRate:
        // The rate of firings of an immediate transition in this marking: the exit rate times
        // the firings of the passage that follows the next exit (unbiased: the sojourn is
        // memoryless, so the exit after the sample time is distributed as any exit).
        value_[slot] = 0;
        if (exit_rate > 0) pending_.push_back({s.slot, s.transition, exit_rate, 0});
        break;
      case Kind::kHistogram:
        acc.histograms[slot][std::llround(values_.value[static_cast<std::size_t>(s.watched)])] += 1;
        break;
    }
  }
}

void TransientPath::integrate(double from, double to) {
  const PathPlan& p = plan_.paths;
  for (std::size_t i = 0; i < p.reward_until.size(); ++i) {
    if (until_[i] != kOpen || !std::isfinite(to)) continue;
    for (const PathPlan::Term& t : p.reward_until[i].terms) {
      if (t.watched >= 0)
        until_reward_[i] +=
            t.weight * values_.value[static_cast<std::size_t>(t.watched)] * (to - from);
      else if (!sim_.net().transition(t.transition).immediate())
        until_reward_[i] += t.weight * sim_.rate_of(t.transition) * (to - from);
    }
  }
  for (std::size_t i = 0; i < p.cumulative.size(); ++i) {
    const PathPlan::Cumulative& c = p.cumulative[i];
    if (from >= c.bound) continue;
    const double dt = std::min(to, c.bound) - from;
    if (c.watched >= 0)
      cumulative_[i] += values_.value[static_cast<std::size_t>(c.watched)] * dt;
    else if (!sim_.net().transition(c.transition).immediate())
      cumulative_[i] += sim_.rate_of(c.transition) * dt;  // expected firings, not counted ones
  }
}

// Every question of the path has its value before `next`: no sample left to take (the caller
// checks), no reachability or mean time open, no reward still accumulating.
bool TransientPath::decided(double next) const {
  for (std::int8_t r : reach_)
    if (r == kOpen) return false;
  for (std::int8_t r : reached_)
    if (r == kOpen) return false;
  for (std::int8_t r : next_)
    if (r == kOpen) return false;
  for (std::int8_t r : until_)
    if (r == kOpen) return false;
  for (const PathPlan::Cumulative& c : plan_.paths.cumulative)
    if (next <= c.bound) return false;
  return true;
}

bool TransientPath::unbounded_open() const {
  const PathPlan& p = plan_.paths;
  for (std::size_t i = 0; i < p.reach.size(); ++i)
    if (reach_[i] == kOpen && !p.reach[i].bounded()) return true;
  for (std::int8_t r : reached_)
    if (r == kOpen) return true;
  for (std::int8_t r : until_)
    if (r == kOpen) return true;
  return false;
}

// The open unbounded questions are cut at `time`: counted as undecided.
void TransientPath::cut(double time) {
  const PathPlan& p = plan_.paths;
  for (std::size_t i = 0; i < p.reach.size(); ++i)
    if (reach_[i] == kOpen && !p.reach[i].bounded()) reach_[i] = kCut;
  for (std::size_t i = 0; i < reached_.size(); ++i)
    if (reached_[i] == kOpen) {
      reached_[i] = kCut;
      reach_time_[i] = time;
    }
  for (std::int8_t& r : until_)
    if (r == kOpen) r = kCut;
}

void TransientPath::run(std::uint64_t seed, std::uint64_t index, Accumulator& acc) {
  const PathPlan& p = plan_.paths;
  sim_.start(PathStream(seed, StreamPurpose::kPath, index));
  plan_.watched.reset(values_);
  events_ = 0;
  reach_.assign(p.reach.size(), kOpen);
  reached_.assign(p.mean_times.size(), kOpen);
  reach_time_.assign(p.mean_times.size(), 0);
  cumulative_.assign(p.cumulative.size(), 0);
  value_.assign(p.slots.size(), 0);
  next_.assign(p.nexts.size(), kOpen);
  until_.assign(p.reward_until.size(), kOpen);
  until_reward_.assign(p.reward_until.size(), 0);
  jumps_ = 0;
  pending_.clear();
  std::size_t grid = 0;
  double time = 0;
  settle(0, false);
  for (;;) {
    plan_.watched.refresh(values_, sim_.marking(), sim_.changed());
    sim_.clear_changed();
    const double rate = sim_.exit_rate();
    const double next = rate > 0 ? time + sim_.draw_delay(rate) : kInfinity;
    decide(time, next);
    for (; grid < p.grid.size() && p.grid[grid] < next; ++grid) sample(grid, rate, acc);
    integrate(time, next);
    for (std::size_t i = 0; i < p.reach.size(); ++i)
      if (reach_[i] == kOpen && next > p.reach[i].upper) reach_[i] = kFalse;
    if (rate == 0) {  // a deadlock: nothing changes any more
      for (std::size_t i = 0; i < p.reach.size(); ++i)
        if (reach_[i] == kOpen) reach_[i] = kFalse;
      for (std::int8_t& r : reached_)
        if (r == kOpen) r = kFalse;
      for (std::int8_t& r : until_)
        if (r == kOpen) r = kFalse;
      break;
    }
    if (unbounded_open()) {
      if (horizon_ && next > *horizon_) {
        cut(*horizon_);
      } else if (events_ >= max_events_) {
        if (!horizon_)
          throw SimulationStop("a path of an unbounded question ran " +
                                   std::to_string(max_events_) +
                                   " firings without deciding it: its paths do not end",
                               true);
        cut(time);
      }
    }
    // An open X psi waits for the marking to change, beyond the end of the time grid too.
    const bool next_pending = std::find(next_.begin(), next_.end(), kOpen) != next_.end();
    if (pending_.empty() && !unbounded_open() && !next_pending &&
        (next > p.end_time || (grid == p.grid.size() && decided(next))))
      break;
    time = next;
    const bool next_open = next_pending;
    const std::size_t places = sim_.net().place_count();
    if (next_open) before_.assign(sim_.marking(), sim_.marking() + places);
    sim_.fire(sim_.draw_exit(rate));
    ++events_;
    settle(time, true);
    if (!next_open || !std::equal(before_.begin(), before_.end(), sim_.marking())) ++jumps_;
    for (const Pending& s : pending_) value_[static_cast<std::size_t>(s.slot)] = s.rate * s.firings;
    pending_.clear();
  }
  finish(acc);
}

void TransientPath::finish(Accumulator& acc) {
  const PathPlan& p = plan_.paths;
  for (const auto& samples : p.at)
    for (const PathPlan::Sample& s : samples)
      if (s.kind != PathPlan::Sample::Kind::kHistogram)
        acc.tallies[static_cast<std::size_t>(s.slot)].add(value_[static_cast<std::size_t>(s.slot)]);
  for (std::size_t i = 0; i < p.reach.size(); ++i) {
    Tally& t = acc.tallies[static_cast<std::size_t>(p.reach[i].slot)];
    const bool reached = reach_[i] == kTrue;
    t.add(reached != p.reach[i].complement ? 1 : 0);
    if (reach_[i] == kCut) ++t.undecided;
  }
  for (std::size_t i = 0; i < p.nexts.size(); ++i)
    acc.tallies[static_cast<std::size_t>(p.nexts[i].slot)].add(next_[i] == kTrue ? 1 : 0);
  for (std::size_t i = 0; i < p.reward_until.size(); ++i) {
    Tally& t = acc.tallies[static_cast<std::size_t>(p.reward_until[i].slot)];
    if (until_[i] == kFalse) {
      ++t.never;
      continue;
    }
    t.add(until_reward_[i]);  // a cut path adds what it accumulated: a lower bound
    if (until_[i] == kCut) ++t.undecided;
  }
  for (std::size_t i = 0; i < p.mean_times.size(); ++i) {
    Tally& t = acc.tallies[static_cast<std::size_t>(p.mean_times[i].slot)];
    if (reached_[i] == kFalse) {
      ++t.never;
      continue;
    }
    t.add(reach_time_[i]);  // a cut path adds the time it was cut at: a lower bound
    if (reached_[i] == kCut) ++t.undecided;
  }
  for (std::size_t i = 0; i < p.cumulative.size(); ++i) {
    const auto slot = static_cast<std::size_t>(p.cumulative[i].slot);
    value_[slot] = cumulative_[i] * p.cumulative[i].scale;
    acc.tallies[slot].add(value_[slot]);
  }
  for (const PathPlan::Sum& sum : p.sums) {  // a reward structure: its terms' weighted sum
    double total = 0;
    for (const auto& [part, weight] : sum.parts)
      total += weight * value_[static_cast<std::size_t>(part)];
    acc.tallies[static_cast<std::size_t>(sum.slot)].add(total);
  }
  acc.events += events_;
  acc.paths += 1;
}

}  // namespace tasknet::analysis::statistical
