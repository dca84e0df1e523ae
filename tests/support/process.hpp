#pragma once
// Runs a real child process for integration tests: captures stdout and stderr, enforces a
// timeout, and never leaves the child behind.

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace tasknet::testing {

// An empty directory of its own under the system's temporary directory, for files a test writes
// (named after the test and this process, so parallel tests never share one).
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

// A process running beside the test. Its stdout and stderr are collected as it goes; the
// destructor kills it (SIGKILL) and reaps it if it is still running.
class Child {
 public:
  explicit Child(const std::vector<std::string>& argv);
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  int pid() const { return pid_; }
  const std::string& out();  // everything written to stdout so far
  const std::string& err();
  bool wait_for_output(const std::string& needle, std::chrono::milliseconds timeout);
  // Waits for exit (killing it at the timeout); returns the exit status or 128 + signal.
  int wait(std::chrono::milliseconds timeout = std::chrono::seconds(60));
  void signal(int sig);
  bool running();

 private:
  void pump(int timeout_ms);
  int pid_ = -1;
  int out_fd_ = -1, err_fd_ = -1;
  std::string out_, err_;
  bool reaped_ = false;
  int status_ = -1;
};

}  // namespace tasknet::testing
