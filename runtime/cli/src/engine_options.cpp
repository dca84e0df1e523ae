#include "engine_options.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "tasknet/core/text.hpp"

namespace tasknet::runtime::cli {

using namespace tasknet::analysis;

namespace {

// A CLI11 check whose message reads "--option: error: must be …; not 'VALUE'".
CLI::Validator number_check(const std::string& what, std::function<bool(double)> ok) {
  return CLI::Validator(
      [what, ok](std::string& text) -> std::string {
        const std::optional<double> v = parse_double(text);
        if (v && ok(*v)) return {};
        return "error: must be " + what + "; not '" + text + "'";
      },
      "", "");
}

CLI::Validator whole_number_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const bool digits =
            !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        if (digits && text.size() <= 19) v = std::stoull(text);
        if (digits && text.size() <= 19 && v >= 1) return {};
        return "error: must be a whole number of paths ≥ 1; not '" + text + "'";
      },
      "", "");
}

std::optional<double> optional_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  return parse_double(text);
}

}  // namespace

void add_engine_options(CLI::App* sub, EngineOptions& o, const std::string& default_engine,
                        bool own_seed_option) {
  o.engine = default_engine;
  sub->add_option("--engine", o.engine,
                  "exact: solve the CTMC; simulate: the statistical engine (paths with confidence "
                  "intervals, docs/statistical.md); auto: exact within --state-budget and "
                  "--time-budget, simulation beyond them (says which answered)")
      ->check(CLI::IsMember({"exact", "simulate", "auto"}))
      ->capture_default_str();
  const auto open_unit = [](double v) { return v > 0 && v < 1; };
  sub->add_option("--confidence", o.confidence,
                  "Simulation: the level of every interval, in (0, 1)")
      ->check(number_check("a level in (0, 1), such as 0.99", open_unit))
      ->capture_default_str();
  sub->add_option("--width", o.width,
                  "Simulation: the largest half-width wanted (probabilities ± WIDTH, other values "
                  "± WIDTH·max(1, |value|)); paths are added until every interval is that narrow")
      ->check(number_check("a half-width in (0, 1), such as 0.001", open_unit))
      ->capture_default_str();
  sub->add_option("--paths", o.paths,
                  "Simulation: this many paths instead of a width (the transient and unbounded "
                  "questions; the steady state uses --batches)")
      ->check(whole_number_check());
  sub->add_option("--bound", o.bound,
                  "Simulation: wilson (paths added until the Wilson intervals are --width "
                  "narrow) or chernoff (the paths fixed in advance by the Chernoff–Hoeffding "
                  "bound)")
      ->check(CLI::IsMember({"wilson", "chernoff"}))
      ->capture_default_str();
  if (own_seed_option)
    sub->add_option("--seed", o.seed,
                    "Simulation: the seed every path's random stream is derived from (with the "
                    "path's index: the same answer on any number of threads)")
        ->check(unsigned_check<CLI::Validator>("a seed"))
        ->capture_default_str();
  sub->add_option("--horizon", o.horizon,
                  "Simulation: cut the paths of unbounded questions (F psi, U, T=?) at this time "
                  "and count them as undecided; without it every path must decide")
      ->check(
          number_check("a finite time > 0", [](double v) { return std::isfinite(v) && v > 0; }));
  sub->add_option("--batches", o.batches,
                  "Simulation: independent long paths whose time averages give the steady state "
                  "(batch means, Student t)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            const std::optional<double> v = parse_double(text);
            if (v && *v >= 2 && *v <= 100000 && std::floor(*v) == *v) return {};
            return "error: must be a whole number of batches from 2 to 100000; not '" + text + "'";
          },
          "", ""))
      ->capture_default_str();
  sub->add_option("--warm-up", o.warm_up,
                  "Simulation: the simulated time each batch discards first (default: its first "
                  "1000 firings)")
      ->check(
          number_check("a finite time >= 0", [](double v) { return std::isfinite(v) && v >= 0; }));
  sub->add_option("--batch-time", o.batch_time,
                  "Simulation: observe each batch for this long after its warm-up (default: "
                  "doubled until every steady-state interval is --width narrow)")
      ->check(
          number_check("a finite time > 0", [](double v) { return std::isfinite(v) && v > 0; }));
  sub->add_option("--state-budget", o.state_budget,
                  "--engine auto: the most markings the exact analysis may explore before the "
                  "simulation answers instead")
      ->capture_default_str();
  sub->add_option("--time-budget", o.time_budget,
                  "--engine auto: the seconds the exact analysis may take before the simulation "
                  "answers instead")
      ->check(number_check("a number of seconds > 0",
                           [](double v) { return std::isfinite(v) && v > 0; }))
      ->capture_default_str();
}

SimulationOptions simulation_options(const EngineOptions& o, unsigned threads,
                                     const std::atomic<bool>* cancel, ProgressLine* line) {
  SimulationOptions s;
  s.confidence = o.confidence;
  s.width = o.width;
  if (!o.paths.empty()) s.paths = std::stoull(o.paths);
  s.bound = o.bound == "chernoff" ? WidthBound::kChernoff : WidthBound::kWilson;
  s.seed = o.seed;
  s.threads = threads;
  s.horizon = optional_number(o.horizon);
  s.batches = o.batches;
  s.warm_up_time = optional_number(o.warm_up);
  s.batch_time = optional_number(o.batch_time);
  s.cancel = cancel;
  if (line)
    s.progress = [line](const SimulationProgress& p) {
      std::string text = "simulating: " + p.phase + ", ";
      if (p.phase == "paths")
        text += human_count(static_cast<double>(p.paths)) + "paths, widest ±" +
                fixed(p.worst_half_width, 5) + ", ";
      else
        text += std::to_string(p.paths) + " long paths at " + fixed(p.simulated_time, 1) +
                " time units, ";
      text += human_count(static_cast<double>(p.events)) + "firings (" +
              human_count(static_cast<double>(p.events) / std::max(p.seconds, 1e-9)) + "/s), " +
              fixed(p.seconds, 1) + " s";
      line->update(text);
    };
  check_simulation_options(s);
  return s;
}

std::string estimate_text(const Estimate& e) {
  if (e.infinite) return "Infinity";
  const double half = e.half_width();
  int digits = 4;
  if (half > 0 && std::isfinite(half))
    digits = std::clamp(static_cast<int>(std::ceil(-std::log10(half))) + 1, 1, 12);
  std::string text = fixed(e.value, digits);
  if (std::isfinite(e.high))
    text += " ± " + fixed(half, digits) + "  [" + fixed(e.low, digits) + ", " +
            fixed(e.high, digits) + "]";
  else
    text += "  [" + fixed(e.low, digits) + ", Infinity)";
  return text;
}

namespace {

std::string samples_text(const Estimate& e, bool batch) {
  std::string text = std::to_string(e.samples) + (batch ? " batches" : " paths");
  if (e.undecided > 0)
    text += "; " + std::to_string(e.undecided) +
            " cut at the horizon undecided, the interval covers them";
  return text;
}

}  // namespace

// A comparison decided by simulation: only when the whole interval is on one side of the bound
// (unset: the interval straddles it, or the question has no comparison).
std::optional<bool> simulated_verdict(const SimulatedQuery& q) {
  if (q.query.compare == Query::Compare::kNone) return std::nullopt;
  const bool low = compare_holds(q.query, q.estimate.low);
  const bool high = compare_holds(q.query, q.estimate.high);
  if (low != high) return std::nullopt;
  return low;
}

void print_simulation(const SimulationRequest& request, const SimulationResult& r,
                      const SimulationOptions& o) {
  const std::string level =
      fixed(100 * r.confidence, r.confidence * 100 == std::floor(r.confidence * 100) ? 0 : 1) +
      " %";
  std::printf(
      "engine       simulation: %s firings in %.2f s on %u thread%s, seed %llu, %s intervals\n",
      human_count(static_cast<double>(r.events)).c_str(), r.seconds, r.threads,
      r.threads == 1 ? "" : "s", static_cast<unsigned long long>(o.seed), level.c_str());
  std::printf(
      "logic        not decided by simulation (bounds, deadlocks, liveness and invariants "
      "need the exact analysis)\n");
  if (r.paths > 0) std::printf("paths        %s\n", r.path_method.c_str());
  if (r.batches > 0) std::printf("batches      %s\n", r.batch_method.c_str());
  if (!r.width_reached && !r.cancelled && !o.paths)
    std::printf("note         stopped before every half-width reached ±%s\n",
                format_double(o.width).c_str());
  for (const SimulatedMeasure& m : r.measures) {
    std::printf("measure      %s = %s\n", m.measure.name.c_str(), m.measure.definition.c_str());
    const std::size_t rows = std::max(m.steady.size(), m.transient.size());
    for (std::size_t row = 0; row < rows; ++row) {
      const std::string prefix =
          m.values.empty() ? "" : "k=" + std::to_string(m.values[row]) + "  ";
      if (row < m.steady.size())
        std::printf("  %ssteady state  %s  (%s)\n", prefix.c_str(),
                    estimate_text(m.steady[row]).c_str(),
                    samples_text(m.steady[row], true).c_str());
      if (row < m.transient.size())
        for (std::size_t t = 0; t < request.times.size(); ++t)
          std::printf("  %st=%-10g %s  (%s)\n", prefix.c_str(), request.times[t],
                      estimate_text(m.transient[row][t]).c_str(),
                      samples_text(m.transient[row][t], false).c_str());
    }
  }
  for (const SimulatedQuery& q : r.queries) {
    const bool batch = q.interval.rfind("batch", 0) == 0;
    std::string extra;
    if (q.estimate.infinite)
      extra = "; " + std::to_string(q.estimate.samples - static_cast<std::uint64_t>(0)) +
              " paths, some ended without reaching psi: P(F psi) < 1";
    const std::optional<bool> holds = simulated_verdict(q);
    const std::string verdict = q.query.compare == Query::Compare::kNone ? ""
                                : holds ? (*holds ? "true, " : "false, ")
                                        : "undecided, ";
    std::printf("query        %s = %s%s  (%s, %s%s)\n", q.query.text.c_str(), verdict.c_str(),
                estimate_text(q.estimate).c_str(), q.interval.c_str(),
                samples_text(q.estimate, batch).c_str(), extra.c_str());
  }
}

nlohmann::json estimate_json(const Estimate& e) {
  const auto number = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json j = {{"value", number(e.value)},
                      {"low", number(e.low)},
                      {"high", number(e.high)},
                      {"half_width", number(e.half_width())},
                      {"samples", e.samples}};
  if (e.undecided > 0) j["undecided"] = e.undecided;
  if (e.infinite) j["infinite"] = true;
  return j;
}

nlohmann::json simulation_json(const SimulationResult& r, const SimulationOptions& o) {
  nlohmann::json measures = nlohmann::json::object();
  for (const SimulatedMeasure& m : r.measures) {
    nlohmann::json entry = {{"definition", m.measure.definition}};
    static const char* kinds[] = {"probability", "expectation", "distribution", "throughput"};
    entry["kind"] = kinds[static_cast<int>(m.measure.kind)];
    if (m.values.empty()) {
      if (!m.steady.empty()) entry["steady"] = estimate_json(m.steady[0]);
      if (!m.transient.empty()) {
        nlohmann::json curve = nlohmann::json::array();
        for (const Estimate& e : m.transient[0]) curve.push_back(estimate_json(e));
        entry["transient"] = curve;
      }
    } else {
      nlohmann::json steady = nlohmann::json::object(), transient = nlohmann::json::object();
      for (std::size_t row = 0; row < m.values.size(); ++row) {
        const std::string k = std::to_string(m.values[row]);
        if (row < m.steady.size()) steady[k] = estimate_json(m.steady[row]);
        if (row < m.transient.size()) {
          nlohmann::json curve = nlohmann::json::array();
          for (const Estimate& e : m.transient[row]) curve.push_back(estimate_json(e));
          transient[k] = curve;
        }
      }
      if (!steady.empty()) entry["steady"] = steady;
      if (!transient.empty()) entry["transient"] = transient;
    }
    measures[m.measure.name] = entry;
  }
  nlohmann::json queries = nlohmann::json::array();
  for (const SimulatedQuery& q : r.queries) {
    nlohmann::json j = estimate_json(q.estimate);
    j["query"] = q.query.text;
    j["interval"] = q.interval;
    if (q.query.compare != Query::Compare::kNone) {
      const std::optional<bool> holds = simulated_verdict(q);
      j["holds"] = holds ? nlohmann::json(*holds) : nlohmann::json(nullptr);
    }
    queries.push_back(j);
  }
  nlohmann::json sim = {{"confidence", r.confidence},
                        {"seed", o.seed},
                        {"threads", r.threads},
                        {"width", o.width},
                        {"width_reached", r.width_reached},
                        {"bound", o.bound == WidthBound::kChernoff ? "chernoff" : "wilson"},
                        {"paths", r.paths},
                        {"path_method", r.path_method},
                        {"batches", r.batches},
                        {"batch_time", r.batch_time},
                        {"mean_warm_up", r.mean_warm_up},
                        {"batch_method", r.batch_method},
                        {"events", r.events},
                        {"seconds", r.seconds},
                        {"cancelled", r.cancelled}};
  return {{"simulation", sim}, {"measures", measures}, {"queries", queries}};
}

}  // namespace tasknet::runtime::cli
