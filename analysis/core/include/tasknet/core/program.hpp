#pragma once
// What every TaskNet program (tasknet, tasknet-robot, tasknet-sim) does the same way: hear Ctrl-C
// and SIGTERM, and turn what its body throws into the documented exit status.
//
//   int main(int argc, char** argv) {
//     const std::atomic<bool>& interrupted = tasknet::install_interrupt_handlers();
//     return tasknet::run_program("tasknet", [&] { return work(argc, argv, interrupted); },
//                                 tasknet::exit_status::kIncomplete);
//   }

#include <atomic>
#include <exception>
#include <functional>
#include <string>

namespace tasknet {

// SIGINT and SIGTERM set the returned flag (once per process, from main(); the same flag on every
// call). Long work polls it and ends with exit_status::kInterrupted.
const std::atomic<bool>& install_interrupt_handlers();

// How a program reports a failure of its own work (a DDS error, a run that broke): by default
// "PROGRAM: error: MESSAGE" on stderr; a robot or world logs it instead.
using FailureReport = std::function<void(const std::exception&)>;

// Runs `body` and returns its status, or the status of what it threw — the one ladder of every
// program: tasknet::InputError → its file:line diagnostic, exit 1; std::bad_alloc → "out of
// memory", exit 3; any other exception → `report`, then exit 4 for an tasknet::WriteError (a
// file that could not be written) and `failure_status` for the rest (3 for tasknet's analyses, 4
// for a robot's or the world's run).
int run_program(const std::string& program, const std::function<int()>& body, int failure_status,
                const FailureReport& report = {});

}  // namespace tasknet
