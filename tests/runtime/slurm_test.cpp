// tasknet experiment --slurm on a one-node Slurm cluster that each test starts and stops itself
// (scripts/slurm-cluster: munged, slurmctld and slurmd from Debian's packages, on free loopback
// ports), with real teams over real DDS in the tasks.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "support/process.hpp"

namespace tasknet {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

const std::string kSource = TASKNET_SOURCE_DIR;
const std::string kPassSweep = kSource + "/configs/experiments/pass_loss_gspn.yaml";

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The cluster of one test: started in the constructor (a failure to start fails the test with
// the script's reason), stopped in the destructor, also when the test fails.
class OneNodeCluster {
 public:
  explicit OneNodeCluster(const fs::path& dir, const std::string& node_read_only = "") : dir_(dir) {
    std::vector<std::string> argv = {kSource + "/scripts/slurm-cluster", "start", dir.string()};
    if (!node_read_only.empty()) argv.insert(argv.end(), {"--node-read-only", node_read_only});
    const auto started = testing::run_process(argv, 60s);
    up_ = started.exit_code == 0;
    reason_ = started.out + started.err;
    if (up_) ::setenv("SLURM_CONF", (dir / "slurm.conf").c_str(), 1);
  }
  ~OneNodeCluster() {
    testing::run_process({kSource + "/scripts/slurm-cluster", "stop", dir_.string()}, 60s);
    ::unsetenv("SLURM_CONF");
  }
  bool up() const { return up_; }
  const std::string& reason() const { return reason_; }

 private:
  fs::path dir_;
  bool up_ = false;
  std::string reason_;
};

testing::ProcessResult experiment(const fs::path& out, std::vector<std::string> extra,
                                  const std::string& episodes) {
  std::vector<std::string> argv = {TASKNET_BINARY, "experiment", kPassSweep, "--out",
                                   out.string(),   "--episodes", episodes,   "-q"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return testing::run_process(argv, 600s);
}

// results.json, results.csv and every point's episodes.csv and results.json, byte for byte.
void expect_same_bytes(const fs::path& here, const fs::path& there) {
  for (const char* file : {"results.json", "results.csv"})
    EXPECT_EQ(slurp(there / file), slurp(here / file)) << file;
  for (int i = 0; i < 4; ++i)
    for (const char* file : {"episodes.csv", "results.json"}) {
      const fs::path f = fs::path("point-" + std::to_string(i)) / file;
      EXPECT_FALSE(slurp(here / f).empty()) << f;
      EXPECT_EQ(slurp(there / f), slurp(here / f)) << f;
    }
}

std::string job_of(const fs::path& out) {
  std::ifstream in(out / "slurm" / "job.json");
  return json::parse(in).at("job").get<std::string>();
}

// The four points of the PASS sweep through Slurm give the bytes of a run here with --jobs 1
// (where and how long each ran is in run.json, apart from the results).
TEST(Slurm, AnExperimentThroughSlurmGivesTheBytesOfALocalRun) {
  const fs::path dir = testing::fresh_directory("slurm_bytes");
  const OneNodeCluster cluster(dir / "cluster");
  ASSERT_TRUE(cluster.up()) << cluster.reason();
  const auto local = experiment(dir / "local", {"--jobs", "1"}, "60");
  ASSERT_EQ(local.exit_code, 0) << local.err;
  const auto slurm = experiment(dir / "slurm", {"--slurm"}, "60");
  ASSERT_EQ(slurm.exit_code, 0) << slurm.err;
  EXPECT_NE(slurm.err.find("submitted Slurm job " + job_of(dir / "slurm") +
                           ": 4 task(s), task N running point-N/ for N in 0-3"),
            std::string::npos)
      << slurm.err;
  EXPECT_NE(slurm.err.find("results: " + (dir / "slurm").string() +
                           "/results.json (4 of 4 points finished)"),
            std::string::npos)
      << slurm.err;
  expect_same_bytes(dir / "local", dir / "slurm");
  for (int i = 0; i < 4; ++i)  // each task logged beside the job's script, and said where it ran
    EXPECT_TRUE(
        fs::exists(dir / "slurm" / "slurm" /
                   ("job-" + job_of(dir / "slurm") + "-task-" + std::to_string(i) + ".log")));
  EXPECT_TRUE(json::parse(slurp(dir / "slurm" / "point-2" / "run.json")).contains("domain"));
}

// A task cancelled half-way leaves its point unfinished: --collect says which and how it ended,
// the next --slurm run submits that point alone, and the results are again those of a local run.
TEST(Slurm, ACancelledTaskIsResubmittedAloneAndTheResultsAreTheSame) {
  const fs::path dir = testing::fresh_directory("slurm_cancel");
  const OneNodeCluster cluster(dir / "cluster");
  ASSERT_TRUE(cluster.up()) << cluster.reason();
  const fs::path out = dir / "slurm";
  const auto submitted = experiment(out, {"--slurm", "--detach"}, "150");
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string job = job_of(out);
  // A run here on the same directory would race the job's tasks.
  const auto here = experiment(out, {}, "150");
  EXPECT_EQ(here.exit_code, 1) << here.err;
  EXPECT_EQ(here.err, (out / "slurm" / "job.json").string() + ":1: error: Slurm job " + job +
                          " is still running points of '" + out.string() +
                          "': --collect waits for it, scancel " + job + " stops it\n");
  // --collect with other options than the submission's would merge other points: refused.
  const auto other = experiment(out, {"--collect"}, "100");
  EXPECT_EQ(other.exit_code, 1) << other.err;
  EXPECT_EQ(other.err, (out / "slurm" / "submission.json").string() +
                           ":1: error: point-0 is not what the job was submitted to run: the "
                           "experiment file, its scenario or the options (--episodes, --seed, "
                           "--set, --identified) changed since; --collect merges what job " +
                           job +
                           " ran only with the experiment and options it was submitted "
                           "with\n");
  // Half-way: point-1's world has recorded some of its 150 episodes.
  const fs::path world_out = out / "point-1" / "logs" / "world.out";
  std::size_t episodes = 0;
  const auto deadline = std::chrono::steady_clock::now() + 120s;  // the task may wait its turn
  while (episodes < 20 && std::chrono::steady_clock::now() < deadline) {
    const std::string text = slurp(world_out);
    episodes = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
    if (episodes < 20) std::this_thread::sleep_for(20ms);  // a poll of the condition, not an order
  }
  ASSERT_GE(episodes, 20u) << "point-1 never started";
  ASSERT_EQ(testing::run_process({"scancel", job + "_1"}).exit_code, 0);
  const auto collected = experiment(out, {"--collect"}, "150");
  EXPECT_EQ(collected.exit_code, 4) << collected.err;
  EXPECT_TRUE(std::regex_search(
      collected.err, std::regex("point 2/4 \\(loss=0.1\\): task " + job +
                                "_1 ended CANCELLED \\(exit code [0-9:]+\\) without finishing "
                                "it; its log: .*/slurm/job-" +
                                job + "-task-1.log\n")))
      << collected.err;
  EXPECT_NE(collected.err.find("(3 of 4 points finished; 1 stopped before its end)"),
            std::string::npos)
      << collected.err;
  const auto again = experiment(out, {"--slurm"}, "150");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find(": 1 task(s), task N running point-N/ for N in 1;"), std::string::npos)
      << again.err;
  const auto local = experiment(dir / "local", {}, "150");
  ASSERT_EQ(local.exit_code, 0) << local.err;
  expect_same_bytes(dir / "local", out);
}

json read_json(const fs::path& f) {
  std::ifstream in(f);
  return json::parse(in);
}

// The statistical engine's transient path slices and steady-state batches drawn by Slurm tasks
// give the estimate drawn here, to the last bit: every measure and query, the paths, batches,
// their length and the firings (only the seconds and threads differ). The run's directory of
// pieces is removed when it succeeds.
TEST(Slurm, TheFiveRobotSoccerSimulatedThroughSlurmGivesTheEstimateDrawnHere) {
  const fs::path dir = testing::fresh_directory("slurm_simulate");
  const OneNodeCluster cluster(dir / "cluster");
  ASSERT_TRUE(cluster.up()) << cluster.reason();
  const std::vector<std::string> analyse = {TASKNET_BINARY,
                                            "analyse",
                                            kSource + "/configs/thesis/coordinated_soccer.yaml",
                                            "--set",
                                            "case=B",
                                            "--robots",
                                            "5",
                                            "--engine",
                                            "simulate",
                                            "--width",
                                            "0.003",
                                            "--times",
                                            "5",
                                            "--quiet"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> argv = analyse;
    argv.insert(argv.end(), extra.begin(), extra.end());
    return testing::run_process(argv, 600s);
  };
  const auto here = with({"--json", (dir / "here.json").string()});
  ASSERT_EQ(here.exit_code, 0) << here.err;
  const auto there = with({"--json", (dir / "there.json").string(), "--slurm", "--slurm-tasks", "2",
                           "--slurm-dir", (dir / "pieces").string()});
  ASSERT_EQ(there.exit_code, 0) << there.err;
  EXPECT_TRUE(std::regex_search(
      there.out, std::regex("\nslurm        [0-9]+ pieces in [0-9]+ job array\\(s\\) of up to 2 "
                            "tasks \\(" +
                            (dir / "pieces").string() + "/analyse-[0-9]+-[0-9]+\\)\n")))
      << there.out;
  json a = read_json(dir / "here.json"), b = read_json(dir / "there.json");
  EXPECT_EQ(b["measures"], a["measures"]);
  EXPECT_EQ(b["queries"], a["queries"]);
  ASSERT_GT(a["simulation"]["paths"].get<long long>(), 0);
  ASSERT_GT(a["simulation"]["batches"].get<long long>(), 0);
  for (json* j : {&a, &b})
    for (const char* key : {"seconds", "threads"}) (*j)["simulation"].erase(key);
  EXPECT_EQ(b["simulation"], a["simulation"]);
  EXPECT_TRUE(fs::is_empty(dir / "pieces"));

  std::vector<std::string> exact_argv(analyse.begin(), analyse.begin() + 7);
  exact_argv.push_back("--slurm");
  const auto exact = testing::run_process(exact_argv, 60s);
  EXPECT_EQ(exact.exit_code, 1);
  EXPECT_EQ(exact.err,
            "--slurm: error: draws the statistical engine's paths on a cluster: give --engine "
            "simulate\n");
}

// identify --slurm records each collection run as a task, then identifies here from them: the
// same recordings, models and scenario as when everything runs here.
TEST(Slurm, AnIdentificationRecordsItsCollectionRunsThroughSlurm) {
  const fs::path dir = testing::fresh_directory("slurm_identify");
  const OneNodeCluster cluster(dir / "cluster");
  ASSERT_TRUE(cluster.up()) << cluster.reason();
  auto identify = [&](const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> argv = {
        TASKNET_BINARY,  "identify",    kSource + "/configs/thesis/pass.yaml",
        "--collect-set", "comm.loss=0", "--collect-set",
        "comm.loss=0.5", "--field",     kSource + "/configs/field/chapter7.yaml",
        "--episodes",    "6",           "--out",
        out.string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return testing::run_process(argv, 600s);
  };
  const auto here = identify(dir / "here", {"-q"});
  ASSERT_EQ(here.exit_code, 0) << here.err;
  const auto there = identify(dir / "there", {"--slurm"});
  ASSERT_EQ(there.exit_code, 0) << there.err;
  EXPECT_TRUE(std::regex_search(
      there.err,
      std::regex("identify: submitted Slurm job [0-9]+: 2 collection run\\(s\\); logs: " +
                 (dir / "there").string() + "/slurm/job-[0-9]+-task-N.log\n")))
      << there.err;
  EXPECT_NE(there.err.find("identify: reusing the finished team run with comm.loss=0.5 in " +
                           (dir / "there").string() + "/collect/point-1\n"),
            std::string::npos)
      << there.err;
  for (const char* file : {"identified-models.yaml", "scenario.yaml",
                           "collect/point-0/episodes.csv", "collect/point-1/episodes.csv"}) {
    EXPECT_FALSE(slurp(dir / "here" / file).empty()) << file;
    EXPECT_EQ(slurp(dir / "there" / file), slurp(dir / "here" / file)) << file;
  }
}

// A node that cannot write the output directory is found by the probe job before anything is
// submitted; no sbatch, a controller that does not answer and options that do not go together
// are said before anything runs.
TEST(Slurm, FaultsOfTheClusterAreSaidBeforeAnyWorkIsSubmitted) {
  const fs::path dir = testing::fresh_directory("slurm_faults");
  const fs::path read_only = dir / "read-only";
  fs::create_directories(read_only);
  {
    const OneNodeCluster cluster(dir / "cluster", read_only.string());
    ASSERT_TRUE(cluster.up()) << cluster.reason();
    const auto probe = experiment(read_only / "out", {"--slurm"}, "5");
    EXPECT_EQ(probe.exit_code, 4) << probe.err;
    EXPECT_TRUE(std::regex_search(
        probe.err,
        std::regex("--slurm: a job on the cluster cannot write " + (read_only / "out").string() +
                   "/slurm \\(the probe job [0-9]+ ended FAILED \\(exit code [0-9:]+\\) without "
                   "writing there\\): the output directory must be on a file system the nodes "
                   "share and may write\n")))
        << probe.err;
    EXPECT_FALSE(fs::exists(read_only / "out" / "slurm" / "job.json"));
    EXPECT_FALSE(fs::exists(read_only / "out" / "point-0"));

    const auto own = experiment(dir / "own", {"--slurm", "--slurm-opt=--output=/tmp/x-%a"}, "5");
    EXPECT_EQ(own.exit_code, 1) << own.err;
    EXPECT_EQ(own.err,
              "--slurm-opt: error: '--output=/tmp/x-%a': TaskNet sets --output itself (the array, "
              "its logs under the output directory, the working directory and the environment "
              "the tasks need)\n");

    const auto collect = experiment(dir / "none", {"--collect"}, "5");
    EXPECT_EQ(collect.exit_code, 1) << collect.err;
    EXPECT_EQ(collect.err, "--collect: error: no Slurm job was submitted for '" +
                               (dir / "none").string() + "' (" + (dir / "none").string() +
                               "/slurm/job.json does not exist)\n");
  }
  // The cluster is stopped now: its controller does not answer.
  ::setenv("SLURM_CONF", (dir / "cluster" / "slurm.conf").c_str(), 1);
  const auto down = experiment(dir / "down", {"--slurm"}, "5");
  EXPECT_EQ(down.exit_code, 4) << down.err;
  EXPECT_EQ(down.err.rfind("--slurm: Slurm's controller does not answer (scontrol ping: ", 0), 0u)
      << down.err;
  EXPECT_FALSE(fs::exists(dir / "down"));  // nothing made on the disk
  ::unsetenv("SLURM_CONF");

  const char* path = std::getenv("PATH");
  const std::string saved = path ? path : "";
  ::setenv("PATH", (dir / "empty").c_str(), 1);
  const auto no_sbatch = experiment(dir / "nosbatch", {"--slurm"}, "5");
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(no_sbatch.exit_code, 4) << no_sbatch.err;
  EXPECT_EQ(no_sbatch.err,
            "--slurm: sbatch is not on PATH: --slurm needs Slurm's client programs (sbatch, "
            "squeue, scontrol, scancel) on this machine\n");

  const auto detach = experiment(dir / "d", {"--detach"}, "5");
  EXPECT_EQ(detach.exit_code, 1);
  EXPECT_EQ(detach.err, "--detach: error: goes with --slurm, which is not given\n");
  const auto jobs = experiment(dir / "j", {"--slurm", "--jobs", "2"}, "5");
  EXPECT_EQ(jobs.exit_code, 1);
  EXPECT_EQ(jobs.err,
            "--jobs: error: with --slurm the cluster runs the points; --jobs is for here\n");
}

}  // namespace
}  // namespace tasknet
