#pragma once
// tasknet-robot: one robot of a scenario as a process (docs/execution.md). It builds the scenario's
// expanded net with the analyser's code, keeps its own part of it (PlanProgram) and executes it
// against the world's predicates, its perception filters and its communication actions; it
// acknowledges every world update once its plan has settled, so the world can run in lockstep.

#include <atomic>

namespace tasknet::comm {
class DdsRuntime;
}

namespace tasknet::runtime {

// Parses the command line and runs the robot. Exit status: 0 stopped by the world's shutdown
// command, 1 bad input (before anything starts), 2 bad usage, 4 a run-time failure (DDS, a trace
// that cannot be written), 130 stopped by a signal.
int robot_main(int argc, char** argv, const std::atomic<bool>& interrupted, comm::DdsRuntime& dds);

}  // namespace tasknet::runtime
