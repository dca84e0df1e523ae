#pragma once
// The best and worst policies of a plan's decisions (docs/optimise.md): a task marks a conflict of
// immediate transitions as a decision (`decision: NAME` on each alternative), and
//
//   DecisionSearch d;
//   d.objective = "P=? [F goal]";
//   const DecisionResult r = optimise_decisions("configs/examples/decisions.yaml", {}, d);
//   std::printf("best %.10g worst %.10g\n", r.best.value, r.worst.value);
//
// builds the Markov decision process of the expanded net (mdp.hpp), solves it exactly for the
// maximum and the minimum, and says what the best policy needs to know: the same alternative in
// every marking it meets (written into the plan as weights 1 and 0, and checked by the exact
// analysis of that plan), a choice that depends only on what the deciding robot sees (its plan
// places, its own predicates and the world's), or one that needs more (other robots' places).
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "tasknet/analysis/mdp.hpp"

namespace tasknet::analysis {

struct DecisionSearch {
  std::string objective;  // P=? [F psi], P=? [phi U psi], T=? [F psi], R{"r"}=? [F psi], a measure
  bool maximise = true;
  std::string objective_option = "--maximise";  // where the objective came from, for errors
  std::uint64_t max_states = 0;                 // 0: no limit
  // Non-empty: write the decision process as PRISM's explicit MDP to BASE.tra, .sta, .lab (and
  // .srew for a reward), for `prism -importmodel BASE.tra,sta,lab[,srew] -mdp`.
  std::string export_prism;
  const std::atomic<bool>* cancel = nullptr;
  // Policies' systems of more unknowns than this are solved by Gauss-Seidel sweeps, not LU.
  std::size_t direct_limit = kDirectSolveLimit;
};

// What a policy does at one decision over the markings it reaches with the policy.
struct DecisionPolicy {
  std::string decision;                   // INSTANCE.NAME
  std::vector<std::string> alternatives;  // MODEL.TRANSITION, the weight keys
  std::vector<std::size_t> chosen;        // per alternative: markings where the policy takes it
  std::size_t markings = 0;               // markings reached where the decision is open
  // An alternative that is best in every one of them (when there is one).
  std::optional<std::size_t> always;
};

enum class PolicyView {
  kNone,      // no decision is open in a marking the policy reaches
  kConstant,  // one alternative per decision, whatever the marking
  kOwnView,   // depends only on what the deciding robot sees (its plan, its and the world's
              // predicates)
  kGlobal,    // needs places the deciding task does not have
};

struct PolicySummary {
  double value = 0;
  std::vector<DecisionPolicy> decisions;
  PolicyView view = PolicyView::kNone;
  // kConstant (or kNone): the weights that carry the policy out, and the exact analysis of the
  // plan with them (the CTMC of the scenario with those weights).
  std::vector<std::pair<std::string, double>> weights;
  std::optional<double> weights_value;
  std::string weights_error;  // why the plan with the weights has no value
};

struct DecisionResult {
  std::string objective;  // as solved (a measure becomes P=? [F measure])
  PolicySummary best, worst;
  std::optional<double> as_written;  // the plan with its own weights
  std::string as_written_error;
  std::size_t states = 0, decision_markings = 0, choices = 0;
  std::size_t folded = 0;  // vanishing markings that decide nothing, not unknowns of the solves
  bool iterative = false;  // solved by Gauss-Seidel sweeps (too large for LU)
  long sweeps = 0;
  int rounds = 0;            // policy evaluations, both directions
  double solve_seconds = 0;  // policy iteration, both directions
  double seconds = 0;        // everything, with the exact analyses of the plans
  bool cancelled = false;
};

// Throws InputError when the scenario marks no decision, the net is unbounded, or the objective
// is not one an MDP answers (with where it was written).
DecisionResult optimise_decisions(const std::string& scenario, const std::vector<std::string>& sets,
                                  const DecisionSearch& search);

std::string_view to_string(PolicyView view);

}  // namespace tasknet::analysis
