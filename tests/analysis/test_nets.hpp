#pragma once
// Helpers shared by the analysis tests.

#include <string>
#include <vector>

#include "tasknet/analysis/analyse.hpp"
#include "tasknet/analysis/net_io.hpp"
#include "tasknet/core/text.hpp"

namespace tasknet::analysis::testing {

inline std::string source_dir() {
  return TASKNET_SOURCE_DIR;
}
inline std::string data_dir() {
  return source_dir() + "/tests/data";
}

inline Net net_from_yaml(const std::string& text) {
  return read_yaml_net(text, "test.yaml");
}

// Analyses a net with the given measures ("NAME=DEF"), steady state and optional times.
inline AnalysisResult run(const Net& net, const std::vector<std::string>& measures,
                          std::vector<double> times = {},
                          LinearMethod method = LinearMethod::kDirect, double tolerance = 1e-14) {
  AnalysisRequest request;
  for (const auto& m : measures) request.measures.push_back(parse_measure_assignment(m, net));
  request.times = std::move(times);
  request.steady = true;
  request.solver.method = method;
  request.solver.tolerance = tolerance;
  request.transient.epsilon = 1e-13;
  return analyse(net, request);
}

inline const MeasureResult& measure(const AnalysisResult& r, const std::string& name) {
  for (const auto& m : r.measures)
    if (m.measure.name == name) return m;
  throw std::runtime_error("no measure " + name);
}

}  // namespace tasknet::analysis::testing
