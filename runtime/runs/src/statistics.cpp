#include "tasknet/runs/statistics.hpp"

#include <algorithm>
#include <cmath>

namespace tasknet::runtime {

std::pair<double, double> wilson_interval(std::uint64_t k, std::uint64_t n, double z) {
  if (n == 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn, z2 = z * z;
  const double centre = (p + z2 / (2 * nn)) / (1 + z2 / nn);
  const double half = z / (1 + z2 / nn) * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  // At k = 0 or k = n the bound is exactly 0 or 1; rounding must not move it inside.
  return {k == 0 ? 0.0 : std::max(0.0, centre - half), k == n ? 1.0 : std::min(1.0, centre + half)};
}

std::pair<double, double> newcombe_interval(std::uint64_t ka, std::uint64_t na, std::uint64_t kb,
                                            std::uint64_t nb, double z) {
  const double pa = static_cast<double>(ka) / na, pb = static_cast<double>(kb) / nb;
  const auto [la, ua] = wilson_interval(ka, na, z);
  const auto [lb, ub] = wilson_interval(kb, nb, z);
  const double d = pb - pa;
  return {d - std::sqrt((pb - lb) * (pb - lb) + (ua - pa) * (ua - pa)),
          d + std::sqrt((ub - pb) * (ub - pb) + (pa - la) * (pa - la))};
}

}  // namespace tasknet::runtime
