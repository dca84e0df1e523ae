// tasknet launch / experiment / identify / report.
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "console.hpp"
#include "engine_options.hpp"
#include "slurm_options.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/launch/launch.hpp"
#include "tasknet/runs/episodes.hpp"
#include "tasknet/team_options/team_options.hpp"

namespace tasknet::runtime::cli {

namespace {

// The prediction options of launch, experiment and identify: by default the statistical engine
// where the exact analysis would pass its budget.
std::shared_ptr<EngineOptions> add_prediction_options(CLI::App* sub) {
  auto e = std::make_shared<EngineOptions>();
  add_engine_options(sub, *e, "auto", false);
  return e;
}

// --detach and --collect do not go together; a task of a job runs one point at a time.
void check_slurm_flags(const SlurmFlags& f, int jobs) {
  if (f.detach && f.collect)
    throw tasknet::InputError({"--collect", 0},
                              "waits for the job that --detach does not wait for: give one");
  if (f.slurm && jobs != 1)
    throw tasknet::InputError({"--jobs", 0},
                              "with --slurm the cluster runs the points; --jobs is for here");
}

PredictionEngine prediction_engine(const EngineOptions& e) {
  PredictionEngine p;
  p.engine = e.engine;
  p.budget = {e.state_budget, e.time_budget};
  p.simulation = simulation_options(e, 0, nullptr, nullptr);
  return p;
}

std::string fixed_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", v);
  return text;
}

// The verdict on P(end by t): the Kolmogorov–Smirnov distance against its critical value.
void print_timing_verdicts(const nlohmann::json& point) {
  const auto curve = point.value("curve", nlohmann::json::object());
  const auto tests = curve.value("ks_test", nlohmann::json::object());
  for (const auto& [which, t] : tests.items()) {
    std::printf("timing: P(%s by t), %s: largest gap %.3f (Kolmogorov–Smirnov, on the time grid)",
                curve.value("condition", "").c_str(),
                which == "handwritten" ? "predicted" : "identified", t.value("distance", 0.0));
    if (!point.value("complete", false)) {
      std::printf(": no verdict (the run did not finish)\n");
      continue;
    }
    const double error = t.value("prediction_error", 0.0);
    std::printf(
        ", critical %.3f at 99 %% for %llu episodes%s: %s\n", t.value("critical", 0.0),
        static_cast<unsigned long long>(t.value("episodes", 0ull)),
        error > 0 ? (" (with the simulated curve's ±" + fixed_text(error) + ")").c_str() : "",
        t.value("agrees", false) ? "agrees" : "DIFFERS");
  }
}

// The summary line of each measure: measured, its interval, and the verdicts, said only when the
// run finished and has episodes.
void print_launch_summary(const LaunchReport& r, const std::string& out) {
  if (r.point.is_null()) {  // stopped before the team started: nothing was written
    std::fprintf(stderr, "tasknet launch: %s\n", r.message.c_str());
    return;
  }
  const auto& measures = r.point.value("measures", nlohmann::json::object());
  for (const auto& [name, m] : measures.items()) {
    std::printf("%s: measured %.3f (%s/%s), 95 %% interval [%.3f, %.3f]", name.c_str(),
                m.value("proportion", 0.0), m["count"].dump().c_str(), m["n"].dump().c_str(),
                m["interval"][0].get<double>(), m["interval"][1].get<double>());
    auto verdict = [&](const char* what, const std::string& key, const char* inside) {
      if (!m.contains(key)) return;
      std::printf(", %s %.3f", what, m[key].get<double>());
      if (m.contains(key + "_interval"))
        std::printf(" [%.3f, %.3f] by simulation", m[key + "_interval"][0].get<double>(),
                    m[key + "_interval"][1].get<double>());
      if (!r.point.value("complete", false)) {
        std::printf(": no verdict (the run did not finish)");
      } else if (!m.contains(inside)) {
        std::printf(": no verdict (no episodes)");
      } else if (m.contains(key + "_test")) {
        const auto& t = m[key + "_test"];
        std::printf(": %s (%s at 99 %%, p = %.2g)", m[inside].get<bool>() ? "agrees" : "DIFFERS",
                    t.value("method", "").c_str(), t.value("p_value", 0.0));
      } else {
        std::printf(": %s", m[inside].get<bool>() ? "inside" : "OUTSIDE");
      }
    };
    verdict("predicted", "prediction", "inside");
    verdict("identified", "identified_prediction", "identified_inside");
    std::printf("\n");
  }
  print_timing_verdicts(r.point);
  if (const int aborted = r.point.value("episodes_aborted", 0); aborted > 0)
    std::printf("aborted: %d episode%s (%s), counted in no measure\n", aborted,
                aborted == 1 ? "" : "s", aborted_reasons_text(r.point).c_str());
  std::printf("results: %s/results.json\n", out.c_str());
  if (!r.message.empty()) std::fprintf(stderr, "tasknet launch: %s\n", r.message.c_str());
}

// A launch file's options under those given on the command line: a file's value is taken
// wherever the option was not given.
void merge_launch_file(const CLI::App& sub, LaunchOptions& o) {
  const LaunchFile file = read_launch_file(o.scenario);
  const LaunchOptions& f = file.options;
  auto given = [&](const char* option) { return sub.count(option) > 0; };
  o.scenario = f.scenario;
  // Overrides: the file's first, then the command line's (a later one wins).
  std::vector<std::string> sets = f.sets;
  sets.insert(sets.end(), o.sets.begin(), o.sets.end());
  o.sets = sets;
  if (!given("--world")) o.episode.world = f.episode.world;
  if (!given("--field")) o.episode.field = f.episode.field;
  if (!given("--episodes")) o.episode.episodes = f.episode.episodes;
  if (!given("--loss")) o.faults.loss = f.faults.loss;
  if (!given("--delay")) o.faults.delay = f.faults.delay;
  if (!given("--burst")) o.faults.burst = f.faults.burst;
  if (!given("--partition")) o.faults.partitions = f.faults.partitions;
  if (!given("--seed")) o.episode.seed = f.episode.seed;
  if (!given("--until")) o.episode.until = f.episode.until;
  if (!given("--max-time")) o.episode.max_time = f.episode.max_time;
  if (!given("--mode")) o.episode.mode = f.episode.mode;
  if (!given("--transport")) o.dds.transport = f.dds.transport;
  if (!given("--restart")) o.restart = f.restart;
  if (!given("--netns")) o.netns = f.netns;
  if (!given("--monitor")) o.monitor_port = f.monitor_port;
  if (!given("--out")) o.out = f.out;
  if (!given("--log-level")) o.log_level = file.log_level;
}

int print_dry_run(const LaunchOptions& o) {
  const auto processes = dry_run(o);
  std::printf("dry run: %zu processes, nothing started or written%s\n", processes.size(),
              o.netns ? " (under --netns each runs on a network namespace of its own, with a "
                        "discovery server)"
                      : "");
  for (const auto& [name, command] : processes)
    std::printf("%-6s %s\n", name.c_str(), command.c_str());
  return exit_status::kOk;
}

// tasknet launch: one point, its summary line per measure.
void add_launch(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<LaunchOptions>();
  o->observer = std::make_shared<ConsoleObserver>();
  CLI::App* sub = app.add_subcommand("launch",
                                     "Run a team on this machine: tasknet-sim and one "
                                     "tasknet-robot per robot, supervised, with results");
  sub->add_option("scenario", o->scenario,
                  "Scenario file, or a launch file (format tasknet-launch/1: the team's run in "
                  "one file, docs/results-format.md; options given here override it)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--set", o->sets,
                  "Scenario override, KEY=VALUE (also for the analyser's prediction)");
  sub->add_option(
         "--robots",
         [o](const CLI::results_t& r) {
           o->sets.push_back("robots=" + r[0]);
           return true;
         },
         "Number of robots (a template scenario)")
      ->check(CLI::Range(1, 64));
  o->episode.add_to(*sub);
  o->faults.add_to(*sub);
  comm::add_participant_options(sub, o->dds, comm::ParticipantScope::kTeam);
  sub->add_option("--monitor", o->monitor_port,
                  "Watch the team in the browser: a tasknet monitor serves its page on this port "
                  "(http://127.0.0.1:PORT/) while the run lasts, with the predicted-vs-measured "
                  "table as the episodes finish")
      ->check(CLI::Range(1, 65535));
  sub->add_option("--monitor-bind", o->monitor_bind,
                  "Address the monitor serves on (default: this machine only)")
      ->capture_default_str();
  sub->add_option("-o,--out", o->out,
                  "Output directory (traces, logs, config.json, results.json); required unless "
                  "a launch file gives 'out'");
  auto dry = std::make_shared<bool>(false);
  sub->add_flag("--dry-run", *dry,
                "Print every process the launch would start, with its command line, and stop: "
                "nothing is started, predicted or written");
  sub->add_option("--log-level", o->log_level,
                  "The robots' and the world's log level in DIR/logs: trace, debug, info, warn, "
                  "error or off (default: warnings and errors)");
  sub->add_option("--identified", o->identified,
                  "Predict with this scenario too (the scenario.yaml tasknet identify writes), "
                  "with the same "
                  "overrides")
      ->check(CLI::ExistingFile);
  auto no_prediction = std::make_shared<bool>(false);
  sub->add_flag("--no-prediction", *no_prediction,
                "Measure only: skip the analyser's prediction (for a model whose state space "
                "takes too long); the results and the report then have nothing to compare with")
      ->excludes("--identified");
  team_options::add_restart_option(*sub, o->restart);
  auto stall = std::make_shared<double>(0);
  auto* stall_option =
      sub->add_option("--stall-time", *stall,
                      "ODE: end an episode in which nothing changed for this long (default: "
                      "--max-time, so every episode runs to the horizon the prediction uses)")
          ->check(CLI::PositiveNumber);
  sub->add_flag(
      "-q,--quiet,--no-progress", [o](std::int64_t) { o->progress = false; }, "No progress line");
  sub->add_flag("--netns", o->netns,
                "Run every process on a simulated host of its own: a Linux network namespace per "
                "process, joined by a bridge, multicast off, discovery through a Fast DDS "
                "discovery server on a host of its own (needs root; every namespace is removed "
                "at the end)");
  sub->add_flag("--strict", o->strict,
                "Warnings are errors: a lint finding or a predicate the ODE field does not "
                "compute stops the launch before anything starts (exit 1)");
  sub->add_flag("--force", o->force,
                "Run even when the run would mean nothing: the ODE field computes no predicate "
                "the plan or a measure reads (it would keep its initial value), or a robot "
                "waits for a message no robot sends (tasknet lint)");
  const auto engine = add_prediction_options(sub);
  sub->callback([o, sub, stall, stall_option, no_prediction, engine, dry, &ctx] {
    o->predict = !*no_prediction;
    o->prediction = prediction_engine(*engine);
    if (stall_option->count() > 0) o->stall_time = *stall;
    ctx.run = [o, sub, dry, &ctx] {
      if (is_launch_file(o->scenario)) merge_launch_file(*sub, *o);
      if (*dry) return print_dry_run(*o);
      if (o->out.empty())
        throw tasknet::InputError({"--out", 0},
                                  "the output directory is required (or 'out' in a launch file)");
      const LaunchReport r = launch_point(*o, ctx.interrupted);
      print_launch_summary(r, o->out);
      return r.status;
    };
  });
}

// tasknet experiment: a sweep, resumable.
void add_experiment(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<ExperimentOptions>();
  o->observer = std::make_shared<ConsoleObserver>();
  CLI::App* sub = app.add_subcommand(
      "experiment",
      "Run (or resume) a parameter sweep: every point launched, predicted and measured");
  sub->add_option("file", o->file,
                  "Experiment file (format tasknet-experiment/1, docs/results-format.md)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("-o,--out", o->out,
                  "Results directory (default: the file's 'out', or FILE.results beside it)");
  sub->add_option(
         "--identified", o->identified,
         "Predict every point with this scenario too (the scenario.yaml tasknet identify writes)")
      ->check(CLI::ExistingFile);
  sub->add_option("-j,--jobs", o->jobs,
                  "Points run at once, each team on its own DDS domain (a fixed 'domain: D' gives "
                  "the jobs D, D+1, ...); in lockstep mode (the default) the episodes are those "
                  "of one point at a time")
      ->capture_default_str();
  auto episodes = std::make_shared<int>(0);
  auto* episodes_option = sub->add_option(
      "--episodes", *episodes, "Episodes of every point, instead of the file's 'episodes'");
  auto seed = std::make_shared<std::uint64_t>(0);
  auto* seed_option =
      sub->add_option("--seed", *seed, "Seed of every point, instead of the file's 'seed'")
          ->check(tasknet::unsigned_check<CLI::Validator>("a seed"));
  sub->add_option("--set", o->sets,
                  "KEY=VALUE for every point, after the file's 'set' (loss, delay, burst, "
                  "episodes or a scenario override); a key the experiment sweeps is refused");
  sub->add_option("--points", o->points,
                  "Run only these points, by the N of their directories point-N (e.g. 0,2 or "
                  "1-3); the others are not run, and a finished one stays in the results");
  sub->add_flag(
      "-q,--quiet,--no-progress", [o](std::int64_t) { o->progress = false; }, "No progress line");
  const auto engine = add_prediction_options(sub);
  auto slurm = std::make_shared<SlurmFlags>();
  add_slurm_options(sub, *slurm, "point", SlurmUse::kPoints);
  sub->callback([o, engine, episodes, episodes_option, seed, seed_option, slurm, sub, &ctx] {
    o->prediction = prediction_engine(*engine);
    if (episodes_option->count() > 0) o->episodes = *episodes;
    if (seed_option->count() > 0) o->seed = *seed;
    if (slurm->slurm || slurm->collect) o->slurm = slurm->options;
    o->detach = slurm->detach;
    o->collect = slurm->collect;
    o->slurm_task = slurm->task;
    // Each task: this command again, for its point alone, one point at a time, quietly.
    o->task_command = task_command(*sub, {"points", "jobs", "quiet"});
    for (const char* word : {"--slurm-task", "-q", "--points", "{task}"})
      o->task_command.push_back(word);
    ctx.run = [o, slurm, sub, &ctx] {
      refuse_slurm_options_alone(*sub, *slurm);
      check_slurm_flags(*slurm, o->jobs);
      return run_experiment(*o, ctx.interrupted);
    };
  });
}

// tasknet identify: action models from runs on the ODE field.
void add_identify(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<IdentifyOptions>();
  o->observer = std::make_shared<ConsoleObserver>();
  CLI::App* sub = app.add_subcommand(
      "identify",
      "Identify action models from runs on the ODE field (thesis ch. 7), robot by robot: a "
      "one-robot "
      "scenario runs the data collection experiment, a team runs its plan (or give --from "
      "RUN_DIR); "
      "phase-type chains for regular durations; coverage, the channel checked against the "
      "communication model, and fresh runs against hand-written and identified predictions");
  sub->add_option("scenario", o->scenario,
                  "Scenario: one robot with episodes.actions "
                  "(configs/thesis/identification.yaml) or a team "
                  "(configs/thesis/pass.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--set", o->sets, "Scenario override, KEY=VALUE (the task variant, ...)");
  sub->add_option("--field", o->field, "ODE field file (e.g. configs/field/identification.yaml)");
  sub->add_option("--episodes", o->episodes, "Episodes recorded (per --collect-set)")
      ->capture_default_str();
  sub->add_option(
      "--from", o->from,
      "Identify from these finished runs (tasknet launch or experiment directories) instead of "
      "recording new ones");
  sub->add_option(
      "--collect-set", o->collect_sets,
      "A team's recording: one run of the plan per KEY=VALUE (repeatable: e.g. comm.loss=0 "
      "comm.loss=0.5), seeds --seed, --seed+1, ...");
  sub->add_flag(
      "--no-phases", [o](std::int64_t) { o->phases = false; },
      "Exponential stays only (the thesis's §7.2), no phase-type chains");
  sub->add_flag(
      "--no-contests", [o](std::int64_t) { o->contests = false; },
      "Rates never depend on whether another robot runs the same template's action");
  sub->add_flag(
      "--no-fill", [o](std::int64_t) { o->fill = false; },
      "States the runs did not show an action in get no transitions (the thesis's §7.3: too "
      "little data gives deadlocks); by default they do what the most similar seen state did");
  sub->add_flag(
      "--no-companions", [o](std::int64_t) { o->companions = false; },
      "Rates never depend on which action a teammate runs (the kicker dribbling or passing, for "
      "the receiver's catch)");
  auto stages = std::make_shared<int>(0);
  auto* stages_option =
      sub->add_option("--max-stages", *stages,
                      "Stages of a phase-type chain, at most (default: 100 for one robot, 20 for "
                      "a team, whose robots' chains multiply the states)");
  sub->add_option("--joint-min-count", o->joint_min_count,
                  "Changes of several robots at one world update become a joint event of their "
                  "actions when seen at least this often; rarer ones are each robot's own (0: no "
                  "joint events)")
      ->capture_default_str();
  sub->add_option("--compare", o->compare_episodes,
                  "Fresh episodes of the task to compare the predictions with (0: none)")
      ->capture_default_str();
  sub->add_option("--compare-set", o->compare_sets,
                  "Compare this variant too, KEY=VALUE (repeatable: e.g. task=Shoot_First "
                  "task=Shoot_Later); the "
                  "collection is shared");
  sub->add_option("--measure", o->measure, "The measure compared (default: the scenario's first)");
  sub->add_option("--seed", o->seed, "Seed of the field and of the action choices")
      ->check(tasknet::unsigned_check<CLI::Validator>("a seed"))
      ->capture_default_str();
  sub->add_option("--max-time", o->max_time, "Simulated seconds after which an episode ends")
      ->capture_default_str();
  sub->add_option("-o,--out", o->out,
                  "Output directory (collect/, fresh/, identified-models.yaml, scenario.yaml, "
                  "coverage.csv, results.json); a finished collection there is reused")
      ->required();
  sub->add_option("--domain", o->domain, "DDS domain (default: chosen from the process id)")
      ->check(CLI::Range(0, 232));
  sub->add_flag(
      "-q,--quiet,--no-progress", [o](std::int64_t) { o->progress = false; }, "No progress line");
  const auto engine = add_prediction_options(sub);
  auto slurm = std::make_shared<SlurmFlags>();
  add_slurm_options(sub, *slurm, "collection run", SlurmUse::kRuns);
  sub->callback([o, stages, stages_option, engine, slurm, sub, &ctx] {
    if (stages_option->count() > 0) o->max_stages = *stages;
    o->prediction = prediction_engine(*engine);
    if (slurm->slurm) o->slurm = slurm->options;
    o->slurm_task = slurm->task ? std::max(0, slurm->index) : -1;
    // Each task: this command again, for its collection run alone, quietly.
    o->task_command = task_command(*sub, {"quiet"});
    for (const char* word : {"--slurm-task", "-q", "--slurm-index", "{task}"})
      o->task_command.push_back(word);
    ctx.run = [o, slurm, sub, &ctx] {
      refuse_slurm_options_alone(*sub, *slurm);
      return run_identify(*o, ctx.interrupted);
    };
  });
}

// tasknet report: the predicted-vs-measured pages.
void add_report(CLI::App& app, CommandContext& ctx) {
  auto dir = std::make_shared<std::string>();
  auto html = std::make_shared<std::string>();
  auto md = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "report",
      "Write the predicted-vs-measured report (HTML and Markdown) of a results directory");
  sub->add_option("dir", *dir, "Directory with results.json (from launch or experiment)")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("-o,--out,--output", *html, "HTML file (default: DIR/report.html)");
  sub->add_option("--markdown", *md, "Markdown file (default: next to the HTML, .md)");
  sub->callback([dir, html, md, &ctx] {
    ctx.run = [dir, html, md] {
      const std::string h =
          html->empty() ? (std::filesystem::path(*dir) / "report.html").string() : *html;
      const std::string m =
          md->empty() ? std::filesystem::path(h).replace_extension(".md").string() : *md;
      write_report(*dir, h, m);
      std::printf("report: %s\nsummary: %s\n", h.c_str(), m.c_str());
      return kOk;
    };
  });
}

}  // namespace

void add_launch_commands(CLI::App& app, CommandContext& ctx) {
  add_launch(app, ctx);
  add_experiment(app, ctx);
  add_identify(app, ctx);
  add_report(app, ctx);
}

}  // namespace tasknet::runtime::cli
