#include "tasknet/runs/point_measures.hpp"

#include <cmath>

#include "tasknet/runs/episodes.hpp"
#include "tasknet/runs/statistics.hpp"
#include "tasknet/statistical/intervals.hpp"

namespace tasknet::runtime {

using nlohmann::json;

namespace {

constexpr double kZ95 = 1.959963984540054;
// The level of the two-sample tests that judge a simulated prediction (its own interval is the
// simulation's, 99 % by default).
constexpr double kTestLevel = 0.99;

json test_json(const analysis::TwoSampleTest& t) {
  return {{"method", t.method},
          {"statistic", t.statistic},
          {"p_value", t.p_value},
          {"level", kTestLevel},
          {"agree", t.agree}};
}

// The prediction's interval when the statistical engine made it (none: an exact value).
const json* simulated_interval(const json& prediction, const char* quantity,
                               const std::string& measure) {
  if (!prediction.contains("intervals")) return nullptr;
  const json& all = prediction["intervals"];
  if (!all.contains(quantity) || !all[quantity].contains(measure)) return nullptr;
  return &all[quantity][measure];
}

// A prediction against the measured proportion k of n: an exact value lies inside the measured
// interval or not; a simulated one (an estimate of its own) agrees with the measurement unless
// a two-proportion test rejects it. No verdict without episodes.
void judge(json& entry, const std::string& key, const char* verdict, const json& prediction,
           const std::string& measure, std::uint64_t k, std::uint64_t n) {
  if (!prediction.contains("measures") || !prediction["measures"].contains(measure)) return;
  const double p = prediction["measures"][measure];
  entry[key] = p;
  if (const json* interval = simulated_interval(prediction, "measures", measure)) {
    entry[key + "_interval"] = {(*interval)["low"], (*interval)["high"]};
    const double samples = (*interval)["samples"].get<double>();
    if (n > 0 && samples > 0) {
      const analysis::TwoSampleTest t = analysis::two_proportions(
          static_cast<double>(k), static_cast<double>(n), p * samples, samples, kTestLevel);
      entry[key + "_test"] = test_json(t);
      entry[verdict] = t.agree;
    }
    return;
  }
  // A transient value carries the uniformisation's error (at most 1e-10): a prediction of
  // 1 + 1e-12 against an interval ending at 1 is inside.
  constexpr double kSlack = 1e-9;
  if (n > 0)
    entry[verdict] = p >= entry["interval"][0].get<double>() - kSlack &&
                     p <= entry["interval"][1].get<double>() + kSlack;
}

// The measured share of time (each episode one batch) with its predictions; a simulated one is
// compared by a two-sample test of the means when the share is the predicted quantity (every
// episode ran to max_time).
json share_entry(const std::vector<double>& shares, const Predictions& predicted,
                 const std::string& measure, bool comparable) {
  double mean = 0, var = 0;
  for (double v : shares) mean += v;
  mean /= static_cast<double>(shares.size());
  for (double v : shares) var += (v - mean) * (v - mean);
  const double se = shares.size() > 1 ? std::sqrt(var / static_cast<double>(shares.size() - 1) /
                                                  static_cast<double>(shares.size()))
                                      : 0.0;
  json share = {{"mean", mean},
                {"standard_error", se},
                {"batches", shares.size()},
                {"interval", {std::max(0.0, mean - kZ95 * se), std::min(1.0, mean + kZ95 * se)}}};
  for (const auto& [key, p] :
       {std::pair{std::string("prediction"), &predicted.handwritten},
        std::pair{std::string("identified_prediction"), &predicted.identified}}) {
    if (!p->contains("time_share") || !(*p)["time_share"].contains(measure)) continue;
    const double value = (*p)["time_share"][measure];
    share[key] = value;
    const json* interval = simulated_interval(*p, "time_share", measure);
    if (!interval) continue;
    share[key + "_interval"] = {(*interval)["low"], (*interval)["high"]};
    if (comparable && shares.size() > 1)
      share[key + "_test"] = test_json(analysis::two_means(
          mean, se, value, (*interval)["standard_error"].get<double>(), kTestLevel));
  }
  return share;
}

}  // namespace

json to_json(const Predictions& p) {
  return {{"handwritten", p.handwritten},
          {"identified", p.identified},
          {"error", p.error},
          {"identified_error", p.identified_error}};
}

Predictions predictions_from_json(const json& j) {
  Predictions p;
  if (!j.is_object()) return p;
  p.handwritten = j.value("handwritten", json::object());
  p.identified = j.value("identified", json::object());
  p.error = j.value("error", "");
  p.identified_error = j.value("identified_error", "");
  return p;
}

json measure_point(const analysis::ScenarioNet& net, const std::vector<json>& episodes,
                   const Predictions& predicted) {
  json measured = json::object();
  for (const auto& m : net.measures) {
    if (m.kind != analysis::MeasureKind::kProbability) continue;
    std::uint64_t k = 0;
    for (const json& e : episodes)
      k += e.contains("measures") && e["measures"].value(m.name, false);
    const std::uint64_t n = episodes.size();
    const auto [lo, hi] = wilson_interval(k, n, kZ95);
    json entry = {{"definition", m.definition},
                  {"count", k},
                  {"n", n},
                  {"proportion", n ? static_cast<double>(k) / static_cast<double>(n) : 0.0},
                  {"interval", {lo, hi}},
                  {"confidence", 0.95}};
    judge(entry, "prediction", "inside", predicted.handwritten, m.name, k, n);
    judge(entry, "identified_prediction", "identified_inside", predicted.identified, m.name, k, n);
    if (predicted.handwritten.contains("eventual") &&
        predicted.handwritten["eventual"].contains(m.name))
      entry["eventual"] = predicted.handwritten["eventual"][m.name];
    std::vector<double> shares;
    for (const json& e : episodes)
      if (e.contains("time_share") && e["time_share"].contains(m.name))
        shares.push_back(e["time_share"][m.name]);
    bool to_horizon = !episodes.empty();
    for (const json& e : episodes) to_horizon = to_horizon && e.value("end", "") == "max-time";
    if (!shares.empty()) entry["time_share"] = share_entry(shares, predicted, m.name, to_horizon);
    measured[m.name] = entry;
  }
  return measured;
}

namespace {

// The Kolmogorov–Smirnov test of n episodes' times against a predicted distribution: the
// critical distance at 99 % (Stephens' form of the asymptotic c(α)/√n, within 1 % of the exact
// value from n = 5 on), widened by the largest half-width of a simulated prediction. The distance
// is taken on the time grid, which can only make it smaller than over every t: a "differs" is
// certain, an "agrees" is the grid's.
json ks_test(double distance, std::size_t n, double prediction_error) {
  constexpr double kLevel = 0.99, kC = 1.6276;  // sqrt(-ln((1 − level) / 2) / 2)
  const double root = std::sqrt(static_cast<double>(n));
  const double critical = kC / (root + 0.12 + 0.11 / root) + prediction_error;
  return {{"distance", distance},
          {"critical", critical},
          {"level", kLevel},
          {"episodes", n},
          {"agrees", distance <= critical},
          {"prediction_error", prediction_error}};
}

}  // namespace

// P(end condition by t): predicted on the grid, measured, and the largest gap (Kolmogorov–
// Smirnov) over the part of the grid the run reached, with its test.
json end_time_curve(const std::string& until, const std::vector<double>& grid,
                    const std::vector<json>& episodes, const Predictions& predicted) {
  double horizon = 0;
  for (const json& e : episodes) horizon = std::max(horizon, e.value("time", 0.0));
  std::size_t shown = 0;
  while (shown < grid.size() && (shown < 2 || grid[shown - 1] < horizon)) ++shown;
  const std::vector<double> times(grid.begin(), grid.begin() + static_cast<std::ptrdiff_t>(shown));
  const std::vector<double> measured = measured_curve(episodes, times);
  json curve = {
      {"condition", until}, {"times", times}, {"measured", measured}, {"ks", json::object()}};
  for (const auto& [key, p] : {std::pair{"predicted", &predicted.handwritten},
                               std::pair{"identified", &predicted.identified}}) {
    if (!p->contains("until_curve")) continue;
    const std::vector<double> values = (*p)["until_curve"]["values"].get<std::vector<double>>();
    std::vector<double> part(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(
                                                                  std::min(shown, values.size())));
    double ks = 0, error = 0;
    const std::vector<double> half_widths =
        (*p)["until_curve"].value("half_widths", std::vector<double>{});
    for (std::size_t i = 0; i < part.size() && i < measured.size(); ++i) {
      ks = std::max(ks, std::abs(part[i] - measured[i]));
      if (i < half_widths.size()) error = std::max(error, half_widths[i]);
    }
    curve[key] = part;
    const char* which = std::string(key) == "predicted" ? "handwritten" : "identified";
    curve["ks"][which] = ks;
    if (!episodes.empty()) curve["ks_test"][which] = ks_test(ks, episodes.size(), error);
  }
  return curve;
}

}  // namespace tasknet::runtime
