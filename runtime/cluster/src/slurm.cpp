#include "tasknet/cluster/slurm.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/process/child.hpp"

namespace tasknet::cluster {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

constexpr const char* kPrograms[] = {"sbatch", "squeue", "scontrol", "scancel"};
// A Slurm command waits up to its MessageTimeout (10 s by default) for the controller.
constexpr std::chrono::seconds kCommandTimeout{60};

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && ::access((fs::path(dir) / program).c_str(), X_OK) == 0) return true;
  return false;
}

struct Output {
  int status = -1;
  std::string out, err;
};

// Runs a Slurm program to its end; a program that hangs past the timeout is killed (status 137).
Output run(const std::vector<std::string>& argv) {
  process::Child child(argv);
  Output o;
  o.status = child.wait(kCommandTimeout);
  child.drain(1s);
  o.out = child.out();
  o.err = child.err();
  return o;
}

std::string trimmed(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  const std::size_t start = text.find_first_not_of(" \n");
  return start == std::string::npos ? "" : text.substr(start);
}

// "sbatch: error: ..." as the program said it, or its exit status when it said nothing.
std::string failure_text(const std::string& program, const Output& o) {
  if (o.status == 137)
    return program + " did not answer within " + std::to_string(kCommandTimeout.count()) + " s";
  std::string said = trimmed(o.err.empty() ? o.out : o.err);
  said = said.substr(0, said.find('\n'));               // the first line says it
  if (said.rfind(program + ": ", 0) == 0) return said;  // "sbatch: error: ..." names itself
  if (said.empty()) said = "exit status " + std::to_string(o.status);
  return program + ": " + said;
}

Output run_checked(const std::vector<std::string>& argv) {
  Output o = run(argv);
  if (o.status != 0) throw SlurmError(failure_text(argv[0], o));
  return o;
}

std::string quoted(const std::string& word) {
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The sbatch options every job of a run gets: partition, time limit, the user's extra ones.
std::vector<std::string> common_options(const SlurmOptions& o) {
  std::vector<std::string> args;
  if (!o.partition.empty()) args.push_back("--partition=" + o.partition);
  if (!o.time_limit.empty()) args.push_back("--time=" + o.time_limit);
  args.insert(args.end(), o.extra.begin(), o.extra.end());
  return args;
}

// The job id sbatch --parsable prints: "ID" or "ID;CLUSTER".
std::string parsed_job_id(const Output& o) {
  const std::string line = trimmed(o.out);
  const std::string id = line.substr(0, line.find(';'));
  if (id.empty() || !std::all_of(id.begin(), id.end(), ::isdigit))
    throw SlurmError("sbatch printed no job id: '" + line + "'");
  return id;
}

std::string field(const std::string& text, const std::string& key) {
  const std::size_t at = text.find(key + "=");
  if (at == std::string::npos) return "";
  const std::size_t start = at + key.size() + 1;
  return text.substr(start, text.find_first_of(" \n", start) - start);
}

}  // namespace

fs::path task_log(const fs::path& dir, const std::string& job, int task) {
  return dir / ("job-" + job + "-task-" + std::to_string(task) + ".log");
}

std::string task_logs(const fs::path& dir, const std::string& job) {
  return (dir / ("job-" + job + "-task-N.log")).string();
}

std::string array_text(std::vector<int> tasks) {
  std::sort(tasks.begin(), tasks.end());
  tasks.erase(std::unique(tasks.begin(), tasks.end()), tasks.end());
  std::string text;
  for (std::size_t i = 0; i < tasks.size();) {
    std::size_t j = i;
    while (j + 1 < tasks.size() && tasks[j + 1] == tasks[j] + 1) ++j;
    if (!text.empty()) text += ",";
    text += std::to_string(tasks[i]);
    if (j > i) text += "-" + std::to_string(tasks[j]);
    i = j + 1;
  }
  return text;
}

std::string batch_script(const ArrayJobRequest& r, const SlurmOptions& options,
                         const fs::path& working_directory) {
  std::ostringstream s;
  s << "#!/bin/sh\n"
    << "# Written by TaskNet: one task of this job array per piece of work; the task's index\n"
    << "# says which. The nodes must see " << working_directory.string()
    << " and the output directory.\n"
    << "#SBATCH --job-name=" << r.name << "\n"
    << "#SBATCH --array=" << array_text(r.tasks) << "\n"
    << "#SBATCH --output=" << (r.dir / "job-%A-task-%a.log").string() << "\n"
    << "#SBATCH --chdir=" << working_directory.string() << "\n"
    << "#SBATCH --ntasks=1\n";
  for (const std::string& o : common_options(options)) s << "#SBATCH " << o << "\n";
  s << "exec";
  for (const std::string& word : r.command)
    s << " " << (word == "{task}" ? std::string("\"$SLURM_ARRAY_TASK_ID\"") : quoted(word));
  s << "\n";
  return s.str();
}

// The sbatch options a user may add: not those TaskNet sets itself, whose results it relies on.
static void check_extra_options(const std::vector<std::string>& extra) {
  static const std::set<std::string> kOwn = {
      "--output",   "-o", "--error",  "-e", "--array",  "-a",
      "--job-name", "-J", "--chdir",  "-D", "--wrap",   "--parsable",
      "--wait",     "-W", "--ntasks", "-n", "--export", "--open-mode"};
  for (const std::string& o : extra) {
    if (o.size() < 2 || o[0] != '-')
      throw InputError({"--slurm-opt", 0},
                       "'" + o + "': expected an sbatch option, e.g. --slurm-opt=--mem=2G");
    const std::string name = o.rfind("--", 0) == 0 ? o.substr(0, o.find('=')) : o.substr(0, 2);
    if (kOwn.count(name))
      throw InputError({"--slurm-opt", 0},
                       "'" + o + "': TaskNet sets " + name +
                           " itself (the array, its logs under the output directory, the working "
                           "directory and the environment the tasks need)");
  }
}

Slurm::Slurm(SlurmOptions options) : options_(std::move(options)) {
  check_extra_options(options_.extra);
  for (const char* program : kPrograms)
    if (!on_path(program))
      throw SlurmError(std::string(program) +
                       " is not on PATH: --slurm needs Slurm's client programs (sbatch, squeue, "
                       "scontrol, scancel) on this machine");
  const Output ping = run({"scontrol", "ping"});
  if (ping.status != 0 || ping.out.find("UP") == std::string::npos)
    throw SlurmError("Slurm's controller does not answer (" + failure_text("scontrol ping", ping) +
                     ")");
}

void Slurm::check_writable(const fs::path& dir, const std::atomic<bool>& interrupted) const {
  std::random_device random;
  const fs::path probe = dir / ("probe-" + std::to_string(random()) + ".written");
  std::vector<std::string> argv = {"sbatch", "--parsable", "--job-name=tasknet-probe",
                                   "--output=/dev/null", "--ntasks=1"};
  for (const std::string& o : common_options(options_)) argv.push_back(o);
  argv.push_back("--wrap=echo written > " + quoted(probe.string()));
  const ArrayJob job{parsed_job_id(run_checked(argv)), {}, {}};
  const auto started = std::chrono::steady_clock::now();
  while (!queued(job).empty()) {
    if (interrupted.load()) {
      cancel(job);
      throw SlurmError("interrupted while the write probe (job " + job.id + ") waited");
    }
    if (std::chrono::steady_clock::now() - started > options_.probe_wait) {
      cancel(job);
      throw SlurmError("the write probe (job " + job.id + ") did not run within " +
                       std::to_string(options_.probe_wait.count()) + " s; nothing was submitted");
    }
    std::this_thread::sleep_for(500ms);
  }
  std::error_code error;
  const bool written = fs::exists(probe, error);
  fs::remove(probe, error);
  if (!written)
    throw SlurmError("a job on the cluster cannot write " + dir.string() + " (the probe job " +
                     job.id + " ended " + end_state(job, -1) +
                     " without writing there): the output directory must be on a file system "
                     "the nodes share and may write");
}

ArrayJob Slurm::submit(const ArrayJobRequest& r) const {
  if (r.tasks.empty()) throw SlurmError("nothing to submit");
  fs::create_directories(r.dir);
  const fs::path script = r.dir / ("job-" + array_text(r.tasks) + ".sh");
  {
    std::ofstream out(script);
    out << batch_script(r, options_, fs::current_path());
    if (!out) throw SlurmError("cannot write " + script.string());
  }
  const Output o = run_checked({"sbatch", "--parsable", script.string()});
  return ArrayJob{parsed_job_id(o), r.tasks, script};
}

std::map<int, std::string> Slurm::queued(const ArrayJob& job) const {
  const Output o = run({"squeue", "-h", "-r", "-j", job.id, "-o", "%K %t"});
  std::map<int, std::string> states;
  if (o.status != 0) {
    if (o.err.find("Invalid job id") != std::string::npos) return states;  // long gone
    throw SlurmError(failure_text("squeue", o));
  }
  std::istringstream lines(o.out);
  for (std::string index, state; lines >> index >> state;) {
    const auto task = tasknet::parse_integer(index);
    states[task ? static_cast<int>(*task) : -1] = state;  // "N/A": a job that is no array
  }
  return states;
}

std::string Slurm::end_state(const ArrayJob& job, int task) const {
  const std::string id = task < 0 ? job.id : job.id + "_" + std::to_string(task);
  const Output shown = run({"scontrol", "-o", "show", "job", id});
  if (shown.status == 0) {
    const std::string state = field(shown.out, "JobState");
    const std::string code = field(shown.out, "ExitCode");
    if (!state.empty()) return state + (code.empty() ? "" : " (exit code " + code + ")");
  }
  if (on_path("sacct")) {  // with accounting, Slurm remembers a task longer than scontrol does
    const Output acct = run({"sacct", "-n", "-P", "-X", "-j", id, "-o", "State,ExitCode"});
    const std::string line = trimmed(acct.out.substr(0, acct.out.find('\n')));
    if (acct.status == 0 && !line.empty()) {
      const std::size_t bar = line.find('|');
      return line.substr(0, bar) +
             (bar == std::string::npos ? "" : " (exit code " + line.substr(bar + 1) + ")");
    }
  }
  return "unknown";
}

void Slurm::cancel(const ArrayJob& job) const {
  run({"scancel", job.id});
}

}  // namespace tasknet::cluster

namespace tasknet::cluster {

namespace {

constexpr const char* kPiecesHeader = "tasknet-pieces/1";

std::string substituted(const std::string& word, const fs::path& round) {
  return word == "{round}" ? round.string() : word;
}

fs::path answers_file(const fs::path& round, int task) {
  return round / ("answers-" + std::to_string(task) + ".txt");
}

// The share of task `task` of `count` pieces among `tasks` tasks: [first, last).
std::pair<std::size_t, std::size_t> share(std::size_t count, int tasks, int task) {
  const std::size_t per =
      (count + static_cast<std::size_t>(tasks) - 1) / static_cast<std::size_t>(tasks);
  const std::size_t first = std::min(count, per * static_cast<std::size_t>(task));
  return {first, std::min(count, first + per)};
}

std::vector<std::string> read_lines(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace

SlurmPieces::SlurmPieces(const Slurm& slurm, fs::path dir, std::string name,
                         std::vector<std::string> command, int max_tasks,
                         const std::atomic<bool>& interrupted)
    : slurm_(slurm),
      dir_(std::move(dir)),
      name_(std::move(name)),
      command_(std::move(command)),
      max_tasks_(std::max(1, max_tasks)),
      interrupted_(interrupted) {}

std::vector<std::string> SlurmPieces::operator()(const std::vector<std::string>& pieces) {
  if (pieces.empty() || !failure_.empty()) return {};
  const fs::path round = dir_ / ("round-" + std::to_string(++rounds_));
  fs::create_directories(round);
  const int tasks = static_cast<int>(std::min<std::size_t>(pieces.size(), max_tasks_));
  {
    std::ofstream out(round / "pieces.txt");
    out << kPiecesHeader << " " << tasks << "\n";
    for (const std::string& p : pieces) out << p << "\n";
    if (!out) {
      failure_ = "cannot write " + (round / "pieces.txt").string();
      return {};
    }
  }
  std::vector<std::string> command;
  for (const std::string& word : command_) command.push_back(substituted(word, round));
  std::vector<int> indices(static_cast<std::size_t>(tasks));
  for (int t = 0; t < tasks; ++t) indices[static_cast<std::size_t>(t)] = t;
  const ArrayJob job = slurm_.submit({name_, round, indices, command});
  if (!wait(job)) return {};
  std::vector<std::string> answers;
  for (int t = 0; t < tasks; ++t) {
    const auto [first, last] = share(pieces.size(), tasks, t);
    std::vector<std::string> lines;
    if (fs::exists(answers_file(round, t))) lines = read_lines(answers_file(round, t));
    if (lines.size() != last - first) {
      failure_ = "task " + job.id + "_" + std::to_string(t) + " ended " + slurm_.end_state(job, t) +
                 " without answering its " + std::to_string(last - first) +
                 " piece(s); its log: " + task_log(round, job.id, t).string();
      return {};
    }
    answers.insert(answers.end(), lines.begin(), lines.end());
  }
  pieces_ += pieces.size();
  return answers;
}

bool wait_for_job(const Slurm& slurm, const ArrayJob& job, const JobWatch& watch,
                  const std::atomic<bool>& interrupted) {
  std::set<int> finished;
  std::string shown;
  for (;;) {
    const std::map<int, std::string> queued = slurm.queued(job);
    for (int t : job.tasks)
      if (!finished.count(t) && !queued.count(t) && watch.finished && watch.finished(t))
        finished.insert(t);
    if (queued.empty()) return true;
    if (interrupted.load()) {
      if (watch.cancel_on_interrupt) slurm.cancel(job);
      return false;
    }
    if (watch.progress) {
      std::size_t running = 0;
      for (const auto& [task, state] : queued) running += state == "R" || state == "CG";
      const std::string line = "slurm job " + job.id + ": " + std::to_string(finished.size()) +
                               " of " + std::to_string(job.tasks.size()) + " " + watch.unit +
                               " finished, " + std::to_string(running) + " running, " +
                               std::to_string(queued.size() - running) + " pending";
      if (watch.redraw || line != shown) watch.progress(line);
      shown = line;
    }
    std::this_thread::sleep_for(1s);
  }
}

bool SlurmPieces::wait(const ArrayJob& job) {
  while (!slurm_.queued(job).empty()) {
    if (interrupted_.load()) {
      slurm_.cancel(job);
      return false;
    }
    std::this_thread::sleep_for(250ms);
  }
  return true;
}

void answer_pieces(const fs::path& round, int task,
                   const std::function<std::string(const std::string&)>& answer, unsigned threads) {
  const std::vector<std::string> lines = read_lines(round / "pieces.txt");
  std::istringstream header(lines.empty() ? "" : lines[0]);
  std::string format;
  int tasks = 0;
  header >> format >> tasks;
  if (format != kPiecesHeader || tasks < 1 || task < 0 || task >= tasks)
    throw std::runtime_error((round / "pieces.txt").string() +
                             " is not a round of pieces for task " + std::to_string(task));
  const std::size_t count = lines.size() - 1;
  const auto [first, last] = share(count, tasks, task);
  std::vector<std::string> answers(last - first);
  std::atomic<std::size_t> next{first};
  std::exception_ptr error;
  std::mutex error_mutex;
  std::vector<std::thread> workers;
  for (unsigned w = 0; w < std::max(1u, threads); ++w)
    workers.emplace_back([&] {
      for (std::size_t i; (i = next++) < last;) {
        try {
          answers[i - first] = answer(lines[i + 1]);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
          next = last;
        }
      }
    });
  for (std::thread& w : workers) w.join();
  if (error) std::rethrow_exception(error);
  const fs::path file = answers_file(round, task);
  const fs::path partial = file.string() + ".partial";
  {
    std::ofstream out(partial);
    for (const std::string& a : answers) out << a << "\n";
    if (!out) throw std::runtime_error("cannot write " + partial.string());
  }
  fs::rename(partial, file);
}

}  // namespace tasknet::cluster
