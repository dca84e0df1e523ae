#pragma once
// The two kinds of path: a path of the transient questions, run from the initial marking until
// every question has its value, and a batch path of the steady state, run on and on after a
// warm-up, its time averages read whenever the batches are compared.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <vector>

#include "path_simulator.hpp"
#include "plan.hpp"

namespace tasknet::analysis::statistical {

// The paths cannot go on: a vanishing loop that is never left, or an unbounded question whose
// paths do not end. The message says which and why.
struct SimulationStop : std::runtime_error {
  explicit SimulationStop(const std::string& what, bool horizon = false)
      : std::runtime_error(what), needs_horizon(horizon) {}
  bool needs_horizon;  // the paths would end with a horizon
};

// Zero-time firings in a row after which a path is taken to be in a timeless trap.
inline constexpr std::uint64_t kMaxVanishingRun = 1'000'000;

class TransientPath {
 public:
  TransientPath(const Plan& plan, std::optional<double> horizon, std::uint64_t max_events);
  // Runs path `index` of `seed`, adding one value per slot (and per histogram) to `acc`.
  void run(std::uint64_t seed, std::uint64_t index, Accumulator& acc);

 private:
  void settle(double time, bool counted);
  void decide(double time, double next);
  void sample(std::size_t grid, double exit_rate, Accumulator& acc);
  void integrate(double from, double to);
  bool unbounded_open() const;
  bool decided(double next) const;
  void cut(double time);
  void finish(Accumulator& acc);

  const Plan& plan_;
  std::optional<double> horizon_;
  std::uint64_t max_events_;
  PathSimulator sim_;
  Watched::Values values_;
  std::uint64_t events_ = 0;
  enum : std::int8_t { kOpen = -1, kFalse = 0, kTrue = 1, kCut = 2 };
  std::vector<std::int8_t> reach_;
  std::vector<std::int8_t> reached_;  // mean times: kOpen, kTrue (time known), kFalse (never), kCut
  std::vector<double> reach_time_;
  std::vector<double> cumulative_;
  std::vector<std::int8_t> next_, until_;  // X psi; R [F psi]: kOpen, kTrue, kFalse (never), kCut
  std::vector<double> until_reward_;
  // Changes of the tangible marking so far (a firing that leads back to the marking it left is
  // none: X psi is about the next other marking, as in the exact analysis).
  std::uint64_t jumps_ = 0;
  std::vector<Tokens> before_;  // the marking a firing left, while an X question is open
  std::vector<double> value_;   // per slot of a sample
  struct Pending {
    int slot;
    TransitionIndex transition;
    double rate;
    double firings;
  };
  std::vector<Pending> pending_;
};

class BatchPath {
 public:
  explicit BatchPath(const Plan& plan);
  void start(std::uint64_t seed, std::uint64_t index);
  // The warm-up: `events` firings, or simulated time `time` when given; observing starts after.
  void warm_up(std::uint64_t events, std::optional<double> time);
  // Observes until `length` of simulated time has passed since the warm-up.
  void observe_until(double length);
  double warm_up_time() const { return start_; }
  std::uint64_t events() const { return events_; }
  // The time averages so far: one value per slot, a share per value of each histogram.
  void averages(std::vector<double>& slots, std::vector<Histogram>& shares) const;

 private:
  void run_until(double stop, std::uint64_t event_goal);
  void prepare_sojourn();
  void accumulate(double dt);

  const Plan& plan_;
  PathSimulator sim_;
  Watched::Values values_;
  double time_ = 0, start_ = 0;
  bool observing_ = false, have_next_ = false;
  double next_ = 0;
  TransitionIndex winner_ = 0;
  std::uint64_t events_ = 0;
  std::vector<double> integral_;       // per slot
  std::vector<double> sojourn_rate_;   // per entry of plan.batches.rates (exponential ones)
  std::vector<Histogram> share_time_;  // per histogram
};

}  // namespace tasknet::analysis::statistical
