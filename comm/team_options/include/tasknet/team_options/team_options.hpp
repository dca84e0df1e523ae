#pragma once
// The options the team's programs share — tasknet launch, tasknet-robot and tasknet-sim — each
// defined once: a struct per role registers its options with a CLI11 command and writes itself
// back as a command line, so that tasknet launch starts its children with the definitions they
// parse.
//
//   team_options::RobotRunOptions robot;          // what a robot process is told
//   robot.add_to(app);                            // tasknet-robot: --scenario, --seed, --loss, …
//   …
//   std::vector<std::string> argv = {"tasknet-robot"};
//   robot.write(argv);                            // tasknet launch: the same options, as text
//
// The names (world, pace, restart policy) are read once, where they enter: on the command line
// (a usage error, exit 2) or in a file (an error at its line, exit 1).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tasknet/comm/faults.hpp"
#include "tasknet/comm/participant_options.hpp"
#include "tasknet/core/diagnostic.hpp"

namespace CLI {
class App;
}

namespace tasknet::team_options {

using Arguments = std::vector<std::string>;

// Where a team's episodes run: the GSPN world (the scenario's own models) or the ODE field.
enum class World { kGspn, kOde };
// The world's pace (--mode): as fast as the robots settle, real time, or K times real time.
struct Pace {
  enum class Kind { kLockstep, kRealtime, kFactor };
  Kind kind = Kind::kLockstep;
  double factor = 1;  // kFactor: simulated seconds per wall-clock second
  // Simulated seconds per wall-clock second; 0: as fast as the robots settle.
  double speed() const;
  bool operator==(const Pace&) const = default;
};
// What tasknet launch does with a robot process that dies.
enum class RestartPolicy { kNone, kRestart };

// Each throws tasknet::InputError(where, prefix + "'TEXT'; expected …").
World parse_world(const std::string& text, const SourceLocation& where,
                  const std::string& prefix = "");
Pace parse_pace(const std::string& text, const SourceLocation& where,
                const std::string& prefix = "");
RestartPolicy parse_restart(const std::string& text, const SourceLocation& where,
                            const std::string& prefix = "");
std::string name(World world);
std::string name(const Pace& pace);
std::string name(RestartPolicy policy);

// --world gspn|ode (tasknet-sim, tasknet launch, tasknet lint).
void add_world_option(CLI::App& app, World& world, const std::string& help);

// --restart none|restart (tasknet launch).
void add_restart_option(CLI::App& app, RestartPolicy& policy);

// --set KEY=VALUE (repeatable), an override of a scenario value; the same in every program.
void add_set_option(CLI::App& app, std::vector<std::string>& sets, const std::string& help);

// What a robot or the world writes to stderr: --log-level LEVEL, or --quiet (warnings and
// errors). Neither: info.
struct LogOptions {
  std::string level;
  bool quiet = false;
  void add_to(CLI::App& app);
  void write(Arguments& argv) const;
  // trace, debug, info, warn, error or off.
  std::string effective_level() const;
};

// The episodes of a run, as tasknet-sim runs them and tasknet launch asks for them.
struct EpisodeOptions {
  World world = World::kGspn;
  std::string field;  // ODE field file; empty: the built-in field
  int episodes = 1;
  std::uint64_t seed = 1;
  Pace mode;
  double max_time = 300;   // simulated seconds after which an episode ends
  std::string until;       // a measure name or condition that ends an episode
  int liveness_ms = 1000;  // silence after which a robot is declared lost
  void add_to(CLI::App& app);
  void write(Arguments& argv) const;
};

// The faults on the robots' links, as tasknet-robot injects them and tasknet launch asks for
// (tasknet comm send: the loss and the delay only).
struct LinkFaultOptions {
  enum class Scope { kAll, kLossAndDelay };
  std::optional<double> loss;           // drop probability on every link
  std::string delay;                    // none | fixed:D | exponential:MEAN | uniform:MIN:MAX
  std::string burst;                    // MEAN_LOSS:MEAN_BURST_LENGTH
  std::vector<std::string> partitions;  // ROBOT-ROBOT@START:DURATION (or EARLIEST..LATEST)
  void add_to(CLI::App& app, Scope scope = Scope::kAll);
  // Throws tasknet::InputError naming --burst when both a burst and a loss are given.
  void check() const;
  void write(Arguments& argv) const;
};

// The older spelling of a delay law, still read by tasknet-robot and tasknet comm send: a plain
// number in --delay with --delay-law LAW, --delay-rate MU and --delay-max S.
struct OlderDelayOptions {
  std::string law = "none";
  double rate = 1, delay_max = 0;
  bool law_given = false;
  void add_to(CLI::App& app);
  // The law of `faults.delay` read with these (comm::make_link_faults), with `loss`.
  comm::LinkFaults link_faults(double loss, const LinkFaultOptions& faults) const;
};

// Everything tasknet launch tells one robot process (tasknet-robot reads the same options).
struct RobotRunOptions {
  std::string scenario;
  std::vector<std::string> sets;
  std::string robot;
  std::uint64_t seed = 1;
  std::string trace;
  int liveness_ms = 1000;  // without a heartbeat from a peer for this long, it is unreachable
  std::optional<std::uint64_t> partition_seed;  // of random partition starts (default: seed)
  bool collect = false;                         // the data collection experiment (§7.1)
  LinkFaultOptions faults;
  comm::ParticipantOptions dds;
  bool team_given = false;  // --team given; else the scenario's name
  LogOptions log;
  void add_to(CLI::App& app);
  void write(Arguments& argv) const;
};

// Everything tasknet launch tells the world process (tasknet-sim reads the same options).
struct WorldRunOptions {
  std::string scenario;
  std::vector<std::string> sets;
  EpisodeOptions episode;
  std::string trace;
  double rejoin_timeout = 0;  // > 0: a lost robot aborts its episode and may come back
  // ODE: an episode without any change for this long ends as "stalled".
  double stall_time = 20;
  comm::ParticipantOptions dds;
  bool team_given = false;  // --team given; else the scenario's name
  LogOptions log;
  void add_to(CLI::App& app);
  void write(Arguments& argv) const;
};

}  // namespace tasknet::team_options
