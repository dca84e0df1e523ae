#pragma once
// One DDS domain per team on this machine: a launch holds an exclusive lock on a file named after
// its domain for as long as it or any process of its team lives (the team inherits the lock), so
// that two launches never meet on one domain. Teams on other machines are kept apart by the team
// id in their topic names instead.
//
//   DomainLock lock = DomainLock::acquire(requested);  // requested < 0: the first free domain
//   run_team(lock.domain());

#include <string>

namespace tasknet::runtime {

class DomainLock {
 public:
  // requested ≥ 0: that domain, or an InputError naming --domain when another launch holds it;
  // requested < 0: the first free one of 160..199, starting from one chosen by the process id.
  static DomainLock acquire(int requested);
  ~DomainLock();
  DomainLock(DomainLock&& other) noexcept;
  DomainLock& operator=(DomainLock&&) = delete;
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;

  int domain() const { return domain_; }
  // Close-on-exec: only the team's processes inherit it (process::ChildOptions::keep_fd), so a
  // team started beside it by the same launcher never holds this domain.
  int fd() const { return fd_; }

 private:
  DomainLock(int domain, int fd) : domain_(domain), fd_(fd) {}
  int domain_;
  int fd_;
};

// A team id no other launch uses: the scenario's name and a random suffix ("PASS-3f9a12bc").
std::string unique_team_id(const std::string& scenario_name);

}  // namespace tasknet::runtime
