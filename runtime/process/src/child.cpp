#include "tasknet/process/child.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace tasknet::process {
namespace {

using Clock = std::chrono::steady_clock;

int exit_status(int wait_status) {
  return WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
}

// The two ends of where one stream goes: the child's end, and the parent's read end of a pipe
// (-1 for a file).
struct Stream {
  int child_end = -1;
  int parent_end = -1;
};

Stream open_stream(const std::string& file) {
  if (!file.empty()) {
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw std::runtime_error("cannot create " + file + ": " + std::strerror(errno));
    return {fd, -1};
  }
  int ends[2];
  if (::pipe2(ends, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("cannot create a pipe: ") + std::strerror(errno));
  ::fcntl(ends[0], F_SETFL, O_NONBLOCK);
  return {ends[1], ends[0]};
}

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// In the child, between fork and exec: only async-signal-safe calls.
[[noreturn]] void become(const std::vector<char*>& args, const ChildOptions& o, pid_t parent,
                         int out, int err) {
  if (o.own_process_group) ::setpgid(0, 0);
  if (o.die_with_parent) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);  // the parent is already gone
  }
  ::dup2(out, STDOUT_FILENO);
  ::dup2(err, STDERR_FILENO);
  if (o.keep_fd >= 0) ::fcntl(o.keep_fd, F_SETFD, 0);  // clear FD_CLOEXEC in this child only
  ::execvp(args[0], args.data());
  const char* msg = "exec failed\n";
  (void)!::write(STDERR_FILENO, msg, std::strlen(msg));
  ::_exit(127);
}

}  // namespace

Child::Child(const std::vector<std::string>& argv, const ChildOptions& options) {
  if (argv.empty()) throw std::invalid_argument("Child: an empty argument vector");
  Stream out = open_stream(options.out_file);
  Stream err;
  try {
    err = open_stream(options.err_file);
  } catch (...) {
    close_fd(out.child_end);
    close_fd(out.parent_end);
    throw;
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ == 0) become(args, options, parent, out.child_end, err.child_end);
  const int fork_errno = errno;
  close_fd(out.child_end);
  close_fd(err.child_end);
  out_fd_ = out.parent_end;
  err_fd_ = err.parent_end;
  if (pid_ < 0) {
    close_fd(out_fd_);
    close_fd(err_fd_);
    throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(fork_errno));
  }
}

Child::~Child() {
  if (!reaped_ && pid_ > 0) kill_and_reap();
  close_fd(out_fd_);
  close_fd(err_fd_);
}

void Child::kill_and_reap() {
  ::kill(pid_, SIGKILL);
  int st = 0;
  ::waitpid(pid_, &st, 0);
  reaped_ = true;
  status_ = 128 + SIGKILL;
}

bool Child::running() {
  if (reaped_) return false;
  int st = 0;
  if (::waitpid(pid_, &st, WNOHANG) != pid_) return true;
  reaped_ = true;
  status_ = exit_status(st);
  return false;
}

void Child::signal(int sig) {
  if (running()) ::kill(pid_, sig);
}

int Child::stop(std::chrono::milliseconds grace) {
  if (!running()) return status_;
  ::kill(pid_, SIGTERM);
  const auto deadline = Clock::now() + grace;
  while (running() && Clock::now() < deadline) pump(10);
  if (running()) kill_and_reap();
  return status_;
}

bool Child::wait_for_exit(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (running()) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return false;
    pump(static_cast<int>(std::min<long long>(left.count(), 20)));
  }
  return true;
}

int Child::wait(std::chrono::milliseconds timeout) {
  if (!wait_for_exit(timeout)) kill_and_reap();
  pump(0);
  return status_;
}

void Child::pump(int timeout_ms) {
  pollfd fds[2] = {{out_fd_, POLLIN, 0}, {err_fd_, POLLIN, 0}};
  if (out_fd_ < 0 && err_fd_ < 0) {
    // Nothing captured: only the wait.
    if (timeout_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
    return;
  }
  if (::poll(fds, 2, timeout_ms) <= 0) return;
  char buffer[65536];
  int* ends[2] = {&out_fd_, &err_fd_};
  std::string* into[2] = {&out_, &err_};
  for (int k = 0; k < 2; ++k) {
    if (*ends[k] < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
    for (;;) {
      const ssize_t n = ::read(*ends[k], buffer, sizeof buffer);
      if (n > 0) {
        into[k]->append(buffer, static_cast<std::size_t>(n));
        continue;
      }
      if (n == 0 || (errno != EAGAIN && errno != EINTR)) close_fd(*ends[k]);  // end of file
      break;
    }
  }
}

void Child::drain(std::chrono::milliseconds timeout) {
  auto quiet_since = Clock::now();
  while ((out_fd_ >= 0 || err_fd_ >= 0) && Clock::now() - quiet_since < timeout) {
    const std::size_t before = out_.size() + err_.size();
    pump(20);
    if (out_.size() + err_.size() != before) quiet_since = Clock::now();
  }
}

const std::string& Child::out() {
  pump(0);
  return out_;
}

const std::string& Child::err() {
  pump(0);
  return err_;
}

bool Child::wait_for_output(const std::string& needle, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    pump(20);
    if (out_.find(needle) != std::string::npos) return true;
    if (!running()) {
      drain(std::chrono::milliseconds(200));
      return out_.find(needle) != std::string::npos;
    }
  }
  return false;
}

}  // namespace tasknet::process
