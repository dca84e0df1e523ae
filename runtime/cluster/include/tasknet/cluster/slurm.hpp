#pragma once
// Independent pieces of work run as the tasks of one Slurm job array, on a cluster whose nodes
// share the directory the results go to. TaskNet writes the batch script and calls Slurm's own
// programs; it schedules nothing itself.
//
//   tasknet::cluster::Slurm slurm(options);          // sbatch & co. on PATH, the controller up
//   slurm.check_writable(out / "slurm", interrupted); // a probe job writes there from a node
//   const auto job = slurm.submit({.name = "tasknet-pass", .dir = out / "slurm",
//                                  .tasks = {0, 2}, .command = {"tasknet", "...", "{task}"}});
//   while (!slurm.queued(job).empty()) sleep(1);       // task -> "PD", "R", ...
//   for (int t : job.tasks) std::puts(slurm.end_state(job, t).c_str());  // "COMPLETED", ...
//
// Failures of the cluster (no sbatch, a controller that does not answer, a refused submission)
// are SlurmError: an expected run-time failure, which the caller reports and turns into a status.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace tasknet::cluster {

struct SlurmError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct SlurmOptions {
  std::string partition;                 // --partition (empty: the cluster's default)
  std::string time_limit;                // --time, in Slurm's forms (MM, HH:MM:SS, D-HH)
  std::vector<std::string> extra;        // further sbatch options, given as they are
  std::chrono::seconds probe_wait{600};  // how long the write probe may wait in the queue
};

struct ArrayJobRequest {
  std::string name;                  // the job's name in squeue
  std::filesystem::path dir;         // the script and the tasks' logs (task_log) go here
  std::vector<int> tasks;            // the array's indices
  std::vector<std::string> command;  // what each task runs; "{task}" becomes its index
};

struct ArrayJob {
  std::string id;
  std::vector<int> tasks;
  std::filesystem::path script;
};

class Slurm {
 public:
  // Throws SlurmError when a Slurm program is not on PATH or the controller does not answer.
  explicit Slurm(SlurmOptions options);

  // Runs a one-task job (with the same partition and options) that writes a file in `dir` and
  // waits for it: a node that cannot write there fails before any work is submitted. Throws
  // SlurmError saying why (the job failed, or waited longer than probe_wait, or Ctrl-C).
  void check_writable(const std::filesystem::path& dir, const std::atomic<bool>& interrupted) const;

  ArrayJob submit(const ArrayJobRequest& request) const;

  // The tasks of the job still known to the queue (pending, running, completing), by index: their
  // squeue state code (PD, R, CG, ...). Throws SlurmError when squeue fails.
  std::map<int, std::string> queued(const ArrayJob& job) const;

  // How a task that left the queue ended, as Slurm names it (COMPLETED, FAILED, CANCELLED,
  // TIMEOUT, NODE_FAIL, OUT_OF_MEMORY, ...), with its exit code; "unknown" when Slurm no longer
  // knows the task.
  std::string end_state(const ArrayJob& job, int task) const;

  void cancel(const ArrayJob& job) const;

  const SlurmOptions& options() const { return options_; }

 private:
  SlurmOptions options_;
};

// The text of a batch script (exposed for the tests): #SBATCH lines for the array, the log
// files, the working directory and the options; then the command, each word quoted.
std::string batch_script(const ArrayJobRequest& request, const SlurmOptions& options,
                         const std::filesystem::path& working_directory);

// Where task `task` of `job` writes its output: DIR/job-J-task-N.log (a job of its own per
// submission, so that a later one keeps the earlier logs).
std::filesystem::path task_log(const std::filesystem::path& dir, const std::string& job, int task);
std::string task_logs(const std::filesystem::path& dir, const std::string& job);  // …-task-N.log

// "0,2,5-7": the indices as sbatch --array takes them.
std::string array_text(std::vector<int> tasks);

}  // namespace tasknet::cluster

namespace tasknet::cluster {

// How wait_for_job shows a job: `finished(task)` says whether a task's work is there; the line
// "slurm job J: N of M <unit> finished, R running, P pending" goes to `progress` when it changes
// (every second when `redraw`, a terminal's line).
struct JobWatch {
  std::function<bool(int task)> finished;
  std::string unit;
  std::function<void(const std::string&)> progress;
  bool redraw = false;
  bool cancel_on_interrupt = true;
};

// Waits until no task of the job is queued. On Ctrl-C it cancels the job (cancel_on_interrupt)
// and returns false.
bool wait_for_job(const Slurm& slurm, const ArrayJob& job, const JobWatch& watch,
                  const std::atomic<bool>& interrupted);

// Pieces of work given as one-line texts, run by the tasks of a Slurm job array, one job per
// call, each task answering a contiguous share; the answers come back in the pieces' order. The
// command each task runs has "{round}" for the round's directory and "{task}" for its index; it
// answers with answer_pieces.
class SlurmPieces {
 public:
  SlurmPieces(const Slurm& slurm, std::filesystem::path dir, std::string name,
              std::vector<std::string> command, int max_tasks,
              const std::atomic<bool>& interrupted);

  // Fewer answers than pieces when Ctrl-C came (the job is cancelled) or a task failed
  // (failure() says which and how).
  std::vector<std::string> operator()(const std::vector<std::string>& pieces);

  const std::string& failure() const { return failure_; }
  int rounds() const { return rounds_; }
  std::size_t pieces() const { return pieces_; }

 private:
  bool wait(const ArrayJob& job);
  const Slurm& slurm_;
  std::filesystem::path dir_;
  std::string name_;
  std::vector<std::string> command_;
  int max_tasks_;
  const std::atomic<bool>& interrupted_;
  std::string failure_;
  int rounds_ = 0;
  std::size_t pieces_ = 0;
};

// The side of a task of SlurmPieces: answers its share of the round's pieces with `answer`, on
// `threads` threads, and writes the answers where the caller reads them. Throws
// std::runtime_error when the round's files cannot be read or written.
void answer_pieces(const std::filesystem::path& round, int task,
                   const std::function<std::string(const std::string&)>& answer, unsigned threads);

}  // namespace tasknet::cluster
