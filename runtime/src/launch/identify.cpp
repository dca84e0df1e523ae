// tasknet identify (thesis ch. 7): collect, estimate, write the models, compare.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "launch/episodes.hpp"
#include "tasknet/analysis/diagnostic.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/analysis/identification.hpp"
#include "tasknet/runtime/launch.hpp"

namespace tasknet::runtime {

namespace fs = std::filesystem;
using analysis::InputError;
using nlohmann::json;

namespace {

// The robot's observation lines, per episode, in the order written.
std::vector<analysis::CollectedEpisode> read_collection(const std::string& trace) {
  std::vector<analysis::CollectedEpisode> episodes;
  for (const json& line : read_json_lines(trace)) {
    if (line.value("ev", "") != "observe" || !line.contains("state")) continue;
    const std::uint64_t episode = line.value("episode", std::uint64_t{0});
    if (episodes.empty() || episodes.back().episode != episode) episodes.push_back({episode, {}});
    analysis::CollectedObservation o;
    o.time = line.value("t", 0.0);
    for (const json& p : line["state"]) o.true_predicates.push_back(p.get<std::string>());
    o.action = line.value("action", "");
    o.selected = line.value("selected", false);
    episodes.back().observations.push_back(std::move(o));
  }
  return episodes;
}

json identification_json(const analysis::Identification& id) {
  json actions = json::array();
  for (const analysis::IdentifiedAction& a : id.actions) {
    json coverage = json::array();
    for (const analysis::CoveragePoint& c : a.coverage)
      coverage.push_back({c.episodes, c.selections, c.fired, c.distinct});
    json events = json::array();
    for (const analysis::IdentifiedEvent& e : a.events) {
      json from = json::array(), to = json::array();
      for (std::size_t i = 0; i < id.predicates.size(); ++i) {
        if (a.states[e.from][i] == a.states[e.to][i]) continue;
        from.push_back(std::string(a.states[e.from][i] ? "" : "NOT_") + id.predicates[i]);
        to.push_back(std::string(a.states[e.to][i] ? "" : "NOT_") + id.predicates[i]);
      }
      events.push_back({{"changes", from}, {"to", to}, {"count", e.count}, {"rate", e.rate}, {"exposure", a.exposure[e.from]}});
    }
    actions.push_back({{"name", a.name}, {"selections", a.selections}, {"fired", a.fired}, {"distinct", a.events.size()},
                       {"states", a.states.size()}, {"coverage_columns", {"episodes", "selections", "fired", "distinct"}},
                       {"coverage", coverage}, {"events", events}});
  }
  json initial = json::array();
  for (std::size_t i = 0; i < id.predicates.size(); ++i)
    if (id.initial[i]) initial.push_back(id.predicates[i]);
  return {{"episodes", id.episodes}, {"seconds", id.seconds}, {"predicates", id.predicates}, {"initial", initial},
          {"initial_episodes", id.initial_episodes}, {"unattributed", id.unattributed}, {"actions", actions}};
}

// How far a predicted P(measure by t) is from the measured one on a grid from 0: the area between
// the curves (∫|P̂ − P| dt, in seconds; for two distributions of the time to the outcome it is their
// Wasserstein distance), the largest difference (Kolmogorov–Smirnov) and the difference at the end.
struct CurveError {
  double area = 0, largest = 0, at_end = 0;
};
CurveError curve_error(const std::vector<double>& times, const std::vector<double>& predicted,
                       const std::vector<double>& measured) {
  CurveError e;
  const std::size_t n = std::min({times.size(), predicted.size(), measured.size()});
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::abs(predicted[i] - measured[i]);
    e.largest = std::max(e.largest, d);
    if (i > 0) e.area += 0.5 * (d + std::abs(predicted[i - 1] - measured[i - 1])) * (times[i] - times[i - 1]);
    e.at_end = d;
  }
  return e;
}

struct Comparison {
  int status = 0;
  json point, config, comparison;
};

// Fresh runs of the task and the predictions of both model sets on one grid.
Comparison compare(const LaunchOptions& fresh, const std::string& identified_scenario, const std::string& measure,
                   const std::atomic<bool>& interrupted) {
  Comparison out;
  const LaunchReport r = launch_point(fresh, interrupted);
  if (r.status != 0) {
    std::fprintf(stderr, "identify: the fresh runs did not finish: %s\n", r.message.c_str());
    out.status = r.status;
    return out;
  }
  const json launched = json::parse(analysis::read_text_file((fs::path(fresh.out) / "results.json").string()));
  out.point = launched["points"][0];
  out.config = launched["config"];
  // One fine grid over the whole episode length for the measured and both predicted curves.
  const int steps = std::max(100, static_cast<int>(std::ceil(fresh.max_time / 0.1)));
  std::vector<double> times;
  for (int i = 0; i <= steps; ++i) times.push_back(fresh.max_time * i / steps);
  const std::vector<json> episodes = read_json_lines((fs::path(fresh.out) / "logs" / "world.out").string());
  const std::vector<double> measured = measured_curve(episodes, times);
  LaunchOptions model = fresh;
  const json handwritten = predict(model, times);
  model.scenario = identified_scenario;
  const json identified = predict(model, times);
  const json& m = out.point["measures"][measure];
  const double proportion = m.value("proportion", 0.0);
  double last_outcome = 0;
  for (const json& e : episodes)
    if (e.value("end", "") == "end") last_outcome = std::max(last_outcome, e.value("time", 0.0));
  json& c = out.comparison;
  c = {{"measure", measure}, {"episodes", episodes.size()}, {"measured", proportion},
       {"interval", m["interval"]}, {"max_time", fresh.max_time}, {"last_outcome", last_outcome}};
  auto entry = [&](const json& prediction) {
    const std::vector<double> curve = prediction["until_curve"]["values"].get<std::vector<double>>();
    const double p = prediction["measures"].value(measure, 0.0);
    const CurveError e = curve_error(times, curve, measured);
    return json{{"prediction", p},      {"error", std::abs(p - proportion)}, {"curve", curve},
                {"curve_area", e.area}, {"curve_largest", e.largest},      {"curve_at_end", e.at_end},
                {"states", prediction.value("states", 0)}};
  };
  c["handwritten"] = entry(handwritten);
  c["identified"] = entry(identified);
  // The plotted part: until every curve is within 1 % of where it ends, and a tenth more.
  std::size_t shown = times.size();
  for (std::size_t i = times.size(); i-- > 0;) {
    bool settled = times[i] >= last_outcome;
    for (const char* k : {"handwritten", "identified"}) {
      const json& curve = c[k]["curve"];
      settled = settled && std::abs(curve[i].get<double>() - curve.back().get<double>()) <= 0.01;
    }
    if (!settled) break;
    shown = i + 1;
  }
  c["shown"] = std::min(times.size(), shown + shown / 10 + 1);
  c["times"] = times;
  c["measured_curve"] = measured;
  return out;
}

}  // namespace

int run_identify(const IdentifyOptions& o, const std::atomic<bool>& interrupted) {
  if (o.out.empty()) throw InputError({"--out", 0}, "an output directory is needed");
  if (o.episodes < 1) throw InputError({"--episodes", 0}, "must be ≥ 1");
  if (o.compare_episodes < 0) throw InputError({"--compare", 0}, "must be ≥ 0");
  const analysis::Scenario scenario = analysis::load_scenario(o.scenario, o.sets);
  const analysis::ScenarioNet net = analysis::build_scenario(scenario);
  const std::vector<analysis::CollectionAction> actions = analysis::collection_actions(scenario);
  const std::vector<std::string> predicates = analysis::identification_predicates(scenario, net.expanded);
  if (scenario.robots.size() > 1)
    throw InputError(scenario.request.origin, "identification needs a one-robot scenario: the thesis's method cannot "
                                              "tell one robot's effects from another's (§7.3)");
  const std::string robot = scenario.robots.empty() ? "R1" : scenario.robots.front();
  std::string measure = o.measure;
  if (measure.empty() && !scenario.measures.empty()) measure = scenario.measures.front().first;
  if (o.compare_episodes > 0 && measure.empty())
    throw InputError(scenario.request.origin, "the scenario has no measure to compare (give --measure)");
  if (!o.measure.empty() && std::none_of(scenario.measures.begin(), scenario.measures.end(),
                                         [&](const auto& m) { return m.first == o.measure; }))
    throw InputError({"--measure", 0}, "'" + o.measure + "' is not a measure of the scenario");
  // Every compared variant must load before minutes of collection are spent.
  for (const std::string& v : o.compare_sets) {
    std::vector<std::string> sets = o.sets;
    sets.push_back(v);
    analysis::build_scenario(analysis::load_scenario(o.scenario, sets));
  }
  const fs::path dir = o.out;
  fs::create_directories(dir);

  // 1. The data collection experiment (§7.1), unless a finished one with the same settings is here.
  LaunchOptions collect;
  collect.scenario = o.scenario;
  collect.sets = o.sets;
  collect.world = "ode";
  collect.field = o.field;
  collect.episodes = o.episodes;
  collect.seed = o.seed;
  collect.out = (dir / "collect").string();
  collect.domain = o.domain;
  collect.max_time = o.max_time;
  collect.progress = o.progress;
  collect.collect = true;
  const fs::path collected_results = dir / "collect" / "results.json";
  bool reuse = false;
  if (fs::exists(collected_results)) {
    try {
      const json previous = json::parse(analysis::read_text_file(collected_results.string()));
      const json& c = previous["config"];
      const json& point = previous["points"][0];
      reuse = point.value("complete", false) && c.value("episodes", 0) == o.episodes && c.value("seed", 0ull) == o.seed &&
              c.value("field", "") == o.field && c["sets"] == json(o.sets) && c.value("max_time", 0.0) == o.max_time;
    } catch (const std::exception&) {
      reuse = false;
    }
  }
  if (reuse) {
    if (o.progress) std::fprintf(stderr, "identify: reusing the finished collection in %s\n", collect.out.c_str());
  } else {
    if (o.progress) std::fprintf(stderr, "identify: data collection, %d episodes on the ODE field\n", o.episodes);
    const LaunchReport r = launch_point(collect, interrupted);
    if (r.status != 0) {
      std::fprintf(stderr, "identify: the data collection did not finish: %s\n", r.message.c_str());
      return r.status;
    }
  }

  // Stalled episodes mean the robot got stuck (an obstacle, a ball out of sight): their data is
  // thin, and the user should know.
  try {
    const json collected = json::parse(analysis::read_text_file(collected_results.string()));
    const int stalled = collected["points"][0]["ends"].value("stalled", 0);
    if (stalled * 10 > o.episodes)
      std::fprintf(stderr,
                   "identify: warning: %d of %d collection episodes stalled (nothing changed for 20 s); a field where "
                   "the robot sees the ball all round and meets no obstacle avoids it (configs/field/identification.yaml, "
                   "docs/identification.md)\n",
                   stalled, o.episodes);
  } catch (const std::exception&) {
    // no episode counts: nothing to warn about
  }

  // 2. Estimation (§7.2) and the model files.
  const std::vector<analysis::CollectedEpisode> episodes = read_collection((dir / "collect" / "traces" / (robot + ".jsonl")).string());
  const analysis::Identification id = analysis::identify(predicates, actions, episodes);
  if (id.episodes == 0) {
    std::fprintf(stderr, "identify: the collection trace holds no observations\n");
    return 4;
  }
  const analysis::IdentifiedScenario files = analysis::identified_scenario(scenario, id, actions, "identified-models.yaml");
  // The pair is checked in a staging directory first: a pair that does not load replaces nothing.
  const fs::path staging = dir / ".staging";
  fs::create_directories(staging);
  analysis::write_file_atomically((staging / "identified-models.yaml").string(), files.models);
  analysis::write_file_atomically((staging / "scenario.yaml").string(), files.scenario);
  analysis::ScenarioNet identified_net = analysis::build_scenario(analysis::load_scenario((staging / "scenario.yaml").string(), o.sets));
  const fs::path models_file = dir / "identified-models.yaml", scenario_file = dir / "scenario.yaml";
  fs::rename(staging / "identified-models.yaml", models_file);
  fs::rename(staging / "scenario.yaml", scenario_file);
  fs::remove(staging);
  std::ostringstream coverage;
  coverage << "action,episodes,selections,fired,distinct\n";
  for (const analysis::IdentifiedAction& a : id.actions)
    for (const analysis::CoveragePoint& c : a.coverage)
      coverage << a.name << "," << c.episodes << "," << c.selections << "," << c.fired << "," << c.distinct << "\n";
  analysis::write_file_atomically((dir / "coverage.csv").string(), coverage.str());
  json summary = identification_json(id);
  summary["models"] = models_file.string();
  summary["scenario"] = scenario_file.string();
  summary["identified_net"] = {{"places", identified_net.expanded.net.place_count()},
                               {"transitions", identified_net.expanded.net.transition_count()}};
  std::printf("identified from %zu episodes (%.0f s simulated) over %zu predicates:\n", id.episodes, id.seconds,
              id.predicates.size());
  std::printf("  %-16s %10s %10s %10s %8s\n", "action", "selected", "changes", "distinct", "states");
  for (const analysis::IdentifiedAction& a : id.actions)
    std::printf("  %-16s %10llu %10llu %10zu %8zu\n", a.name.c_str(), static_cast<unsigned long long>(a.selections),
                static_cast<unsigned long long>(a.fired), a.events.size(), a.states.size());
  std::printf("models: %s\nscenario: %s\n", models_file.c_str(), scenario_file.c_str());

  // 3. Fresh runs of the task (per compared variant), against both predictions.
  json results = {{"format", "tasknet-results/1"}, {"name", scenario.name}, {"scenario", fs::absolute(o.scenario).string()},
                  {"description", scenario.description}, {"source", scenario.source}, {"points", json::array()}};
  if (o.compare_episodes > 0) {
    std::vector<std::string> variants = o.compare_sets;
    if (variants.empty()) variants.push_back("");
    json comparisons = json::array();
    for (std::size_t i = 0; i < variants.size() && !interrupted.load(); ++i) {
      LaunchOptions fresh = collect;
      fresh.collect = false;
      if (!variants[i].empty()) fresh.sets.push_back(variants[i]);
      fresh.episodes = o.compare_episodes;
      fresh.seed = o.seed + 7919;  // runs the collection never saw
      fresh.out = (dir / "fresh" / ("point-" + std::to_string(i))).string();
      fresh.until = measure;
      const std::string label = variants[i].empty() ? "(scenario as given)" : variants[i];
      if (o.progress) std::fprintf(stderr, "identify: %d fresh episodes of %s\n", o.compare_episodes, label.c_str());
      const Comparison c = compare(fresh, scenario_file.string(), measure, interrupted);
      if (c.status != 0) return c.status;
      json point = c.point;
      point["id"] = "point-" + std::to_string(i);
      point["label"] = label;
      results["points"].push_back(point);
      if (i == 0) results["config"] = c.config;
      json comparison = c.comparison;
      comparison["label"] = label;
      comparisons.push_back(comparison);
      std::printf("%s, %s over %zu fresh episodes: measured %.3f; eventual probability predicted %.3f (hand-written), "
                  "%.3f (identified)\n",
                  label.c_str(), measure.c_str(), static_cast<std::size_t>(comparison["episodes"].get<std::size_t>()),
                  comparison["measured"].get<double>(), comparison["handwritten"]["prediction"].get<double>(),
                  comparison["identified"]["prediction"].get<double>());
      std::printf("  P(%s by t) against the measured share, t in [0, %.0f s]: area between the curves %.3f s "
                  "(hand-written) / %.3f s (identified), largest difference %.3f / %.3f\n",
                  measure.c_str(), o.max_time, comparison["handwritten"]["curve_area"].get<double>(),
                  comparison["identified"]["curve_area"].get<double>(),
                  comparison["handwritten"]["curve_largest"].get<double>(),
                  comparison["identified"]["curve_largest"].get<double>());
    }
    summary["comparisons"] = comparisons;
  }
  results["identification"] = summary;
  analysis::write_file_atomically((dir / "results.json").string(), results.dump(2) + "\n");
  std::printf("results: %s (tasknet report %s)\n", (dir / "results.json").c_str(), dir.c_str());
  return interrupted.load() ? 130 : 0;
}

}  // namespace tasknet::runtime
