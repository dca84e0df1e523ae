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

// The member `key` of `j`, or an empty object: a reference, safe to iterate with items().
inline const nlohmann::json& object_at(const nlohmann::json& j, const char* key) {
  static const nlohmann::json empty = nlohmann::json::object();
  const auto it = j.find(key);
  return it == j.end() ? empty : *it;
}

}  // namespace tasknet::runtime
