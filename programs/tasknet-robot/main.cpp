#include "tasknet/comm/dds.hpp"
#include "tasknet/core/program.hpp"
#include "tasknet/robot/robot.hpp"

int main(int argc, char** argv) {
  const std::atomic<bool>& interrupted = tasknet::install_interrupt_handlers();
  tasknet::comm::DdsRuntime dds;
  return tasknet::runtime::robot_main(argc, argv, interrupted, dds);
}
