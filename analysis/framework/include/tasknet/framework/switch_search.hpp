#pragma once
// The best and the worst weights of a random switch of a plan — two immediate transitions in
// conflict, such as t3/t4 of Score_Goal (thesis §6.1.1.4), whose weights decide the task — for an
// objective the exact analysis computes (a query or a measure's steady-state value), by search
// over the share of the first alternative with the exact value at each step.
//
//   SwitchSearch s;
//   s.alternatives = {"Score_Goal.t3", "Score_Goal.t4"};
//   s.objective = "T=? [F goal]";
//   s.maximise = false;
//   const SwitchResult r = search_switch("configs/thesis/score_goal.yaml", {}, s);
//   std::printf("best share %.6f: %.10g\n", r.best.share, r.best.value);
//
// The weights tried are (share, 1 − share), written as the overrides weights.MODEL.T the
// scenario format takes; every value is the exact analysis's of that scenario.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace tasknet::analysis {

struct ScenarioNet;
class Net;
struct Measure;
struct QueryNames;

struct SwitchSearch {
  std::vector<std::string> alternatives;  // MODEL.TRANSITION, two of them
  std::string objective;                  // a query (P=? [...], T=? [...], R=? ...) or a measure
  bool maximise = true;
  std::string objective_option = "--maximise";  // where the objective came from, for errors
  int grid = 20;                                // shares 0, 1/grid, ..., 1 are evaluated first
  double tolerance = 1e-9;                      // the share at an interior optimum, to within this
  const std::atomic<bool>* cancel = nullptr;
  std::function<void(int analyses)> progress;
};

struct SwitchPoint {
  double share = 0;  // of the first alternative: weights (share, 1 − share)
  double value = 0;
};

struct SwitchResult {
  SwitchPoint best, worst;
  SwitchPoint as_written;         // the scenario's own weights, as a share
  std::vector<double> written;    // those weights
  std::vector<SwitchPoint> grid;  // the grid's values, in order
  int analyses = 0;
  bool cancelled = false;
};

// Throws InputError for alternatives that are not two immediate transitions of the scenario in
// conflict (sharing an input place), or an objective that is neither a query nor a measure.
// The objective's value for the scenario as built: a query, or a measure with one value (its
// steady state). Throws InputError at `option` for neither, std::runtime_error without a chain
// or when `cancel` stopped the analysis.
double exact_objective(const ScenarioNet& scenario, const std::string& objective,
                       const std::string& option, const std::atomic<bool>* cancel = nullptr);
// The same for a net with its measures and the names its queries may use.
double exact_objective(const Net& net, const std::vector<Measure>& measures,
                       const QueryNames& names, const std::string& objective,
                       const std::string& option, const std::atomic<bool>* cancel = nullptr);

SwitchResult search_switch(const std::string& scenario, const std::vector<std::string>& sets,
                           const SwitchSearch& search);

}  // namespace tasknet::analysis
