#pragma once
// tasknet-sim: the world process. It owns simulated time and publishes the clock and the world
// predicates, receives the robots' action commands, and runs episodes. In lockstep it advances
// only after every robot acknowledged the last update, to the earliest of its own next event
// and the robots' (an observation, a message due), so runs are reproducible for a seed.

#include <atomic>

namespace tasknet::comm {
class DdsRuntime;
}

namespace tasknet::sim_ode {

class OdeLibrary;

// Exit status: 0 all episodes done, 1 bad input, 2 bad usage, 4 run-time failure (a robot lost
// or silent, DDS), 130 interrupted.
// `ode` is the process's one ODE initialisation and `dds` its one Fast DDS owner, both made in
// main().
int sim_main(int argc, char** argv, const std::atomic<bool>& interrupted, comm::DdsRuntime& dds,
             const OdeLibrary& ode);

}  // namespace tasknet::sim_ode
