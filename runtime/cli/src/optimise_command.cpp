// tasknet optimise: the best and worst weights of a plan's random switch (docs/optimise.md).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "console.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/framework/switch_search.hpp"

namespace tasknet::runtime::cli {

namespace {

struct OptimiseOptions {
  std::string scenario;
  std::string alternatives;  // "MODEL.T1,MODEL.T2"
  std::string maximise, minimise;
  std::vector<std::string> sets;
  int grid = 20;
  double tolerance = 1e-9;
  std::string json;
  bool quiet = false;
};

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t comma; (comma = text.find(',', start)) != std::string::npos; start = comma + 1)
    parts.push_back(text.substr(start, comma - start));
  parts.push_back(text.substr(start));
  return parts;
}

std::string value_text(double v) {
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  char text[40];
  std::snprintf(text, sizeof text, "%.10f", v);
  return text;
}

void print_point(const char* what, const analysis::SwitchPoint& p,
                 const std::vector<std::string>& names) {
  std::printf("%-12s share %.9f (weights %s=%.9f, %s=%.9f): %s\n", what, p.share, names[0].c_str(),
              p.share, names[1].c_str(), 1 - p.share, value_text(p.value).c_str());
}

nlohmann::json point_json(const analysis::SwitchPoint& p) {
  return {{"share", p.share},
          {"weights", {p.share, 1 - p.share}},
          {"value", std::isfinite(p.value) ? nlohmann::json(p.value) : nlohmann::json(nullptr)}};
}

int run_optimise(const OptimiseOptions& o, const CommandContext& ctx) {
  if (o.maximise.empty() == o.minimise.empty())
    throw InputError({"--maximise", 0}, "give one objective: --maximise Q or --minimise Q");
  analysis::SwitchSearch s;
  s.alternatives = split_commas(o.alternatives);
  s.objective = o.maximise.empty() ? o.minimise : o.maximise;
  s.maximise = !o.maximise.empty();
  s.objective_option = s.maximise ? "--maximise" : "--minimise";
  s.grid = o.grid;
  s.tolerance = o.tolerance;
  s.cancel = &ctx.interrupted;
  ProgressLine line(!o.quiet);
  s.progress = [&line](int n) { line.update("optimise: " + std::to_string(n) + " analyses"); };
  const auto start = std::chrono::steady_clock::now();
  analysis::SwitchResult r;
  try {
    r = analysis::search_switch(o.scenario, o.sets, s);
  } catch (const InputError&) {
    line.finish();
    throw;
  } catch (const std::runtime_error& e) {
    line.finish();
    std::fprintf(stderr, "tasknet optimise: %s\n", e.what());
    return exit_status::kIncomplete;
  }
  line.finish();
  if (r.cancelled) {
    std::fprintf(stderr, "tasknet: interrupted\n");
    return exit_status::kInterrupted;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("switch       %s / %s (the share of the first; weights as written %g, %g)\n",
              s.alternatives[0].c_str(), s.alternatives[1].c_str(), r.written[0], r.written[1]);
  std::printf("objective    %s %s\n", s.maximise ? "maximise" : "minimise", s.objective.c_str());
  print_point("as written", r.as_written, s.alternatives);
  print_point("best", r.best, s.alternatives);
  print_point("worst", r.worst, s.alternatives);
  std::printf(
      "searched     %d shares on a grid, then golden section to ±%g around the best and "
      "the worst: %d exact analyses in %.2f s\n",
      s.grid + 1, s.tolerance, r.analyses, seconds);
  std::printf(
      "policy       fixed weights for every visit of the switch (the robot's own choice, "
      "without the global marking)\n");
  if (!o.json.empty()) {
    nlohmann::json grid = nlohmann::json::array();
    for (const analysis::SwitchPoint& p : r.grid) grid.push_back(point_json(p));
    const nlohmann::json j = {{"format", "tasknet-optimise/1"},
                              {"scenario", o.scenario},
                              {"sets", o.sets},
                              {"switch", s.alternatives},
                              {"objective", s.objective},
                              {"maximise", s.maximise},
                              {"as_written", point_json(r.as_written)},
                              {"best", point_json(r.best)},
                              {"worst", point_json(r.worst)},
                              {"grid", grid},
                              {"analyses", r.analyses}};
    analysis::write_file_atomically(o.json, j.dump(2) + "\n");
  }
  return exit_status::kOk;
}

}  // namespace

void add_optimise_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<OptimiseOptions>();
  CLI::App* sub = app.add_subcommand(
      "optimise",
      "The best and worst weights of a random switch of a plan (two immediate transitions in "
      "conflict) for a query or measure, by exact analysis at each weight (docs/optimise.md)");
  sub->alias("optimize");
  sub->add_option("scenario", o->scenario, "Scenario file (tasknet-scenario/1)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--switch", o->alternatives,
                  "The switch's two transitions, MODEL.T1,MODEL.T2 (e.g. "
                  "Score_Goal.t3,Score_Goal.t4); their weights become (s, 1 - s)")
      ->required();
  sub->add_option("--maximise,--maximize", o->maximise,
                  "The objective to maximise: a query (P=? [F<=20 goal], ...) or a measure");
  sub->add_option("--minimise,--minimize", o->minimise,
                  "The objective to minimise: a query (T=? [F goal], ...) or a measure");
  sub->add_option("--set", o->sets, "KEY=VALUE scenario override (repeatable)");
  sub->add_option("--grid", o->grid, "Shares tried before refining: 0, 1/N, ..., 1")
      ->capture_default_str();
  sub->add_option("--tolerance", o->tolerance, "The share at an interior optimum, to within")
      ->capture_default_str();
  sub->add_option("--json", o->json, "Write the result (tasknet-optimise/1) to FILE");
  sub->add_flag("-q,--quiet", o->quiet, "No progress line");
  sub->callback([o, &ctx] { ctx.run = [o, &ctx] { return run_optimise(*o, ctx); }; });
}

}  // namespace tasknet::runtime::cli
