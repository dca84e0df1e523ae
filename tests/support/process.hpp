#pragma once
// Real child processes for integration tests (the launcher's own process helper): stdout and
// stderr captured, a timeout enforced, the child never left behind.

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "tasknet/process/child.hpp"

namespace tasknet::testing {

// An empty directory of its own under the system's temporary directory, for files a test writes
// (named after the test and this process, so parallel tests never share one), removed with
// everything in it when the test program exits (kept when TASKNET_KEEP_TEST_FILES=1).
std::filesystem::path fresh_directory(const std::string& name);

struct ProcessResult {
  int exit_code = -1;  // exit status, or 128 + signal
  std::string out;
  std::string err;
  bool timed_out = false;
};

// Runs argv[0] with the arguments; `interrupt_after` > 0 sends SIGINT after that long.
ProcessResult run_process(const std::vector<std::string>& argv,
                          std::chrono::milliseconds timeout = std::chrono::seconds(120),
                          std::chrono::milliseconds interrupt_after = std::chrono::milliseconds(0));

// A process running beside the test, its stdout and stderr captured as it goes; the destructor
// kills it (SIGKILL) and reaps it if it is still running.
using Child = process::Child;

}  // namespace tasknet::testing
