#include "tasknet/comm/dds.hpp"
#include "tasknet/core/program.hpp"
#include "tasknet/sim_ode/field.hpp"
#include "tasknet/sim_ode/world.hpp"

int main(int argc, char** argv) {
  const std::atomic<bool>& interrupted = tasknet::install_interrupt_handlers();
  const tasknet::sim_ode::OdeLibrary ode;
  tasknet::comm::DdsRuntime dds;
  return tasknet::sim_ode::sim_main(argc, argv, interrupted, dds, ode);
}
