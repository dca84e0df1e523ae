#pragma once
// A child process of the launcher: its own process group, stdout and stderr to files, told to
// stop (SIGTERM) when the launcher dies, and always reaped.

#include <chrono>
#include <string>
#include <vector>

namespace tasknet::runtime {

class ChildProcess {
 public:
  // Starts argv[0] with its arguments; throws std::runtime_error when it cannot.
  ChildProcess(std::string name, const std::vector<std::string>& argv, const std::string& out_file,
               const std::string& err_file);
  ~ChildProcess();  // SIGKILL and reap if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  const std::string& name() const { return name_; }
  int pid() const { return pid_; }
  bool running();
  // Exit status (or 128 + signal) once it has ended.
  int status() const { return status_; }
  void signal(int sig);
  // Asks it to stop (SIGTERM), then kills it after `grace`; returns the exit status.
  int stop(std::chrono::milliseconds grace);

 private:
  std::string name_;
  int pid_ = -1;
  bool reaped_ = false;
  int status_ = -1;
};

// The path of a TaskNet executable: $TASKNET_<NAME> (e.g. TASKNET_ROBOT), beside this program,
// in the build tree next to it, or on PATH.
std::string find_executable(const std::string& name, const std::string& env);

}  // namespace tasknet::runtime
