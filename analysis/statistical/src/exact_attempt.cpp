#include "tasknet/statistical/exact_attempt.hpp"

#include <chrono>

namespace tasknet::analysis {

ExactAttempt::ExactAttempt(const std::atomic<bool>* outer, double seconds)
    : outer_(outer), seconds_(seconds) {
  watchdog_ = std::thread([this] {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(seconds_ > 0 ? seconds_ : 1e9));
    std::unique_lock lock(mutex_);
    while (!finished_) {
      // The caller's flag is polled: a Ctrl-C reaches the analysis within 50 ms.
      done_.wait_for(lock, std::chrono::milliseconds(50));
      if (finished_) break;
      if (outer_ != nullptr && outer_->load()) cancel_ = true;
      if (seconds_ > 0 && std::chrono::steady_clock::now() >= deadline && !cancel_) {
        expired_ = true;
        cancel_ = true;
      }
    }
  });
}

ExactAttempt::~ExactAttempt() {
  {
    std::lock_guard lock(mutex_);
    finished_ = true;
  }
  done_.notify_all();
  watchdog_.join();
}

}  // namespace tasknet::analysis
