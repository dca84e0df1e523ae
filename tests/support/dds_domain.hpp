#pragma once
// DDS domains for one test: a block of consecutive domain ids that no other test on this machine
// holds while the object lives, so that tests run in parallel (ctest --parallel) never meet on a
// domain. Each id is an exclusive lock on a file in the system's temporary directory, released
// when the object goes or the test process dies. Ids come from 81..159 and 200..232: apart from
// the launcher's automatic 160..199 and from 0..80, left to people working on the machine.
//
//   const testing::DdsDomains domain;  // one id
//   run_process({TASKNET_BINARY, "launch", scenario, "--domain", domain.text(), ...});
//   const testing::DdsDomains two(2);  // two.id(0) and two.id(1) == two.id(0) + 1

#include <string>
#include <vector>

namespace tasknet::testing {

class DdsDomains {
 public:
  // Waits up to two minutes for a free block; throws std::runtime_error after that.
  explicit DdsDomains(int count = 1);
  ~DdsDomains();
  DdsDomains(const DdsDomains&) = delete;
  DdsDomains& operator=(const DdsDomains&) = delete;

  int id(int i = 0) const { return ids_.at(static_cast<std::size_t>(i)); }
  std::string text(int i = 0) const { return std::to_string(id(i)); }

 private:
  std::vector<int> ids_;
  std::vector<int> fds_;
};

}  // namespace tasknet::testing
