#pragma once
// The CTMC of a GSPN (Alg. B.2.1–B.2.2): vanishing markings are eliminated (loops included), an
// initial vanishing marking becomes an initial distribution, and the generator is kept without
// its diagonal as rows of rates: row i lists (j, q_ij). Without vanishing markings the rows are
// the reachability graph's own successor lists (shared, not copied); entries with j == i are
// self-loops and are ignored everywhere.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "tasknet/analysis/graph.hpp"
#include "tasknet/analysis/sparse.hpp"
#include "tasknet/analysis/state_space.hpp"

namespace tasknet::analysis {

struct Ctmc {
  std::size_t size() const { return exit_rate.size(); }

  SparseRows rates;                                       // off-diagonal generator, by source state
  std::vector<double> exit_rate;                          // q_i = −q_ii
  std::vector<std::pair<std::uint32_t, double>> initial;  // initial distribution (sparse)
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;

  // Tangible index ↔ reachability-graph state; the identity (and stored as nothing) when the
  // graph has no vanishing markings.
  StateIndex graph_state(std::uint32_t i) const { return state.empty() ? i : state[i]; }
  std::uint32_t tangible_index(StateIndex s) const {
    return tangible_of.empty() ? s : tangible_of[s];
  }
  std::vector<double> initial_distribution() const;

  std::vector<StateIndex> state;
  std::vector<std::uint32_t> tangible_of;

  std::size_t memory_bytes() const;
};

struct CtmcBuild {
  std::optional<Ctmc> chain;
  // Set when the chain does not exist: a set of vanishing markings the net can never leave
  // (a timeless trap) — the message names one of its markings.
  std::string error;
  double seconds = 0;
};

CtmcBuild build_ctmc(const StateSpace& graph);

// Expected number of firings of each immediate transition in `transitions` during the zero-time
// passage that starts when a tangible state i moves into the vanishing part. For each tangible i:
// Σ over its exponential edges of rate × expected firings; this is the reward whose expectation
// is the throughput of the immediate transition (§B.4.4 extended to immediates).
std::vector<std::vector<double>> immediate_firing_rewards(
    const StateSpace& graph, const Ctmc& chain, const std::vector<TransitionIndex>& transitions);

// Communication classes (§B.3): strongly connected components of the CTMC, whether each is closed,
// and its period in the embedded chain.
struct ChainClass {
  std::vector<std::uint32_t> states;  // tangible indices, ascending
  bool closed = false;
  std::uint64_t period = 1;
};
struct ClassStructure {
  std::vector<ChainClass> classes;
  std::vector<std::uint32_t> class_of;  // per tangible state
  std::size_t closed_count() const;
};
ClassStructure classify(const Ctmc& chain);
// The same from components already known for the chain's graph — the reachability graph's
// components when it has no vanishing markings (its edges are the chain's, plus self-loops).
// `levels`, when given, are breadth-first distances from one of the chain's states (the
// exploration's): a chain that is one class then gets its period from one pass over its entries.
ClassStructure classify(const Ctmc& chain, StronglyConnectedComponents components,
                        std::span<const std::uint32_t> levels = {});

}  // namespace tasknet::analysis
