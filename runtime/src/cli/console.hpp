#pragma once
// Terminal output helpers for the command line: progress lines on stderr and number formatting.

#include <chrono>
#include <cstddef>
#include <string>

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

enum ExitCode { kOk = 0, kBadInput = 1, kBadUsage = 2, kIncomplete = 3, kInterrupted = 130 };

}  // namespace tasknet::runtime::cli
