#pragma once
// The Markov decision process of a GSPN whose decisions are left open: a decision is a set of
// immediate transitions (its alternatives); in a vanishing marking where two or more of them are
// enabled, which one fires is not chosen by weight but by a policy. Choosing an alternative gives
// it the weight of all the decision's enabled alternatives together, so the decision as a whole
// keeps its share against other immediate transitions enabled at the same time. A tangible
// marking has one choice: its exponential transitions, each with probability rate / exit rate,
// taking 1 / exit rate on average. The optimum is sought over all policies that see the whole
// marking (memoryless deterministic policies suffice for these objectives).
//
//   const Mdp mdp = build_mdp(graph, {{"Score_Goal.shoot", {t3, t4}}});
//   MdpObjective goal = reach_objective(mdp, graph, target);  // target: per state
//   const MdpSolution best = solve_mdp(mdp, goal, /*maximise=*/true);
//   std::printf("Pmax %.10g in %d improvements\n", best.value[graph.initial()], best.rounds);
//
// Objectives: the probability of reaching target states (optionally only through states where a
// condition holds: phi U psi), and the expected reward accumulated until they are reached (time,
// state rewards, impulses on firings), infinite from a state where the target is not reached with
// probability 1. The solution is found by policy iteration: each policy's values are solved
// exactly (UMFPACK's sparse LU), and the policy is improved until no choice betters any
// state's value by more than 1e-12 (relative beyond 1). The vanishing states with one choice are
// not unknowns of those solves: each is replaced by the distribution over the other states its
// immediate firings lead to (found once: no policy changes it), except on a cycle of them.
// A system of more than 400000 unknowns is solved by Gauss-Seidel sweeps from the last policy's
// values until no value changes by more than 1e-12 (relative), and a choice must then better a
// value by 1e-9 to replace the policy's.

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "tasknet/analysis/state_space.hpp"

namespace tasknet::analysis {

struct Decision {
  std::string name;
  std::vector<TransitionIndex> alternatives;
};

struct Mdp {
  static constexpr std::uint32_t kNoChoice = 0xFFFFFFFFu;
  std::size_t states() const { return choice_start.size() - 1; }
  std::size_t choices(StateIndex s) const { return choice_start[s + 1] - choice_start[s]; }

  // Per state: its choices [choice_start[s], choice_start[s + 1]); a state without choices is
  // absorbing (a deadlock). Per choice: its entries [entry_start[c], entry_start[c + 1]).
  std::vector<std::uint64_t> choice_start;
  std::vector<std::uint64_t> entry_start;
  std::vector<StateIndex> entry_target;
  std::vector<double> entry_probability;
  std::vector<TransitionIndex> entry_transition;
  std::vector<double> sojourn;  // per state: the mean time of a visit (0 when vanishing)
  // Per choice: what it decides, as (decision index, alternative transition) pairs in
  // [pick_start[c], pick_start[c + 1]); empty for a choice that decides nothing.
  std::vector<std::uint64_t> pick_start;
  std::vector<std::pair<std::uint32_t, TransitionIndex>> picks;
  std::size_t decision_states = 0;  // states with more than one choice
  bool cancelled = false;           // stopped by MdpLimits::cancel: incomplete
};

struct MdpLimits {
  std::size_t max_bytes = 0;  // the choices' entries may take this much (0: no limit)
  const std::atomic<bool>* cancel = nullptr;
};

// Throws std::invalid_argument when a transition is an alternative of two decisions, and
// std::runtime_error when a marking offers more than 65536 combinations of choices, the weights
// of a marking overflow, or the entries pass limits.max_bytes.
Mdp build_mdp(const StateSpace& graph, const std::vector<Decision>& decisions,
              const MdpLimits& limits = {});

struct MdpObjective {
  enum class Kind { kReach, kReward };
  Kind kind = Kind::kReach;
  std::vector<std::uint8_t> target;  // per state
  std::vector<std::uint8_t> avoid;   // per state (reach only): value 0 there; empty: none
  std::vector<double> state_reward;  // per state (reward only): earned per visit
  std::vector<double> impulse;       // per transition (reward only): per firing; empty: none
};

struct MdpSolution {
  std::vector<double> value;          // per state (+infinity: the reward is not bounded)
  std::vector<std::uint32_t> choice;  // per state: the chosen choice's offset, or kNoChoice
  int rounds = 0;                     // policy evaluations
  // Vanishing states that decide nothing, solved through where they lead instead of as unknowns.
  std::size_t eliminated = 0;
  // More than 400000 unknowns: solved by Gauss-Seidel sweeps (to a relative change of 1e-12)
  // instead of LU; their total over the rounds.
  bool iterative = false;
  long sweeps = 0;
  bool cancelled = false;
  double seconds = 0;
};

// Throws std::runtime_error when a policy's linear system cannot be solved, or when the
// improvements do not settle within 10000 rounds.
inline constexpr std::size_t kDirectSolveLimit = 400000;
MdpSolution solve_mdp(const Mdp& mdp, const MdpObjective& objective, bool maximise,
                      const std::atomic<bool>* cancel = nullptr,
                      std::size_t direct_limit = kDirectSolveLimit);

// The value of choosing choice `c` (of its state) once and then following `value`.
double choice_value(const Mdp& mdp, const MdpObjective& objective, const std::vector<double>& value,
                    std::uint64_t c);

}  // namespace tasknet::analysis
