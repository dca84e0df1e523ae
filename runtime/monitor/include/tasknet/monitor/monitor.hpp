#pragma once
// tasknet monitor: a live view of a running team in the browser, or the replay of a finished run.
// A passive participant: it only reads (the robots' and the world's trace lines over DDS, or the
// traces of a run directory) and serves one self-contained page on 127.0.0.1 (docs/monitor.md).
//
//   MonitorOptions o;
//   o.domain = 7;        // live: the team on DDS domain 7 (its team id found by discovery)
//   o.port = 8080;
//   run_monitor(o, interrupted, dds);  // serves http://127.0.0.1:8080/ until interrupted
//
//   o.run_dir = "runs/pass";  // replay: the run's traces, with a step slider

#include <atomic>
#include <memory>
#include <string>

#include "tasknet/comm/participant_options.hpp"
#include "tasknet/core/observer.hpp"

namespace tasknet::comm {
class DdsRuntime;
}

namespace tasknet::runtime {

struct MonitorOptions {
  std::string run_dir;  // replay this finished run (no DDS); or, with `live`, the launch's run
  bool live = true;     // watch the team on DDS (false: replay run_dir)
  comm::ParticipantOptions dds;  // domain, team, transport, security, discovery server
  bool team_given = false;
  std::string bind = "127.0.0.1";
  int port = 8080;         // 0: any free port (printed)
  double wait = 10;        // live: seconds to wait for a team before giving up
  bool once = false;       // live: stop when the team has stopped (every process wrote its 'stop')
  std::string ready_file;  // written with the page's address once it is served (for scripts)
  // Where its messages and warnings go (the page's address, a trace's errors, no team heard).
  std::shared_ptr<RunObserver> observer = std::make_shared<RunObserver>();
};

// Why `bind`:`port` cannot be listened on ("Address already in use", ...), or empty.
std::string monitor_port_problem(const std::string& bind, int port);

// Serves the page until interrupted (or, with `once`, until the team stopped). Exit status:
// 0 done, 1 bad input (unknown run directory, port in use), 4 no team on the domain, 130
// interrupted. Throws tasknet::InputError on bad input before anything is served.
int run_monitor(const MonitorOptions& options, const std::atomic<bool>& interrupted,
                comm::DdsRuntime& dds);

}  // namespace tasknet::runtime
