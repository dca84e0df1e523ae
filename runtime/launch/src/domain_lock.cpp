#include "domain_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "lock_file.hpp"
#include "tasknet/core/diagnostic.hpp"

namespace tasknet::runtime {
namespace {

constexpr int kFirstAutomatic = 160;
constexpr int kAutomaticCount = 40;  // 160..199: tests and users fix 200 and above

std::string lock_path(int domain) {
  return (std::filesystem::temp_directory_path() /
          ("tasknet-dds-domain-" + std::to_string(domain) + ".lock"))
      .string();
}

// The lock file's descriptor when this process now holds the domain, −1 when another does.
int try_lock(int domain) {
  const std::string path = lock_path(domain);
  // Close-on-exec; the team's processes are started keeping it, and hold the lock while they live.
  const int fd = open_lock_file(path, "DDS domain " + std::to_string(domain)).fd;
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return fd;
  const int saved = errno;
  ::close(fd);
  if (saved == EWOULDBLOCK) return -1;
  throw std::runtime_error("cannot lock " + path + ": " + std::strerror(saved));
}

}  // namespace

DomainLock DomainLock::acquire(int requested) {
  if (requested >= 0) {
    const int fd = try_lock(requested);
    if (fd < 0)
      throw tasknet::InputError({"--domain", 0},
                                "DDS domain " + std::to_string(requested) +
                                    " is in use by another tasknet launch on this machine; "
                                    "choose another or leave --domain out");
    return DomainLock(requested, fd);
  }
  const int start = static_cast<int>(::getpid() % kAutomaticCount);
  for (int i = 0; i < kAutomaticCount; ++i) {
    const int domain = kFirstAutomatic + (start + i) % kAutomaticCount;
    const int fd = try_lock(domain);
    if (fd >= 0) return DomainLock(domain, fd);
  }
  throw std::runtime_error(
      "every DDS domain in 160..199 is in use by a tasknet launch on this "
      "machine; give one with --domain");
}

DomainLock::DomainLock(DomainLock&& other) noexcept : domain_(other.domain_), fd_(other.fd_) {
  other.fd_ = -1;
}

DomainLock::~DomainLock() {
  if (fd_ >= 0) ::close(fd_);
}

std::string unique_team_id(const std::string& scenario_name) {
  std::random_device entropy;
  char suffix[16];
  std::snprintf(suffix, sizeof suffix, "%08x", static_cast<unsigned>(entropy()));
  std::string name;
  for (char c : scenario_name)
    name += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  return (name.empty() ? "team" : name) + "-" + suffix;
}

}  // namespace tasknet::runtime
