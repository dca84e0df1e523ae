#pragma once
// Launching a team on this machine (tasknet launch) and sweeping parameters (tasknet experiment):
// one tasknet-sim and one tasknet-robot per robot as child processes, supervised and always
// stopped; the analyser run on the same parameters; results.json (docs/results-format.md) with
// per point the prediction and the measurement of every named measure.

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "tasknet/cluster/slurm.hpp"
#include "tasknet/comm/participant_options.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/observer.hpp"
#include "tasknet/runs/statistics.hpp"
#include "tasknet/statistical/exact_attempt.hpp"
#include "tasknet/statistical/simulate.hpp"
#include "tasknet/team_options/team_options.hpp"

namespace tasknet::runtime {

// Which engine predicts a launch (docs/statistical.md): exact, simulate, or auto — the exact
// analysis within its budget of markings and seconds, the statistical engine beyond it.
struct PredictionEngine {
  std::string engine = "auto";
  analysis::AutoBudget budget;
  analysis::SimulationOptions simulation;  // its seed is the launch's
};

struct LaunchOptions {
  LaunchOptions() {
    episode.episodes = 20;
    dds.domain = -1;
    dds.team.clear();
  }
  std::string scenario;
  std::vector<std::string> sets;  // scenario overrides, KEY=VALUE
  // The world, the episodes and their seed (the robots' seeds derive from it), as tasknet-sim
  // reads them.
  team_options::EpisodeOptions episode;
  // The faults on the robots' links: --loss and --burst become the model's comm.loss and
  // comm.burst, --delay its delay law; the robots inject the same.
  team_options::LinkFaultOptions faults;
  std::string out;  // output directory
  // The DDS options of every process: domain −1 is chosen from the process id, an empty team id
  // is the scenario's name and a random suffix; transport, security, discovery servers.
  comm::ParticipantOptions dds;
  bool netns = false;  // every process on a simulated host: a network namespace of its own
  // ODE: an episode in which nothing changed for this long ends as "stalled". Unset: max_time for
  // runs of a plan (so every episode is judged by the model's own horizon), the world's 20 s for
  // the data collection experiment.
  std::optional<double> stall_time;
  team_options::RestartPolicy restart = team_options::RestartPolicy::kNone;
  bool progress = true;
  bool collect = false;    // robots run the data collection experiment (§7.1), no prediction
  bool force = false;      // run although the field cannot compute a predicate the plan reads
  bool strict = false;     // warnings (lint findings, predicates the field lacks) are errors
  std::string identified;  // a second model to predict with (tasknet identify's scenario.yaml)
  bool predict = true;     // false: measure only (a model whose prediction takes too long)
  PredictionEngine prediction;
  int monitor_port = -1;  // ≥ 1: a tasknet monitor of the team serves its page on this port
  std::string monitor_bind = "127.0.0.1";
  // The robots' and the world's log level (trace, debug, info, warn, error, off) in DIR/logs;
  // empty: warnings and errors only.
  std::string log_level;
  // Where the progress, the messages and the warnings go (by default nowhere); shared by the
  // points of an experiment, which may run at once.
  std::shared_ptr<RunObserver> observer = std::make_shared<RunObserver>();
};

// A team launch file (format tasknet-launch/1): the options of a launch in one YAML file.
struct LaunchFile {
  std::string file;
  LaunchOptions options;
  std::set<std::string> given;  // the keys the file sets
  std::string log_level;        // empty: the programs' default
  std::vector<std::pair<std::string, tasknet::SourceLocation>> robots;      // named robots
  std::vector<std::pair<std::string, tasknet::SourceLocation>> robot_sets;  // their overrides
  std::vector<tasknet::SourceLocation> partition_lines;
  std::map<std::string, tasknet::SourceLocation> lines;  // where each key ("faults.delay") is
};
bool is_launch_file(const std::string& path);
// Throws tasknet::InputError naming the file and line.
LaunchFile read_launch_file(const std::string& path);

// The processes a launch would start, one line each (name, then its command line quoted for a
// shell), without starting or writing anything.
std::vector<std::pair<std::string, std::string>> dry_run(const LaunchOptions& options);

struct LaunchReport {
  int status = 0;        // 0 done, 1 bad input, 4 a run-time failure, 130 interrupted
  nlohmann::json point;  // the point's entry of results.json
  std::string message;
};

// Runs one point: writes DIR/config.json, DIR/traces/*.jsonl, DIR/logs/*.log, DIR/episodes.csv and
// DIR/results.json. Throws tasknet::InputError on bad input before anything starts.
LaunchReport launch_point(const LaunchOptions& options, const std::atomic<bool>& interrupted);

// The checks a launch makes of its options and scenario before anything runs (no prediction, no
// process): an InputError naming the option or the file's line.
void check_launch(const LaunchOptions& options);

// Everything a launch's results depend on (the scenario's and model files' content included): a
// finished point is reused only when this is unchanged.
nlohmann::json launch_identity(const LaunchOptions& options);

// The analyser's predictions for the options' scenario and parameters: per measure its value
// (probability measures: steady state, which is the absorption probability for absorbing
// chains) and, for `until`, the transient curve P(condition by t) on `times`. A set `cancel`
// stops the analysis, and predict throws PredictionInterrupted.
struct PredictionInterrupted : std::runtime_error {
  PredictionInterrupted() : std::runtime_error("the prediction was interrupted") {}
};
nlohmann::json predict(const LaunchOptions& options, const std::vector<double>& times,
                       const std::atomic<bool>* cancel = nullptr);

struct ExperimentOptions {
  std::string file;
  std::string out;         // overrides the file's `out`
  std::string identified;  // overrides the file's `identified`
  bool progress = true;
  int jobs = 1;                 // points run at once, each team on its own DDS domain
  PredictionEngine prediction;  // every point's
  // Overrides of the file's 'episodes', 'seed' and 'set' (after the file's own sets).
  std::optional<int> episodes;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;
  // The points to run, by the number N of their directory point-N (e.g. "0,2" or "1-3"); the
  // others are left as they are (a finished one stays in the results). Empty: every point.
  std::string points;
  std::shared_ptr<RunObserver> observer = std::make_shared<RunObserver>();  // also the points'
  // --slurm: every point one task of a Slurm job array (docs/cluster.md); unset: run here.
  std::optional<cluster::SlurmOptions> slurm;
  bool detach = false;   // return once the job is submitted
  bool collect = false;  // wait for the job submitted before, then merge its points
  // What each task runs: this command again, with "{task}" for its point (the CLI writes it).
  std::vector<std::string> task_command;
  bool slurm_task = false;  // this process is one such task: its --points only, no merge
};
// Runs (or resumes) the sweep of an experiment file (docs/results-format.md).
int run_experiment(const ExperimentOptions& options, const std::atomic<bool>& interrupted);

struct IdentifyOptions {
  std::string scenario;
  std::vector<std::string> sets;
  std::string field;                      // ODE field file
  int episodes = 200;                     // data collection episodes (per collection setting)
  std::vector<std::string> from;          // identify from these finished runs instead of collecting
  std::vector<std::string> collect_sets;  // a team's collection: one run of the plan per KEY=VALUE
  bool phases = true;                     // phase-type chains for regular stays
  bool contests = true;                   // rates that depend on a rival running the same action
  bool companions = true;                 // rates that depend on a teammate's action (the kicker's)
  bool fill = true;  // unseen states do what the most similar seen one did (false: nothing)
  std::optional<int>
      max_stages;  // stages of a chain, at most (default: 100 for one robot, 20 for a team)
  int joint_min_count = 2;   // a joint event seen fewer times is each robot's own (0: none)
  int compare_episodes = 0;  // fresh runs of the task to compare with (0: none)
  std::vector<std::string>
      compare_sets;  // one comparison per KEY=VALUE (a task variant); none: the scenario as given
  std::string measure;  // the compared measure (default: the scenario's first)
  std::uint64_t seed = 1;
  double max_time = 120;
  std::string out;
  int domain = -1;
  bool progress = true;
  PredictionEngine prediction;  // the comparison runs' predictions
  std::shared_ptr<RunObserver> observer = std::make_shared<RunObserver>();  // also the runs'
  // --slurm: each collection run one task of a Slurm job array (docs/cluster.md); the
  // identification then reads them here.
  std::optional<cluster::SlurmOptions> slurm;
  std::vector<std::string> task_command;  // this command again; "{task}": the run's index
  int slurm_task = -1;                    // this process is that task: collection run N only
};
// tasknet identify: records the robots on the ODE field — a one-robot scenario runs the data
// collection experiment (§7.1), a team runs its plan (once per collection setting) — or reads the
// traces of earlier runs (`from`); estimates every robot's action models (§7.2, phase-type chains
// for regular stays) into DIR/identified-models.yaml and DIR/scenario.yaml; reports coverage
// (Fig. 7.5–7.6) and the channel against the communication model; and, with compare_episodes,
// runs the task afresh against the hand-written and the identified predictions (DIR/results.json,
// read by tasknet report). Returns the exit status.
int run_identify(const IdentifyOptions& options, const std::atomic<bool>& interrupted);

// Writes DIR/report.html and DIR/report.md (or the given paths) from DIR/results.json.
void write_report(const std::string& dir, const std::string& html_path, const std::string& md_path);

}  // namespace tasknet::runtime
