#include <cstddef>
#include <cstdint>
#include <string>

#include "tasknet/analysis/net_io.hpp"
#include "tasknet/analysis/state_space.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const tasknet::analysis::Net net = tasknet::analysis::read_pnml(text, "fuzz.pnml");
    tasknet::analysis::ExplorationOptions options;
    options.max_states = 2000;
    tasknet::analysis::explore(net, options);
  } catch (const tasknet::InputError&) {
  }
  return 0;
}
