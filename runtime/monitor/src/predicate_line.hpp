#pragma once
// A robot's `predicates` trace line read without building a JSON document (nlohmann's SAX
// interface): the most frequent line of a trace, and the one the live monitor reads most.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tasknet::runtime::monitor {

struct PredicateLine {
  struct Change {
    std::string name, source;
    bool value = false;
  };
  std::vector<Change> changes;
  std::uint64_t episode = 0, tick = 0;
  double t = 0;
};

// Nothing when the text is not a `predicates` line of the trace format (the caller then reads
// it as any other line).
std::optional<PredicateLine> read_predicate_line(const std::string& text);

}  // namespace tasknet::runtime::monitor
