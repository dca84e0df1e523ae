#pragma once
// Terminal output helpers for the command line: progress lines on stderr and number formatting.

#include <chrono>
#include <cstddef>
#include <string>

#include "tasknet/core/diagnostic.hpp"

namespace tasknet::runtime::cli {

// A progress line on stderr: rewritten in place on a terminal, a plain line every few seconds
// otherwise; silent when disabled.
class ProgressLine {
 public:
  explicit ProgressLine(bool enabled);
  ~ProgressLine();
  void update(const std::string& text);
  void finish();

 private:
  bool enabled_;
  bool terminal_;
  bool dirty_ = false;
  std::chrono::steady_clock::time_point last_;
};

std::size_t resident_bytes();
std::string human_bytes(double bytes);
std::string human_count(double count);
std::string fixed(double value, int digits);

using exit_status::kBadInput;
using exit_status::kBadUsage;
using exit_status::kIncomplete;
using exit_status::kInterrupted;
using exit_status::kOk;
using exit_status::kRunFailed;

}  // namespace tasknet::runtime::cli
