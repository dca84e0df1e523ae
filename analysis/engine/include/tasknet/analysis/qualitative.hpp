#pragma once
// Logical properties from the reachability graph (§B.1.1): bounds, safeness, deadlocks with a
// shortest firing sequence, liveness and reversibility from the strongly connected components.
// For unbounded nets, the coverability tree of Alg. B.1.1 gives bounds with ω.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tasknet/analysis/graph.hpp"
#include "tasknet/analysis/state_space.hpp"

namespace tasknet::analysis {

struct QualitativeReport {
  std::vector<Tokens> place_bounds;
  Tokens max_bound = 0;  // the net is max_bound-safe
  bool safe() const { return max_bound <= 1; }

  std::size_t deadlocks = 0;
  std::optional<StateIndex> first_deadlock;        // the one closest to the initial marking
  std::vector<TransitionIndex> deadlock_sequence;  // a shortest firing sequence reaching it

  std::size_t components = 0;           // strongly connected components of the graph
  std::size_t terminal_components = 0;  // those no edge leaves
  bool reversible = false;              // the initial marking is reachable from every marking
  // False when the graph was explored in one order of independent immediate transitions, the
  // initial marking is vanishing and not every explored marking returns to it: the markings of
  // the other orders might.
  bool reversible_decided = true;
  std::vector<bool> live;   // per transition: can fire again from every marking
  std::vector<bool> fires;  // per transition: fires somewhere (quasi-live)
  bool all_live() const;
  StronglyConnectedComponents graph_components;  // of the reachability graph
};

// Needs the graph's edges.
QualitativeReport qualitative(const StateSpace& graph);

inline constexpr Tokens kOmega = 0xFFFFFFFFu;

struct CoverabilityTree {
  std::vector<Marking> nodes;  // kOmega marks an unbounded place
  std::vector<std::vector<std::pair<TransitionIndex, std::uint32_t>>> children;
  std::vector<Tokens> place_bounds;      // kOmega where unbounded
  std::vector<std::uint32_t> deadlocks;  // nodes with nothing enabled (no ω in them)
  bool truncated = false;                // stopped at max_nodes
};

// Alg. B.1.1 (Karp–Miller) under the given firing rule.
CoverabilityTree coverability_tree(const Net& net, FiringRule rule = FiringRule::kPlaceTransition,
                                   std::size_t max_nodes = 1000000);

}  // namespace tasknet::analysis
