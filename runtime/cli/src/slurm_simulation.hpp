#pragma once
// tasknet analyse --engine simulate --slurm: the statistical engine's path slices and batches
// drawn by the tasks of Slurm job arrays, a round of them per job, merged here exactly as the
// paths drawn here would be (docs/cluster.md).
#include <atomic>
#include <memory>
#include <string>

#include "slurm_options.hpp"
#include "tasknet/statistical/simulate.hpp"

namespace tasknet::runtime::cli {

class SlurmSimulation {
 public:
  // Checks Slurm (the programs, the controller, a node's write to the directory of this run);
  // throws cluster::SlurmError saying why not.
  SlurmSimulation(const SlurmFlags& flags, const std::atomic<bool>& interrupted);
  ~SlurmSimulation();

  // Makes the options draw their pieces on Slurm; the object must outlive their use.
  void attach(analysis::SimulationOptions& options);
  // Set when a task failed (the simulation then says it was cancelled).
  const std::string& failure() const;
  // "1536 pieces in 9 job arrays of up to 8 tasks (tasknet-slurm/analyse-…)".
  std::string summary() const;
  std::string directory() const;
  // The run's directory is removed (it holds the pieces, answers and logs only).
  void remove_directory();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// The task's side: answers its share of the round's pieces; 0, or 4 with the reason on stderr.
int answer_slurm_round(const SlurmFlags& flags, const analysis::Net& net,
                       const analysis::SimulationRequest& request,
                       const analysis::SimulationOptions& options);

}  // namespace tasknet::runtime::cli
