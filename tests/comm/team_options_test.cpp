// The team's shared options are defined once: what tasknet launch writes for a child is what the
// child reads back, option for option.

#include "tasknet/team_options/team_options.hpp"

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>

#include "support/expect_error.hpp"

namespace tasknet::team_options {
namespace {

// Parses a command line written by write() with the options add_to() registers.
template <class Options>
Options read_back(const Arguments& written) {
  Options read;
  CLI::App app;
  read.add_to(app);
  std::vector<const char*> argv = {"program"};
  for (const std::string& a : written) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return read;
}

comm::ParticipantOptions changed_dds() {
  comm::ParticipantOptions dds;
  dds.domain = 17;
  dds.team = "blue";
  dds.transport = "lossy-udp";
  dds.drop_data = 5;
  dds.drop_heartbeat = 6;
  dds.drop_acknack = 7;
  dds.drop_seed = 9;
  dds.any_interface = true;
  dds.discovery_server = "127.0.0.1:11811";
  dds.lease_ms = 4000;
  dds.security_dir = "/certs";
  return dds;
}

void expect_same_dds(const comm::ParticipantOptions& a, const comm::ParticipantOptions& b) {
  EXPECT_EQ(a.domain, b.domain);
  EXPECT_EQ(a.team, b.team);
  EXPECT_EQ(a.transport, b.transport);
  EXPECT_EQ(a.drop_data, b.drop_data);
  EXPECT_EQ(a.drop_heartbeat, b.drop_heartbeat);
  EXPECT_EQ(a.drop_acknack, b.drop_acknack);
  EXPECT_EQ(a.drop_seed, b.drop_seed);
  EXPECT_EQ(a.any_interface, b.any_interface);
  EXPECT_EQ(a.discovery_server, b.discovery_server);
  EXPECT_EQ(a.lease_ms, b.lease_ms);
  EXPECT_EQ(a.security_dir, b.security_dir);
}

TEST(TeamOptions, ARobotReadsBackEveryOptionTheLauncherWrites) {
  RobotRunOptions r;
  r.scenario = TASKNET_SOURCE_DIR "/configs/thesis/pass.yaml";
  r.sets = {"comm.loss=0.2", "rates.R1PassBallToR2.s1=2"};
  r.robot = "R2";
  r.seed = 18446744073709551615ull;
  r.trace = "/tmp/R2.jsonl";
  r.liveness_ms = 2500;
  r.partition_seed = 0;
  r.collect = true;
  r.faults.loss = 0.125;
  r.faults.delay = "uniform:0.1:0.3";
  r.faults.partitions = {"R1-R2@5:10", "R1-R2@1..4:2"};
  r.dds = changed_dds();
  r.team_given = true;
  r.log.level = "debug";
  Arguments argv;
  r.write(argv);
  const RobotRunOptions b = read_back<RobotRunOptions>(argv);
  EXPECT_EQ(b.scenario, r.scenario);
  EXPECT_EQ(b.sets, r.sets);
  EXPECT_EQ(b.robot, r.robot);
  EXPECT_EQ(b.seed, r.seed);
  EXPECT_EQ(b.trace, r.trace);
  EXPECT_EQ(b.liveness_ms, r.liveness_ms);
  EXPECT_EQ(b.partition_seed, r.partition_seed);
  EXPECT_EQ(b.collect, r.collect);
  EXPECT_EQ(b.faults.loss, r.faults.loss);
  EXPECT_EQ(b.faults.delay, r.faults.delay);
  EXPECT_EQ(b.faults.partitions, r.faults.partitions);
  expect_same_dds(b.dds, r.dds);
  EXPECT_TRUE(b.team_given);
  EXPECT_EQ(b.log.level, "debug");
  EXPECT_FALSE(b.log.quiet);
  // A burst excludes --loss: the two are written and read alone.
  RobotRunOptions bursty = r;
  bursty.faults.loss.reset();
  bursty.faults.burst = "0.3:3";
  Arguments bursty_argv;
  bursty.write(bursty_argv);
  const RobotRunOptions c = read_back<RobotRunOptions>(bursty_argv);
  EXPECT_EQ(c.faults.burst, "0.3:3");
  EXPECT_FALSE(c.faults.loss);
}

TEST(TeamOptions, TheWorldReadsBackEveryOptionTheLauncherWrites) {
  WorldRunOptions w;
  w.scenario = TASKNET_SOURCE_DIR "/configs/thesis/pass.yaml";
  w.sets = {"robots=3"};
  w.episode.world = World::kOde;
  w.episode.field = "/fields/small.yaml";
  w.episode.episodes = 12;
  w.episode.seed = 99;
  w.episode.mode = {Pace::Kind::kFactor, 2.5};
  w.episode.max_time = 42.5;
  w.episode.until = "#action.R2StandBy > 0";
  w.episode.liveness_ms = 700;
  w.trace = "/tmp/world.jsonl";
  w.rejoin_timeout = 30;
  w.stall_time = 7.25;
  w.dds = changed_dds();
  w.team_given = true;
  w.log.quiet = true;
  Arguments argv;
  w.write(argv);
  const WorldRunOptions b = read_back<WorldRunOptions>(argv);
  EXPECT_EQ(b.scenario, w.scenario);
  EXPECT_EQ(b.sets, w.sets);
  EXPECT_EQ(b.episode.world, World::kOde);
  EXPECT_EQ(b.episode.field, w.episode.field);
  EXPECT_EQ(b.episode.episodes, 12);
  EXPECT_EQ(b.episode.seed, 99u);
  EXPECT_EQ(b.episode.mode, w.episode.mode);
  EXPECT_EQ(b.episode.max_time, 42.5);
  EXPECT_EQ(b.episode.until, w.episode.until);
  EXPECT_EQ(b.episode.liveness_ms, 700);
  EXPECT_EQ(b.trace, w.trace);
  EXPECT_EQ(b.rejoin_timeout, 30);
  EXPECT_EQ(b.stall_time, 7.25);
  expect_same_dds(b.dds, w.dds);
  EXPECT_TRUE(b.team_given);
  EXPECT_TRUE(b.log.quiet);
  // Defaults written are defaults read.
  WorldRunOptions plain;
  plain.scenario = w.scenario;
  Arguments plain_argv;
  plain.write(plain_argv);
  const WorldRunOptions d = read_back<WorldRunOptions>(plain_argv);
  EXPECT_EQ(d.episode.world, World::kGspn);
  EXPECT_EQ(d.episode.mode, Pace{});
  EXPECT_FALSE(d.team_given);
  EXPECT_EQ(d.dds.team, comm::ParticipantOptions{}.team);
}

// A name is read once where it enters, with one wording: on the command line as a usage error,
// in a file at its line.
TEST(TeamOptions, NamesAreReadWithOneWording) {
  EXPECT_EQ(parse_pace("realtime", {"f", 1}).speed(), 1);
  EXPECT_EQ(parse_pace("factor:4", {"f", 1}).speed(), 4);
  EXPECT_EQ(parse_pace("lockstep", {"f", 1}).speed(), 0);
  EXPECT_EQ(name(parse_pace("factor:0.5", {"f", 1})), "factor:0.5");
  testing::expect_input_error(
      [] {
        parse_world("moon", {"run.yaml", 3}, "'world': ");
      },
      "run.yaml:3: error: 'world': 'moon'; expected gspn or ode");
  testing::expect_input_error(
      [] {
        parse_pace("factor:-1", {"run.yaml", 4});
      },
      "run.yaml:4: error: 'factor:-1'; the factor must be a positive "
      "number");
  testing::expect_input_error(
      [] {
        parse_pace("fast", {"run.yaml", 4});
      },
      "run.yaml:4: error: 'fast'; expected lockstep, realtime or factor:K");
  testing::expect_input_error(
      [] {
        parse_restart("always", {"run.yaml", 5});
      },
      "run.yaml:5: error: 'always'; expected none or restart");
  WorldRunOptions w;
  CLI::App app;
  w.add_to(app);
  const char* argv[] = {"tasknet-sim", "--scenario", TASKNET_SOURCE_DIR "/configs/thesis/pass.yaml",
                        "--world", "moon"};
  try {
    app.parse(5, argv);
    ADD_FAILURE() << "--world moon was taken";
  } catch (const CLI::ValidationError& e) {
    EXPECT_EQ(std::string(e.what()), "--world: error: 'moon'; expected gspn or ode");
  }
}

}  // namespace
}  // namespace tasknet::team_options
