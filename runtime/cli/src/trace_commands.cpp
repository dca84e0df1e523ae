// tasknet trace check: validates traces against the schema (docs/trace-format.md) and replays
// each robot's firings on the scenario's expanded net.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "console.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/executor/trace.hpp"
#include "tasknet/framework/scenario.hpp"
#include "tasknet/runs/team_record.hpp"

namespace tasknet::runtime::cli {
namespace {

struct TraceCheckOptions {
  std::vector<std::string> files;
  std::string scenario;
  std::vector<std::string> sets;
};

// Traces checked against one scenario with one set of overrides.
struct TraceGroup {
  std::string scenario;
  std::vector<std::string> sets, files;
  std::vector<std::string> missing;    // a run directory's traces that should be there and are not
  std::vector<std::string> strangers;  // traces in it of no writer its config.json names
};

// Whether a trace file of a run is one of its writers' (a robot, its restarts, the world).
bool written_by_the_run(const std::filesystem::path& file,
                        const std::vector<std::filesystem::path>& expected) {
  const std::string stem = file.stem().string();
  for (const auto& e : expected) {
    const std::string writer = e.stem().string();
    if (stem == writer || stem.rfind(writer + ".restart-", 0) == 0) return true;
  }
  return false;
}

// The files as given (with --scenario and --set), and each run directory's traces with the
// scenario and overrides its config.json records (unless --scenario is given).
std::vector<TraceGroup> trace_groups(const TraceCheckOptions& o) {
  namespace fs = std::filesystem;
  std::vector<TraceGroup> groups;
  TraceGroup files{o.scenario, o.sets, {}};
  for (const std::string& given : o.files) {
    if (!fs::is_directory(given)) {
      files.files.push_back(given);
      continue;
    }
    for (const RunDirectory& run : run_directories({given}, "files")) {
      TraceGroup g{o.scenario, o.sets, {}};
      if (o.scenario.empty()) {
        g.scenario = run.config.value("scenario", "");
        g.sets = run.config.value("sets", std::vector<std::string>{});
      }
      const std::vector<fs::path> expected = expected_traces(run);
      for (const auto& entry : fs::directory_iterator(run.dir / "traces")) {
        if (entry.path().extension() != ".jsonl") continue;
        (written_by_the_run(entry.path(), expected) ? g.files : g.strangers)
            .push_back(entry.path().string());
      }
      std::sort(g.strangers.begin(), g.strangers.end());
      std::sort(g.files.begin(), g.files.end());
      // Every robot the run started, and the world, wrote a trace: one missing is no "ok" run.
      for (const fs::path& trace : expected)
        if (!fs::exists(trace)) g.missing.push_back(trace.string());
      groups.push_back(std::move(g));
    }
  }
  if (!files.files.empty()) {
    if (files.scenario.empty())
      throw tasknet::InputError({"--scenario", 0},
                                "needed for trace files (a run directory names its own)");
    groups.insert(groups.begin(), std::move(files));
  }
  return groups;
}

bool check_group(const TraceGroup& group) {
  const analysis::Scenario scenario = analysis::load_scenario(group.scenario, group.sets);
  const analysis::ScenarioNet net = analysis::build_scenario(scenario);
  bool all_ok = true;
  for (const std::string& file : group.missing) {
    std::fprintf(stderr,
                 "%s: error: missing: the run's config.json names its writer, and its "
                 "trace is not there\n",
                 file.c_str());
    std::printf("%s: missing\n", file.c_str());
    all_ok = false;
  }
  for (const std::string& file : group.strangers) {
    std::fprintf(stderr,
                 "%s: error: not a trace of this run: its config.json names no such robot\n",
                 file.c_str());
    std::printf("%s: not of this run\n", file.c_str());
    all_ok = false;
  }
  for (const std::string& file : group.files) {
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
  return all_ok;
}

int run_trace_check(const TraceCheckOptions& o) {
  bool all_ok = true;
  for (const TraceGroup& group : trace_groups(o)) all_ok = check_group(group) && all_ok;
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
  check
      ->add_option("files", o->files,
                   "Trace files (JSON Lines), or run directories (tasknet launch or experiment: "
                   "their traces, with the scenario and overrides the run recorded)")
      ->required()
      ->check(CLI::ExistingPath);
  check->add_option("--scenario", o->scenario,
                    "The scenario the traces were recorded with (needed for trace files)");
  check->add_option("--set", o->sets, "The scenario overrides of the run, KEY=VALUE");
  check->callback([o, &ctx] { ctx.run = [o] { return run_trace_check(*o); }; });
}

}  // namespace tasknet::runtime::cli
