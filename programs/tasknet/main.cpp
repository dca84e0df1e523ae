#include "tasknet/cli/cli.hpp"
#include "tasknet/comm/dds.hpp"
#include "tasknet/core/program.hpp"

int main(int argc, char** argv) {
  const std::atomic<bool>& interrupted = tasknet::install_interrupt_handlers();
  tasknet::comm::DdsRuntime dds;
  return tasknet::runtime::run_tasknet(argc, argv, interrupted, dds);
}
