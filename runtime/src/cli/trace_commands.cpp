// tasknet trace check: validates traces against the schema (docs/trace-format.md) and replays
// each robot's firings on the scenario's expanded net.
#include <cstdio>

#include "cli/commands.hpp"
#include "cli/console.hpp"
#include "tasknet/analysis/scenario.hpp"
#include "tasknet/runtime/trace.hpp"

namespace tasknet::runtime::cli {
namespace {

struct TraceCheckOptions {
  std::vector<std::string> files;
  std::string scenario;
  std::vector<std::string> sets;
};

int run_trace_check(const TraceCheckOptions& o) {
  const analysis::Scenario scenario = analysis::load_scenario(o.scenario, o.sets);
  const analysis::ScenarioNet net = analysis::build_scenario(scenario);
  bool all_ok = true;
  for (const std::string& file : o.files) {
    const TraceCheckResult r = check_trace(file, scenario, net.expanded);
    for (const std::string& e : r.errors) std::fprintf(stderr, "%s\n", e.c_str());
    if (!r.errors.empty()) {
      all_ok = false;
      std::printf("%s: %zu error(s) in %zu lines\n", file.c_str(), r.errors.size(), r.lines);
      continue;
    }
    // A trace without its 'stop' line is valid as far as it goes, but not a finished run.
    std::printf("%s: %s — %zu events, %zu episodes, %zu firings replayed%s%s\n", file.c_str(),
                r.stopped ? "ok" : "valid but incomplete", r.events, r.episodes, r.fired,
                r.stopped ? "" : "; it has no 'stop' line (the process was killed or still runs)",
                r.truncated
                    ? "; the last line is incomplete (the process was stopped while writing it)"
                    : "");
  }
  return all_ok ? kOk : kBadInput;
}

}  // namespace

void add_trace_commands(CLI::App& app, CommandContext& ctx) {
  CLI::App* trace =
      app.add_subcommand("trace", "Work with the JSON Lines traces of robots and worlds");
  trace->require_subcommand(1);
  auto o = std::make_shared<TraceCheckOptions>();
  CLI::App* check = trace->add_subcommand(
      "check",
      "Validate traces against the schema and replay each robot's firings on the scenario's net");
  check->add_option("files", o->files, "Trace files (JSON Lines)")
      ->required()
      ->check(CLI::ExistingFile);
  check->add_option("--scenario", o->scenario, "The scenario the traces were recorded with")
      ->required();
  check->add_option("--set", o->sets, "The scenario overrides of the run, KEY=VALUE");
  check->callback([o, &ctx] { ctx.run = [o] { return run_trace_check(*o); }; });
}

}  // namespace tasknet::runtime::cli
