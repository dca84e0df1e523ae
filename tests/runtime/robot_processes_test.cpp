// Real processes over real Fast DDS on loopback: tasknet-sim (the GSPN world) and two
// tasknet-robot processes run the thesis PASS. Every test has a domain id of its own
// (tests/support) and stops what it starts.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "support/dds_domain.hpp"
#include "support/process.hpp"
#include "tasknet/analysis/state_space.hpp"
#include "tasknet/framework/plan.hpp"
#include "tasknet/framework/scenario.hpp"

namespace tasknet {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Child;
using namespace std::chrono_literals;

const std::string kPass = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml";

fs::path fresh_dir(const std::string& name) {
  return testing::fresh_directory("robot_" + name);
}

std::vector<json> json_lines(std::istream& in) {
  std::vector<json> out;
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] == '{') out.push_back(json::parse(line));
  return out;
}

std::vector<json> read_lines(const fs::path& file) {
  std::ifstream in(file);
  return json_lines(in);
}

std::vector<json> stdout_lines(const std::string& text) {
  std::istringstream in(text);
  return json_lines(in);
}

struct TeamRun {
  int world_status = -1, r1_status = -1, r2_status = -1;
  std::vector<json> episodes;  // the world's per-episode lines
  std::string world_err;
  fs::path dir;
};

// The PASS team: two robots and the world (by default the GSPN world, seed 5; `world_args` replace
// those defaults).
TeamRun run_pass(const std::string& name, int episodes, std::vector<std::string> robot_args,
                 std::vector<std::string> world_args = {"--seed", "5"}) {
  TeamRun run;
  run.dir = fresh_dir(name);
  const testing::DdsDomains dds;
  const std::string d = dds.text();
  auto robot = [&](const std::string& r) {
    std::vector<std::string> argv = {TASKNET_ROBOT,
                                     "--scenario",
                                     kPass,
                                     "--robot",
                                     r,
                                     "--domain",
                                     d,
                                     "--quiet",
                                     "--trace",
                                     (run.dir / (r + ".jsonl")).string()};
    argv.insert(argv.end(), robot_args.begin(), robot_args.end());
    return argv;
  };
  Child r1(robot("R1"));
  Child r2(robot("R2"));
  std::vector<std::string> world_argv = {TASKNET_SIM,
                                         "--scenario",
                                         kPass,
                                         "--domain",
                                         d,
                                         "--episodes",
                                         std::to_string(episodes),
                                         "--trace",
                                         (run.dir / "world.jsonl").string(),
                                         "--quiet"};
  world_argv.insert(world_argv.end(), world_args.begin(), world_args.end());
  Child world(world_argv);
  run.world_status = world.wait(120s);
  run.r1_status = r1.wait(10s);
  run.r2_status = r2.wait(10s);
  run.episodes = stdout_lines(world.out());
  run.world_err = world.err();
  return run;
}

// The last plan marking each robot traced in each episode.
std::map<std::uint64_t, std::set<std::string>> last_markings(const fs::path& trace) {
  std::map<std::uint64_t, std::set<std::string>> out;
  for (const json& line : read_lines(trace)) {
    if (line["ev"] != "marking") continue;
    std::set<std::string> marked;
    for (const auto& p : line["marked"]) marked.insert(p.get<std::string>());
    out[line["episode"].get<std::uint64_t>()] = marked;
  }
  return out;
}

// The plan states (robot places marked) of the analysed net's dead markings, per robot.
std::set<std::set<std::string>> dead_plan_states(const std::string& robot) {
  const analysis::Scenario s = analysis::load_scenario(kPass);
  const analysis::ScenarioNet net = analysis::build_scenario(s);
  const analysis::PlanProgram program = analysis::PlanProgram::build(s, net.expanded, robot);
  const auto explored = analysis::explore(net.expanded.net);
  std::set<std::set<std::string>> out;
  for (analysis::StateIndex i = 0; i < explored.graph.size(); ++i) {
    if (explored.graph.kind(i) != analysis::StateKind::kDeadlock) continue;
    std::set<std::string> marked;
    for (analysis::PlaceIndex p : program.robot_places())
      if (explored.graph.tokens(i, p)) marked.insert(net.expanded.net.place(p).id);
    out.insert(marked);
  }
  return out;
}

void expect_traces_check(const TeamRun& run) {
  const auto r = testing::run_process(
      {TASKNET_BINARY, "trace", "check", (run.dir / "R1.jsonl").string(),
       (run.dir / "R2.jsonl").string(), (run.dir / "world.jsonl").string(), "--scenario", kPass},
      60s);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}

TEST(RobotProcesses, ThePassSucceedsWhenTheMessageGetsThrough) {
  const TeamRun run = run_pass("success", 3, {"--loss", "0"});
  ASSERT_EQ(run.world_status, 0) << run.world_err;
  EXPECT_EQ(run.r1_status, 0);
  EXPECT_EQ(run.r2_status, 0);
  ASSERT_EQ(run.episodes.size(), 3u);
  // pass.yaml ends a run of the team when R2 stands by after the pass (its episodes.end).
  for (const json& e : run.episodes) {
    EXPECT_EQ(e["end"], "end") << e.dump();
    EXPECT_EQ(e["measures"]["pass_success"], true) << e.dump();
  }
  for (const auto& [episode, marked] : last_markings(run.dir / "R2.jsonl"))
    EXPECT_TRUE(marked.count("R2CoordinatedReceive:a.R2StandBy")) << "episode " << episode;
  for (const auto& [episode, marked] : last_markings(run.dir / "R1.jsonl"))
    EXPECT_TRUE(marked.count("R1CoordinatedKick:a.R1StandBy")) << "episode " << episode;
  int delivered = 0;
  for (const json& line : read_lines(run.dir / "R1.jsonl"))
    delivered += line["ev"] == "comm" && line["kind"] == "delivered";
  EXPECT_EQ(delivered, 3);
  expect_traces_check(run);
}

// With DDS Security every participant may write only on its own topics (scripts/make-certs): the
// team still runs the PASS, encrypted, with the same outcomes.
TEST(RobotProcesses, AnEncryptedTeamRunsThePassOnItsOwnTopics) {
  const fs::path certs = fresh_dir("certs");
  const auto made =
      testing::run_process({std::string(TASKNET_SOURCE_DIR) + "/scripts/make-certs", certs.string(),
                            "--team", "secure", "--participants", "R1,R2,world"},
                           60s);
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const std::vector<std::string> secure = {"--team", "secure", "--security", certs.string()};
  std::vector<std::string> robot_args = {"--loss", "0"}, world_args = {"--seed", "5"};
  robot_args.insert(robot_args.end(), secure.begin(), secure.end());
  world_args.insert(world_args.end(), secure.begin(), secure.end());
  const TeamRun run = run_pass("secure", 3, robot_args, world_args);
  ASSERT_EQ(run.world_status, 0) << run.world_err;
  EXPECT_EQ(run.r1_status, 0);
  EXPECT_EQ(run.r2_status, 0);
  ASSERT_EQ(run.episodes.size(), 3u);
  for (const json& e : run.episodes) EXPECT_EQ(e["measures"]["pass_success"], true) << e.dump();
}

// A trace checked against another scenario says so (not 100 marking differences); a trace whose
// process never wrote its 'stop' line is valid as far as it goes but not called "ok".
TEST(RobotProcesses, TraceCheckNamesTheScenarioATraceWasRecordedWith) {
  const TeamRun run = run_pass("check", 2, {"--loss", "0"});
  ASSERT_EQ(run.world_status, 0) << run.world_err;
  const std::string trace = (run.dir / "R1.jsonl").string();
  const std::string soccer =
      std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml";
  const auto other =
      testing::run_process({TASKNET_BINARY, "trace", "check", trace, "--scenario", soccer}, 60s);
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_EQ(other.err, trace + ":1: error: the trace was recorded with scenario 'pass' (" + kPass +
                           "), not 'coordinated_soccer'; check it with --scenario " + kPass + "\n");
  const auto overrides = testing::run_process(
      {TASKNET_BINARY, "trace", "check", trace, "--scenario", kPass, "--set", "comm.loss=0.3"},
      60s);
  EXPECT_EQ(overrides.exit_code, 1);
  EXPECT_EQ(
      overrides.err,
      trace + ":1: error: the trace was recorded with other overrides; check it with no --set\n");

  const auto whole =
      testing::run_process({TASKNET_BINARY, "trace", "check", trace, "--scenario", kPass}, 60s);
  EXPECT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_NE(whole.out.find(": ok — "), std::string::npos) << whole.out;
  // The same trace without its last line ('stop').
  std::vector<std::string> lines;
  {
    std::ifstream in(trace);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  ASSERT_NE(lines.back().find("\"ev\":\"stop\""), std::string::npos) << lines.back();
  const std::string cut = (run.dir / "R1-cut.jsonl").string();
  {
    std::ofstream out(cut);
    for (std::size_t i = 0; i + 1 < lines.size(); ++i) out << lines[i] << "\n";
  }
  const auto incomplete =
      testing::run_process({TASKNET_BINARY, "trace", "check", cut, "--scenario", kPass}, 60s);
  EXPECT_EQ(incomplete.exit_code, 0) << incomplete.err;
  EXPECT_NE(incomplete.out.find(cut + ": valid but incomplete — "), std::string::npos)
      << incomplete.out;
  EXPECT_NE(incomplete.out.find("it has no 'stop' line (the process was killed or still runs)"),
            std::string::npos)
      << incomplete.out;
}

// A full disk (/dev/full refuses every write) stops a robot and the world with the reason, exit 4,
// instead of a trace cut short unnoticed.
TEST(RobotProcesses, AFullDiskStopsTheRunWithAClearError) {
  const testing::DdsDomains dds;
  // Only the device refuses writes: a regular file of that name would take them (and the test
  // would wait for nothing).
  ASSERT_TRUE(std::filesystem::is_character_file("/dev/full"))
      << "/dev/full is not the full device on this machine";
  const auto robot = testing::run_process({TASKNET_ROBOT, "--scenario", kPass, "--robot", "R1",
                                           "--domain", dds.text(), "--trace", "/dev/full"},
                                          30s);
  EXPECT_EQ(robot.exit_code, 4);
  EXPECT_NE(robot.err.find("cannot write the trace /dev/full: No space left on device"),
            std::string::npos)
      << robot.err;
  const auto world = testing::run_process(
      {TASKNET_SIM, "--scenario", kPass, "--domain", dds.text(), "--trace", "/dev/full"}, 30s);
  EXPECT_EQ(world.exit_code, 4);
  EXPECT_NE(world.err.find("cannot write the trace /dev/full: No space left on device"),
            std::string::npos)
      << world.err;
}

TEST(RobotProcesses, ThePassDeadlocksAsTheModelSaysWhenTheMessageIsDropped) {
  // Loss 0.5, seeded: every episode whose message the injector dropped must end in one of the
  // analysed net's dead markings without success, every other one in success.
  const TeamRun run = run_pass("drop", 12, {"--loss", "0.5", "--seed", "11"});
  ASSERT_EQ(run.world_status, 0) << run.world_err;
  ASSERT_EQ(run.episodes.size(), 12u);
  std::map<std::uint64_t, bool> dropped;
  for (const json& line : read_lines(run.dir / "R2.jsonl"))
    if (line["ev"] == "comm" && line["message"] == "Ready2ReceiveBall")
      dropped[line["episode"].get<std::uint64_t>()] = line["kind"] == "dropped";
  ASSERT_EQ(dropped.size(), 12u);
  int drops = 0;
  const auto dead_r1 = dead_plan_states("R1"), dead_r2 = dead_plan_states("R2");
  const auto r1 = last_markings(run.dir / "R1.jsonl"), r2 = last_markings(run.dir / "R2.jsonl");
  for (const json& e : run.episodes) {
    const std::uint64_t k = e["episode"];
    // A pass that arrives ends the run (episodes.end); a dropped one leaves the team dead.
    EXPECT_EQ(e["end"], dropped[k] ? "absorbed" : "end") << "episode " << k;
    EXPECT_EQ(e["measures"]["pass_success"], !dropped[k]) << "episode " << k;
    EXPECT_TRUE(dead_r1.count(r1.at(k))) << "episode " << k;
    EXPECT_TRUE(dead_r2.count(r2.at(k))) << "episode " << k;
    if (dropped[k]) {
      ++drops;
      EXPECT_TRUE(r1.at(k).count("R1CoordinatedKick:m.R1RecvR2_Ready2ReceiveBall/running"))
          << "R1 still waits";
      EXPECT_TRUE(r2.at(k).count("R2CoordinatedReceive:a.R2CatchBall"))
          << "R2 waits for a ball never passed";
    }
  }
  // The seed gives some of each (otherwise the test would check one branch only).
  EXPECT_GT(drops, 0);
  EXPECT_LT(drops, 12);
  expect_traces_check(run);

  // Same seeds, same decisions and outcomes.
  const TeamRun again = run_pass("drop_again", 12, {"--loss", "0.5", "--seed", "11"});
  ASSERT_EQ(again.world_status, 0) << again.world_err;
  ASSERT_EQ(again.episodes.size(), run.episodes.size());
  for (std::size_t i = 0; i < run.episodes.size(); ++i)
    EXPECT_EQ(again.episodes[i], run.episodes[i]) << i;
  // Lockstep with the same seeds: byte-identical traces.
  auto bytes = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  for (const char* file : {"R1.jsonl", "R2.jsonl", "world.jsonl"}) {
    EXPECT_FALSE(bytes(run.dir / file).empty()) << file;
    const std::string a = bytes(run.dir / file), b = bytes(again.dir / file);
    std::size_t at = 0;
    while (at < a.size() && at < b.size() && a[at] == b[at]) ++at;
    EXPECT_TRUE(a == b) << file << " differs at byte " << at << ": " << a.substr(at, 80) << " | "
                        << b.substr(at, 80);
  }
}

TEST(RobotProcesses, SigtermStopsARobotWithinOneSecondWithItsTraceComplete) {
  const testing::DdsDomains dds;
  const fs::path dir = fresh_dir("sigterm");
  Child robot({TASKNET_ROBOT, "--scenario", kPass, "--robot", "R1", "--domain", dds.text(),
               "--trace", (dir / "R1.jsonl").string()});
  // The trace's first line is written once the robot is up on DDS.
  const auto up_deadline = std::chrono::steady_clock::now() + 30s;
  while (read_lines(dir / "R1.jsonl").empty() && std::chrono::steady_clock::now() < up_deadline)
    std::this_thread::sleep_for(20ms);
  ASSERT_FALSE(read_lines(dir / "R1.jsonl").empty()) << robot.err();
  const auto start = std::chrono::steady_clock::now();
  robot.signal(SIGTERM);
  EXPECT_EQ(robot.wait(5s), 130) << robot.err();  // stopped by a signal, as every program
  EXPECT_LT(std::chrono::steady_clock::now() - start, 1s);
  const auto lines = read_lines(dir / "R1.jsonl");
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(lines.front()["ev"], "start");
  EXPECT_EQ(lines.back()["ev"], "stop");
  EXPECT_EQ(lines.back()["reason"], "signal");
  const auto check = testing::run_process(
      {TASKNET_BINARY, "trace", "check", (dir / "R1.jsonl").string(), "--scenario", kPass}, 60s);
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
}

TEST(RobotProcesses, AKilledRobotLeavesATraceReadableToItsLastCompleteLine) {
  const fs::path dir = fresh_dir("killed");
  const testing::DdsDomains dds;
  const std::string d = dds.text();
  Child r1({TASKNET_ROBOT, "--scenario", kPass, "--robot", "R1", "--domain", d, "-q", "--trace",
            (dir / "R1.jsonl").string()});
  Child r2({TASKNET_ROBOT, "--scenario", kPass, "--robot", "R2", "--domain", d, "-q", "--trace",
            (dir / "R2.jsonl").string()});
  // Paced at 50× real time so that the team does not take the machine from other tests.
  Child world({TASKNET_SIM, "--scenario", kPass, "--domain", d, "--episodes", "100000", "--mode",
               "factor:50", "--liveness-bound", "1000", "-q"});
  ASSERT_TRUE(world.wait_for_output("\"episode\":20,", 60s)) << world.err();
  r2.signal(SIGKILL);
  r2.wait(5s);
  // The world notices the lost robot (liveness) and stops with a run-time failure.
  EXPECT_EQ(world.wait(30s), 4);
  EXPECT_NE(world.err().find("robot R2 lost"), std::string::npos) << world.err();
  r1.wait(10s);
  // Whatever the kill left, every complete line checks; a half-written last line is reported.
  std::ifstream in(dir / "R2.jsonl", std::ios::binary);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(content.size(), 100u);
  std::ofstream(dir / "R2_cut.jsonl", std::ios::binary) << content.substr(0, content.size() - 7);
  for (const char* file : {"R2.jsonl", "R2_cut.jsonl"}) {
    const auto r = testing::run_process(
        {TASKNET_BINARY, "trace", "check", (dir / file).string(), "--scenario", kPass}, 60s);
    EXPECT_EQ(r.exit_code, 0) << file << r.out << r.err;
    if (std::string(file) == "R2_cut.jsonl") {
      EXPECT_NE(r.out.find("the last line is incomplete"), std::string::npos) << r.out;
    }
  }
}

TEST(RobotProcesses, AnUnknownRobotIsRefusedBeforeAnythingStarts) {
  const testing::DdsDomains dds;
  const fs::path dir = fresh_dir("unknown");
  const auto r =
      testing::run_process({TASKNET_ROBOT, "--scenario", kPass, "--robot", "R9", "--domain",
                            dds.text(), "--trace", (dir / "R9.jsonl").string()},
                           30s);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, kPass + ": error: no robot 'R9' in scenario 'pass'; its robots are R1, R2\n");
  EXPECT_FALSE(fs::exists(dir / "R9.jsonl"));
}

TEST(RobotProcesses, ABadScenarioIsRefusedWithItsFileAndLine) {
  const fs::path dir = fresh_dir("bad");
  std::ofstream(dir / "bad.yaml")
      << "format: tasknet-scenario/1\nname: bad\nrobots: [R1]\nmodels: []\nbase: X\n";
  const auto r = testing::run_process(
      {TASKNET_ROBOT, "--scenario", (dir / "bad.yaml").string(), "--robot", "R1"}, 30s);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, (dir / "bad.yaml").string() + ":5: error: no model named 'X'\n");
}

TEST(RobotProcesses, ThePassOnTheOdeFieldRepeatsByteForByteInLockstep) {
  auto run = [&](const std::string& name) {
    return run_pass(
        name, 3, {"--loss", "0", "--seed", "4"},
        {"--world", "ode", "--seed", "8", "--end", "#action.R2StandBy > 0", "--max-time", "60"});
  };
  const TeamRun first = run("ode1"), second = run("ode2");
  ASSERT_EQ(first.world_status, 0) << first.world_err;
  ASSERT_EQ(second.world_status, 0) << second.world_err;
  ASSERT_EQ(first.episodes.size(), 3u);
  int successes = 0;
  for (const json& e : first.episodes) successes += e["measures"]["pass_success"].get<bool>();
  EXPECT_GT(successes, 0) << "the physical pass never worked";
  auto bytes = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  for (const char* file : {"R1.jsonl", "R2.jsonl", "world.jsonl"}) {
    const std::string a = bytes(first.dir / file), b = bytes(second.dir / file);
    EXPECT_FALSE(a.empty()) << file;
    std::size_t at = 0;
    while (at < a.size() && at < b.size() && a[at] == b[at]) ++at;
    EXPECT_TRUE(a == b) << file << " differs at byte " << at << ": " << a.substr(at, 80) << " | "
                        << b.substr(at, 80);
  }
  expect_traces_check(first);
}

TEST(RobotProcesses, ABadFieldFileIsRefusedWithItsFileAndLine) {
  const fs::path dir = fresh_dir("badfield");
  std::ofstream(dir / "field.yaml") << "length: 18\nwidht: 12\n";
  const auto r = testing::run_process({TASKNET_SIM, "--scenario", kPass, "--world", "ode",
                                       "--field", (dir / "field.yaml").string()},
                                      30s);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind((dir / "field.yaml").string() +
                            ":2: error: unknown key 'widht' in the field file; expected one of: ",
                        0),
            0u)
      << r.err;
}

}  // namespace
}  // namespace tasknet
