#pragma once
// A child process that is always reaped: started from an argument vector, its stdout and stderr
// written to files or captured through pipes, stopped with a grace period, and killed by the
// destructor if it is still running.
//
//   tasknet::process::Child world({"/usr/bin/tasknet-sim", "--world", "ode"},
//                                 {.out_file = "world.out", .err_file = "world.log",
//                                  .own_process_group = true, .die_with_parent = true});
//   ...
//   if (!world.running()) std::cerr << "the world exited with " << world.status() << "\n";
//   world.stop(std::chrono::seconds(2));  // SIGTERM, then SIGKILL after 2 s
//
//   tasknet::process::Child tool({"tasknet", "lint", "plan.yaml"});  // output captured
//   const int status = tool.wait(std::chrono::seconds(60));
//   std::cout << tool.out();

#include <chrono>
#include <string>
#include <vector>

namespace tasknet::process {

struct ChildOptions {
  // Where stdout and stderr go: a file (created or truncated), or, when empty, a pipe whose
  // contents out() and err() return.
  std::string out_file;
  std::string err_file;
  // Its own process group, so that a Ctrl-C at the terminal reaches only the parent, which then
  // stops its children in order.
  bool own_process_group = false;
  // SIGTERM to the child when the parent dies.
  bool die_with_parent = false;
  // A close-on-exec descriptor of the parent that this child alone keeps across exec (-1: none).
  int keep_fd = -1;
};

class Child {
 public:
  // Starts argv[0] (searched on PATH when it has no slash); throws std::runtime_error when the
  // process or its files cannot be created. A program that cannot be executed exits 127.
  explicit Child(const std::vector<std::string>& argv, const ChildOptions& options = {});
  ~Child();  // SIGKILL and reap if still running
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  int pid() const { return pid_; }
  bool running();
  // Exit status, or 128 + signal, once it has ended (-1 before).
  int status() const { return status_; }
  void signal(int sig);
  // Asks it to stop (SIGTERM), kills it after `grace`; returns the exit status.
  int stop(std::chrono::milliseconds grace);
  // Waits until it ends or the timeout passes (then it keeps running); says whether it ended.
  bool wait_for_exit(std::chrono::milliseconds timeout);
  // Waits until it ends, killing it (SIGKILL) at the timeout; returns the exit status.
  int wait(std::chrono::milliseconds timeout);

  // Captured output so far (empty when it goes to a file).
  const std::string& out();
  const std::string& err();
  // Waits until the captured stdout contains `needle`, the child ends or the timeout passes.
  bool wait_for_output(const std::string& needle, std::chrono::milliseconds timeout);
  // Reads the captured output until both pipes are closed or `timeout` passes without any.
  void drain(std::chrono::milliseconds timeout);

 private:
  void pump(int timeout_ms);
  void kill_and_reap();
  int pid_ = -1;
  int out_fd_ = -1, err_fd_ = -1;
  std::string out_, err_;
  bool reaped_ = false;
  int status_ = -1;
};

}  // namespace tasknet::process
