#pragma once
// The robot's side of the data collection experiment (thesis §7.1, Fig. 7.1): one action at a
// time, chosen at random among those whose running-conditions hold and whose desired effects do
// not all hold yet, with weight 1 / (1 + times chosen so far) so that less-chosen actions come up
// more often. The action runs until its desired effects hold or a running-condition fails; then
// the next one is chosen. The counters live across episodes, as in the thesis.

#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "tasknet/framework/identification.hpp"

namespace tasknet::runtime {

class DataCollector {
 public:
  DataCollector(std::vector<analysis::CollectionAction> actions, std::uint64_t seed);

  struct Decision {
    std::string action;     // empty: no action can run now
    bool selected = false;  // chosen on this update (possibly the same action again)
  };
  // The world's predicates after an update (a predicate not given is false).
  Decision update(const std::map<std::string, bool>& predicates);
  // A new episode: nothing runs; the selection counters stay.
  void start_episode() { current_ = kNone; }

  const std::vector<analysis::CollectionAction>& actions() const { return actions_; }
  const std::vector<std::uint64_t>& selections() const { return selections_; }

 private:
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  bool holds(const std::vector<analysis::Condition>& conditions,
             const std::map<std::string, bool>& predicates) const;
  bool can_run(std::size_t action, const std::map<std::string, bool>& predicates) const;

  std::vector<analysis::CollectionAction> actions_;
  std::vector<std::uint64_t> selections_;
  std::mt19937_64 rng_;
  std::size_t current_ = kNone;
};

}  // namespace tasknet::runtime
