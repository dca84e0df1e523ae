#pragma once
// The whole analysis of one net: state space, logical properties, CTMC, steady state, transient
// curves and measures. One entry point for the command line, the experiment runner and tests.
//
//   const Net net = read_net_file("configs/nets/rolling_ball.yaml");
//   AnalysisRequest request;
//   request.measures.push_back(parse_measure_assignment("stopped=BallStopped", net));
//   request.times = {10, 30};
//   const AnalysisResult r = analyse(net, request);
//   if (r.chain) std::printf("%.6f\n", r.measures[0].transient[0][1]);  // P(stopped at 30 s)

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tasknet/analysis/ctmc.hpp"
#include "tasknet/analysis/invariants.hpp"
#include "tasknet/analysis/measures.hpp"
#include "tasknet/analysis/qualitative.hpp"
#include "tasknet/analysis/solvers.hpp"
#include "tasknet/analysis/state_space.hpp"

namespace tasknet::analysis {

struct AnalysisRequest {
  std::vector<Measure> measures;
  bool steady = true;
  // The steady state of the largest communicating class alone, its exits cut
  // (steady_state_within), instead of the whole chain's; the same when the chain is one class.
  bool largest_class = false;
  std::vector<double> times;  // transient curve points
  bool qualitative = true;
  bool semiflows = true;
  std::size_t semiflow_limit = 20000;
  bool keep_graph = true;  // false: drop the graph's edges once the CTMC is built (saves memory)
  bool chain = false;      // build the CTMC even when no number is asked (queries come after)
  ExplorationOptions exploration;
  SolverOptions solver;
  TransientOptions transient;
};

struct MeasureResult {
  Measure measure;
  std::vector<long long> values;               // distributions: the k of each row
  std::vector<double> steady;                  // one per row (a single row except distributions)
  std::vector<std::vector<double>> transient;  // [row][time]
};

struct AnalysisResult {
  ExplorationStatus status = ExplorationStatus::kComplete;
  std::optional<UnboundedWitness> unbounded;
  std::optional<CoverabilityTree> coverability;  // computed when the net is unbounded
  StateSpace graph;
  double exploration_seconds = 0;
  std::size_t graph_bytes = 0;

  std::optional<QualitativeReport> logic;
  std::optional<SemiflowResult> p_flows, t_flows;

  std::string ctmc_error;  // e.g. a timeless trap
  std::optional<Ctmc> chain;
  std::optional<ClassStructure> classes;
  double ctmc_seconds = 0;
  std::optional<SteadyState> steady;
  std::optional<std::size_t> steady_class;  // set when the steady state is that of one class
  std::string steady_error;  // largest_class: no single largest class (nothing after the classes)
  double steady_seconds = 0;
  std::optional<TransientCurves> curves;
  std::vector<MeasureResult> measures;
  double probability_sum = 0;  // Σ steady-state probabilities (checked ≈ 1)
  double qualitative_seconds = 0;
  double classes_seconds = 0;
  double measures_seconds = 0;
  bool cancelled = false;
};

// The net must outlive the result.
AnalysisResult analyse(const Net& net, const AnalysisRequest& request);

// The documented machine-readable result (docs/analysis-json.md).
nlohmann::json to_json(const Net& net, const AnalysisResult& result);

// "0:60:0.5" (start:stop:step, inclusive) or "1,2,5"; throws InputError at `where`.
std::vector<double> parse_time_grid(const std::string& text, const SourceLocation& where = {});

}  // namespace tasknet::analysis
