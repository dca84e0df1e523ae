#include <csignal>

#include "tasknet/cli/cli.hpp"
#include "tasknet/comm/dds.hpp"

namespace {
std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) {
  g_interrupted.store(true);
}
}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  tasknet::comm::DdsRuntime dds;
  return tasknet::runtime::run_tasknet(argc, argv, g_interrupted, dds);
}
