#include "tasknet/analysis/graph.hpp"

namespace tasknet::analysis {

StronglyConnectedComponents strongly_connected_components(std::span<const std::uint64_t> row_start,
                                                           std::span<const std::uint32_t> targets) {
  return strongly_connected_components<std::uint32_t>(row_start, targets,
                                                      [](std::size_t) { return false; });
}

}  // namespace tasknet::analysis
