#pragma once
// The statistical engine: the same questions as the exact analysis (analyse.hpp, queries.hpp),
// answered by simulating the net's paths in process, each with a confidence interval. For nets
// whose state space does not fit (large teams), and as a cross-check of the solvers.
//
//   const Net net = read_net_file("configs/nets/rolling_ball.yaml");
//   SimulationRequest request;
//   request.measures.push_back(parse_measure_assignment("stopped=BallStopped", net));
//   request.times = {10, 30};
//   SimulationOptions options;
//   options.width = 0.005;  // ±0.005 at 99 % on every probability
//   const SimulationResult r = simulate(net, request, options);
//   const Estimate& e = r.measures[0].transient[0][1];  // P(stopped at 30 s)
//   std::printf("%.4f [%.4f, %.4f], %llu paths\n", e.value, e.low, e.high, e.samples);
//
// Semantics are the analyser's: the net's firing rule (Net::locally_enabled, Net::intensity,
// pick_weighted), immediate transitions of the highest enabled priority chosen by weight until
// the marking is tangible, exponential races in tangible markings, measures and conditions seen
// in tangible markings only. Every path draws from its own stream, derived from the seed and the
// path's index: the answer is the same on any number of threads, and slices of paths merge.
//
// Transient measures, bounded and unbounded reachability, mean times and cumulative or
// instantaneous rewards are estimated from independent paths (Wilson intervals for
// probabilities, the normal approximation for means); steady-state measures, S=?, R=? [S] and
// long-run throughputs from batch means over independent long paths (Student t).

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tasknet/analysis/measures.hpp"
#include "tasknet/analysis/net.hpp"
#include "tasknet/analysis/queries.hpp"

namespace tasknet::analysis {

struct SimulationRequest {
  std::vector<Measure> measures;
  bool steady = true;         // long-run values of the measures
  std::vector<double> times;  // transient values of the measures at these times
  std::vector<Query> queries;
  // The mean of each measure over [0, T] (a condition: its share of that time), by path.
  std::optional<double> average_until;
};

// How many paths: a target half-width, or a fixed number.
enum class WidthBound {
  kWilson,    // paths are added until every interval is narrow enough (checked after each slice)
  kChernoff,  // the number of paths is fixed in advance by the Chernoff–Hoeffding bound
};

struct SimulationProgress {
  std::string phase;  // "paths" or "batches"
  std::uint64_t paths = 0;
  std::uint64_t events = 0;
  double simulated_time = 0;  // batches: the length every batch path has reached
  double worst_half_width = 0;
  double seconds = 0;
};

struct SimulationOptions {
  double confidence = 0.99;
  // The largest half-width wanted: probabilities ± width; other values ± width·max(1, |value|).
  // Used unless `paths` is set (then the paths are that many).
  double width = 0.01;
  std::optional<std::uint64_t> paths;
  WidthBound bound = WidthBound::kWilson;
  std::uint64_t seed = 1;
  unsigned threads = 0;  // 0: one per core
  // Unbounded questions (F psi, U, T=?): a path that has not decided by this time is cut and
  // counted as undecided. Without it, a path must decide within max_path_events.
  std::optional<double> horizon;
  std::uint64_t max_path_events = 10'000'000;
  std::uint64_t max_paths = 1'000'000'000;
  // Steady state: independent long paths (the batches), each discarding a warm-up.
  unsigned batches = 32;
  std::uint64_t warm_up_events = 1000;
  std::optional<double> warm_up_time;  // instead of warm_up_events
  std::optional<double> batch_time;    // a fixed length of each batch after its warm-up
  const std::atomic<bool>* cancel = nullptr;
  std::function<void(const SimulationProgress&)> progress;  // about twice a second
  // Where the paths are drawn: here on `threads` threads (unset), or elsewhere — a cluster's
  // tasks (docs/cluster.md). Given pieces of work (one-line texts), it returns each one's answer
  // as SimulationPieces::run gives it, in order; fewer answers mean the work was stopped
  // (cancelled). The pieces are the slices and batches drawn here, merged by the same rules in
  // the same order: the answer is the one drawn here, to the last bit.
  std::function<std::vector<std::string>(const std::vector<std::string>& pieces)> remote;
};

// One estimated value.
struct Estimate {
  double value = 0;
  double low = 0, high = 0;     // the interval at the confidence level
  std::uint64_t samples = 0;    // paths, or batches
  std::uint64_t undecided = 0;  // unbounded questions: paths cut before they decided
  bool infinite = false;        // a mean time: some path ended without reaching the target
  double half_width() const { return 0.5 * (high - low); }
};

struct SimulatedMeasure {
  Measure measure;
  std::vector<long long> values;                 // distributions: the k of each row (seen ones)
  std::vector<Estimate> steady;                  // one per row
  std::vector<std::vector<Estimate>> transient;  // [row][time]
  std::optional<Estimate> average;               // over [0, average_until]; not distributions
};

struct SimulatedQuery {
  Query query;
  Estimate estimate;
  std::string interval;  // how the interval was made, in words
  // A comparison (P>=p ...): holds or not when the whole interval says so; unset when the
  // interval straddles the bound (more paths, a smaller --width, would tell).
  std::optional<bool> holds;
};

struct SimulationResult {
  std::vector<SimulatedMeasure> measures;
  std::vector<SimulatedQuery> queries;
  double confidence = 0.99;
  // Independent paths (transient and unbounded questions).
  std::uint64_t paths = 0;
  std::string path_method;  // e.g. "Wilson, 24576 paths until ±0.001"
  // Steady state by batch means.
  unsigned batches = 0;
  double batch_time = 0;    // each batch's length after its warm-up
  double mean_warm_up = 0;  // simulated time, averaged over the batches
  std::string batch_method;
  std::uint64_t events = 0;  // firings, exponential and immediate, over every path
  double seconds = 0;
  unsigned threads = 1;
  bool width_reached = true;  // false: stopped at max_paths (or cancelled) first
  bool cancelled = false;
  // Set when the paths cannot go on: a vanishing loop never left (a timeless trap), or paths of
  // an unbounded question that do not end without a horizon. No estimate then.
  std::string error;
  bool needs_horizon = false;  // the error is an unbounded question's: a horizon would cut it
};

// Throws InputError for options that mean nothing (confidence outside (0, 1), width ≤ 0, …),
// naming the option as --confidence, --width, --paths, --horizon or --batches.
void check_simulation_options(const SimulationOptions& options);

// The net must outlive the call.
SimulationResult simulate(const Net& net, const SimulationRequest& request,
                          const SimulationOptions& options = {});

// The remote side of SimulationOptions::remote: answers the pieces of the simulation of this net,
// request and options (the same as the caller's, but for `remote`). Thread-safe; the net must
// outlive it.
class SimulationPieces {
 public:
  SimulationPieces(const Net& net, const SimulationRequest& request,
                   const SimulationOptions& options);
  ~SimulationPieces();
  // Throws InputError for a text that is not a piece of this simulation.
  std::string run(const std::string& piece) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace tasknet::analysis
