#include <cmath>
#include <limits>
#include <string>

#include "runners.hpp"

namespace tasknet::analysis::statistical {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kNoGoal = std::numeric_limits<std::uint64_t>::max();
}  // namespace

BatchPath::BatchPath(const Plan& plan) : plan_(plan), sim_(plan.index) {}

void BatchPath::start(std::uint64_t seed, std::uint64_t index) {
  sim_.start(PathStream(seed, StreamPurpose::kBatch, index));
  plan_.watched.reset(values_);
  time_ = start_ = 0;
  observing_ = have_next_ = false;
  events_ = 0;
  integral_.assign(plan_.batches.slots.size(), 0);
  sojourn_rate_.assign(plan_.batches.rates.size(), 0);
  share_time_.assign(plan_.batches.histograms, {});
}

void BatchPath::warm_up(std::uint64_t events, std::optional<double> time) {
  if (time) {
    run_until(*time, kNoGoal);
    start_ = *time;
  } else {
    run_until(kInfinity, events);
    start_ = time_;
  }
  observing_ = true;
}

void BatchPath::observe_until(double length) {
  run_until(start_ + length, kNoGoal);
}

// The tangible marking just entered: its values, rates and the next exit.
void BatchPath::prepare_sojourn() {
  plan_.watched.refresh(values_, sim_.marking(), sim_.changed());
  sim_.clear_changed();
  const auto& rates = plan_.batches.rates;
  for (std::size_t i = 0; i < rates.size(); ++i)
    if (!rates[i].immediate) sojourn_rate_[i] = sim_.rate_of(rates[i].transition);
  const double rate = sim_.exit_rate();
  if (rate > 0) {
    next_ = time_ + sim_.draw_delay(rate);
    winner_ = sim_.draw_exit(rate);
  } else {
    next_ = kInfinity;  // a deadlock: the path stays in this marking for ever
  }
  have_next_ = true;
}

void BatchPath::accumulate(double dt) {
  const BatchPlan& b = plan_.batches;
  for (const BatchPlan::Value& v : b.values)
    integral_[static_cast<std::size_t>(v.slot)] +=
        values_.value[static_cast<std::size_t>(v.watched)] * dt;
  for (std::size_t i = 0; i < b.rates.size(); ++i)
    if (!b.rates[i].immediate)
      integral_[static_cast<std::size_t>(b.rates[i].slot)] += sojourn_rate_[i] * dt;
  for (const BatchPlan::Share& s : b.shares)
    share_time_[static_cast<std::size_t>(s.histogram)]
               [std::llround(values_.value[static_cast<std::size_t>(s.watched)])] += dt;
}

// Runs until simulated time `stop`, or (warming up) until `event_goal` firings have been made and
// the marking is tangible. A sojourn that crosses `stop` is kept: the path goes on from there.
void BatchPath::run_until(double stop, std::uint64_t event_goal) {
  const BatchPlan& b = plan_.batches;
  if (events_ == 0 && time_ == 0 && !have_next_) {
    for (std::uint64_t run = 0; sim_.vanishing(); ++run, ++events_) {
      if (run == kMaxVanishingRun)
        throw SimulationStop(
            "the initial marking leads into a vanishing loop it never leaves "
            "(a timeless trap)");
      sim_.fire_immediate();
    }
  }
  for (;;) {
    if (!have_next_) prepare_sojourn();
    if (events_ >= event_goal) return;
    if (next_ == kInfinity && stop == kInfinity) return;  // warming up into a deadlock
    const double end = std::min(next_, stop);
    if (observing_) accumulate(end - time_);
    time_ = end;
    if (next_ > stop) return;
    sim_.fire(winner_);
    ++events_;
    for (std::uint64_t run = 0; sim_.vanishing(); ++run) {
      if (run == kMaxVanishingRun)
        throw SimulationStop("a path fired " + std::to_string(kMaxVanishingRun) +
                             " immediate transitions in a row without time passing: a "
                             "vanishing loop it does not leave (a timeless trap)");
      const TransitionIndex u = sim_.fire_immediate();
      ++events_;
      if (!observing_) continue;
      for (const BatchPlan::Rate& r : b.rates)
        if (r.immediate && r.transition == u) integral_[static_cast<std::size_t>(r.slot)] += 1;
    }
    have_next_ = false;
  }
}

void BatchPath::averages(std::vector<double>& slots, std::vector<Histogram>& shares) const {
  const double length = time_ - start_;
  slots.assign(integral_.size(), 0);
  shares.assign(share_time_.size(), {});
  if (!(length > 0)) return;
  for (std::size_t i = 0; i < integral_.size(); ++i) slots[i] = integral_[i] / length;
  for (const PathPlan::Sum& sum : plan_.batches.sums) {  // a reward structure's terms, summed
    double total = 0;
    for (const auto& [part, weight] : sum.parts)
      total += weight * slots[static_cast<std::size_t>(part)];
    slots[static_cast<std::size_t>(sum.slot)] = total;
  }
  for (std::size_t h = 0; h < share_time_.size(); ++h)
    for (const auto& [k, w] : share_time_[h]) shares[h][k] = w / length;
}

}  // namespace tasknet::analysis::statistical
