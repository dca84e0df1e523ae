#pragma once
// Symmetry reduction: agents (robots made from one template) whose places and transitions are the
// same up to their names can be interchanged. A permutation of such agents that maps the net onto
// itself — every transition onto one with the same timing and the permuted arcs — and leaves every
// requested measure unchanged maps each reachable marking to one with the same future, so the
// chain lumps exactly (strong lumpability) onto one marking per orbit.
//
//   SymmetryRequirements keep;
//   for (const Measure& m : measures) keep.add(m);
//   const Symmetry symmetry = Symmetry::find(net, {"R1", "R2", "R3"}, keep);
//   ExplorationOptions options;
//   if (!symmetry.trivial()) options.symmetry = std::make_shared<const Symmetry>(symmetry);
//   ExplorationResult r = explore(net, options);  // one canonical marking per orbit
//
// Agents are found in place and transition ids by name ("p.R2SeeBall", "R2R1CloseToBall"); every
// candidate permutation is checked on the whole net, so a name that only looks like an agent's
// costs the reduction, never its exactness. The group used is a product of symmetric groups, one
// per class of interchangeable agents.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tasknet/analysis/measures.hpp"
#include "tasknet/analysis/net.hpp"

namespace tasknet::analysis {

// What a reduction must leave unchanged: the expressions of measures and queries, and the
// transitions whose throughput is asked for.
struct SymmetryRequirements {
  struct Expressed {
    std::string name;
    const Expression* expression = nullptr;
  };
  std::vector<Expressed> expressions;
  struct Throughput {
    std::string name;
    TransitionIndex transition = 0;
  };
  std::vector<Throughput> transitions;
  // Set when a question counts markings one by one (filter(count, ...), sum, avg, first): an
  // orbit stands for several, so no reduction is made; the text says which question.
  std::string counts_markings;

  void add(const Measure& m);
};

class Symmetry {
 public:
  // The largest group of agent permutations (a product of symmetric groups over classes of
  // agents) that is an automorphism of `net` and fixes every requirement.
  static Symmetry find(const Net& net, const std::vector<std::string>& agents,
                       const SymmetryRequirements& keep);

  bool trivial() const { return classes_.empty(); }
  // The classes of two or more interchangeable agents, by name.
  std::vector<std::vector<std::string>> classes() const;
  double group_order() const;
  // "S3 on {R1, R2, R3}", "S2 on {R2, R3} × S2 on {R4, R5}", or "none".
  std::string description() const;
  // Why agents that look alike are not interchanged: "measure catcher_R1 names R1", ...
  const std::vector<std::string>& notes() const { return notes_; }
  // Why no reduction was looked for (a question that counts markings), or empty.
  const std::string& refused() const { return refused_; }

  // Work space of canonicalize(): one per thread.
  struct Scratch {
    std::vector<Tokens> copy;
    std::vector<std::uint32_t> order, best, trial;
    std::vector<Tokens> best_values, trial_values;
    std::vector<std::vector<std::uint32_t>> sorted;  // per class: its members' positions, sorted
    std::vector<std::array<std::size_t, 3>> ties;    // (class, begin, end) of equal members
  };
  // Replaces `marking` by the canonical member of its orbit; returns the size of its stabiliser
  // (how many group elements leave the canonical marking as it is), so that the orbit holds
  // group_order() / stabiliser markings.
  std::uint64_t canonicalize(Tokens* marking, Scratch& scratch) const;

  // The smallest index in the orbit of a place / a transition.
  PlaceIndex place_orbit(PlaceIndex p) const { return place_orbit_[p]; }
  TransitionIndex transition_orbit(TransitionIndex t) const { return transition_orbit_[t]; }

  struct Names;  // how ids decompose into a pattern and the agents they name (symmetry.cpp)

 private:
  static constexpr std::uint32_t kAbsent = 0xFFFFFFFFu;

  // The image of a place under an agent map (agent → agent), kAbsent if the net has none.
  std::uint32_t image(PlaceIndex p, const std::vector<std::uint32_t>& agent_map) const;
  void apply(const Tokens* from, Tokens* to, const std::vector<std::uint32_t>& agent_map) const;
  void build_tables(const Net& net, const Names& names);

  std::vector<std::string> agents_;
  std::vector<std::vector<std::uint32_t>> classes_;  // agent indices, each class of size >= 2
  std::vector<std::string> notes_;
  std::string refused_;
  // Per place: its pattern slot and the agents it names (kAbsent beyond the first ones).
  std::size_t place_count_ = 0;
  std::vector<std::uint32_t> slot_;
  std::vector<std::array<std::uint32_t, 3>> tuple_;
  std::vector<std::uint8_t> arity_;
  // slot → place per agent tuple (a0 + n·a1 + n²·a2), kAbsent where the net has no such place.
  std::vector<std::vector<std::uint32_t>> slot_places_;
  std::vector<PlaceIndex> relational_;  // moved places naming more than one agent
  // The places naming one agent of a class: where each moves, through its slot's row of
  // own_table_ (the slot's place per agent).
  struct OwnMove {
    PlaceIndex place;
    std::uint32_t agent, row;
  };
  std::vector<OwnMove> own_moves_;
  std::vector<std::uint32_t> own_table_;
  // Per class: per own slot (a place naming one agent of the class), the place of each member.
  std::vector<std::vector<std::vector<PlaceIndex>>> own_;
  std::vector<PlaceIndex> place_orbit_;
  std::vector<TransitionIndex> transition_orbit_;
};

}  // namespace tasknet::analysis
