#include "out_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "lock_file.hpp"
#include "tasknet/core/diagnostic.hpp"

namespace tasknet::runtime {

namespace fs = std::filesystem;

namespace {

// FNV-1a of the directory's absolute, normalised path: one lock file per directory however it
// is spelled (run, ./run, /abs/run).
std::string lock_path(const fs::path& dir) {
  const std::string key = fs::weakly_canonical(fs::absolute(dir)).lexically_normal().string();
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : key) h = (h ^ c) * 1099511628211ull;
  char name[64];
  std::snprintf(name, sizeof name, "tasknet-out-%016llx.lock", static_cast<unsigned long long>(h));
  return (fs::temp_directory_path() / name).string();
}

long holder(int fd) {
  char text[32] = {};
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  return n > 0 ? std::strtol(text, nullptr, 10) : 0;
}

}  // namespace

OutLock OutLock::acquire(const fs::path& dir, const std::string& option) {
  const std::string path = lock_path(dir);
  const LockFile file = open_lock_file(path, dir.string());
  const int fd = file.fd;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int saved = errno;
    const long pid = saved == EWOULDBLOCK ? holder(fd) : 0;
    ::close(fd);
    if (saved != EWOULDBLOCK)
      throw std::runtime_error("cannot lock " + path + ": " + std::strerror(saved));
    throw tasknet::InputError(
        {option, 0}, "'" + dir.string() + "' is in use by another run" +
                         (pid > 0 ? " (process " + std::to_string(pid) + ")" : std::string()) +
                         ": two runs in one directory would mix their results; give another " +
                         option + " or wait for it to end");
  }
  // The pid is only for the message of a refused run: the lock holds without it, and another
  // user's lock file is not written.
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (file.own && (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) < 0)) {
  }
  return OutLock(fd);
}

void refuse_other_kind_of_run(const fs::path& dir, RunKind kind, const std::string& option) {
  std::error_code error;
  bool experiment = fs::exists(dir / "results.csv", error);
  if (fs::is_directory(dir, error))
    for (const auto& entry : fs::directory_iterator(dir, error))
      experiment = experiment || (entry.is_directory() &&
                                  entry.path().filename().string().rfind("point-", 0) == 0);
  const bool launch = fs::exists(dir / "config.json", error) && fs::exists(dir / "traces", error);
  if (kind == RunKind::kLaunch && experiment)
    throw tasknet::InputError({option, 0}, "'" + dir.string() +
                                               "' holds an experiment (point-*/): a launch there "
                                               "would mix with it; give another " +
                                               option);
  if (kind == RunKind::kExperiment && launch)
    throw tasknet::InputError({option, 0}, "'" + dir.string() +
                                               "' holds a launch (config.json, traces/): an "
                                               "experiment there would mix with it; give "
                                               "another " +
                                               option);
}

OutLock::~OutLock() {
  if (fd_ >= 0) ::close(fd_);
}

OutLock::OutLock(OutLock&& other) noexcept : fd_(other.fd_) {
  other.fd_ = -1;
}

}  // namespace tasknet::runtime
