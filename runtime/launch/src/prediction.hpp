#pragma once
// What a launch is judged against: the scenario's predictions for the launch's parameters, by the
// exact analysis or the statistical engine (LaunchOptions::prediction), in one JSON shape:
//   measures {name: P(measure at max_time)}, eventual {name: steady state}, time_share {name:
//   mean over [0, max_time]}, until_curve {times, values}, verdicts, and, when simulated,
//   engine "simulation" with intervals {measures, time_share, eventual: {name: {low, high,
//   standard_error, samples}}} and the method.

#include <atomic>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tasknet/framework/scenario.hpp"
#include "tasknet/launch/launch.hpp"

namespace tasknet::runtime {

// `until` is the end condition (a condition, not a measure's name; empty: none). A set `cancel`
// stops the work and the prediction throws PredictionInterrupted.
nlohmann::json predict_loaded(const LaunchOptions& o, const analysis::Scenario& scenario,
                              const analysis::ScenarioNet& net, const std::string& until,
                              const std::vector<double>& times, const std::atomic<bool>* cancel);

}  // namespace tasknet::runtime
