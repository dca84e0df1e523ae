#include "tasknet/core/program.hpp"

#include <csignal>
#include <cstdio>
#include <new>

#include "tasknet/core/diagnostic.hpp"

namespace tasknet {
namespace {

// The one flag a signal handler may touch: lock-free, set and never cleared.
std::atomic<bool> interrupt_requested{false};

extern "C" void on_interrupt(int) {
  interrupt_requested.store(true);
}

}  // namespace

const std::atomic<bool>& install_interrupt_handlers() {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  return interrupt_requested;
}

int run_program(const std::string& program, const std::function<int()>& body, int failure_status,
                const FailureReport& report) {
  try {
    return body();
  } catch (const tasknet::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return exit_status::kBadInput;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: error: out of memory\n", program.c_str());
    return exit_status::kIncomplete;
  } catch (const std::exception& e) {
    if (report)
      report(e);
    else
      std::fprintf(stderr, "%s: error: %s\n", program.c_str(), e.what());
    return dynamic_cast<const tasknet::WriteError*>(&e) ? exit_status::kRunFailed : failure_status;
  }
}

}  // namespace tasknet
