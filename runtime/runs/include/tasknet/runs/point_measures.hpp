#pragma once
// A point's measures against its predictions, as results.json gives them — shared by the launcher
// (results.json) and the monitor (the running table of a launch).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tasknet/framework/scenario.hpp"

namespace tasknet::runtime {

// The analyser's predictions a launch is judged against (DIR/prediction.json).
struct Predictions {
  nlohmann::json handwritten = nlohmann::json::object(), identified = nlohmann::json::object();
  std::string error, identified_error;
};
nlohmann::json to_json(const Predictions& p);
Predictions predictions_from_json(const nlohmann::json& j);  // missing members: none

// Every probability measure: counted over the finished episodes' ends, with its 95 % Wilson
// interval and the predictions; its share of time (each episode one batch), with a normal
// interval.
nlohmann::json measure_point(const analysis::ScenarioNet& net,
                             const std::vector<nlohmann::json>& episodes,
                             const Predictions& predicted);

// P(until by t): predicted on `grid` cut where the episodes ended ("predicted", "identified"),
// measured, the largest gap to each prediction ("ks") and its Kolmogorov–Smirnov test at 99 %
// ("ks_test": distance, critical, level, episodes, agrees, prediction_error).
nlohmann::json end_time_curve(const std::string& until, const std::vector<double>& grid,
                              const std::vector<nlohmann::json>& episodes,
                              const Predictions& predicted);

}  // namespace tasknet::runtime
