#pragma once

#include <algorithm>

namespace tasknet::analysis {

template <class Index, class Skip>
StronglyConnectedComponents strongly_connected_components(std::span<const std::uint64_t> row_start,
                                                           std::span<const Index> targets,
                                                           Skip skip) {
  const std::size_t n = row_start.size() - 1;
  constexpr std::uint32_t kUnvisited = 0xFFFFFFFFu;
  StronglyConnectedComponents out;
  out.component.assign(n, kNoComponent);
  std::vector<std::uint32_t> index(n, kUnvisited), low(n, 0);
  std::vector<std::uint32_t> stack;
  struct Frame {
    std::uint32_t node;
    std::uint64_t edge;
  };
  std::vector<Frame> calls;
  std::uint32_t next_index = 0;
  for (std::size_t root = 0; root < n; ++root) {
    if (index[root] != kUnvisited || skip(root)) continue;
    calls.push_back({static_cast<std::uint32_t>(root), row_start[root]});
    index[root] = low[root] = next_index++;
    stack.push_back(static_cast<std::uint32_t>(root));
    while (!calls.empty()) {
      Frame& f = calls.back();
      const std::uint32_t v = f.node;
      if (f.edge < row_start[v + 1]) {
        const std::uint32_t w = static_cast<std::uint32_t>(targets[f.edge++]);
        if (skip(w)) continue;
        if (index[w] == kUnvisited) {
          index[w] = low[w] = next_index++;
          stack.push_back(w);
          calls.push_back({w, row_start[w]});
        } else if (out.component[w] == kNoComponent) {
          low[v] = std::min(low[v], index[w]);  // w is on the stack
        }
        continue;
      }
      if (low[v] == index[v]) {
        std::uint32_t w;
        do {
          w = stack.back();
          stack.pop_back();
          out.component[w] = out.count;
        } while (w != v);
        ++out.count;
      }
      calls.pop_back();
      if (!calls.empty()) {
        const std::uint32_t parent = calls.back().node;
        low[parent] = std::min(low[parent], low[v]);
      }
    }
  }
  return out;
}

}  // namespace tasknet::analysis
