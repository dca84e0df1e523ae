// tasknet optimise: the best and worst weights of a plan's random switch (docs/optimise.md).
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <new>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "console.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/framework/decisions.hpp"
#include "tasknet/framework/scenario.hpp"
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
  std::string write;
  std::string export_prism;
  std::uint64_t max_states = 0;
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

int run_decisions(const OptimiseOptions& o, const CommandContext& ctx);

int run_optimise(const OptimiseOptions& o, const CommandContext& ctx) {
  if (o.maximise.empty() == o.minimise.empty())
    throw InputError({"--maximise", 0}, "give one objective: --maximise Q or --minimise Q");
  if (o.alternatives.empty()) return run_decisions(o, ctx);
  if (!o.write.empty())
    throw InputError({"--write", 0},
                     "writes the policy of the plan's decisions; with --switch, give the weights "
                     "found with --set");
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

// ---------------------------------------------------------------- decisions (the MDP)

// Two exact values of one objective agree (an infinite mean time agrees with itself).
bool same_value(double a, double b) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

const char* view_text(analysis::PolicyView v) {
  switch (v) {
    case analysis::PolicyView::kNone:
      return "no decision is open in a marking the policy reaches";
    case analysis::PolicyView::kConstant:
      return "the same alternative in every marking where the decision is open: a plan the "
             "robots run as written";
    case analysis::PolicyView::kOwnView:
      return "depends on the marking, but only on what the deciding robot sees (its plan, its "
             "own and the world's predicates): a robot could carry it out with conditions in its "
             "plan";
    case analysis::PolicyView::kGlobal:
      return "depends on what other robots do (their plans and predicates): the deciding robot "
             "cannot carry it out from its own view";
  }
  return "";
}

void print_policy(const char* what, const analysis::PolicySummary& p, double optimum) {
  std::printf("%-12s %s\n", what, view_text(p.view));
  for (const analysis::DecisionPolicy& d : p.decisions) {
    if (d.markings == 0) {
      std::printf("             %s: never open in a marking the policy reaches\n",
                  d.decision.c_str());
    } else if (d.always) {
      if (d.markings == 1)
        std::printf("             %s: %s in the one marking where it is open\n", d.decision.c_str(),
                    d.alternatives[*d.always].c_str());
      else
        std::printf("             %s: %s in all %zu markings where it is open\n",
                    d.decision.c_str(), d.alternatives[*d.always].c_str(), d.markings);
    } else {
      std::string taken;
      for (std::size_t k = 0; k < d.alternatives.size(); ++k)
        if (d.chosen[k] > 0)
          taken += (taken.empty() ? "" : ", ") + d.alternatives[k] + " in " +
                   std::to_string(d.chosen[k]);
      std::printf("             %s: open in %zu markings; %s (none is best in all of them)\n",
                  d.decision.c_str(), d.markings, taken.c_str());
    }
  }
  if (!p.weights.empty()) {
    std::string text;
    for (const auto& [key, w] : p.weights)
      text += (text.empty() ? "" : " ") + key + "=" + format_double(w);
    if (p.weights_value)
      std::printf("             as weights %s: exact analysis %s (%s)\n", text.c_str(),
                  value_text(*p.weights_value).c_str(),
                  same_value(*p.weights_value, optimum)
                      ? "the optimum"
                      : "NOT the optimum: the weights block an alternative where it is the only "
                        "one enabled");
    else
      std::printf("             as weights %s: no value (%s)\n", text.c_str(),
                  p.weights_error.c_str());
  } else if (!p.weights_error.empty()) {
    std::printf("             not written as weights: %s\n", p.weights_error.c_str());
  }
}

nlohmann::json policy_json(const analysis::PolicySummary& p) {
  nlohmann::json decisions = nlohmann::json::array();
  for (const analysis::DecisionPolicy& d : p.decisions) {
    nlohmann::json chosen = nlohmann::json::object();
    for (std::size_t k = 0; k < d.alternatives.size(); ++k) chosen[d.alternatives[k]] = d.chosen[k];
    decisions.push_back({{"decision", d.decision},
                         {"alternatives", d.alternatives},
                         {"markings", d.markings},
                         {"chosen", chosen},
                         {"always", d.always ? nlohmann::json(d.alternatives[*d.always])
                                             : nlohmann::json(nullptr)}});
  }
  nlohmann::json weights = nlohmann::json::object();
  for (const auto& [key, w] : p.weights) weights[key] = w;
  auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  return {{"value", finite(p.value)},
          {"view", std::string(analysis::to_string(p.view))},
          {"decisions", decisions},
          {"weights", weights},
          {"weights_value", p.weights_value ? finite(*p.weights_value) : nlohmann::json(nullptr)}};
}

// The scenario with the policy's weights: the original's keys, its model files named from where
// the new file is, and `weights:` carrying the decision. It is written beside FILE first and
// analysed there; only a scenario that gives the optimum becomes FILE (a variant that sets the
// same weights would override them).
bool write_optimised_scenario(const std::string& scenario, const std::string& out,
                              const analysis::DecisionResult& r, const std::string& option) {
  YAML::Node root = YAML::LoadFile(scenario);
  const std::filesystem::path from = std::filesystem::absolute(scenario).parent_path();
  const std::filesystem::path to = std::filesystem::absolute(out).parent_path();
  if (root["models"] && root["models"].IsSequence())
    for (std::size_t i = 0; i < root["models"].size(); ++i) {
      const std::filesystem::path file = from / root["models"][i].as<std::string>();
      root["models"][i] = file.lexically_normal().lexically_relative(to).string();
    }
  for (const auto& [key, w] : r.best.weights) root["weights"][key] = w;
  YAML::Emitter e;
  e << root;
  const std::string text = "# " + scenario +
                           " with the weights of the best policy (tasknet optimise)\n" + e.c_str() +
                           "\n";
  const std::string check = out + ".check.yaml";
  analysis::write_file_atomically(check, text);
  double value = 0;
  try {
    value = analysis::exact_objective(analysis::build_scenario(analysis::load_scenario(check)),
                                      r.objective, option);
  } catch (const std::exception& e) {
    std::remove(check.c_str());
    std::fprintf(stderr,
                 "tasknet optimise: --write: the written scenario cannot be analysed (%s); "
                 "nothing written\n",
                 e.what());
    return false;
  }
  std::remove(check.c_str());
  if (!same_value(value, r.best.value)) {
    std::fprintf(stderr,
                 "tasknet optimise: --write: the scenario with the weights gives %s, not the "
                 "optimum %s (a variant of the scenario sets the same weights and overrides "
                 "them?); nothing written\n",
                 value_text(value).c_str(), value_text(r.best.value).c_str());
    return false;
  }
  analysis::write_file_atomically(out, text);
  return true;
}

// --write writes a scenario as its file has it: it needs one, without overrides, and not itself.
void check_write_target(const OptimiseOptions& o) {
  if (o.write.empty()) return;
  const SourceLocation where{"--write", 0};
  if (!analysis::is_scenario_file(o.scenario))
    throw InputError(where, "applies to scenarios; " + o.scenario +
                                " is a net file (write its weights into it)");
  if (!o.sets.empty())
    throw InputError(where,
                     "writes the scenario as its file has it, so the --set overrides would be "
                     "lost; put them in a copy of the scenario and optimise that");
  std::error_code ec;
  if (std::filesystem::equivalent(o.scenario, o.write, ec))
    throw InputError(where, "'" + o.write + "' is the scenario itself; give another file");
}

int run_decisions(const OptimiseOptions& o, const CommandContext& ctx) {
  check_write_target(o);
  analysis::DecisionSearch d;
  d.objective = o.maximise.empty() ? o.minimise : o.maximise;
  d.maximise = !o.maximise.empty();
  d.objective_option = d.maximise ? "--maximise" : "--minimise";
  d.max_states = o.max_states;
  d.export_prism = o.export_prism;
  d.cancel = &ctx.interrupted;
  ProgressLine line(!o.quiet);
  line.update("optimise: exploring and solving the decision process");
  analysis::DecisionResult r;
  try {
    r = analysis::optimise_decisions(o.scenario, o.sets, d);
  } catch (const InputError&) {
    line.finish();
    throw;
  } catch (const std::bad_alloc&) {
    line.finish();
    std::fprintf(stderr,
                 "tasknet optimise: out of memory: the decision process and its solves do not "
                 "fit in this machine's memory (or ulimit -v); try fewer robots\n");
    return exit_status::kIncomplete;
  } catch (const std::exception& e) {
    line.finish();
    std::fprintf(stderr, "tasknet optimise: %s\n", e.what());
    return exit_status::kIncomplete;
  }
  line.finish();
  if (r.cancelled || ctx.interrupted.load()) {
    std::fprintf(stderr, "tasknet: interrupted\n");
    return exit_status::kInterrupted;
  }
  std::string names;
  for (const analysis::DecisionPolicy& p : r.best.decisions) {
    std::string alts;
    for (const std::string& a : p.alternatives) alts += (alts.empty() ? "" : ", ") + a;
    names += (names.empty() ? "" : "; ") + p.decision + " (" + alts + ")";
  }
  std::printf("decisions    %s\n", names.c_str());
  std::printf("objective    %s %s\n", d.maximise ? "maximise" : "minimise", r.objective.c_str());
  const std::string solves = r.iterative ? "Gauss-Seidel solves to a relative change of 1e-12, " +
                                               std::to_string(r.sweeps) + " sweeps"
                                         : std::string("exact solves");
  std::printf(
      "mdp          %zu markings, %zu where a decision is open, %zu choices; policy iteration "
      "(%s; %zu vanishing markings that decide nothing folded in), %d rounds, %.2f s\n",
      r.states, r.decision_markings, r.choices, solves.c_str(), r.folded, r.rounds,
      r.solve_seconds);
  std::printf("best         %s\n", value_text(r.best.value).c_str());
  std::printf("worst        %s\n", value_text(r.worst.value).c_str());
  if (r.as_written)
    std::printf("as written   %s (the plan's own weights)\n", value_text(*r.as_written).c_str());
  else
    std::printf("as written   no value: %s\n", r.as_written_error.c_str());
  print_policy("best policy", r.best, r.best.value);
  print_policy("worst policy", r.worst, r.worst.value);
  if (!o.json.empty()) {
    const nlohmann::json j = {
        {"format", "tasknet-optimise/1"},
        {"scenario", o.scenario},
        {"sets", o.sets},
        {"objective", r.objective},
        {"maximise", d.maximise},
        {"markings", r.states},
        {"decision_markings", r.decision_markings},
        {"best", policy_json(r.best)},
        {"worst", policy_json(r.worst)},
        {"as_written", r.as_written && std::isfinite(*r.as_written) ? nlohmann::json(*r.as_written)
                                                                    : nlohmann::json(nullptr)},
        {"rounds", r.rounds}};
    analysis::write_file_atomically(o.json, j.dump(2) + "\n");
  }
  if (!o.write.empty()) {
    if (r.best.weights.empty() || !r.best.weights_value ||
        !same_value(*r.best.weights_value, r.best.value)) {
      std::fprintf(stderr,
                   "tasknet optimise: --write: the best policy is not a plan of fixed weights "
                   "that reaches the optimum; nothing written\n");
      return exit_status::kIncomplete;
    }
    if (!write_optimised_scenario(o.scenario, o.write, r, d.objective_option))
      return exit_status::kIncomplete;
    std::printf("written      %s\n", o.write.c_str());
  }
  return exit_status::kOk;
}

}  // namespace

void add_optimise_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<OptimiseOptions>();
  CLI::App* sub = app.add_subcommand(
      "optimise",
      "The best and worst policies of a plan's decisions (the Markov decision process of the "
      "net, solved exactly), or with --switch the best and worst weights of a random switch "
      "(docs/optimise.md)");
  sub->alias("optimize");
  sub->add_option("scenario", o->scenario,
                  "Scenario file (tasknet-scenario/1), or a net file with decisions")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--switch", o->alternatives,
                  "Instead of the plan's decisions: two transitions, MODEL.T1,MODEL.T2 (e.g. "
                  "Score_Goal.t3,Score_Goal.t4) whose weights become (s, 1 - s), searched for "
                  "the best fixed weights");
  sub->add_option("--maximise,--maximize", o->maximise,
                  "The objective to maximise: a query or a measure; decisions answer P=? [F psi], "
                  "P=? [phi U psi], T=? [F psi] and R{\"r\"}=? [F psi], --switch any query");
  sub->add_option("--minimise,--minimize", o->minimise,
                  "The objective to minimise (the same forms as --maximise)");
  sub->add_option("--set", o->sets, "KEY=VALUE scenario override (repeatable)");
  sub->add_option("--grid", o->grid, "--switch: shares tried before refining: 0, 1/N, ..., 1")
      ->capture_default_str();
  sub->add_option("--tolerance", o->tolerance,
                  "--switch: the share at an interior optimum, to within")
      ->capture_default_str();
  sub->add_option("--json", o->json, "Write the result (tasknet-optimise/1) to FILE");
  sub->add_option("--write", o->write,
                  "Decisions: write the scenario with the best policy's weights to FILE (when "
                  "the policy is the same alternative everywhere and reaches the optimum)");
  sub->add_option("--export-prism", o->export_prism,
                  "Decisions: also write the decision process as PRISM's explicit MDP to "
                  "BASE.tra, .sta, .lab (.srew for a reward): prism -importmodel "
                  "BASE.tra,sta,lab,srew -mdp");
  sub->add_option("--max-states", o->max_states,
                  "Decisions: stop exploring beyond this many markings (0: no limit)");
  sub->add_flag("-q,--quiet", o->quiet, "No progress line");
  sub->callback([o, &ctx] { ctx.run = [o, &ctx] { return run_optimise(*o, ctx); }; });
}

}  // namespace tasknet::runtime::cli
