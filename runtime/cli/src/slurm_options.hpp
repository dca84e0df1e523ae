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
  // The statistical engine's pieces (analyse): where the rounds go, how many tasks each, and,
  // in a task, its round and index (hidden).
  std::string dir = "tasknet-slurm";
  int tasks = 8;
  std::string round;
  int index = -1;
  std::vector<std::string> command;  // what each task runs ({round}, {task})
};

// What a command hands to Slurm: an experiment's points (with --detach and --collect), identify's
// collection runs (a task of each), or the statistical engine's rounds of pieces (--slurm-dir,
// --slurm-tasks).
enum class SlurmUse { kPoints, kRuns, kPieces };

// `unit` names what a task runs.
void add_slurm_options(CLI::App* sub, SlurmFlags& flags, const std::string& unit, SlurmUse use);

// Throws InputError naming a Slurm option given without --slurm (or --collect), which would
// otherwise be ignored.
void refuse_slurm_options_alone(const CLI::App& sub, const SlurmFlags& flags);

// argv of this program running `sub` again as given, without the Slurm options and without the
// options named in `skip` (long names, without dashes).
std::vector<std::string> task_command(const CLI::App& sub, const std::set<std::string>& skip);

}  // namespace tasknet::runtime::cli
