#include "prediction.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "tasknet/analysis/analyse.hpp"
#include "tasknet/analysis/symmetry.hpp"
#include "tasknet/statistical/intervals.hpp"

namespace tasknet::runtime {

using nlohmann::json;

namespace {

// An episode's measure is counted where the episode ends, at max_time at the latest: its
// prediction is the probability at max_time. Its share of time over an episode that runs to
// max_time (a plan that plays on) is the mean of the probability over [0, max_time].
constexpr int kShareSteps = 200;

std::string fixed1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// What the analyser is doing while a launch predicts: a large model takes minutes before the
// first episode starts (as often as the observer takes it live, else a line every 5 s).
class PredictionProgress {
 public:
  PredictionProgress(bool enabled, std::string name, RunObserver& observer)
      : enabled_(enabled), name_(std::move(name)), observer_(observer) {}
  ~PredictionProgress() {
    if (enabled_ && shown_) observer_.end_progress();
  }

  void show(const std::string& what) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!observer_.live() && shown_ && now - last_ < std::chrono::seconds(5)) return;
    last_ = now;
    shown_ = true;
    observer_.progress("predicting " + name_ + ": " + what);
  }

  void watch(analysis::AnalysisRequest& request) {
    request.exploration.progress = [this](const analysis::ExplorationProgress& p) {
      show("exploring, " + std::to_string(p.states) + " markings, " + fixed1(p.seconds) + " s");
    };
    const auto solver = [this](const analysis::SolverProgress& p) {
      show(p.phase + ", iteration " + std::to_string(p.iteration) + ", " + fixed1(p.seconds) +
           " s");
    };
    request.solver.progress = solver;
    request.transient.progress = solver;
  }

  void watch(analysis::SimulationOptions& options) {
    options.progress = [this](const analysis::SimulationProgress& p) {
      show("simulating, " + std::to_string(p.paths) + (p.phase == "paths" ? " paths" : " batches") +
           ", " + std::to_string(p.events) + " firings, " + fixed1(p.seconds) + " s");
    };
  }

 private:
  bool enabled_;
  std::string name_;
  RunObserver& observer_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point last_;
};

json verdicts_json(const analysis::ScenarioNet& net, const analysis::AnalysisResult* r) {
  json verdicts = json::array();
  const analysis::QualitativeReport* logic = r && r->logic ? &*r->logic : nullptr;
  for (const auto& v : analysis::thesis_checks(net.expanded, logic))
    verdicts.push_back({{"name", v.name}, {"holds", v.holds}, {"detail", v.detail}});
  if (logic)
    verdicts.push_back({{"name", "deadlock markings"},
                        {"holds", true},
                        {"detail", std::to_string(r->graph.deadlock_count())}});
  return verdicts;
}

struct Exact {
  std::optional<json> prediction;  // none: the budget was reached first
  std::string why;                 // ... and which budget
  std::uint64_t explored = 0;
  double seconds = 0;
};

// The exact prediction; with a budget (auto), none when the analysis passes it.
Exact predict_exactly(const LaunchOptions& o, const analysis::Scenario& scenario,
                      const analysis::ScenarioNet& net, const std::string& until,
                      const std::vector<double>& times, const std::atomic<bool>* cancel,
                      PredictionProgress& progress, const analysis::AutoBudget* budget) {
  analysis::ExactAttempt attempt(cancel, budget ? budget->seconds : 0);
  analysis::AnalysisRequest request;
  request.exploration.cancel = attempt.flag();
  request.solver.cancel = attempt.flag();
  request.transient.cancel = attempt.flag();
  progress.watch(request);
  request.measures = net.measures;
  request.steady = true;
  request.semiflows = true;
  if (budget) {  // auto: what does not fit is simulated
    request.exploration.max_states = budget->markings;
    request.exploration.max_bytes = analysis::automatic_memory_budget();
  }
  request.times = times;
  for (int k = 0; k <= kShareSteps; ++k)
    request.times.push_back(o.episode.max_time * k / kShareSteps);
  const std::size_t share_begin = times.size();
  std::optional<std::size_t> until_index;
  if (!until.empty()) {
    request.measures.push_back(
        analysis::parse_measure("until", until, net.expanded.net, {"--until", 0}));
    until_index = request.measures.size() - 1;
  }
  // Interchangeable robots: one marking per orbit, the same values (docs/symmetry.md).
  analysis::SymmetryRequirements keep;
  for (const analysis::Measure& m : request.measures) keep.add(m);
  request.exploration.symmetry = std::make_shared<const analysis::Symmetry>(
      analysis::Symmetry::find(net.expanded.net, scenario.robots, keep));
  // A prediction needs the measures, place bounds and deadlocks: all the same when immediate
  // transitions that cannot affect one another fire in one order only (docs/symmetry.md).
  request.exploration.interleavings = analysis::Interleavings::kOneOrder;
  const auto started = std::chrono::steady_clock::now();
  const analysis::AnalysisResult r = analysis::analyse(net.expanded.net, request);
  if (attempt.interrupted()) throw PredictionInterrupted();
  Exact exact;
  exact.explored = r.graph.size();
  exact.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (attempt.expired()) {
    exact.why =
        "the exact analysis took longer than its " + fixed1(budget->seconds) + " s (--time-budget)";
    return exact;
  }
  if (budget && r.status == analysis::ExplorationStatus::kLimitReached) {
    exact.why = "the exact analysis passed its budget of " + std::to_string(budget->markings) +
                " markings in " + fixed1(exact.seconds) + " s (--state-budget)";
    return exact;
  }
  if (r.status == analysis::ExplorationStatus::kMemoryLimit) {
    exact.why = "the exact analysis passed its memory limit of " +
                std::to_string(request.exploration.max_bytes >> 20) + " MiB at " +
                std::to_string(exact.explored) + " markings";
    return exact;
  }
  json out = {{"engine", "exact"},
              {"states", r.graph.size()},
              {"markings", r.graph.represented_markings()},
              {"measures", json::object()},
              {"eventual", json::object()},
              {"time_share", json::object()},
              {"max_time", o.episode.max_time}};
  for (std::size_t i = 0; i < r.measures.size(); ++i) {
    const auto& m = r.measures[i];
    if (m.transient.empty() || m.transient[0].size() != request.times.size()) continue;
    const std::vector<double>& values = m.transient[0];
    if (until_index && i == *until_index) {
      if (!times.empty())
        out["until_curve"] = {
            {"times", times},
            {"values",
             std::vector<double>(values.begin(),
                                 values.begin() + static_cast<std::ptrdiff_t>(share_begin))}};
      continue;
    }
    if (m.measure.kind != analysis::MeasureKind::kProbability) continue;
    if (!m.steady.empty()) out["eventual"][m.measure.name] = m.steady[0];
    out["measures"][m.measure.name] = values.back();
    double area = 0;
    for (int k = 1; k <= kShareSteps; ++k)
      area += 0.5 * (values[share_begin + k - 1] + values[share_begin + k]);
    out["time_share"][m.measure.name] = area / kShareSteps;
  }
  out["verdicts"] = verdicts_json(net, &r);
  exact.prediction = std::move(out);
  return exact;
}

// An estimate as a prediction's interval: its ends, its standard error (the half-width over
// the normal critical value of its level) and its sample size.
json interval_json(const analysis::Estimate& e, double confidence) {
  return {{"low", e.low},
          {"high", e.high},
          {"standard_error", e.half_width() / analysis::normal_critical(confidence)},
          {"samples", e.samples}};
}

json predict_by_simulation(const LaunchOptions& o, const analysis::ScenarioNet& net,
                           const std::string& until, const std::vector<double>& times,
                           const std::atomic<bool>* cancel, PredictionProgress& progress,
                           const std::string& why) {
  analysis::SimulationRequest request;
  for (const analysis::Measure& m : net.measures)
    if (m.kind == analysis::MeasureKind::kProbability) request.measures.push_back(m);
  const std::size_t measured = request.measures.size();
  if (!until.empty())
    request.measures.push_back(
        analysis::parse_measure("until", until, net.expanded.net, {"--until", 0}));
  request.times = times;
  if (request.times.empty() || request.times.back() != o.episode.max_time)
    request.times.push_back(o.episode.max_time);
  request.steady = true;
  request.average_until = o.episode.max_time;  // the share of time over [0, max_time]
  analysis::SimulationOptions options = o.prediction.simulation;
  options.seed = o.episode.seed;
  options.cancel = cancel;
  progress.watch(options);
  const analysis::SimulationResult r = analysis::simulate(net.expanded.net, request, options);
  if (cancel != nullptr && cancel->load()) throw PredictionInterrupted();
  if (!r.error.empty()) throw std::runtime_error("the simulation stopped: " + r.error);
  const double c = r.confidence;
  const std::size_t last = request.times.size() - 1;
  json out = {{"engine", "simulation"},         {"measures", json::object()},
              {"eventual", json::object()},     {"time_share", json::object()},
              {"max_time", o.episode.max_time}, {"intervals", json::object()}};
  json& intervals = out["intervals"];
  for (std::size_t i = 0; i < measured; ++i) {
    const analysis::SimulatedMeasure& m = r.measures[i];
    const std::string& name = m.measure.name;
    out["measures"][name] = m.transient[0][last].value;
    intervals["measures"][name] = interval_json(m.transient[0][last], c);
    out["eventual"][name] = m.steady[0].value;
    intervals["eventual"][name] = interval_json(m.steady[0], c);
    out["time_share"][name] = m.average->value;
    intervals["time_share"][name] = interval_json(*m.average, c);
  }
  if (!until.empty() && !times.empty()) {
    std::vector<double> values, half_widths;
    for (std::size_t t = 0; t < times.size(); ++t) {
      values.push_back(r.measures[measured].transient[0][t].value);
      half_widths.push_back(r.measures[measured].transient[0][t].half_width());
    }
    // The simulated curve's own error, which a timing verdict allows for.
    out["until_curve"] = {{"times", times}, {"values", values}, {"half_widths", half_widths}};
  }
  out["simulation"] = {{"confidence", c},
                       {"paths", r.paths},
                       {"path_method", r.path_method},
                       {"batches", r.batches},
                       {"batch_method", r.batch_method},
                       {"events", r.events},
                       {"seconds", r.seconds},
                       {"width_reached", r.width_reached},
                       {"why", why}};
  out["verdicts"] = verdicts_json(net, nullptr);
  return out;
}

}  // namespace

json predict_loaded(const LaunchOptions& o, const analysis::Scenario& scenario,
                    const analysis::ScenarioNet& net, const std::string& until,
                    const std::vector<double>& times, const std::atomic<bool>* cancel) {
  PredictionProgress progress(o.progress, scenario.name, *o.observer);
  const std::string& engine = o.prediction.engine;
  if (engine == "simulate")
    return predict_by_simulation(o, net, until, times, cancel, progress, "--engine simulate");
  Exact exact = predict_exactly(o, scenario, net, until, times, cancel, progress,
                                engine == "auto" ? &o.prediction.budget : nullptr);
  if (exact.prediction) return *exact.prediction;
  return predict_by_simulation(o, net, until, times, cancel, progress, exact.why);
}

}  // namespace tasknet::runtime
