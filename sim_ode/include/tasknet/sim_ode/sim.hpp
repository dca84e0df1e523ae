#pragma once
// The world process: the ODE soccer field and the GSPN world. Filled in by the world work.

namespace tasknet::sim_ode {

const char* library_name();

}  // namespace tasknet::sim_ode
