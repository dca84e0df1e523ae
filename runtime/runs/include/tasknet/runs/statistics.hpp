#pragma once
// Small statistics and JSON helpers shared by everything that reads runs back.
//
//   const auto [lo, hi] = tasknet::runtime::wilson_interval(219, 300, 2.5758293035489);
//   for (const auto& [name, value] : object_at(results, "measures").items()) ...

#include <cstdint>
#include <nlohmann/json.hpp>
#include <utility>

namespace tasknet::runtime {

// Wilson score interval for k successes of n at normal quantile z.
std::pair<double, double> wilson_interval(std::uint64_t k, std::uint64_t n, double z);

// Newcombe's hybrid score interval (his method 10) for pb − pa, the difference of two independent
// proportions kb/nb and ka/na (both n > 0): each side from the two Wilson intervals at z. It keeps
// its level near 0 and 1, where the Wald interval does not.
std::pair<double, double> newcombe_interval(std::uint64_t ka, std::uint64_t na, std::uint64_t kb,
                                            std::uint64_t nb, double z);

// The member `key` of `j`, or an empty object: a reference, safe to iterate with items().
inline const nlohmann::json& object_at(const nlohmann::json& j, const char* key) {
  static const nlohmann::json empty = nlohmann::json::object();
  const auto it = j.find(key);
  return it == j.end() ? empty : *it;
}

}  // namespace tasknet::runtime
