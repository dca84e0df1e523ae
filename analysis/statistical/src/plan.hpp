#pragma once
// What the paths observe: the request's measures and queries turned into slots — one number per
// path (transient questions) or per batch (the steady state) — and the conditions and expressions
// they read, evaluated only when a place they depend on changed.

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "path_simulator.hpp"
#include "tasknet/analysis/net.hpp"
#include "tasknet/statistical/simulate.hpp"

namespace tasknet::analysis::statistical {

// Running sums of one slot (merged in a fixed order: the same answer on any number of threads).
struct Tally {
  double n = 0, sum = 0, sum_squares = 0;
  std::uint64_t undecided = 0;  // unbounded questions: cut before deciding
  std::uint64_t never = 0;      // mean times: ended without reaching the target
  void add(double v) {
    n += 1;
    sum += v;
    sum_squares += v * v;
  }
  void merge(const Tally& o) {
    n += o.n;
    sum += o.sum;
    sum_squares += o.sum_squares;
    undecided += o.undecided;
    never += o.never;
  }
  double mean() const { return n > 0 ? sum / n : 0; }
  double variance() const;  // sample variance (n − 1)
};

// A distribution's counts by value (transient: paths; steady: per-batch shares, summed).
using Histogram = std::map<long long, double>;

struct Accumulator {
  std::vector<Tally> tallies;
  std::vector<Histogram> histograms;
  std::uint64_t events = 0;
  std::uint64_t paths = 0;
  void merge(const Accumulator& o);
};

// The conditions and expressions the paths evaluate, with the places each reads.
class Watched {
 public:
  int add(const Expression& e);
  void finish(const Net& net);
  std::size_t size() const { return expressions_.size(); }

  // One path's current values: all evaluated on the first refresh, then only those that read a
  // place in `changed`.
  struct Values {
    std::vector<double> value;
    std::vector<std::uint8_t> dirty;
    std::vector<std::uint32_t> pending;  // the dirty ones
    bool fresh = false;
  };
  void reset(Values& v) const;
  void refresh(Values& v, const Tokens* marking, std::span<const PlaceIndex> changed) const;

 private:
  std::vector<const Expression*> expressions_;
  std::vector<std::uint32_t> watcher_start_;  // per place (+1): into watchers_
  std::vector<std::uint32_t> watchers_;
};

// kProportion: a probability, one success or failure per path (Wilson); kFraction: a mean of
// values in [0, 1] (a share of time: normal, within [0, 1]); kMean: any other mean (normal). The
// first two are wanted ± width, the last ± width·max(1, |value|).
enum class SlotKind { kProportion, kFraction, kMean };

// Transient questions, answered from independent paths.
struct PathPlan {
  std::vector<double> grid;  // sample times, ascending, distinct
  struct Sample {
    enum class Kind { kValue, kRate, kImmediateRate, kHistogram } kind;
    int watched = -1;
    TransitionIndex transition = 0;
    int slot = -1;  // or the histogram
  };
  std::vector<std::vector<Sample>> at;  // per grid point
  // phi U[lower, upper] psi; G[lower, upper] phi as the complement of reaching ¬phi.
  struct Reach {
    int hold = -1;  // phi of phi U psi (-1: true)
    int target = -1;
    bool negate_target = false;  // G: the target is ¬phi ...
    bool complement = false;     // ... and the path's value 1 − reached
    double lower = 0, upper = std::numeric_limits<double>::infinity();
    int slot = -1;
    bool bounded() const { return upper < std::numeric_limits<double>::infinity(); }
  };
  std::vector<Reach> reach;
  // X psi: psi in the marking after the first change.
  struct Next {
    int target = -1;
    int slot = -1;
  };
  std::vector<Next> nexts;
  // A term of a reward: a watched value (a state reward, accumulating at its value), or the
  // firings of a transition (exponential: its rate accumulates; immediate: its firings count).
  struct Term {
    int watched = -1;
    TransitionIndex transition = 0;
    double weight = 1;
  };
  // R=? [F psi]: the reward accumulated until psi holds (never: a path that ends without it).
  struct RewardUntil {
    std::vector<Term> terms;
    int target = -1;
    int slot = -1;
  };
  std::vector<RewardUntil> reward_until;
  struct MeanTime {
    int target = -1;
    int slot = -1;
  };
  std::vector<MeanTime> mean_times;
  struct Cumulative {
    int watched = -1;  // a state reward; -1: an impulse of `transition`
    TransitionIndex transition = 0;
    double bound = 0;
    double scale = 1;  // 1 / bound for an average over [0, bound]
    int slot = -1;
  };
  std::vector<Cumulative> cumulative;
  // A reward structure's value per path: the weighted sum of its terms' slots (hidden ones).
  struct Sum {
    int slot = -1;
    std::vector<std::pair<int, double>> parts;
  };
  std::vector<Sum> sums;
  std::vector<SlotKind> slots;
  std::vector<std::uint8_t> hidden;  // per slot: a term of a sum, neither judged nor reported
  std::size_t histograms = 0;
  double end_time = 0;         // the bounded questions' last time
  bool has_unbounded = false;  // some question runs until it decides
  bool empty() const { return slots.empty() && histograms == 0; }
};

// Long-run questions, answered by batch means over independent long paths.
struct BatchPlan {
  struct Value {
    int watched = -1;  // time average of a watched value
    int slot = -1;
  };
  std::vector<Value> values;
  struct Rate {
    TransitionIndex transition = 0;
    bool immediate = false;  // counted firings; exponential: time average of the rate
    int slot = -1;
  };
  std::vector<Rate> rates;
  struct Share {
    int watched = -1;  // time share of each value of a count
    int histogram = -1;
  };
  std::vector<Share> shares;
  std::vector<PathPlan::Sum> sums;  // per batch, like the paths'
  std::vector<SlotKind> slots;
  std::vector<std::uint8_t> hidden;
  std::size_t histograms = 0;
  bool empty() const { return slots.empty() && histograms == 0; }
};

// Where each answer of the request lives.
struct Layout {
  struct MeasureSlots {
    std::vector<int> transient;  // per time (probability, expectation, throughput)
    std::vector<int> transient_histogram;
    int steady = -1, steady_histogram = -1;
    int average = -1;
  };
  std::vector<MeasureSlots> measures;
  struct QuerySlot {
    bool batch = false;
    int slot = -1;
  };
  std::vector<QuerySlot> queries;
  std::vector<std::size_t> time_index;  // request.times[i] → grid index
};

struct Plan {
  std::shared_ptr<const FiringIndex> index;  // every path's
  Watched watched;
  PathPlan paths;
  BatchPlan batches;
  Layout layout;
};

// Throws InputError for a question the paths cannot answer (a reward the request does not name).
Plan make_plan(const Net& net, const SimulationRequest& request);

}  // namespace tasknet::analysis::statistical
