#pragma once

#include <atomic>

namespace tasknet::comm {
class DdsRuntime;
}

namespace tasknet::runtime {

// The `tasknet` command. `interrupted` is set by the caller's signal handler; long work checks it
// and stops cleanly (exit status 130). Exit status: 0 success, 1 bad input, 2 bad usage, 3 the
// analysis could not be completed (unbounded net, solver did not converge, ...), 130 interrupted.
// `dds` is the process's one Fast DDS owner, created in main().
int run_tasknet(int argc, char** argv, const std::atomic<bool>& interrupted, comm::DdsRuntime& dds);

}  // namespace tasknet::runtime
