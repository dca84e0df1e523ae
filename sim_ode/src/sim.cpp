#include "tasknet/sim_ode/sim.hpp"

namespace tasknet::sim_ode {

const char* library_name() { return "tasknet_sim_ode"; }

}  // namespace tasknet::sim_ode
