// The monitor's latency from a robot's firing to the browser showing it: the three-robot
// coordinated soccer (case B, GSPN world) launched with --monitor, its page open in headless
// Chromium (driven over the DevTools protocol) for the whole run. The page measures, for every
// plan state it is pushed, the time from the robot writing it (its trace line's wall clock) to
// its display (both clocks are this machine's).
//
//   build/bench/bench_monitor_latency [EPISODES] [MODE]   (default 20, lockstep)
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "support/browser.hpp"
#include "support/process.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  const std::string episodes = argc > 1 ? argv[1] : "20";
  const std::string mode = argc > 2 ? argv[2] : "lockstep";
  const fs::path dir = tasknet::testing::fresh_directory("monitor-latency");
  const std::string port = std::to_string(18000 + ::getpid() % 1000);
  tasknet::testing::Child launch(
      {TASKNET_BINARY,
       "launch",
       std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml",
       "--set",
       "case=B",
       "--world",
       "gspn",
       "--episodes",
       episodes,
       "--max-time",
       "20",
       "--mode",
       mode,
       "--seed",
       "7",
       "--no-prediction",
       "--no-progress",
       "--monitor",
       port,
       "-o",
       (dir / "run").string()});
  const fs::path ready = dir / "run" / "logs" / "monitor.address";
  for (int i = 0; i < 1200 && !fs::exists(ready); ++i) std::this_thread::sleep_for(50ms);
  if (!fs::exists(ready)) {
    std::fprintf(stderr, "the monitor did not start:\n%s\n", launch.err().c_str());
    return 1;
  }
  tasknet::testing::HeadlessBrowser browser(dir / "profile");
  browser.open("http://127.0.0.1:" + port + "/");
  const int status = launch.wait(3600s);
  const auto value = [&](const char* key) {
    return browser.evaluate(std::string("document.getElementById('latency').dataset.") + key)
        .get<std::string>();
  };
  std::printf(
      "launch exit %d; %s plan states shown; firing → display: median %s ms, p95 %s ms, "
      "max %s ms\n",
      status, value("count").c_str(), value("median").c_str(), value("p95").c_str(),
      value("max").c_str());
  return status;
}
