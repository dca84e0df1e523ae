#pragma once
// Writers for analysis results: PRISM's explicit CTMC files (.sta/.tra/.lab, loadable with
// `prism -importmodel base.sta,tra,lab -ctmc`) and Graphviz dot of a reachability graph.

#include <string>
#include <vector>

#include "tasknet/analysis/ctmc.hpp"
#include "tasknet/analysis/mdp.hpp"
#include "tasknet/analysis/measures.hpp"
#include "tasknet/analysis/queries.hpp"
#include "tasknet/analysis/state_space.hpp"

namespace tasknet::analysis {

struct PrismFiles {
  std::string sta;  // "(v1,...,vn)" then "i:(x1,...,xn)"
  std::string tra;  // "states transitions" then "i j rate", sorted, merged
  std::string lab;  // '0="init" 1="deadlock" ...' then "i: l1 l2"
};

// Labels: "init" (states of the initial distribution), "deadlock" (absorbing states) and one per
// condition measure. Variable names are place ids made into PRISM identifiers.
PrismFiles write_prism(const StateSpace& graph, const Ctmc& chain,
                       const std::vector<Measure>& labels = {});

// A measure as PRISM's explicit state rewards (.srew, `prism -importmodel base.sta,tra,lab,srew`):
// '# Reward structure "NAME"', "states nonzero", then "i r". A condition rewards 1 where it holds,
// E[expr] the value, T(t) the firing rate of t, so that R=? [C<=t] in PRISM counts its firings.
std::string write_prism_state_rewards(const StateSpace& graph, const Ctmc& chain,
                                      const Measure& reward);
// A reward structure (state rewards and impulses) the same way: each state's reward rate.
std::string write_prism_state_rewards(const StateSpace& graph, const Ctmc& chain,
                                      const RewardStructure& reward);

// A decision process as PRISM's explicit MDP (`prism -importmodel base.tra,sta,lab,srew -mdp`):
// every marking a state (vanishing ones included, as the MDP has them), labels "init", "target"
// and "avoid", and for a reward objective its reward per visit as state rewards (`rewards`; an
// objective with impulses on transitions is not written: std::invalid_argument).
struct PrismMdpFiles {
  PrismFiles model;
  std::string rewards;  // .srew: "states entries" then "i r"
};
PrismMdpFiles write_prism_mdp(const StateSpace& graph, const Mdp& mdp,
                              const MdpObjective& objective);

// The PRISM identifier used for a place (letters, digits, '_'; unique within the net).
std::vector<std::string> prism_variable_names(const Net& net);

// Dot of the reachability graph; vanishing markings dashed, deadlocks double-circled.
// Throws std::length_error beyond max_states.
std::string write_reachability_dot(const StateSpace& graph, std::size_t max_states = 5000);

}  // namespace tasknet::analysis
