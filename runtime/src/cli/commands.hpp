#pragma once

#include <CLI/CLI.hpp>

#include <atomic>
#include <functional>

namespace tasknet::runtime::cli {

struct CommandContext {
  const std::atomic<bool>& interrupted;
  std::function<int()> run;  // set by the selected subcommand's callback
};

void add_net_commands(CLI::App& app, CommandContext& context);

}  // namespace tasknet::runtime::cli
