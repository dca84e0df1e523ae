// tasknet monitor: the live view of a running team, or the replay of a finished run, in the
// browser (docs/monitor.md).
#include "commands.hpp"
#include "console.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/monitor/monitor.hpp"

namespace tasknet::runtime::cli {

void add_monitor_commands(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<MonitorOptions>();
  o->observer = std::make_shared<ConsoleObserver>();
  CLI::App* monitor = app.add_subcommand(
      "monitor",
      "Watch a running team in the browser (--domain D), or replay a finished run (RUN_DIR): the "
      "expanded net with every robot's marking, running actions, predicates, messages and their "
      "fate, episodes; read-only");
  monitor->add_option("run_dir", o->run_dir,
                      "A finished run (a tasknet launch directory, or one point-* of an "
                      "experiment) to replay step by step; without it, the team on --domain");
  auto* run = monitor->add_option(
      "--run", o->run_dir,
      "Live, with the launch directory of the team (tasknet launch --monitor passes it): its "
      "scenario, and the predicted-vs-measured table as the episodes finish");
  comm::add_participant_options(monitor, o->dds);
  auto* team = monitor->get_option("--team");
  team->description(
          "The team's id (the topics' tasknet/<team>/…); default: the one team discovery finds "
          "on the domain")
      ->default_str("");
  monitor->get_option("--security")
      ->description(
          "Directory made by scripts/make-certs with a watcher identity 'monitor' (--watcher "
          "monitor): needed to watch a team that uses DDS Security");
  monitor->add_option("--port", o->port, "TCP port of the page (0: any free port, printed)")
      ->capture_default_str();
  monitor
      ->add_option("--bind", o->bind,
                   "Address to serve on (default: this machine only; 0.0.0.0 serves every "
                   "interface)")
      ->capture_default_str();
  monitor->add_option("--wait", o->wait, "Live: seconds to wait for the team before giving up")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            // NaN passes CLI::Range (no comparison holds): parse and compare here.
            const auto v = tasknet::parse_double(text);
            if (v && *v >= 0 && *v <= 86400) return {};
            return "must be seconds in [0, 86400], not '" + text + "'";
          },
          "", ""));
  monitor->add_flag("--once", o->once,
                    "Live: stop once every process of the team has stopped (default: serve until "
                    "Ctrl-C)");
  monitor->add_option("--ready-file", o->ready_file,
                      "Write the page's address to this file once it is served (for scripts)");
  monitor->callback([o, run, team, &ctx] {
    o->live = o->run_dir.empty() || run->count() > 0;
    o->team_given = team->count() > 0;
    ctx.run = [o, &ctx] { return run_monitor(*o, ctx.interrupted, ctx.dds); };
  });
}

}  // namespace tasknet::runtime::cli
