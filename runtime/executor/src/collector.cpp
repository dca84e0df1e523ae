#include "tasknet/executor/collector.hpp"

namespace tasknet::runtime {

DataCollector::DataCollector(std::vector<analysis::CollectionAction> actions, std::uint64_t seed)
    : actions_(std::move(actions)), selections_(actions_.size(), 0), rng_(seed) {}

bool DataCollector::holds(const std::vector<analysis::Condition>& conditions,
                          const std::map<std::string, bool>& predicates) const {
  for (const analysis::Condition& c : conditions) {
    const auto it = predicates.find(c.predicate);
    if ((it != predicates.end() && it->second) != c.value) return false;
  }
  return true;
}

// An action whose desired effects already hold would end as soon as it started (and be chosen
// again at once), so it is not a candidate; an action without desired effects always is.
bool DataCollector::can_run(std::size_t a, const std::map<std::string, bool>& predicates) const {
  const auto& action = actions_[a];
  return holds(action.running, predicates) &&
         (action.desired.empty() || !holds(action.desired, predicates));
}

DataCollector::Decision DataCollector::update(const std::map<std::string, bool>& predicates) {
  if (current_ != kNone && can_run(current_, predicates)) return {actions_[current_].name, false};
  std::vector<double> weights(actions_.size(), 0.0);
  double total = 0;
  for (std::size_t a = 0; a < actions_.size(); ++a)
    if (can_run(a, predicates))
      total += weights[a] = 1.0 / (1.0 + static_cast<double>(selections_[a]));
  current_ = kNone;
  if (total <= 0) return {"", false};
  const double u = std::uniform_real_distribution<double>(0.0, total)(rng_);
  double acc = 0;
  for (std::size_t a = 0; a < actions_.size(); ++a) {
    if (weights[a] <= 0) continue;
    current_ = a;
    acc += weights[a];
    if (u < acc) break;
  }
  ++selections_[current_];
  return {actions_[current_].name, true};
}

}  // namespace tasknet::runtime
