#pragma once
// The options that choose between the exact analysis and the statistical engine, shared by
// `tasknet analyse` and the commands that predict (launch, experiment, identify), and the console
// and JSON form of a simulated answer.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "console.hpp"
#include "tasknet/statistical/simulate.hpp"

namespace tasknet::runtime::cli {

struct EngineOptions {
  std::string engine = "exact";  // exact | simulate | auto
  double confidence = 0.99;
  double width = 0.01;
  std::string paths;  // checked by its validator: a whole number ≥ 1
  std::string bound = "wilson";
  std::uint64_t seed = 1;
  std::string horizon, warm_up, batch_time;
  unsigned batches = 32;
  std::uint64_t state_budget = 5'000'000;
  double time_budget = 10;
};

// --engine (with `default_engine` as the default), --confidence, --width, --paths, --bound,
// --seed, --horizon, --batches, --warm-up, --batch-time, --state-budget, --time-budget. A value
// that means nothing is a usage error at parse time ("--width: error: …", exit 2).
void add_engine_options(CLI::App* sub, EngineOptions& o, const std::string& default_engine,
                        bool own_seed_option);

analysis::SimulationOptions simulation_options(const EngineOptions& o, unsigned threads,
                                               const std::atomic<bool>* cancel, ProgressLine* line);

// "0.0204 ± 0.0008  [0.0196, 0.0212]": the value to the interval's precision.
std::string estimate_text(const analysis::Estimate& e);

void print_simulation(const analysis::SimulationRequest& request,
                      const analysis::SimulationResult& r, const analysis::SimulationOptions& o);
nlohmann::json simulation_json(const analysis::SimulationResult& r,
                               const analysis::SimulationOptions& o);
nlohmann::json estimate_json(const analysis::Estimate& e);

}  // namespace tasknet::runtime::cli
