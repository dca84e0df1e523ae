#pragma once
// One path of a net at a time: the marking, the enabled transitions kept up to date firing by
// firing (only the transitions that read a changed place are checked again), and the two kinds of
// step of the GSPN rule — an immediate transition of the highest enabled priority chosen by
// weight, or the race of the enabled exponential ones — drawn through the net's own rule
// (Net::locally_enabled, Net::intensity, pick_weighted).

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "stream.hpp"
#include "tasknet/analysis/firing.hpp"
#include "tasknet/analysis/net.hpp"

namespace tasknet::analysis::statistical {

// What every path of one net shares, built once: which transitions can fire, and for each place
// the transitions to check again when it changes.
class FiringIndex {
 public:
  explicit FiringIndex(const Net& net);

  const Net& net() const { return *net_; }
  bool immediate(TransitionIndex t) const { return immediate_[t]; }  // an immediate that can fire
  bool never(TransitionIndex t) const { return never_[t]; }          // an immediate of weight 0

  // The transitions with a condition on place p, in runs of one anchor each: the place a
  // transition needs that is marked least often as far as the net tells (an action's or a
  // phase's place rather than a predicate). While the anchor holds too few tokens the run's
  // transitions are disabled whatever else changes, and the run is passed over with one look —
  // a predicate that thousands of an identified model's transitions read, few of them of a
  // running action. A transition anchored at p itself is in a run without anchor.
  static constexpr PlaceIndex kNoAnchor = std::numeric_limits<PlaceIndex>::max();
  struct Run {
    PlaceIndex anchor;  // kNoAnchor: always looked at
    Tokens need;
    std::uint32_t begin, end;  // into transitions()
  };
  std::span<const Run> runs(PlaceIndex p) const {
    return {runs_.data() + run_start_[p], runs_.data() + run_start_[p + 1]};
  }
  std::span<const TransitionIndex> transitions() const { return run_transitions_; }

 private:
  void choose_anchors();
  void build_runs();

  const Net* net_;
  std::vector<std::uint8_t> immediate_, never_;
  std::vector<PlaceIndex> anchor_;
  std::vector<Tokens> anchor_need_;
  std::vector<std::uint32_t> run_start_;  // per place (+1): into runs_
  std::vector<Run> runs_;
  std::vector<TransitionIndex> run_transitions_;
};

class PathSimulator {
 public:
  explicit PathSimulator(std::shared_ptr<const FiringIndex> index);

  // The initial marking, every transition checked, drawing from `stream`.
  void start(const PathStream& stream);

  const Net& net() const { return *net_; }
  const Tokens* marking() const { return marking_.data(); }
  PathStream& stream() { return stream_; }

  // An immediate transition that can fire is enabled: the marking is left in zero time.
  bool vanishing() const { return !immediates_.empty(); }
  // Fires one enabled immediate of the highest enabled priority, chosen by weight; returns it.
  TransitionIndex fire_immediate();

  // The total rate of the enabled exponential transitions (0: a deadlock); remembers each
  // one's rate for draw_exit.
  double exit_rate();
  double draw_delay(double total) { return stream_.exponential(total); }
  // The exponential transition that wins the race whose rates exit_rate gave.
  TransitionIndex draw_exit(double total);
  // The rate of exponential transition t in the marking (0 when it is not enabled).
  double rate_of(TransitionIndex t) const {
    return position_[t] != kOut && !index_->immediate(t) ? net_->intensity(t, marking_.data())
                                                         : 0.0;
  }

  void fire(TransitionIndex t);

  // The places whose count changed since clear_changed().
  std::span<const PlaceIndex> changed() const { return changed_; }
  void clear_changed();

 private:
  static constexpr std::uint32_t kOut = std::numeric_limits<std::uint32_t>::max();
  void check(TransitionIndex t);
  void insert(std::vector<TransitionIndex>& list, TransitionIndex t);
  void erase(std::vector<TransitionIndex>& list, TransitionIndex t);

  std::shared_ptr<const FiringIndex> index_;
  const Net* net_;
  std::vector<Tokens> marking_;
  PathStream stream_;
  std::vector<std::uint32_t> position_;      // in its enabled list, or kOut
  std::vector<TransitionIndex> timed_;       // enabled exponential transitions
  std::vector<TransitionIndex> immediates_;  // enabled immediates that can fire
  std::vector<double> rates_;                // of timed_, by exit_rate()
  std::vector<TransitionIndex> level_;       // fire_immediate's candidates
  std::vector<double> weights_;
  std::vector<std::uint32_t> checked_;  // per transition: the firing that last checked it
  std::uint32_t firing_ = 0;
  std::vector<PlaceIndex> changed_;
  std::vector<std::uint8_t> is_changed_;
};

}  // namespace tasknet::analysis::statistical
