#include <csignal>

#include "tasknet/comm/dds.hpp"
#include "tasknet/robot/robot.hpp"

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
  return tasknet::runtime::robot_main(argc, argv, g_interrupted, dds);
}
