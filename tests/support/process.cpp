#include "support/process.hpp"

#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <mutex>
#include <system_error>
#include <vector>

namespace tasknet::testing {
namespace {

// The directories this test program made; removed when it exits, so that running the suite again
// and again does not fill the temporary directory. TASKNET_KEEP_TEST_FILES=1 keeps them to look at.
class ScratchDirectories {
 public:
  void add(const std::filesystem::path& dir) {
    const std::lock_guard<std::mutex> lock(mutex_);
    dirs_.push_back(dir);
  }

  ~ScratchDirectories() {
    const char* keep = std::getenv("TASKNET_KEEP_TEST_FILES");
    if ((keep != nullptr && *keep != '\0' && *keep != '0') || ::getpid() != owner_) return;
    for (const auto& dir : dirs_) {
      std::error_code ignored;  // a test that removed its directory itself is fine
      std::filesystem::remove_all(dir, ignored);
    }
  }

 private:
  std::mutex mutex_;
  std::vector<std::filesystem::path> dirs_;
  pid_t owner_ = ::getpid();
};

ScratchDirectories& scratch_directories() {
  static ScratchDirectories directories;
  return directories;
}

}  // namespace

std::filesystem::path fresh_directory(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("tasknet_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  scratch_directories().add(dir);
  return dir;
}

ProcessResult run_process(const std::vector<std::string>& argv, std::chrono::milliseconds timeout,
                          std::chrono::milliseconds interrupt_after) {
  using Clock = std::chrono::steady_clock;
  Child child(argv);
  ProcessResult result;
  const auto started = Clock::now();
  bool interrupted = false;
  while (!child.wait_for_exit(std::chrono::milliseconds(50))) {
    const auto elapsed = Clock::now() - started;
    if (interrupt_after.count() > 0 && !interrupted && elapsed >= interrupt_after) {
      child.signal(SIGINT);
      interrupted = true;
    }
    if (elapsed >= timeout) {
      result.timed_out = true;
      break;
    }
  }
  result.exit_code = child.wait(std::chrono::milliseconds(0));
  child.drain(std::chrono::seconds(1));
  result.out = child.out();
  result.err = child.err();
  return result;
}

}  // namespace tasknet::testing
