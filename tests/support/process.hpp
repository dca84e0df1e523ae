#pragma once
// Runs a real child process for integration tests: captures stdout and stderr, enforces a
// timeout, and never leaves the child behind.

#include <chrono>
#include <string>
#include <vector>

namespace tasknet::testing {

struct ProcessResult {
  int exit_code = -1;     // exit status, or 128 + signal
  std::string out;
  std::string err;
  bool timed_out = false;
};

// Runs argv[0] with the arguments; `interrupt_after` > 0 sends SIGINT after that long.
ProcessResult run_process(const std::vector<std::string>& argv,
                          std::chrono::milliseconds timeout = std::chrono::seconds(120),
                          std::chrono::milliseconds interrupt_after = std::chrono::milliseconds(0));

}  // namespace tasknet::testing
