#include "slurm_options.hpp"

#include <filesystem>

#include "tasknet/core/diagnostic.hpp"

namespace tasknet::runtime::cli {

namespace {
// Not passed on to a task: the submitter's options (the task gets its own --slurm-task, and
// --points, --slurm-index or --slurm-round as its command says).
const std::set<std::string> kSlurmOptions = {
    "slurm",      "partition",  "time-limit", "slurm-opt",   "detach",      "collect",
    "slurm-task", "probe-wait", "slurm-dir",  "slurm-tasks", "slurm-round", "slurm-index"};
}  // namespace

void add_slurm_options(CLI::App* sub, SlurmFlags& f, const std::string& unit, SlurmUse use) {
  const std::string group = "Slurm (docs/cluster.md)";
  sub->add_flag("--slurm", f.slurm,
                use == SlurmUse::kPieces
                    ? "Draw the paths on a Slurm cluster: each " + unit +
                          " one job array of --slurm-tasks tasks, merged here into the estimate "
                          "drawn here; --slurm-dir must be on a file system the nodes share"
                    : "Run every " + unit +
                          " as one task of a Slurm job array (sbatch) and merge the results; the "
                          "output directory must be on a file system the nodes share")
      ->group(group);
  sub->add_option("--partition", f.options.partition, "Slurm partition (default: the cluster's)")
      ->group(group);
  sub->add_option("--time-limit", f.options.time_limit,
                  "Time limit of each task, as sbatch --time takes it (e.g. 30 or 1:00:00)")
      ->group(group);
  sub->add_option("--slurm-opt", f.options.extra,
                  "A further sbatch option for every task, e.g. --slurm-opt=--mem=2G (repeatable)")
      ->expected(1)
      ->group(group);
  if (use == SlurmUse::kPoints) {
    sub->add_flag("--detach", f.detach,
                  "Return once the job is submitted; --collect later waits for it and merges")
        ->group(group);
    sub->add_flag("--collect", f.collect,
                  "Wait for the job submitted before on this output directory and merge its "
                  "results")
        ->group(group);
  }
  if (use == SlurmUse::kPieces) {
    sub->add_option("--slurm-dir", f.dir,
                    "Directory for the job arrays' pieces, answers and logs, on a file system the "
                    "nodes share (a directory of its own per run inside; removed when the run "
                    "succeeds)")
        ->capture_default_str()
        ->group(group);
    sub->add_option("--slurm-tasks", f.tasks, "Tasks of each job array")
        ->check(CLI::Range(1, 10000))
        ->capture_default_str()
        ->group(group);
    sub->add_option("--slurm-round", f.round)->group("");  // set in the batch script only
  }
  if (use != SlurmUse::kPoints) sub->add_option("--slurm-index", f.index)->group("");
  sub->add_option_function<int>(
         "--probe-wait", [&f](int s) { f.options.probe_wait = std::chrono::seconds(s); },
         "Seconds the write probe job may wait in the queue before submitting is given up "
         "(default 600)")
      ->check(CLI::Range(1, 86400))
      ->group(group);
  sub->add_flag("--slurm-task", f.task)->group("");  // set in the batch script only
}

void refuse_slurm_options_alone(const CLI::App& sub, const SlurmFlags& f) {
  if (f.slurm || f.collect || f.task) return;
  for (const char* name : {"--partition", "--time-limit", "--slurm-opt", "--probe-wait", "--detach",
                           "--slurm-dir", "--slurm-tasks"}) {
    const CLI::Option* opt = sub.get_option_no_throw(name);
    if (opt && opt->count() > 0)
      throw tasknet::InputError({name, 0}, std::string("goes with --slurm, which is not given"));
  }
}

std::vector<std::string> task_command(const CLI::App& sub, const std::set<std::string>& skip) {
  std::vector<std::string> argv = {std::filesystem::read_symlink("/proc/self/exe").string(),
                                   sub.get_name()};
  for (const CLI::Option* opt : sub.get_options()) {
    if (opt->count() == 0) continue;
    const std::string long_name = opt->get_lnames().empty() ? "" : opt->get_lnames()[0];
    if (kSlurmOptions.count(long_name) || skip.count(long_name)) continue;
    if (opt->get_positional() && !opt->nonpositional()) {
      for (const std::string& value : opt->results()) argv.push_back(value);
      continue;
    }
    const std::string name = long_name.empty() ? "-" + opt->get_snames().at(0) : "--" + long_name;
    if (opt->get_type_size() == 0) {
      for (std::size_t i = 0; i < opt->count(); ++i) argv.push_back(name);
      continue;
    }
    for (const std::string& value : opt->results()) {
      if (long_name.empty()) {  // -x VALUE: a short option takes no '='
        argv.push_back(name);
        argv.push_back(value);
      } else {
        argv.push_back(name + "=" + value);
      }
    }
  }
  return argv;
}

}  // namespace tasknet::runtime::cli
