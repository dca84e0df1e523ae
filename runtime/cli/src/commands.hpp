#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <functional>

namespace tasknet::comm {
class DdsRuntime;
}

namespace tasknet::runtime::cli {

struct CommandContext {
  const std::atomic<bool>& interrupted;
  comm::DdsRuntime& dds;
  std::function<int()> run;  // set by the selected subcommand's callback
};

void add_net_commands(CLI::App& app, CommandContext& context);
void add_comm_commands(CLI::App& app, CommandContext& context);
void add_trace_commands(CLI::App& app, CommandContext& context);
void add_launch_commands(CLI::App& app, CommandContext& context);
void add_monitor_commands(CLI::App& app, CommandContext& context);
void add_optimise_command(CLI::App& app, CommandContext& context);

}  // namespace tasknet::runtime::cli
