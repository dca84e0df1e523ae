#include "dds_domain.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>
#include <utility>

namespace tasknet::testing {
namespace {

// Blocks of ids the tests may use; a block never spans two ranges.
constexpr std::pair<int, int> kRanges[] = {{81, 159}, {200, 232}};

// The lock file's descriptor when this process now holds `domain`, -1 when another does.
int try_lock(int domain) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("tasknet-test-dds-domain-" + std::to_string(domain) + ".lock"))
                               .string();
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666);
  if (fd < 0) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  ::fchmod(fd, 0666);  // another user's test run may take the id after this one
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return fd;
  ::close(fd);
  return -1;
}

// Every first id of a block of `count` inside one range.
std::vector<int> block_starts(int count) {
  std::vector<int> starts;
  for (const auto& [first, last] : kRanges)
    for (int d = first; d + count - 1 <= last; ++d) starts.push_back(d);
  return starts;
}

}  // namespace

DdsDomains::DdsDomains(int count) {
  if (count < 1) throw std::invalid_argument("DdsDomains: count must be at least 1");
  const std::vector<int> starts = block_starts(count);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(2);
  // Starting from a place chosen by the process id spreads parallel tests over the ids at once.
  const std::size_t offset = static_cast<std::size_t>(::getpid()) % starts.size();
  for (;;) {
    for (std::size_t i = 0; i < starts.size(); ++i) {
      const int start = starts[(offset + i) % starts.size()];
      for (int d = start; d < start + count; ++d) {
        const int fd = try_lock(d);
        if (fd < 0) break;
        ids_.push_back(d);
        fds_.push_back(fd);
      }
      if (static_cast<int>(ids_.size()) == count) return;
      for (const int fd : fds_) ::close(fd);
      ids_.clear();
      fds_.clear();
    }
    if (std::chrono::steady_clock::now() > give_up)
      throw std::runtime_error("DdsDomains: no block of " + std::to_string(count) +
                               " free DDS domains in 81..159 or 200..232 for two minutes");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

DdsDomains::~DdsDomains() {
  for (const int fd : fds_) ::close(fd);
}

}  // namespace tasknet::testing
