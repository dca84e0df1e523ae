#include "slurm_simulation.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"

namespace tasknet::runtime::cli {

namespace fs = std::filesystem;

struct SlurmSimulation::State {
  SlurmFlags flags;
  fs::path dir;
  cluster::Slurm slurm;
  std::optional<cluster::SlurmPieces> pieces;
};

namespace {

// A directory of its own for this run: the time and the process id.
fs::path run_directory(const std::string& base) {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  const long long ms = std::chrono::duration_cast<std::chrono::milliseconds>(now).count();
  return fs::absolute(fs::path(base) /
                      ("analyse-" + std::to_string(ms) + "-" + std::to_string(::getpid())));
}

// The CPUs Slurm gave the task (--cpus-per-task), one when it says none.
unsigned task_threads() {
  const char* cpus = std::getenv("SLURM_CPUS_PER_TASK");
  const auto n = cpus ? tasknet::parse_integer(cpus) : std::nullopt;
  return n && *n > 0 ? static_cast<unsigned>(*n) : 1u;
}

}  // namespace

SlurmSimulation::SlurmSimulation(const SlurmFlags& flags, const std::atomic<bool>& interrupted)
    : state_(new State{flags, run_directory(flags.dir), cluster::Slurm(flags.options), {}}) {
  State& s = *state_;
  std::error_code error;
  fs::create_directories(s.dir, error);
  if (error)
    throw cluster::SlurmError("cannot make " + s.dir.string() +
                              " (--slurm-dir): " + error.message());
  s.slurm.check_writable(s.dir, interrupted);
  s.pieces.emplace(s.slurm, s.dir, "tasknet-analyse", flags.command, flags.tasks, interrupted);
}

SlurmSimulation::~SlurmSimulation() = default;

void SlurmSimulation::attach(analysis::SimulationOptions& options) {
  cluster::SlurmPieces* pieces = &*state_->pieces;
  options.remote = [pieces](const std::vector<std::string>& work) { return (*pieces)(work); };
}

const std::string& SlurmSimulation::failure() const {
  return state_->pieces->failure();
}

std::string SlurmSimulation::summary() const {
  const State& s = *state_;
  return std::to_string(s.pieces->pieces()) + " pieces in " + std::to_string(s.pieces->rounds()) +
         " job array(s) of up to " + std::to_string(s.flags.tasks) + " tasks (" + s.dir.string() +
         ")";
}

std::string SlurmSimulation::directory() const {
  return state_->dir.string();
}

void SlurmSimulation::remove_directory() {
  std::error_code error;
  fs::remove_all(state_->dir, error);
}

int answer_slurm_round(const SlurmFlags& flags, const analysis::Net& net,
                       const analysis::SimulationRequest& request,
                       const analysis::SimulationOptions& options) {
  try {
    const analysis::SimulationPieces pieces(net, request, options);
    cluster::answer_pieces(
        flags.round, flags.index, [&](const std::string& p) { return pieces.run(p); },
        task_threads());
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "tasknet analyse --slurm-task: %s\n", e.what());
    return exit_status::kRunFailed;
  }
  return exit_status::kOk;
}

}  // namespace tasknet::runtime::cli
