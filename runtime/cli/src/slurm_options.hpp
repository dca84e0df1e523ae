#pragma once
// The options that hand a command's independent work to Slurm (docs/cluster.md), and the command
// line each task runs: the one given, without them.
#include <CLI/CLI.hpp>
#include <set>
#include <string>
#include <vector>

#include "tasknet/cluster/slurm.hpp"

namespace tasknet::runtime::cli {

struct SlurmFlags {
  bool slurm = false;
  cluster::SlurmOptions options;
  bool detach = false;
  bool collect = false;
  bool task = false;  // hidden --slurm-task: this process is one task of a job
};

void add_slurm_options(CLI::App* sub, SlurmFlags& flags, const std::string& unit);

// argv of this program running `sub` again as given, without the Slurm options and without the
// options named in `skip` (long names, without dashes).
std::vector<std::string> task_command(const CLI::App& sub, const std::set<std::string>& skip);

}  // namespace tasknet::runtime::cli
