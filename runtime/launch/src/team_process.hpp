#pragma once
// The processes of a launched team, and where their programs are.

#include <string>
#include <utility>
#include <vector>

#include "tasknet/process/child.hpp"

namespace tasknet::runtime {

// A robot or the world: its own process group (a Ctrl-C reaches the launcher, which stops the
// team in order), stdout and stderr to files, told to stop (SIGTERM) when the launcher dies, and
// always reaped. It inherits `domain_lock` (the team's DomainLock descriptor) and so keeps the
// team's domain reserved while it lives.
class TeamProcess : public process::Child {
 public:
  // Starts argv[0] with its arguments; throws std::runtime_error when it cannot.
  TeamProcess(std::string name, const std::vector<std::string>& argv, const std::string& out_file,
              const std::string& err_file, int domain_lock)
      : Child(argv, {.out_file = out_file,
                     .err_file = err_file,
                     .own_process_group = true,
                     .die_with_parent = true,
                     .keep_fd = domain_lock}),
        name_(std::move(name)) {}

  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

// The path of a TaskNet executable: $TASKNET_<NAME> (e.g. TASKNET_ROBOT), beside this program,
// in the build tree next to it, or on PATH.
std::string find_executable(const std::string& name, const std::string& env);

}  // namespace tasknet::runtime
