#pragma once
// A run directory belongs to one run: a launch, experiment or identify holds an exclusive lock
// named after the directory's absolute path for as long as it writes there, and a second run on
// the same directory is refused, naming the one that holds it. The lock lives beside the DDS
// domain locks (the system's temporary folder), so that a run refused or interrupted before it
// wrote anything leaves the directory as it was.
//
//   const OutLock lock = OutLock::acquire(o.out);  // InputError naming --out when it is taken

#include <filesystem>
#include <string>

namespace tasknet::runtime {

class OutLock {
 public:
  static OutLock acquire(const std::filesystem::path& dir, const std::string& option = "--out");
  ~OutLock();
  OutLock(OutLock&& other) noexcept;
  OutLock& operator=(OutLock&&) = delete;
  OutLock(const OutLock&) = delete;
  OutLock& operator=(const OutLock&) = delete;

 private:
  explicit OutLock(int fd) : fd_(fd) {}
  int fd_;
};

// A launch into an experiment's directory (or the other way round) would leave both kinds of
// results side by side, each claiming the directory: refused with an InputError naming --out.
enum class RunKind { kLaunch, kExperiment };
void refuse_other_kind_of_run(const std::filesystem::path& dir, RunKind kind,
                              const std::string& option = "--out");

}  // namespace tasknet::runtime
