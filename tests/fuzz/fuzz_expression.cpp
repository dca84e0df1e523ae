#include <cstddef>
#include <cstdint>
#include <string>

#include "tasknet/analysis/measures.hpp"
#include "tasknet/analysis/net_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const tasknet::analysis::Net net = tasknet::analysis::read_yaml_net(
      "places: {p.SeeBall: 1, p.NOT_SeeBall: 0, a.R1CatchBall: 0, queue: 3}\n"
      "transitions:\n  t: {rate: 1, in: [queue], out: [a.R1CatchBall]}\n",
      "fuzz.yaml");
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto m = tasknet::analysis::parse_measure_assignment(text, net);
    if (m.expression) {
      const tasknet::analysis::Marking marking = net.initial_marking();
      m.expression->evaluate(marking.data());
    }
  } catch (const tasknet::InputError&) {
  }
  return 0;
}
