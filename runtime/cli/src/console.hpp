#pragma once
// Terminal output helpers for the command line: progress lines on stderr and number formatting.

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/observer.hpp"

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

// A run's progress, messages and warnings on stderr: the progress line rewritten in place on a
// terminal, every line kept otherwise. The points of an experiment may report at once.
class ConsoleObserver : public RunObserver {
 public:
  ConsoleObserver();
  bool live() const override { return terminal_; }
  void progress(const std::string& line) override;
  void end_progress() override;
  void message(const std::string& text) override;
  void warning(const std::string& line) override;

 private:
  void end_open_line();  // with the mutex held
  const bool terminal_;
  bool open_ = false;  // a progress line is shown in place, without its newline
  std::mutex mutex_;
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
