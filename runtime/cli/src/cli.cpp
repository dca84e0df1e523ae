#include "tasknet/cli/cli.hpp"

#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "console.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/program.hpp"

namespace tasknet::runtime {

int run_tasknet(int argc, char** argv, const std::atomic<bool>& interrupted,
                comm::DdsRuntime& dds) {
  CLI::App app{"TaskNet: multi-robot task plans as Petri nets — analyse them, run them, compare.",
               "tasknet"};
  app.set_version_flag("--version", std::string("tasknet ") + TASKNET_VERSION);
  app.require_subcommand(1);
  cli::CommandContext context{interrupted, dds, {}};
  cli::add_net_commands(app, context);
  cli::add_comm_commands(app, context);
  cli::add_trace_commands(app, context);
  cli::add_launch_commands(app, context);
  cli::add_monitor_commands(app, context);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? cli::kOk : cli::kBadUsage;
  }
  return run_program(
      "tasknet", [&] { return context.run ? context.run() : cli::kBadUsage; }, cli::kIncomplete);
}

}  // namespace tasknet::runtime
