#include "lock_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace tasknet::runtime {

LockFile open_lock_file(const std::string& path, const std::string& purpose) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666);
  if (fd < 0) {
    const int saved = errno;
    throw std::runtime_error("cannot open " + path + " to reserve " + purpose + ": " +
                             (saved == ELOOP ? std::string("it is a symbolic link (remove it)")
                                             : std::string(std::strerror(saved))));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_nlink != 1) {
    ::close(fd);
    throw std::runtime_error("cannot use " + path + " to reserve " + purpose +
                             ": it is not a regular file of its own (remove it)");
  }
  LockFile lock{fd, st.st_uid == ::geteuid()};
  if (lock.own) ::fchmod(fd, 0666);  // the umask may have narrowed it
  return lock;
}

}  // namespace tasknet::runtime
