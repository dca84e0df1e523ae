#pragma once
// --engine auto: the exact analysis is tried within a budget of markings and seconds, and the
// statistical engine answers when the attempt passes it. The attempt's cancel flag is set when
// the seconds run out or when the caller's own flag (Ctrl-C) is set; afterwards the attempt says
// which of the two stopped it.
//
//   ExactAttempt attempt(&interrupted, 10.0);
//   request.exploration.cancel = request.solver.cancel = request.transient.cancel = attempt.flag();
//   request.exploration.max_states = 5'000'000;
//   const AnalysisResult r = analyse(net, request);
//   if (attempt.interrupted()) ...;            // Ctrl-C
//   else if (attempt.expired() || r.status == ExplorationStatus::kLimitReached) simulate(...);

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace tasknet::analysis {

struct AutoBudget {
  std::uint64_t markings = 5'000'000;
  double seconds = 10;
};

class ExactAttempt {
 public:
  // `outer` may be null; seconds ≤ 0: no time limit.
  ExactAttempt(const std::atomic<bool>* outer, double seconds);
  ~ExactAttempt();
  ExactAttempt(const ExactAttempt&) = delete;
  ExactAttempt& operator=(const ExactAttempt&) = delete;

  const std::atomic<bool>* flag() const { return &cancel_; }
  bool expired() const { return expired_.load(); }
  bool interrupted() const { return outer_ != nullptr && outer_->load(); }
  double seconds() const { return seconds_; }

 private:
  const std::atomic<bool>* outer_;
  double seconds_;
  std::atomic<bool> cancel_{false}, expired_{false};
  std::mutex mutex_;
  std::condition_variable done_;
  bool finished_ = false;
  std::thread watchdog_;
};

}  // namespace tasknet::analysis
