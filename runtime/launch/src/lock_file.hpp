#pragma once
// Lock files in the shared temporary directory, opened so that nobody else's file can be touched
// through them: never through a symbolic link (another user could point one at a file of yours),
// only a regular file with one name, and written or re-moded only when it is this user's own.

#include <string>

namespace tasknet::runtime {

struct LockFile {
  int fd = -1;       // close-on-exec
  bool own = false;  // this user's file with a single link: it may be written and re-moded
};

// Opens `path`, creating it (mode 0666, so that another user's run can take the lock after this
// one); throws std::runtime_error naming `purpose` when it cannot, or when `path` is a symbolic
// link, not a regular file, or a file with more than one link.
LockFile open_lock_file(const std::string& path, const std::string& purpose);

}  // namespace tasknet::runtime
