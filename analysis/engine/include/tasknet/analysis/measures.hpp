#pragma once
// Measures (§B.4) over a small expression language on place counts:
//   #p            tokens in place p: a place id, or the sum over every place with that label
//                 (an action is all of its places, §5.1), or a predicate's name without prefix
//   p             a condition: #p > 0
//   + - * ( )     arithmetic on counts and numbers
//   < <= > >= == !=   comparisons
//   ! && ||       logic
// A measure definition is a condition (its probability), E[expr] (expected value), D[expr]
// (distribution of an integer-valued expression: P(expr = k) for every k) or T(t) (throughput of
// transition t, exponential or immediate).

#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tasknet/analysis/ctmc.hpp"
#include "tasknet/analysis/net.hpp"
#include "tasknet/analysis/solvers.hpp"
#include "tasknet/analysis/state_space.hpp"

namespace tasknet::analysis {

class Expression {
 public:
  // Throws InputError at `where` (the measure's source) on a syntax error or an unknown place.
  static Expression parse(std::string_view text, const Net& net, const SourceLocation& where = {});

  double evaluate(const Tokens* marking) const;
  bool is_condition() const;
  // The places the value depends on, ascending (a value is unchanged while they are).
  std::vector<PlaceIndex> places() const;
  // A text that two expressions share when they are the same up to the order of the operands of
  // + * && || == != and of the places of a count, every place p read as place_map[p] (an empty
  // map: as itself). An expression is unchanged by a permutation of places when its key is.
  std::string structure_key(std::span<const PlaceIndex> place_map = {}) const;
  const std::string& text() const { return text_; }

  struct Node;

 private:
  std::shared_ptr<const Node> root_;
  std::string text_;
};

enum class MeasureKind { kProbability, kExpectation, kDistribution, kThroughput };

struct Measure {
  std::string name;
  std::string definition;
  MeasureKind kind = MeasureKind::kProbability;
  std::optional<Expression> expression;  // all kinds but throughput
  TransitionIndex transition = 0;        // throughput
};

// Parses "NAME=DEFINITION" or, with the name given separately, DEFINITION.
Measure parse_measure(std::string_view name, std::string_view definition, const Net& net,
                      const SourceLocation& where = {});
Measure parse_measure_assignment(std::string_view assignment, const Net& net,
                                 const SourceLocation& where = {});

// Reward vectors over the tangible states whose expectations are the measure: one vector for
// probabilities, expectations and throughputs, one per value k for distributions.
struct MeasureRewards {
  std::vector<std::vector<double>> rewards;
  std::vector<long long> values;  // distributions: the k of each reward
};
MeasureRewards measure_rewards(const Measure& measure, const StateSpace& graph, const Ctmc& chain);

}  // namespace tasknet::analysis
