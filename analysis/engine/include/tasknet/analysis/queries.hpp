#pragma once
// CSL-style properties on the CTMC of a GSPN, in PRISM's and Storm's language for CTMCs:
//
//   P=? [F psi]  P=? [F<=t psi]  P=? [F>=t psi]  P=? [F[t1,t2] psi]     reach psi (in a time)
//   P=? [phi U psi] with the same bounds                                 ... phi holding before
//   P=? [G phi] with the same bounds                                     phi at all times
//   P=? [X psi]                                                          the next marking
//   S=? [phi]                                                            the long-run probability
//   T=? [F psi]                      the expected time until psi (infinite when P(F psi) < 1)
//   R{"r"}=? [C<=t]  R{"r"}=? [I=t]  R{"r"}=? [S]  R{"r"}=? [F psi]
//                                    reward accumulated over [0, t], its rate at t, its long-run
//                                    rate, accumulated until psi (infinite when P(F psi) < 1)
//   P>=0.9 [...], P<0.1 [...], S<=p [...], R{"r"}<c [...]                 the same, compared:
//                                    the value and whether the comparison holds
//   filter(op, property[, states])   op in min, max, avg, sum, count, forall, exists, first,
//                                    over the reachable markings satisfying `states` (all:
//                                    true; "init": the initial ones), each as the initial one;
//                                    `property` may also be a condition (1 where it holds)
//
// psi and phi are conditions of the measure language (measures.hpp), in which "label" names a
// label or measure of the request and a measure's name stands for its condition. A reward "r"
// names a reward structure (state rewards and impulses on transitions) or a measure: a condition
// or E[expr] accumulates at its value in each marking, T(t) is an impulse of 1 at every firing of
// t. Conditions are evaluated on the tangible markings, the states of the CTMC; X psi is the
// marking after the next change (a self-loop changes nothing).
//
//   const Query q = parse_query("P>=0.5 [F[1,5] R2AtSpot]", net, {"--query", 0});
//   const QueryResult r = evaluate_query(q, result.graph, *result.chain);
//   std::printf("%.10g %s\n", r.value, r.holds && *r.holds ? "true" : "false");
//
// `U` must stand apart from its operands (spaces or parentheses around it).

#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tasknet/analysis/ctmc.hpp"
#include "tasknet/analysis/measures.hpp"
#include "tasknet/analysis/solvers.hpp"
#include "tasknet/analysis/state_space.hpp"

namespace tasknet::analysis {

// A reward structure: the sum of its terms' rewards, each a measure (a state reward, or an
// impulse T(t)) times a weight.
struct RewardStructure {
  std::string name;
  std::vector<std::pair<Measure, double>> terms;
};

// What names a property may use: the measures (labels, rewards), named conditions (labels), and
// reward structures.
struct QueryNames {
  std::vector<Measure> measures;
  std::vector<Measure> labels;  // conditions
  std::vector<RewardStructure> rewards;
};

struct Query {
  enum class Kind { kReach, kSteady, kMeanTime, kReward, kNext, kCondition };
  enum class RewardPath { kCumulative, kInstant, kLongRun, kReach };
  enum class Compare { kNone, kLess, kLessEqual, kGreater, kGreaterEqual };
  enum class Filter { kNone, kMin, kMax, kAvg, kSum, kCount, kForall, kExists, kFirst };
  static constexpr double kNever = std::numeric_limits<double>::infinity();

  Kind kind = Kind::kReach;
  std::string text;
  std::optional<Expression> hold;    // phi of phi U psi; unset for F psi
  std::optional<Expression> target;  // psi (S=?, X, G, a filter's condition: the condition)
  // Reach, G: the time interval [lower, upper] (upper kNever: unbounded). Also the t of C<=t and
  // I=t (upper).
  double lower = 0, upper = kNever;
  bool globally = false;  // G phi: 1 − P(F ¬phi) over the same interval
  // The t of F<=t / U<=t, C<=t and I=t (the upper bound when it is finite and lower is 0).
  std::optional<double> bound;
  std::optional<RewardStructure> reward;  // R=?
  RewardPath reward_path = RewardPath::kCumulative;
  Compare compare = Compare::kNone;
  double threshold = 0;
  Filter filter = Filter::kNone;
  std::optional<Expression> filter_states;  // unset: every reachable marking
  bool filter_initial = false;              // "init": the markings the chain starts in

  bool bounded() const { return upper < kNever; }
};

// Throws InputError at `where` on a malformed property, an unknown place or name.
Query parse_query(std::string_view text, const Net& net, const SourceLocation& where,
                  const QueryNames& names);
// R{"m"} names one of `rewards` (measures).
Query parse_query(std::string_view text, const Net& net, const SourceLocation& where = {},
                  const std::vector<Measure>& rewards = {});

// Conditions of a property file: one property a line; blank lines and comments (// or #) are
// skipped. Returns the properties with their lines.
std::vector<std::pair<std::string, SourceLocation>> read_property_file(const std::string& path);

struct QueryResult {
  double value = 0;  // +infinity for a mean time or reward whose target is not reached w.p. 1
  std::optional<bool> holds;  // a comparison (P>=p ...), or a filter's forall / exists
  std::string method;
  std::vector<SolveReport> solves;
  bool converged = true;
};

// The rate at which `reward` accrues in each state of the chain: state rewards at their value,
// an impulse T(t) at t's firing rate there (its expected count per unit of time).
std::vector<double> reward_rates(const RewardStructure& reward, const StateSpace& graph,
                                 const Ctmc& chain);

// Whether `value` satisfies the query's comparison (true without one).
bool compare_holds(const Query& query, double value);

// `steady`: the chain's steady state if already computed (S=? reuses it).
QueryResult evaluate_query(const Query& query, const StateSpace& graph, const Ctmc& chain,
                           const SolverOptions& solver = {}, const TransientOptions& transient = {},
                           const SteadyState* steady = nullptr);

}  // namespace tasknet::analysis
