#include "tasknet/team_options/team_options.hpp"

#include <CLI/CLI.hpp>
#include <cmath>

#include "tasknet/core/text.hpp"

namespace tasknet::team_options {
namespace {

// A command-line check from a parser that throws InputError: its message, as CLI11 reports it
// ("--world: error: 'moon'; expected gspn or ode", exit 2).
template <class Parse>
CLI::Validator check_with(const char* description, Parse parse) {
  return CLI::Validator(
      [parse](std::string& text) -> std::string {
        try {
          parse(text, SourceLocation{"", 0}, "");
          return {};
        } catch (const InputError& e) {
          return "error: " + e.message();
        }
      },
      description, "");
}

// A team process's DDS options; its team defaults to the scenario's name.
void add_process_dds_options(CLI::App& app, comm::ParticipantOptions& dds, bool& team_given) {
  comm::add_participant_options(&app, dds, comm::ParticipantScope::kProcessWithoutTeam);
  app.add_option("--team", dds.team,
                 "Team name; topics are tasknet/<team>/... (default: the scenario's name)")
      ->each([&team_given](const std::string&) { team_given = true; });
}

void add_text(Arguments& argv, const std::string& option, const std::string& value) {
  argv.push_back(option);
  argv.push_back(value);
}

}  // namespace

double Pace::speed() const {
  switch (kind) {
    case Kind::kLockstep:
      return 0;
    case Kind::kRealtime:
      return 1;
    case Kind::kFactor:
      return factor;
  }
  return 0;
}

World parse_world(const std::string& text, const SourceLocation& where, const std::string& prefix) {
  if (text == "gspn") return World::kGspn;
  if (text == "ode") return World::kOde;
  throw InputError(where, prefix + "'" + text + "'; expected gspn or ode");
}

Pace parse_pace(const std::string& text, const SourceLocation& where, const std::string& prefix) {
  if (text == "lockstep") return {};
  if (text == "realtime") return {Pace::Kind::kRealtime, 1};
  if (text.rfind("factor:", 0) == 0) {
    const std::optional<double> k = parse_double(text.substr(7));
    if (k && *k > 0 && std::isfinite(*k)) return {Pace::Kind::kFactor, *k};
    throw InputError(where, prefix + "'" + text + "'; the factor must be a positive number");
  }
  throw InputError(where, prefix + "'" + text + "'; expected lockstep, realtime or factor:K");
}

RestartPolicy parse_restart(const std::string& text, const SourceLocation& where,
                            const std::string& prefix) {
  if (text == "none") return RestartPolicy::kNone;
  if (text == "restart") return RestartPolicy::kRestart;
  throw InputError(where, prefix + "'" + text + "'; expected none or restart");
}

std::string name(World world) {
  return world == World::kOde ? "ode" : "gspn";
}

std::string name(const Pace& pace) {
  switch (pace.kind) {
    case Pace::Kind::kLockstep:
      return "lockstep";
    case Pace::Kind::kRealtime:
      return "realtime";
    case Pace::Kind::kFactor:
      return "factor:" + format_double(pace.factor);
  }
  return "lockstep";
}

std::string name(RestartPolicy policy) {
  return policy == RestartPolicy::kRestart ? "restart" : "none";
}

void add_world_option(CLI::App& app, World& world, const std::string& help) {
  app.add_option_function<std::string>(
         "--world",
         [&world](const std::string& text) {
           world = parse_world(text, {"--world", 0});
         },
         help)
      ->check(check_with("WORLD", parse_world))
      ->default_str(name(world));
}

void add_restart_option(CLI::App& app, RestartPolicy& policy) {
  app.add_option_function<std::string>(
         "--restart",
         [&policy](const std::string& text) {
           policy = parse_restart(text, {"--restart", 0});
         },
         "What to do with a robot that dies: none (the run stops) or restart (its episode is "
         "aborted, counted apart, and the run goes on once it is back, within 30 s)")
      ->check(check_with("POLICY", parse_restart))
      ->default_str(name(policy));
}

void add_set_option(CLI::App& app, std::vector<std::string>& sets, const std::string& help) {
  app.add_option("--set", sets, help);
}

void LogOptions::add_to(CLI::App& app) {
  app.add_flag("-q,--quiet", quiet, "Only warnings and errors on stderr");
  app.add_option("--log-level", level,
                 "What goes to stderr: trace, debug, info (the default), warn, error or off "
                 "(--quiet: warn)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->excludes("--quiet");
}

void LogOptions::write(Arguments& argv) const {
  if (!level.empty())
    add_text(argv, "--log-level", level);
  else if (quiet)
    argv.push_back("--quiet");
}

std::string LogOptions::effective_level() const {
  return !level.empty() ? level : quiet ? "warn" : "info";
}

void EpisodeOptions::add_to(CLI::App& app) {
  add_world_option(app, world,
                   "gspn (the scenario's environment and action models) or ode (the soccer field)");
  app.add_option("--field", field, "ODE: field file (docs/world.md; default: the built-in field)");
  app.add_option("--episodes", episodes, "Number of episodes")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app.add_option("--seed", seed,
                 "Seed of the world's random choices (and, in a launch, the robots')")
      ->check(unsigned_check<CLI::Validator>("a seed"))
      ->capture_default_str();
  app.add_option_function<std::string>(
         "--mode",
         [this](const std::string& text) {
           mode = parse_pace(text, {"--mode", 0});
         },
         "lockstep (as fast as the robots settle), realtime, or factor:K (K× real time)")
      ->check(check_with("PACE", parse_pace))
      ->default_str(name(mode));
  app.add_option("--max-time", max_time, "Simulated seconds after which an episode ends")
      ->capture_default_str()
      ->check(seconds_check<CLI::Validator>(1e9));
  app.add_option("--until,--end", until,
                 "A measure name or condition that ends an episode when it holds (overrides the "
                 "scenario's episodes.end)");
  app.add_option("--liveness-bound", liveness_ms,
                 "Milliseconds of silence after which the world declares a robot lost; a robot "
                 "frozen for less (a stalled computer) rejoins")
      ->capture_default_str()
      ->check(CLI::Range(100, 600000));
}

void EpisodeOptions::write(Arguments& argv) const {
  add_text(argv, "--world", name(world));
  if (!field.empty()) add_text(argv, "--field", field);
  add_text(argv, "--episodes", std::to_string(episodes));
  add_text(argv, "--seed", std::to_string(seed));
  add_text(argv, "--mode", name(mode));
  add_text(argv, "--max-time", format_double(max_time));
  if (!until.empty()) add_text(argv, "--until", until);
  add_text(argv, "--liveness-bound", std::to_string(liveness_ms));
}

void LinkFaultOptions::add_to(CLI::App& app, Scope scope) {
  app.add_option(
      "--loss", loss,
      "Message loss probability on every link (replaces the scenario's comm.loss and bursts; "
      "the delay stays the scenario's unless --delay is given)");
  app.add_option("--delay", delay,
                 "Delay law on every link: none, fixed:D, exponential:MEAN or uniform:MIN:MAX "
                 "(simulated s)");
  if (scope == Scope::kLossAndDelay) return;
  app.add_option("--burst", burst,
                 "Bursty loss on every link, MEAN_LOSS:MEAN_BURST_LENGTH (messages), e.g. 0.3:3: "
                 "a Gilbert chain per link and message kind that loses every message in its bad "
                 "state and starts every episode in its stationary law (the same as --set "
                 "comm.burst=...; leave --loss out)");
  app.add_option("--partition", partitions,
                 "Cut the link between two robots both ways in every episode, "
                 "ROBOT-ROBOT@START:DURATION (simulated s), e.g. R1-R2@5:10, or "
                 "ROBOT-ROBOT@EARLIEST..LATEST:DURATION, a start drawn in every episode; "
                 "repeatable");
}

void LinkFaultOptions::check() const {
  if (!burst.empty() && loss)
    throw InputError({"--burst", 0}, "gives the mean loss itself; leave --loss out");
}

void LinkFaultOptions::write(Arguments& argv) const {
  if (loss) add_text(argv, "--loss", format_double(*loss));
  if (!delay.empty()) add_text(argv, "--delay", delay);
  if (!burst.empty()) add_text(argv, "--burst", burst);
  for (const std::string& p : partitions) add_text(argv, "--partition", p);
}

void OlderDelayOptions::add_to(CLI::App& app) {
  app.add_option("--delay-law", law, "Older spelling: none, fixed, exponential or uniform")
      ->each([this](const std::string&) { law_given = true; });
  app.add_option("--delay-rate", rate, "Older spelling, exponential: the rate μ (1/s)");
  app.add_option("--delay-max", delay_max, "Older spelling, uniform: the maximum (simulated s)");
  auto* delay = app.get_option("--delay");
  delay->description(delay->get_description() +
                     "; a plain number goes with --delay-law (fixed: the delay; uniform: the "
                     "minimum)");
}

comm::LinkFaults OlderDelayOptions::link_faults(double loss, const LinkFaultOptions& faults) const {
  return comm::make_link_faults(loss, faults.delay, law, rate, delay_max);
}

void RobotRunOptions::add_to(CLI::App& app) {
  app.add_option("--scenario", scenario, "Scenario file (format tasknet-scenario/1)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--robot", robot, "This robot's tag (one of the scenario's robots, e.g. R2)")
      ->required();
  add_set_option(app, sets, "Override a scenario value, KEY=VALUE (as for tasknet analyse)");
  app.add_option("--seed", seed,
                 "Seed of the executor's weighted choices, perception filters and fault injector")
      ->check(unsigned_check<CLI::Validator>("a seed"))
      ->capture_default_str();
  app.add_option("--trace", trace, "Write the JSON Lines trace here (docs/trace-format.md)");
  add_process_dds_options(app, dds, team_given);
  faults.add_to(app);
  app.add_option("--liveness-bound", liveness_ms,
                 "Milliseconds without a heartbeat over the link after which another robot is "
                 "reported unreachable (its <robot>Lost<peer> predicate becomes true)")
      ->capture_default_str()
      ->check(CLI::Range(100, 600000));
  app.add_option("--partition-seed", partition_seed,
                 "Seed of the partitions' random starts (default: --seed); every robot of a team "
                 "needs the same, so that both ends of a link are cut at once");
  app.add_flag("--collect", collect,
               "Data collection experiment (§7.1): instead of the plan, run the scenario's "
               "episodes.actions one at a time, chosen at random among those whose "
               "running-conditions hold, and trace every change");
  log.add_to(app);
}

void RobotRunOptions::write(Arguments& argv) const {
  add_text(argv, "--scenario", scenario);
  add_text(argv, "--robot", robot);
  // The robot and its domain first: `pkill -f "robot R1 --domain 7 "` finds one robot of a team.
  comm::write_participant_options(dds, argv, team_given);
  add_text(argv, "--seed", std::to_string(seed));
  if (!trace.empty()) add_text(argv, "--trace", trace);
  for (const std::string& s : sets) add_text(argv, "--set", s);
  faults.write(argv);
  add_text(argv, "--liveness-bound", std::to_string(liveness_ms));
  if (partition_seed) add_text(argv, "--partition-seed", std::to_string(*partition_seed));
  if (collect) argv.push_back("--collect");
  log.write(argv);
}

void WorldRunOptions::add_to(CLI::App& app) {
  app.add_option("--scenario", scenario, "Scenario file (format tasknet-scenario/1)")
      ->required()
      ->check(CLI::ExistingFile);
  add_set_option(app, sets, "Override a scenario value, KEY=VALUE (as for tasknet analyse)");
  episode.add_to(app);
  app.add_option("--trace", trace, "Write the world's JSON Lines trace here");
  add_process_dds_options(app, dds, team_given);
  app.add_option("--rejoin-timeout", rejoin_timeout,
                 "Seconds a lost robot has to come back (restarted or unfrozen): its episode is "
                 "aborted and the run goes on; 0 ends the run when a robot is lost")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--stall-time", stall_time,
                 "ODE: simulated seconds without any change that end an episode")
      ->capture_default_str()
      ->check(seconds_check<CLI::Validator>(1e6));
  log.add_to(app);
}

void WorldRunOptions::write(Arguments& argv) const {
  add_text(argv, "--scenario", scenario);
  for (const std::string& s : sets) add_text(argv, "--set", s);
  episode.write(argv);
  if (!trace.empty()) add_text(argv, "--trace", trace);
  comm::write_participant_options(dds, argv, team_given);
  if (rejoin_timeout > 0) add_text(argv, "--rejoin-timeout", format_double(rejoin_timeout));
  add_text(argv, "--stall-time", format_double(stall_time));
  log.write(argv);
}

}  // namespace tasknet::team_options
