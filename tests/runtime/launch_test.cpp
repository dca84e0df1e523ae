// tasknet launch / experiment / report with real processes over real DDS (each test's domains from
// the test support, and one the launcher chooses).
#include "tasknet/launch/launch.hpp"

#include <fastrtps/config.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "support/dds_domain.hpp"
#include "support/process.hpp"

namespace tasknet {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Child;
using namespace std::chrono_literals;

const std::string kSource = TASKNET_SOURCE_DIR;

fs::path fresh_dir(const std::string& name) {
  return testing::fresh_directory("launch_" + name);
}

json read_json(const fs::path& f) {
  std::ifstream in(f);
  return json::parse(in);
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::size_t lines_in(const fs::path& f) {
  std::ifstream in(f);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) n += !line.empty();
  return n;
}

// A launch refused before anything starts: exit 1, exactly `message` on stderr, and no `out`.
void expect_launch_refused(std::vector<std::string> args, const fs::path& out,
                           const std::string& message) {
  args.insert(args.begin(), {TASKNET_BINARY, "launch"});
  args.insert(args.end(), {"--out", out.string()});
  const auto r = testing::run_process(args, 60s);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err, message);
  EXPECT_FALSE(fs::exists(out)) << out;
}

// Processes whose command line names this domain (the team of a launch).
int team_processes(int domain) {
  const auto r = testing::run_process(
      {"/usr/bin/pgrep", "-c", "-f", "domain " + std::to_string(domain) + " "}, 10s);
  return std::atoi(r.out.c_str());
}

// A PASS launch that runs until stopped (100,000 episodes, 20 times real time) on `domain`.
std::unique_ptr<Child> endless_pass(const fs::path& out, int domain,
                                    std::vector<std::string> extra = {}) {
  std::vector<std::string> argv = {TASKNET_BINARY,
                                   "launch",
                                   kSource + "/configs/thesis/pass.yaml",
                                   "--episodes",
                                   "100000",
                                   "--domain",
                                   std::to_string(domain),
                                   "--mode",
                                   "factor:20",
                                   "--out",
                                   out.string(),
                                   "--no-progress"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return std::make_unique<Child>(argv);
}

// Waits up to a minute for `done`; returns whether it came.
template <typename Done>
bool wait_for(Done done, std::chrono::milliseconds timeout = 60s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(50ms);
  return done();
}

// For every point, the prediction must lie in the 99 % Wilson interval of the measurement.
void expect_predictions_inside(const json& results, std::size_t points) {
  ASSERT_EQ(results["points"].size(), points);
  for (const json& p : results["points"]) {
    ASSERT_TRUE(p["complete"].get<bool>()) << p.dump();
    const json& m = p["measures"]["pass_success"];
    const auto [lo, hi] = runtime::wilson_interval(m["count"], m["n"], 2.5758293035489004);
    const double predicted = m["prediction"];
    EXPECT_GE(predicted, lo) << p["label"] << ": " << m.dump();
    EXPECT_LE(predicted, hi) << p["label"] << ": " << m.dump();
    EXPECT_EQ(m["n"], 400);
  }
}

TEST(Experiment, GspnWorldPassAgreesWithTheAnalysisAtEveryLossLevel) {
  // Deterministic environment (Table 6.2): P = 1 − p. 4 × 400 seeded episodes.
  const fs::path out = fresh_dir("gspn_det");
  const auto r = testing::run_process(
      {TASKNET_BINARY, "experiment", kSource + "/configs/experiments/pass_loss_gspn.yaml", "--out",
       out.string(), "--no-progress"},
      600s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json results = read_json(out / "results.json");
  expect_predictions_inside(results, 4);
  // The probability at max_time (300 s) of an absorbing chain that absorbs within seconds: 1 − p,
  // up to the uniformisation's stated error bound (1e-10 per value).
  EXPECT_NEAR(results["points"][2]["measures"]["pass_success"]["prediction"].get<double>(), 0.7,
              1e-9);
  EXPECT_DOUBLE_EQ(results["points"][2]["measures"]["pass_success"]["eventual"].get<double>(), 0.7);
  // The same point's traces replay.
  const auto check = testing::run_process(
      {TASKNET_BINARY, "trace", "check", (out / "point-2/traces/R1.jsonl").string(),
       (out / "point-2/traces/R2.jsonl").string(), "--scenario",
       kSource + "/configs/thesis/pass.yaml", "--set", "comm.loss=0.3"},
      60s);
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;

  // The report of that sweep: every point, its plots and the verdict table; Chromium opens it.
  const auto rep = testing::run_process({TASKNET_BINARY, "report", out.string()}, 60s);
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  const std::string html = slurp(out / "report.html");
  for (int i = 0; i < 4; ++i)
    EXPECT_NE(html.find("<tr class='point-row' data-point='point-" + std::to_string(i) + "'>"),
              std::string::npos)
        << i;
  EXPECT_NE(html.find("<table id='verdicts'>"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("class='predicted-curve'"), std::string::npos);
  EXPECT_EQ(html.find("http://"),
            html.find("http://www.w3.org"));  // no network: only the SVG namespace
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_NE(slurp(out / "report.md").find("4 of 4 hand-written predictions lie inside"),
            std::string::npos);
  const fs::path profile = fresh_dir("chromium");
  const auto dom = testing::run_process(
      {"/usr/bin/chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
       "--no-first-run", "--disable-background-networking", "--disable-component-update",
       "--disable-sync", "--enable-logging=stderr", "--user-data-dir=" + profile.string(),
       "--dump-dom", "file://" + (out / "report.html").string()},
      120s);
  EXPECT_EQ(dom.exit_code, 0) << dom.err;
  EXPECT_NE(dom.out.find("id=\"verdicts\""), std::string::npos) << dom.out.substr(0, 400);
  std::size_t rows = 0;
  for (std::size_t at = dom.out.find("class=\"point-row\""); at != std::string::npos;
       at = dom.out.find("class=\"point-row\"", at + 1))
    ++rows;
  EXPECT_EQ(rows, 4u);
  EXPECT_EQ(dom.err.find("CONSOLE"), std::string::npos) << dom.err;
  EXPECT_EQ(dom.err.find("Uncaught"), std::string::npos) << dom.err;
}

// The best policy of the team attack's decisions (tasknet optimise: kick at once, predicted
// +0.117 in P(goal)) against the plan as written, 1000 GSPN episodes each: the measured
// difference's 99 % interval excludes 0 and holds the predicted difference, and the report says
// so. (With 1000 episodes the interval is ±0.055, so a true gain of 0.117 is missed with
// probability below 1e-3.)
TEST(Experiment, TheBestPolicyMeasurablyBeatsThePlanAsWritten) {
  const fs::path out = fresh_dir("team_attack");
  const auto r = testing::run_process(
      {TASKNET_BINARY, "experiment", kSource + "/configs/experiments/team_attack_gspn.yaml",
       "--out", out.string(), "--no-progress"},
      600s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json results = read_json(out / "results.json");
  ASSERT_EQ(results["points"].size(), 2u);
  const json& a = results["points"][0]["measures"]["goal"];
  const json& b = results["points"][1]["measures"]["goal"];
  const auto [lo, hi] =
      runtime::newcombe_interval(a["count"], a["n"], b["count"], b["n"], 2.5758293035489004);
  const double predicted = b["prediction"].get<double>() - a["prediction"].get<double>();
  EXPECT_NEAR(predicted, 0.6759124088 - 0.5588125458, 1e-9);
  EXPECT_GT(lo, 0) << a.dump() << b.dump();
  EXPECT_LE(lo, predicted);
  EXPECT_GE(hi, predicted);
  ASSERT_EQ(testing::run_process({TASKNET_BINARY, "report", out.string()}, 60s).exit_code, 0);
  const std::string md = slurp(out / "report.md");
  EXPECT_NE(md.find("Difference point-1 − point-0"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0.117 | excludes 0, contains the prediction |"), std::string::npos) << md;
  // A point that stopped before its end gives no difference.
  json stopped = results;
  stopped["points"][1]["complete"] = false;
  std::ofstream(out / "results.json") << stopped.dump(2);
  ASSERT_EQ(testing::run_process({TASKNET_BINARY, "report", out.string()}, 60s).exit_code, 0);
  EXPECT_EQ(slurp(out / "report.md").find("Difference point-1"), std::string::npos);
}

// A sweep over two parameters has long point labels ("loss=0.1, delay=fixed:0.25"): in a real
// browser no two labels of a comparison plot overlap (they turn when they would not fit).
TEST(Experiment, TheReportsPointLabelsNeverOverlapInABrowser) {
  const fs::path out = fresh_dir("two_parameters");
  const fs::path file = out / "sweep.yaml";
  std::ofstream(file) << "format: tasknet-experiment/1\nscenario: " << kSource
                      << "/configs/thesis/pass.yaml\nworld: gspn\nepisodes: 5\nseed: 1\n"
                         "until: pass_success\nsweep:\n  loss: [0.1, 0.3]\n"
                         "  delay: ['fixed:0.25', 'fixed:0.5']\n";
  const auto r = testing::run_process(
      {TASKNET_BINARY, "experiment", file.string(), "--out", (out / "sweep").string(), "-q"}, 600s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(
      testing::run_process({TASKNET_BINARY, "report", (out / "sweep").string()}, 60s).exit_code, 0);
  // The report with a script that counts overlapping label boxes in every plot.
  std::string html = slurp(out / "sweep" / "report.html");
  // Each point's wall time, from its run.json (results.json holds none).
  const std::regex wall_time("<td>[0-9]+\\.[0-9] s</td></tr>");
  EXPECT_EQ(std::distance(std::sregex_iterator(html.begin(), html.end(), wall_time),
                          std::sregex_iterator()),
            4)
      << html.substr(html.find("id='episodes'"), 1200);
  const std::string script = R"(<script>
const out = [];
for (const svg of document.querySelectorAll('svg')) {
  const boxes = [...svg.querySelectorAll('text')].filter(t => !t.classList.contains('tick'))
      .map(t => t.getBoundingClientRect());
  let overlaps = 0;
  for (let i = 0; i < boxes.length; ++i) for (let j = i + 1; j < boxes.length; ++j) {
    const a = boxes[i], b = boxes[j];
    if (a.left < b.right - 1 && b.left < a.right - 1 && a.top < b.bottom - 1 && b.top < a.bottom - 1)
      ++overlaps;
  }
  out.push(overlaps);
}
document.body.insertAdjacentHTML('beforeend', '<p id="overlaps">' + out.join(',') + '</p>');
</script>)";
  html.insert(html.rfind("</body>"), script);
  std::ofstream(out / "measured.html") << html;
  const fs::path profile = fresh_dir("chromium_labels");
  const auto dom = testing::run_process(
      {"/usr/bin/chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
       "--no-first-run", "--disable-background-networking", "--disable-component-update",
       "--disable-sync", "--user-data-dir=" + profile.string(), "--dump-dom",
       "file://" + (out / "measured.html").string()},
      120s);
  ASSERT_EQ(dom.exit_code, 0) << dom.err;
  const std::smatch m = [&] {
    std::smatch found;
    std::regex_search(dom.out, found, std::regex("<p id=\"overlaps\">([0-9,]*)</p>"));
    return found;
  }();
  ASSERT_FALSE(m.empty()) << dom.out.substr(0, 400);
  const std::string counts = m[1];
  ASSERT_FALSE(counts.empty()) << "no plot in the report";
  EXPECT_TRUE(std::regex_match(counts, std::regex("0(,0)*"))) << "overlapping labels: " << counts;
}

TEST(Experiment, GspnWorldPassWithAProbabilisticEnvironmentAgrees) {
  const fs::path out = fresh_dir("gspn_prob");
  const auto r =
      testing::run_process({TASKNET_BINARY, "experiment",
                            kSource + "/configs/experiments/pass_probabilistic_loss_gspn.yaml",
                            "--out", out.string(), "--no-progress"},
                           600s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_predictions_inside(read_json(out / "results.json"), 4);
}

// §6.2.2, three robots playing on (Table 6.4): the share of time with two or more robots catching
// the ball, measured over 20 episodes of simulated play (batch means), against the steady state.
json soccer_share(const std::string& which, const std::string& max_time, int domain,
                  fs::path* dir = nullptr) {
  const fs::path out = fresh_dir("soccer_" + which);
  if (dir) *dir = out;
  const auto r = testing::run_process(
      {TASKNET_BINARY, "launch", kSource + "/configs/thesis/coordinated_soccer.yaml", "--set",
       "case=" + which, "--episodes", "20", "--max-time", max_time, "--seed", "6", "--domain",
       std::to_string(domain), "--out", out.string(), "--no-progress"},
      600s);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return read_json(out / "results.json")["points"][0]["measures"]["catchers_ge2"];
}

TEST(Launch, TimeShareOfTwoOrMoreCatchersMatchesTheSteadyStateCaseA) {
  const testing::DdsDomains dds;
  fs::path out;
  const json m = soccer_share("A", "200", dds.id(), &out);
  EXPECT_EQ(m["prediction"].get<double>(), 0.0);
  EXPECT_EQ(m["time_share"]["mean"].get<double>(), 0.0);  // never, as the model says
  // The measured share is 0 in every episode: its interval [0, 0] cannot carry a verdict.
  ASSERT_EQ(testing::run_process({TASKNET_BINARY, "report", out.string()}, 60s).exit_code, 0);
  const std::string html = slurp(out / "report.html");
  const std::size_t table = html.find("id='time-share'");
  ASSERT_NE(table, std::string::npos);
  const std::size_t row = html.find("<td>catchers_ge2</td>", table);
  ASSERT_NE(row, std::string::npos);
  const std::string cells = html.substr(row, html.find("</tr>", row) - row);
  EXPECT_NE(cells.find("no verdict: every episode gave the same share (an interval of width 0)"),
            std::string::npos)
      << cells;
  EXPECT_EQ(cells.find(">inside<"), std::string::npos) << cells;
}

TEST(Launch, TimeShareOfTwoOrMoreCatchersMatchesTheSteadyStateCaseB) {
  const testing::DdsDomains dds;
  const json m = soccer_share("B", "500", dds.id());
  const double predicted = m["prediction"], mean = m["time_share"]["mean"],
               se = m["time_share"]["standard_error"];
  EXPECT_GT(predicted, 0.005);
  EXPECT_GT(se, 0.0);
  EXPECT_NEAR(mean, predicted, 2.5758 * se) << m.dump();  // 99 % batch-means interval
}

// An experiment checks every point as its launch would before it writes anything: an error in
// any point names the experiment file's line, not an option, and no results are written.
TEST(Experiment, EveryPointIsCheckedBeforeAnythingIsWritten) {
  const fs::path dir = fresh_dir("experiment_checked");
  const std::string pass = kSource + "/configs/thesis/pass.yaml";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"world: gsnp\n", ":4: error: 'world': 'gsnp'; expected gspn or ode"},
      {"mode: fast\n", ":4: error: 'mode': 'fast'; expected lockstep, realtime or factor:K"},
      {"sweep:\n  delay: [none, 'exponential:-1']\n",
       ":5: error: 'delay' (point delay=exponential:-1): "},
      {"sweep:\n  comm.los: [0.1, 0.2]\n",
       ":5: error: 'comm.los' (point comm.los=0.1): unknown key 'comm.los' (did you mean "
       "comm.loss?)"},
      // Two keys swept: the one the message names is blamed, not the last one.
      {"sweep:\n  comm.los: [0.1]\n  comm.loss: [0.2]\n",
       ":5: error: 'comm.los' (point comm.los=0.1, comm.loss=0.2): unknown key 'comm.los'"},
      {"sweep:\n  comm.delay_rate: [-1]\n  comm.loss: [0.1]\n",
       ":5: error: 'comm.delay_rate' (point comm.delay_rate=-1, comm.loss=0.1): delay_rate -1 "
       "must be > 0"}};
  for (const auto& [extra, expected] : cases) {
    const fs::path file = dir / "sweep.yaml";
    std::ofstream(file) << "format: tasknet-experiment/1\nscenario: " << pass << "\nepisodes: 2\n"
                        << extra;
    const auto r = testing::run_process({TASKNET_BINARY, "experiment", file.string(), "--out",
                                         (dir / "out").string(), "--no-progress"},
                                        60s);
    EXPECT_EQ(r.exit_code, 1) << extra;
    EXPECT_EQ(r.err.rfind(file.string() + expected, 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << extra;
  }
}

// A measure over communication predicates (R1's Got of two acknowledgements), which only R1
// knows: the world scores it from what R1 tells it, so it is measured, and agrees with its
// prediction (0.8⁴ = 0.4096) at 99 %. It used to read false in every run.
TEST(Launch, AMeasureOverARobotsCommunicationPredicatesIsMeasured) {
  const testing::DdsDomains dds;
  const fs::path out = fresh_dir("acknowledge");
  const auto r = testing::run_process(
      {TASKNET_BINARY, "launch", kSource + "/configs/examples/acknowledge.yaml", "--episodes",
       "300", "--max-time", "5", "--seed", "3", "--domain", dds.text(), "--out", out.string(),
       "--no-progress"},
      600s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json results = read_json(out / "results.json");
  const json& m = results["points"][0]["measures"]["both_acked"];
  ASSERT_EQ(m["n"], 300);
  EXPECT_GT(m["count"].get<int>(), 60) << m.dump();  // not the 0 of a predicate nobody sees
  const auto [lo, hi] = runtime::wilson_interval(m["count"], m["n"], 2.5758293035489004);
  EXPECT_NEAR(m["prediction"].get<double>(), 0.4096, 1e-9);
  EXPECT_GE(0.4096, lo) << m.dump();
  EXPECT_LE(0.4096, hi) << m.dump();
  // Both ways of saying it agree episode by episode: R1 stands by exactly when both arrived.
  EXPECT_EQ(m["count"], results["points"][0]["measures"]["done"]["count"]);
}

// The thesis's rendezvous run by the robots: R2 keeps its Hello in its Send until R1, listening
// only once it is ready (after Exp(1) s), has it or it is lost. Predicted P(heard) =
// 1/(1 + 0.8) · 0.8 = 0.444, inside the 99 % interval of 300 episodes; R2's Send ends with the
// delivery in every episode (its StandBy with R1's), and the traces replay.
TEST(Launch, ARendezvousIsRunAsTheAnalysisModelsIt) {
  const testing::DdsDomains dds;
  const fs::path out = fresh_dir("rendezvous");
  const auto r = testing::run_process(
      {TASKNET_BINARY, "launch", kSource + "/configs/examples/late_listener.yaml", "--episodes",
       "300", "--seed", "21", "--domain", dds.text(), "--out", out.string(), "--no-progress"},
      600s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json results = read_json(out / "results.json");
  for (const char* name : {"heard", "r2_done"}) {
    const json& m = results["points"][0]["measures"][name];
    ASSERT_EQ(m["n"], 300) << name;
    EXPECT_NEAR(m["prediction"].get<double>(), 0.8 / 1.8, 1e-9) << name;
    const auto [lo, hi] = runtime::wilson_interval(m["count"], m["n"], 2.5758293035489004);
    EXPECT_GE(0.8 / 1.8, lo) << name << ": " << m.dump();
    EXPECT_LE(0.8 / 1.8, hi) << name << ": " << m.dump();
  }
  EXPECT_EQ(results["points"][0]["measures"]["heard"]["count"],
            results["points"][0]["measures"]["r2_done"]["count"]);
  const auto check = testing::run_process({TASKNET_BINARY, "trace", "check", out.string()}, 120s);
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  EXPECT_EQ(results["points"][0]["messages"]["unheard"], 0);
  // With hand_over the robots discard a Hello that arrives before R1 listens, which the model
  // keeps in flight: the report says its predictions do not hold.
  const fs::path handed = fresh_dir("hand_over");
  const auto h = testing::run_process(
      {TASKNET_BINARY, "launch", kSource + "/configs/examples/late_listener.yaml", "--set",
       "comm.semantics=hand_over", "--episodes", "100", "--seed", "21", "--domain", dds.text(),
       "--out", handed.string(), "--no-progress"},
      600s);
  ASSERT_EQ(h.exit_code, 0) << h.err;
  const json messages = read_json(handed / "results.json")["points"][0]["messages"];
  const auto unheard = messages["unheard"].get<std::uint64_t>();
  EXPECT_GT(unheard, 30u) << messages.dump();  // P(arrives before R1 listens) = 0.8 · 0.8
  ASSERT_EQ(testing::run_process({TASKNET_BINARY, "report", handed.string()}, 60s).exit_code, 0);
  EXPECT_NE(slurp(handed / "report.md")
                .find("point-0: " + std::to_string(unheard) +
                      " of 100 messages reached a "
                      "receiver that was not listening and were discarded; the hand_over model "
                      "keeps such a message until the receiver listens, so its predictions do "
                      "not hold for this run"),
            std::string::npos)
      << slurp(handed / "report.md");
}

// A run directory belongs to one run: a second launch, experiment or identify on a directory a
// run is writing is refused, naming the run, and leaves the first one's files alone.
TEST(Launch, ASecondRunOnTheSameOutIsRefusedNamingTheFirst) {
  const testing::DdsDomains dds(2);  // the first run's, the others'
  const fs::path out = fresh_dir("one_out") / "run";
  auto first = endless_pass(out, dds.id(0));
  ASSERT_TRUE(wait_for([&] { return fs::exists(out / "config.json"); })) << first->err();
  const std::string message = "--out: error: '" + out.string() +
                              "' is in use by another run (process " +
                              std::to_string(first->pid()) +
                              "): two runs in one directory would mix their results; give another "
                              "--out or wait for it to end\n";
  const std::string config = slurp(out / "config.json");
  const auto second = testing::run_process(
      {TASKNET_BINARY, "launch", kSource + "/configs/thesis/pass.yaml", "--episodes", "2", "--seed",
       "9", "--domain", dds.text(1), "--out", out.string(), "--no-progress"},
      60s);
  EXPECT_EQ(second.exit_code, 1);
  EXPECT_EQ(second.err, message);
  // The same directory spelled another way is the same directory.
  const auto spelled = testing::run_process(
      {TASKNET_BINARY, "launch", kSource + "/configs/thesis/pass.yaml", "--episodes", "2",
       "--domain", dds.text(1), "--out", (out / ".." / "run").string(), "--no-progress"},
      60s);
  EXPECT_EQ(spelled.exit_code, 1);
  EXPECT_NE(spelled.err.find("is in use by another run (process " + std::to_string(first->pid())),
            std::string::npos)
      << spelled.err;
  const auto identify = testing::run_process(
      {TASKNET_BINARY, "identify", kSource + "/configs/thesis/pass.yaml", "--from", out.string(),
       "--out", (out.parent_path() / "ident").string()},
      60s);
  EXPECT_EQ(identify.exit_code, 1);
  EXPECT_NE(identify.err.find("--from: error: '" + out.string() + "' is in use by another run"),
            std::string::npos)
      << identify.err;
  EXPECT_EQ(slurp(out / "config.json"), config);  // the first run's files as they were
  first->stop(10s);
  // Once it has ended the directory is free again.
  const auto after = testing::run_process(
      {TASKNET_BINARY, "launch", kSource + "/configs/thesis/pass.yaml", "--episodes", "2",
       "--domain", dds.text(1), "--out", out.string(), "--no-progress"},
      60s);
  EXPECT_EQ(after.exit_code, 0) << after.err;
  // The same run given twice to identify would count its episodes twice.
  const std::string again = (out / ".." / "run").string();
  const auto twice = testing::run_process(
      {TASKNET_BINARY, "identify", kSource + "/configs/thesis/pass.yaml", "--from", out.string(),
       again, "--out", (out.parent_path() / "ident").string()},
      60s);
  EXPECT_EQ(twice.exit_code, 1);
  EXPECT_EQ(twice.err, "--from: error: the run '" + out.string() + "' is given twice ('" + again +
                           "' is the same one): its episodes would count twice\n");
  EXPECT_FALSE(fs::exists(out.parent_path() / "ident"));
}

// Eight robots (the exact analysis would need billions of markings): the prediction comes from
// the statistical engine once the exact attempt passes its time budget, the report says so, and
// the predicted share of time with two or more catchers agrees with the measured one by the
// two-sample test the report names, at 99 %.
TEST(Launch, EightRobotsArePredictedBySimulationAndAgreeByATwoSampleTest) {
  const testing::DdsDomains dds;
  const fs::path out = fresh_dir("soccer_eight");
  const auto r = testing::run_process(
      {TASKNET_BINARY,  "launch",  kSource + "/configs/thesis/coordinated_soccer.yaml",
       "--robots",      "8",       "--set",
       "case=B",        "--world", "gspn",
       "--episodes",    "30",      "--max-time",
       "200",           "--seed",  "8",
       "--time-budget", "3",       "--domain",
       dds.text(),      "--out",   out.string(),
       "--no-progress"},
      600s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json point = read_json(out / "results.json")["points"][0];
  ASSERT_EQ(point["episodes"], 30);
  const json& engine = point["prediction_engine"]["handwritten"];
  EXPECT_EQ(engine["engine"], "simulation");
  EXPECT_EQ(engine["simulation"]["why"],
            "the exact analysis took longer than its 3.0 s (--time-budget)");
  const json& share = point["measures"]["catchers_ge2"]["time_share"];
  const json& test = share["prediction_test"];
  EXPECT_EQ(test["method"], "two-sample z-test of means (Welch)");
  EXPECT_EQ(test["level"], 0.99);
  EXPECT_TRUE(test["agree"].get<bool>()) << share.dump();
  // Not a vacuous agreement: both sides are estimates with small standard errors.
  EXPECT_GT(share["prediction"].get<double>(), 0.02);
  EXPECT_LT(share["standard_error"].get<double>(), 0.01);
  EXPECT_LT(
      share["prediction_interval"][1].get<double>() - share["prediction_interval"][0].get<double>(),
      0.02);
  for (const auto& [name, m] : point["measures"].items())
    EXPECT_TRUE(m["prediction_test"]["agree"].get<bool>()) << name << ": " << m.dump();
  ASSERT_EQ(testing::run_process({TASKNET_BINARY, "report", out.string()}, 60s).exit_code, 0);
  const std::string md = slurp(out / "report.md");
  EXPECT_NE(md.find("point-0: the hand-written prediction comes from the statistical engine (the "
                    "exact analysis took longer than its 3.0 s (--time-budget)), "),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("agrees (p = "), std::string::npos) << md;
  EXPECT_NE(slurp(out / "report.html").find("two-sample z-test of means (Welch) at 99 %"),
            std::string::npos);
}

// The three-robot soccer on the ODE field: with omnidirectional cameras every robot keeps
// playing: each one catches, and dribbles or kicks, in turn.
TEST(Launch, TheSoccerTeamPlaysOnTheFieldWithOmnidirectionalCameras) {
  const testing::DdsDomains dds;
  const fs::path out = fresh_dir("soccer_field");
  const auto r = testing::run_process(
      {TASKNET_BINARY, "launch", kSource + "/configs/thesis/coordinated_soccer.yaml", "--world",
       "ode", "--field", kSource + "/configs/field/msl_omnidirectional.yaml", "--episodes", "3",
       "--max-time", "120", "--seed", "6", "--domain", dds.text(), "--out", out.string(),
       "--no-progress"},
      300s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json p = read_json(out / "results.json")["points"][0];
  ASSERT_EQ(p["episodes"], 3);
  for (const std::string robot : {"R1", "R2", "R3"}) {
    double catching = 0, attacking = 0;
    for (const auto& [action, share] : p["action_share"].items()) {
      if (action.rfind(robot, 0) != 0) continue;
      if (action.ends_with("CatchBall")) catching += share.get<double>();
      if (action.ends_with("Dribble2Goal") || action.ends_with("Kick2Goal"))
        attacking += share.get<double>();
    }
    EXPECT_GT(catching, 0.01) << robot << ": " << p["action_share"].dump();
    EXPECT_GT(attacking, 0.01) << robot << ": " << p["action_share"].dump();
  }
}

// DIR/sweep.yaml: a PASS sweep (until pass_success) over `losses`, with `settings` (YAML lines).
void write_pass_sweep(const fs::path& dir, const std::string& settings, const std::string& losses) {
  std::ofstream(dir / "sweep.yaml")
      << "format: tasknet-experiment/1\nscenario: " << kSource << "/configs/thesis/pass.yaml\n"
      << settings << "until: pass_success\nsweep:\n  loss: [" << losses << "]\n";
}

// --jobs 2 runs two teams at once, on two consecutive domains: every episode and message count is
// the one of the same sweep run one point at a time (a team that heard the other would differ).
TEST(Experiment, TwoJobsGiveTheResultsOfOneAtATime) {
  const testing::DdsDomains dds(2);
  const fs::path dir = fresh_dir("jobs");
  write_pass_sweep(dir, "episodes: 30\nseed: 4\ndomain: " + dds.text() + "\n", "0, 0.3, 0.5, 0.7");
  const auto zero = testing::run_process(
      {TASKNET_BINARY, "experiment", (dir / "sweep.yaml").string(), "--jobs", "0"});
  EXPECT_EQ(zero.exit_code, 1);
  EXPECT_EQ(zero.err, "--jobs: error: must be a number of points to run at once in 1..64, not 0\n");
  for (const char* jobs : {"1", "2"}) {
    const auto run =
        testing::run_process({TASKNET_BINARY, "experiment", (dir / "sweep.yaml").string(), "--out",
                              (dir / jobs).string(), "--jobs", jobs, "-q"},
                             300s);
    ASSERT_EQ(run.exit_code, 0) << run.err;
  }
  std::set<int> domains;
  for (int i = 0; i < 4; ++i) {
    const fs::path point = "point-" + std::to_string(i);
    EXPECT_EQ(slurp(dir / "2" / point / "episodes.csv"), slurp(dir / "1" / point / "episodes.csv"))
        << point;
    const json one = read_json(dir / "1" / point / "results.json")["points"][0];
    const json two = read_json(dir / "2" / point / "results.json")["points"][0];
    EXPECT_EQ(two["episodes"], 30);
    EXPECT_EQ(two["messages"], one["messages"]) << point;
    EXPECT_EQ(two["measures"]["pass_success"]["count"], one["measures"]["pass_success"]["count"]);
    // The results depend on the configuration and seed only: where and how long is in run.json.
    EXPECT_EQ(slurp(dir / "2" / point / "results.json"), slurp(dir / "1" / point / "results.json"))
        << point;
    const json run = read_json(dir / "2" / point / "run.json");
    EXPECT_EQ(run["domain"], read_json(dir / "2" / point / "config.json")["domain"]);
    EXPECT_GT(run["seconds"].get<double>(), 0);
    domains.insert(run["domain"].get<int>());
  }
  EXPECT_EQ(domains, (std::set<int>{dds.id(0), dds.id(1)}));
  EXPECT_EQ(read_json(dir / "2" / "results.json")["points"].size(), 4u);
  EXPECT_EQ(slurp(dir / "2" / "results.json"), slurp(dir / "1" / "results.json"));
}

// A sweep over the seed runs the same point on other episodes (a large point spread over
// tasks); --seed then cannot fix it, and a value that is no seed is refused with its line.
TEST(Experiment, ASweepOverSeedsRunsThePointOnOtherEpisodes) {
  const fs::path dir = fresh_dir("seed_sweep");
  const fs::path file = dir / "seeds.yaml";
  std::ofstream(file) << "format: tasknet-experiment/1\nscenario: " << kSource
                      << "/configs/thesis/pass.yaml\nworld: gspn\nepisodes: 20\nuntil: "
                         "pass_success\nset: [comm.loss=0.5]\nsweep:\n  seed: [1, 2]\n";
  const auto r = testing::run_process(
      {TASKNET_BINARY, "experiment", file.string(), "--out", (dir / "out").string(), "-q"}, 300s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_json(dir / "out" / "point-0" / "config.json")["seed"], 1);
  EXPECT_EQ(read_json(dir / "out" / "point-1" / "config.json")["seed"], 2);
  EXPECT_NE(slurp(dir / "out" / "point-0" / "episodes.csv"),
            slurp(dir / "out" / "point-1" / "episodes.csv"));
  const auto fixed = testing::run_process({TASKNET_BINARY, "experiment", file.string(), "--out",
                                           (dir / "out").string(), "--seed", "3"});
  EXPECT_EQ(fixed.exit_code, 1);
  EXPECT_EQ(fixed.err, "--seed: error: the experiment sweeps 'seed' (" + file.string() + ":8)\n");
  std::ofstream(file) << "format: tasknet-experiment/1\nscenario: " << kSource
                      << "/configs/thesis/pass.yaml\nsweep:\n  seed: [1, -2]\n";
  const auto bad = testing::run_process({TASKNET_BINARY, "experiment", file.string()});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(bad.err, file.string() +
                         ":4: error: sweep value '-2' of 'seed': expected a seed, a whole number "
                         ">= 0\n");
}

// --episodes, --seed and --set replace the file's for every point; --points runs a subset and
// leaves the others as they are (a finished one stays in the results, quietly). A key the file
// sweeps cannot be fixed, and a point that does not exist is refused before anything runs.
TEST(Experiment, TheCommandLineSetsEpisodesSeedAndWhichPointsRun) {
  const fs::path dir = fresh_dir("experiment_options");
  write_pass_sweep(dir, "episodes: 40\nseed: 3\n", "0, 0.5");
  const std::string file = (dir / "sweep.yaml").string();
  const fs::path out = dir / "out";
  auto experiment = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {TASKNET_BINARY, "experiment", file, "--out", out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return testing::run_process(args, 300s);
  };
  const auto one = experiment({"--episodes", "12", "--seed", "7", "--points", "1", "-q"});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_FALSE(fs::exists(out / "point-0" / "results.json"));
  json results = read_json(out / "results.json");
  ASSERT_EQ(results["points"].size(), 1u);
  EXPECT_EQ(results["points"][0]["id"], "point-1");
  EXPECT_EQ(results["points"][0]["episodes"], 12);
  EXPECT_EQ(results["points"][0]["seed"], 7);
  EXPECT_NE(one.err.find("(1 of 2 points finished)"), std::string::npos) << one.err;
  const auto both = experiment({"--episodes", "12", "--seed", "7", "--points", "0", "-q"});
  ASSERT_EQ(both.exit_code, 0) << both.err;
  EXPECT_EQ(both.err.find("point 2/2"), std::string::npos) << both.err;  // not asked for
  results = read_json(out / "results.json");
  ASSERT_EQ(results["points"].size(), 2u);
  EXPECT_EQ(results["points"][0]["id"], "point-0");
  EXPECT_EQ(results["points"][0]["episodes"], 12);
  // --set applies to every point: the file's scenario with row 3 of Table 6.2.
  const auto set = experiment({"--episodes", "12", "--set", "row=3", "--points", "0-1", "-q"});
  ASSERT_EQ(set.exit_code, 0) << set.err;
  EXPECT_NE(read_json(out / "point-1" / "config.json").dump().find("row=3"), std::string::npos);
  EXPECT_EQ(
      experiment({"--set", "loss=0.3"}).err,
      "--set: error: 'loss' is swept by the experiment (" + file + ":7); --set cannot fix it\n");
  EXPECT_EQ(experiment({"--set", "episodes=x"}).err,
            "--set: error: 'episodes=x': expected a whole number of episodes in 1..1000000\n");
  EXPECT_EQ(experiment({"--points", "2"}).err,
            "--points: error: no point 2 (the points are 0..1)\n");
  EXPECT_EQ(experiment({"--points", "b"}).err,
            "--points: error: 'b': expected point numbers N of point-N, as 0,2 or 1-3 (the "
            "points are 0..1)\n");
  const auto zero = experiment({"--episodes", "0"});
  EXPECT_EQ(zero.exit_code, 1);
  EXPECT_EQ(zero.err, "--episodes: error: must be in 1..1000000\n");
}

// An experiment sweeps the burst length at one mean loss: each point's robots lose in bursts
// (said in their traces), its label names the burst, its prediction models the burst; a bad
// value or a burst swept together with the loss is refused with its line.
TEST(Experiment, ASweepOverBurstLengths) {
  const testing::DdsDomains dds;
  const fs::path dir = fresh_dir("burst_sweep");
  const std::string head = "format: tasknet-experiment/1\nscenario: " + kSource +
                           "/configs/thesis/pass.yaml\nepisodes: 20\ndomain: " + dds.text() + "\n";
  // FILE with `head` and `rest` is refused: exit 1 and exactly FILE:message on stderr.
  auto refused = [&](const std::string& file, const std::string& rest, const std::string& message) {
    std::ofstream(dir / file) << head << rest;
    const auto r =
        testing::run_process({TASKNET_BINARY, "experiment", (dir / file).string(), "-q"});
    EXPECT_EQ(r.exit_code, 1) << file;
    EXPECT_EQ(r.err, (dir / file).string() + message);
  };
  refused("bad.yaml", "burst: 0.3:0.5\n",
          ":5: error: 'burst': '0.3:0.5': the mean burst length must be ≥ 1 message\n");
  refused("both.yaml", "burst: 0.3:3\nsweep:\n  loss: [0.1]\n",
          ":7: error: a burst gives the mean loss itself: sweep 'burst' or 'loss', not both\n");
  std::ofstream(dir / "sweep.yaml") << head
                                    << "until: pass_success\nsweep:\n  burst: [0.3:1, "
                                       "0.3:4]\n";
  const auto run =
      testing::run_process({TASKNET_BINARY, "experiment", (dir / "sweep.yaml").string(), "--out",
                            (dir / "out").string(), "-q"},
                           300s);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json results = read_json(dir / "out" / "results.json");
  ASSERT_EQ(results["points"].size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const json& p = results["points"][i];
    EXPECT_EQ(p["parameters"]["comm.burst"], i == 0 ? "0.3:1" : "0.3:4") << p.dump();
    // One message decides the PASS: bursts or not, it passes with 1 − the mean loss.
    EXPECT_FALSE(p.contains("prediction_error")) << p.dump();
    EXPECT_NEAR(p["measures"]["pass_success"]["eventual"].get<double>(), 0.7, 1e-9);
    EXPECT_TRUE(p["measures"]["pass_success"].contains("inside"));
    EXPECT_EQ(p["parameters"].size(), 1u) << p["parameters"].dump();
    EXPECT_NE(slurp(dir / "out" / ("point-" + std::to_string(i)) / "traces" / "R2.jsonl")
                  .find("\"reason\":\"burst\""),
              std::string::npos)
        << i;
  }
  // The report judges both points.
  ASSERT_EQ(testing::run_process({TASKNET_BINARY, "report", (dir / "out").string()}, 60s).exit_code,
            0);
  EXPECT_NE(slurp(dir / "out" / "report.md").find("hand-written predictions lie inside"),
            std::string::npos)
      << slurp(dir / "out" / "report.md");
}

TEST(Experiment, AnInterruptedSweepResumesWithoutRedoingFinishedPoints) {
  const fs::path dir = fresh_dir("resume");
  write_pass_sweep(dir, "episodes: 40\n", "0.2, 0.4, 0.6");
  const fs::path out = dir / "out";
  {
    Child first({TASKNET_BINARY, "experiment", (dir / "sweep.yaml").string(), "--out", out.string(),
                 "--no-progress"});
    // A point's results.json is there (unfinished) from its start: wait for the finished one.
    auto point_finished = [&] {
      if (!fs::exists(out / "point-0" / "results.json")) return false;
      try {
        return read_json(out / "point-0" / "results.json")["points"][0].value("complete", false);
      } catch (const json::exception&) {
        return false;
      }
    };
    ASSERT_TRUE(wait_for(point_finished, 120s)) << first.err();
    first.signal(SIGINT);
    EXPECT_EQ(first.wait(30s), 130) << first.err();
  }
  const auto finished = fs::last_write_time(out / "point-0" / "results.json");
  const auto again =
      testing::run_process({TASKNET_BINARY, "experiment", (dir / "sweep.yaml").string(), "--out",
                            out.string(), "--no-progress"},
                           300s);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("point 1/3 (loss=0.2): done before, kept"), std::string::npos)
      << again.err;
  EXPECT_EQ(fs::last_write_time(out / "point-0" / "results.json"), finished);
  const json results = read_json(out / "results.json");
  ASSERT_EQ(results["points"].size(), 3u);
  for (const json& p : results["points"]) EXPECT_TRUE(p["complete"].get<bool>()) << p["label"];
  // An edited sweep does not relabel old data: a point whose configuration changed runs again,
  // and a point whose results cannot be read runs again instead of crashing the resume.
  write_pass_sweep(dir, "episodes: 40\nseed: 9\n", "0.2, 0.4, 0.6");
  std::ofstream(out / "point-2" / "results.json") << "{}";
  const auto edited =
      testing::run_process({TASKNET_BINARY, "experiment", (dir / "sweep.yaml").string(), "--out",
                            out.string(), "--no-progress"},
                           300s);
  ASSERT_EQ(edited.exit_code, 0) << edited.err;
  EXPECT_NE(edited.err.find(
                "point 1/3 (loss=0.2): its configuration changed since it ran; running it again"),
            std::string::npos)
      << edited.err;
  EXPECT_NE(edited.err.find("point 3/3 (loss=0.6): " + (out / "point-2" / "results.json").string() +
                            " is unreadable: running it again"),
            std::string::npos)
      << edited.err;
  EXPECT_EQ(read_json(out / "point-0" / "results.json")["points"][0]["seed"], 9);
}

TEST(Launch, SigintStopsTheWholeTeamAndLeavesReadableTraces) {
  const fs::path out = fresh_dir("sigint");
  const testing::DdsDomains dds;
  const int domain = dds.id();
  const auto child = endless_pass(out, domain);
  Child& launch = *child;
  ASSERT_TRUE(wait_for([&] { return lines_in(out / "logs" / "world.out") >= 3; })) << launch.err();
  EXPECT_EQ(team_processes(domain), 4);  // the launcher, the world and two robots
  launch.signal(SIGINT);
  EXPECT_EQ(launch.wait(20s), 130) << launch.err();
  EXPECT_EQ(team_processes(domain), 0) << "processes left behind";
  const json results = read_json(out / "results.json");
  EXPECT_FALSE(results["points"][0]["complete"].get<bool>());
  EXPECT_GE(results["points"][0]["episodes"].get<int>(), 3);
  const auto check = testing::run_process(
      {TASKNET_BINARY, "trace", "check", (out / "traces/R1.jsonl").string(),
       (out / "traces/R2.jsonl").string(), (out / "traces/world.jsonl").string(), "--scenario",
       kSource + "/configs/thesis/pass.yaml"},
      60s);
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  // Its report says there is no verdict, and why, instead of "0 of 0 ... inside".
  const auto report = testing::run_process({TASKNET_BINARY, "report", out.string()}, 60s);
  ASSERT_EQ(report.exit_code, 0) << report.err;
  const std::string md = slurp(out / "report.md");
  EXPECT_NE(md.find("No verdict: the run did not finish (interrupted or stopped), so its "
                    "episodes judge no prediction."),
            std::string::npos)
      << md.substr(0, 400);
  EXPECT_EQ(md.find("0 of 0"), std::string::npos);
  EXPECT_NE(slurp(out / "report.html").find("<p id='summary'><strong>No verdict</strong>"),
            std::string::npos);
}

// The four-robot soccer's prediction (case B) explores millions of markings before any robot
// starts: the launch says what it is doing, and Ctrl-C then stops it at once with nothing written.
TEST(Launch, CtrlCWhilePredictingStopsAtOnceAndWritesNothing) {
  const testing::DdsDomains dds;
  const fs::path out = fresh_dir("interrupted_prediction") / "run";
  const auto run = testing::run_process(
      {TASKNET_BINARY, "launch", kSource + "/configs/thesis/coordinated_soccer.yaml", "--robots",
       "4", "--set", "case=B", "--world", "gspn", "--episodes", "2", "--max-time", "3", "--domain",
       dds.text(), "--out", out.string()},
      60s, 3s);
  EXPECT_FALSE(run.timed_out) << run.err;
  EXPECT_EQ(run.exit_code, 130) << run.err;
  EXPECT_NE(run.err.find("predicting coordinated_soccer: exploring, "), std::string::npos)
      << run.err;
  EXPECT_TRUE(run.err.ends_with("tasknet launch: interrupted while predicting; nothing ran\n"))
      << run.err;
  EXPECT_FALSE(fs::exists(out));
}

// Discovery through a Fast DDS discovery server (fast-discovery-server, as on a network without
// multicast): the team meets through it, and without it the team never meets and the world says
// where it looked.
TEST(Launch, ATeamDiscoversThroughADiscoveryServer) {
  const testing::DdsDomains dds;
  const fs::path out = fresh_dir("discovery_server");
  const std::string pass = kSource + "/configs/thesis/pass.yaml";
  const std::string server = "127.0.0.1:11952";
  const auto malformed = testing::run_process({TASKNET_BINARY, "launch", pass, "--discovery-server",
                                               "127.0.0.1", "--out", (out / "never").string()});
  EXPECT_EQ(malformed.exit_code, 1);
  EXPECT_EQ(malformed.err,
            "--discovery-server: error: '127.0.0.1'; expected ADDRESS:PORT, an IPv4 address and a "
            "port in 1..65535 (several separated by ';')\n");
  EXPECT_FALSE(fs::exists(out / "never"));
  {
    Child discovery({"fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p", "11952"});
    ASSERT_TRUE(wait_for(
        [&] { return discovery.out().find("Server is running") != std::string::npos; }, 10s))
        << discovery.out() << discovery.err();
    const auto run = testing::run_process({TASKNET_BINARY, "launch", pass, "--episodes", "20",
                                           "--discovery-server", server, "--domain", dds.text(),
                                           "-q", "--out", (out / "with").string()});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_EQ(read_json(out / "with" / "results.json")["points"][0]["episodes"], 20);
    EXPECT_EQ(read_json(out / "with" / "config.json")["discovery_server"], server);
  }
  const auto alone = testing::run_process(
      {TASKNET_BINARY, "launch", pass, "--episodes", "20", "--discovery-server", server, "--domain",
       dds.text(), "-q", "--out", (out / "without").string()},
      120s);
  EXPECT_EQ(alone.exit_code, 4) << alone.err;
  EXPECT_NE(slurp(out / "without" / "logs" / "world.log")
                .find("world: 0 of 2 robots showed up within 30 s (team "),
            std::string::npos);
  EXPECT_NE(slurp(out / "without" / "logs" / "world.log")
                .find("missing: R1 R2 (discovering through 127.0.0.1:11952: is a discovery server "
                      "running there?)"),
            std::string::npos)
      << slurp(out / "without" / "logs" / "world.log");
}

// A robot frozen for 3 s (SIGSTOP, SIGCONT) is lost under the default liveness bound of 1 s, and
// rejoins under --liveness-bound 5000: the lockstep world waits for it and the run goes on.
TEST(Launch, AFrozenRobotRejoinsWithinTheLivenessBound) {
  const fs::path out = fresh_dir("frozen");
  const testing::DdsDomains dds;
  const int domain = dds.id();
  auto freeze_r1 = [&](const std::vector<std::string>& extra, const fs::path& dir) {
    std::vector<std::string> argv = {
        TASKNET_BINARY,         "launch", kSource + "/configs/thesis/pass.yaml",
        "--episodes",           "100000", "--domain",
        std::to_string(domain), "--out",  dir.string(),
        "--no-progress"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    auto launch = std::make_unique<Child>(argv);
    EXPECT_TRUE(wait_for([&] { return lines_in(dir / "logs" / "world.out") >= 3; }))
        << launch->err();
    const std::string r1 = "robot R1 --domain " + std::to_string(domain) + " ";
    EXPECT_EQ(testing::run_process({"/usr/bin/pkill", "-STOP", "-f", r1}).exit_code, 0);
    std::this_thread::sleep_for(3s);
    EXPECT_EQ(testing::run_process({"/usr/bin/pkill", "-CONT", "-f", r1}).exit_code, 0);
    return launch;
  };
  {
    const auto launch = freeze_r1({}, out / "default");
    EXPECT_EQ(launch->wait(60s), 4) << launch->err();
    EXPECT_NE(slurp(out / "default" / "logs" / "world.log").find("R1 lost"), std::string::npos)
        << slurp(out / "default" / "logs" / "world.log");
  }
  const auto launch = freeze_r1({"--liveness-bound", "5000"}, out / "bound");
  const std::size_t after = lines_in(out / "bound" / "logs" / "world.out");
  ASSERT_TRUE(wait_for([&] {
    return lines_in(out / "bound" / "logs" / "world.out") >= after + 20;
  })) << launch->err();
  launch->signal(SIGINT);
  EXPECT_EQ(launch->wait(30s), 130) << launch->err();
  EXPECT_EQ(team_processes(domain), 0) << "processes left behind";
  EXPECT_EQ(slurp(out / "bound" / "logs" / "world.log").find("lost"), std::string::npos)
      << slurp(out / "bound" / "logs" / "world.log");
  EXPECT_EQ(read_json(out / "bound" / "config.json")["liveness_bound_ms"], 5000);
}

// A world frozen for 2.5 s (SIGSTOP, SIGCONT), longer than the default liveness bound of 1 s, is
// told from a lost robot: it heard nothing while it was stopped, so it holds no robot's silence
// against it, says that it was paused, and the run goes on with every robot.
TEST(Launch, AFrozenWorldIsNotTakenForALostRobot) {
  const testing::DdsDomains dds;
  const int domain = dds.id();
  const fs::path out = fresh_dir("frozen_world");
  const auto launch = endless_pass(out, domain);
  ASSERT_TRUE(wait_for([&] { return lines_in(out / "logs" / "world.out") >= 3; })) << launch->err();
  const std::string world = "tasknet-sim .*--domain " + std::to_string(domain) + " ";
  ASSERT_EQ(testing::run_process({"/usr/bin/pkill", "-STOP", "-f", world}).exit_code, 0);
  std::this_thread::sleep_for(2500ms);  // the length of the fault, not an ordering of processes
  ASSERT_EQ(testing::run_process({"/usr/bin/pkill", "-CONT", "-f", world}).exit_code, 0);
  const std::size_t after = lines_in(out / "logs" / "world.out");
  ASSERT_TRUE(wait_for([&] { return lines_in(out / "logs" / "world.out") >= after + 20; }))
      << slurp(out / "logs" / "world.log");
  launch->signal(SIGINT);
  EXPECT_EQ(launch->wait(30s), 130) << launch->err();
  EXPECT_EQ(team_processes(domain), 0) << "processes left behind";
  const std::string log = slurp(out / "logs" / "world.log");
  EXPECT_EQ(log.find("lost"), std::string::npos) << log;
  EXPECT_NE(log.find("world: this process was paused for 2"), std::string::npos) << log;
}

// Under the restart policy robots killed mid-run are restarted, each loss aborts the episode in
// flight, and the run finishes its episodes: finished + aborted = requested, the aborted ones in
// no measure, every process's trace replays, the report shows them.
TEST(Launch, KilledRobotsAbortTheirEpisodesAndTheRunGoesOn) {
  const fs::path out = fresh_dir("kills");
  const testing::DdsDomains dds;
  const int domain = dds.id();
  Child launch({TASKNET_BINARY, "launch", kSource + "/configs/thesis/pass.yaml", "--episodes",
                "300", "--seed", "4", "--restart", "restart", "--domain", std::to_string(domain),
                "--no-progress", "--out", out.string()});
  const fs::path world_out = out / "logs" / "world.out";
  std::vector<std::string> killed;
  for (int kill = 0; kill < 5; ++kill) {
    // Each kill after ten more episodes: the team is whole again and an episode is in flight.
    const std::size_t before = lines_in(world_out);
    ASSERT_TRUE(wait_for([&] { return lines_in(world_out) >= before + 10; }, 60s)) << launch.err();
    const std::string robot = kill % 2 == 0 ? "R1" : "R2";
    const std::string pattern = "robot " + robot + " --domain " + std::to_string(domain) + " ";
    ASSERT_EQ(testing::run_process({"/usr/bin/pkill", "-KILL", "-f", pattern}).exit_code, 0);
    killed.push_back(robot + " lost");
  }
  ASSERT_EQ(launch.wait(120s), 0) << launch.err();
  EXPECT_EQ(team_processes(domain), 0) << "processes left behind";
  EXPECT_NE(launch.out().find("aborted: 5 episodes (R1 lost 3, R2 lost 2), counted in no measure"),
            std::string::npos)
      << launch.out();
  const json point = read_json(out / "results.json")["points"][0];
  EXPECT_TRUE(point["complete"].get<bool>());
  EXPECT_EQ(point["episodes_aborted"], 5);
  EXPECT_EQ(point["episodes"].get<int>() + point["episodes_aborted"].get<int>(), 300);
  EXPECT_EQ(point["measures"]["pass_success"]["n"], point["episodes"]);
  std::vector<std::string> reasons;
  for (const json& a : point["aborted"]) reasons.push_back(a["reason"]);
  EXPECT_EQ(reasons, killed);
  EXPECT_EQ(lines_in(out / "episodes.csv"), point["episodes"].get<std::size_t>() + 1);
  EXPECT_TRUE(fs::exists(out / "traces" / "R1.restart-3.jsonl"));
  EXPECT_TRUE(fs::exists(out / "traces" / "R2.restart-2.jsonl"));
  const auto check = testing::run_process({TASKNET_BINARY, "trace", "check", out.string()}, 60s);
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  EXPECT_NE(check.out.find("R1.jsonl: valid but incomplete"), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("R1.restart-3.jsonl: ok"), std::string::npos) << check.out;
  ASSERT_EQ(testing::run_process({TASKNET_BINARY, "report", out.string()}, 60s).exit_code, 0);
  EXPECT_NE(slurp(out / "report.html").find("<td>5 (R1 lost 3, R2 lost 2)</td>"),
            std::string::npos);
}

// The world cannot be restarted: killed, the launch stops its robots and says what happened.
TEST(Launch, AKilledWorldStopsTheRunAndSaysSo) {
  const fs::path out = fresh_dir("world_killed");
  const testing::DdsDomains dds;
  const int domain = dds.id();
  Child launch({TASKNET_BINARY, "launch", kSource + "/configs/thesis/pass.yaml", "--episodes",
                "100000", "--restart", "restart", "--domain", std::to_string(domain),
                "--no-progress", "--out", out.string()});
  ASSERT_TRUE(wait_for([&] { return lines_in(out / "logs" / "world.out") >= 3; })) << launch.err();
  const std::string world = "tasknet-sim .*--domain " + std::to_string(domain) + " ";
  ASSERT_EQ(testing::run_process({"/usr/bin/pkill", "-KILL", "-f", world}).exit_code, 0);
  EXPECT_EQ(launch.wait(30s), 4) << launch.err();
  EXPECT_EQ(team_processes(domain), 0) << "processes left behind";
  EXPECT_NE(launch.err().find("tasknet launch: the world was killed by signal 9 (SIGKILL); the "
                              "robots were stopped, the episodes it finished are kept"),
            std::string::npos)
      << launch.err();
  const json point = read_json(out / "results.json")["points"][0];
  EXPECT_FALSE(point["complete"].get<bool>());
  EXPECT_GE(point["episodes"].get<int>(), 3);
}

// The team's network namespaces (tasknet launch --netns) named by ip netns list.
std::string team_namespaces(int domain) {
  const auto r = testing::run_process({"/usr/sbin/ip", "netns", "list"}, 10s);
  std::string ours;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("tn" + std::to_string(domain) + "-", 0) == 0) ours += line + "\n";
  return ours;
}

// Every process on a simulated host of its own (a network namespace, multicast off, a discovery
// server on a host of its own): the PASS at loss 0.3 agrees with the analysis, its episodes are
// those of the same seed on one host, and nothing is left, after a normal end or a Ctrl-C.
TEST(Launch, ATeamOnSimulatedHostsAgreesAndLeavesNothingBehind) {
  const fs::path out = fresh_dir("netns");
  const std::string pass = kSource + "/configs/thesis/pass.yaml";
  const auto refused =
      testing::run_process({TASKNET_BINARY, "launch", pass, "--netns", "--discovery-server",
                            "127.0.0.1:11811", "--out", (out / "refused").string()});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_EQ(refused.err,
            "--netns: error: starts a discovery server of its own on a simulated host; leave "
            "--discovery-server out\n");
  EXPECT_FALSE(fs::exists(out / "refused"));
  // CI runs as root: a run that cannot make namespaces fails, unless asked to skip them knowingly.
  if (::geteuid() != 0) {
    if (std::getenv("TASKNET_SKIP_NETNS")) GTEST_SKIP() << "TASKNET_SKIP_NETNS is set";
    FAIL() << "network namespaces need root (set TASKNET_SKIP_NETNS=1 to skip this test)";
  }
  const testing::DdsDomains dds;
  const int domain = dds.id();
  const std::string ns = "tn" + dds.text() + "-";
  // A namespace that a killed launcher left behind is replaced (one an earlier failed run of this
  // test left is removed first, so that it cannot turn this run into a skip).
  testing::run_process({"/usr/sbin/ip", "netns", "delete", ns + "R1"});
  const auto stale = testing::run_process({"/usr/sbin/ip", "netns", "add", ns + "R1"});
  if (stale.exit_code != 0) {
    if (std::getenv("TASKNET_SKIP_NETNS"))
      GTEST_SKIP() << "TASKNET_SKIP_NETNS is set: " << stale.err;
    FAIL() << "this machine does not let root make network namespaces: " << stale.err;
  }
  auto launch = [&](const std::string& dir, std::vector<std::string> extra) {
    std::vector<std::string> argv = {TASKNET_BINARY,
                                     "launch",
                                     pass,
                                     "--world",
                                     "gspn",
                                     "--episodes",
                                     "200",
                                     "--set",
                                     "comm.loss=0.3",
                                     "--seed",
                                     "8",
                                     "--domain",
                                     std::to_string(domain),
                                     "-q",
                                     "--out",
                                     (out / dir).string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return testing::run_process(argv, 300s);
  };
  auto server_processes = [&] {
    const auto r = testing::run_process(
        {"/usr/bin/pgrep", "-c", "-f", "discovery-server -i 0 -l 10.213." + dds.text() + ".1 "},
        10s);
    return std::atoi(r.out.c_str());
  };
  const auto hosted = launch("hosts", {"--netns"});
  EXPECT_EQ(team_namespaces(domain), "");
  EXPECT_EQ(team_processes(domain), 0) << "processes left behind";
  EXPECT_EQ(server_processes(), 0) << "the discovery server was left running";
  ASSERT_EQ(hosted.exit_code, 0) << hosted.err;
  const json config = read_json(out / "hosts" / "config.json");
  ASSERT_EQ(config["netns"]["hosts"].size(), 4u) << config["netns"].dump();
  EXPECT_EQ(
      config["netns"]["hosts"][3],
      json({{"host", "R2"}, {"namespace", ns + "R2"}, {"address", "10.213." + dds.text() + ".4"}}));
  EXPECT_EQ(config["netns"]["multicast"], false);
  const json point = read_json(out / "hosts" / "results.json")["points"][0];
  const json& m = point["measures"]["pass_success"];
  EXPECT_EQ(m["n"], 200);
  const auto [lo, hi] = runtime::wilson_interval(m["count"], m["n"], 2.5758293035489004);
  EXPECT_GE(m["prediction"].get<double>(), lo) << m.dump();
  EXPECT_LE(m["prediction"].get<double>(), hi) << m.dump();
  EXPECT_GT(point["messages"]["delivered"].get<int>(), 0);
  // The lockstep world makes the episodes a function of the seeds, wherever the processes run.
  ASSERT_EQ(launch("one_host", {}).exit_code, 0);
  EXPECT_EQ(slurp(out / "hosts" / "episodes.csv"), slurp(out / "one_host" / "episodes.csv"));

  Child endless({TASKNET_BINARY, "launch", pass, "--netns", "--episodes", "100000", "--domain",
                 std::to_string(domain), "--no-progress", "--out", (out / "stopped").string()});
  ASSERT_TRUE(wait_for([&] { return lines_in(out / "stopped" / "logs" / "world.out") >= 3; }))
      << endless.err();
  const std::string running = team_namespaces(domain);
  for (const char* host : {"hub", "discovery-server", "world", "R1", "R2"})
    EXPECT_NE(running.find(ns + host), std::string::npos) << ns + host << " in\n" << running;
  EXPECT_EQ(server_processes(), 1);
  endless.signal(SIGINT);
  EXPECT_EQ(endless.wait(30s), 130) << endless.err();
  EXPECT_EQ(team_namespaces(domain), "");
  EXPECT_EQ(team_processes(domain), 0) << "processes left behind";
  EXPECT_EQ(server_processes(), 0) << "the discovery server was left running";
}

// A partition cuts R1-R2 in every episode: cut from the start, no pass ever arrives and every
// message is dropped for it (said in R2's trace, which still replays); cut only after the
// episodes end, the run is the one without it. No prediction: the analysis has no model of it.
TEST(Launch, APartitionCutsTheLinkForItsTime) {
  const testing::DdsDomains dds;
  const fs::path out = fresh_dir("partition");
  const std::string pass = kSource + "/configs/thesis/pass.yaml";
  auto launch = [&](const std::string& partition, const std::string& dir) {
    return testing::run_process(
        {TASKNET_BINARY, "launch",     pass,     "--set",       "comm.loss=0",
         "--episodes",   "20",         "--seed", "3",           "--until",
         "pass_success", "--max-time", "20",     "--partition", partition,
         "--domain",     dds.text(),   "-q",     "--out",       (out / dir).string()});
  };
  const auto bad = launch("R1-R3@0:1", "never");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(bad.err, "--partition: error: 'R1-R3@0:1': no robot R3 in the team (R1, R2)\n");
  EXPECT_FALSE(fs::exists(out / "never"));
  ASSERT_EQ(launch("R1-R2@0:1000", "cut").exit_code, 0);
  const json cut = read_json(out / "cut" / "results.json")["points"][0];
  EXPECT_EQ(cut["episodes"], 20);
  EXPECT_EQ(cut["measures"]["pass_success"]["count"], 0);
  EXPECT_GT(cut["messages"]["sent"].get<int>(), 0);
  EXPECT_EQ(cut["messages"]["dropped"], cut["messages"]["sent"]);
  EXPECT_EQ(cut["prediction_error"], "not computed: the analysis has no model of a --partition");
  EXPECT_EQ(read_json(out / "cut" / "config.json")["partitions"], json::array({"R1-R2@0:1000"}));
  EXPECT_NE(
      slurp(out / "cut" / "traces" / "R2.jsonl").find("\"reason\":\"partition R1-R2@0:1000\""),
      std::string::npos);
  const auto check =
      testing::run_process({TASKNET_BINARY, "trace", "check", (out / "cut").string()});
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  ASSERT_EQ(launch("R1-R2@100:5", "late").exit_code, 0);
  const json late = read_json(out / "late" / "results.json")["points"][0];
  EXPECT_EQ(late["measures"]["pass_success"]["count"], 20);
  EXPECT_EQ(late["messages"]["dropped"], 0);
  // A start drawn per episode in [0, 3): the message is lost in the episodes cut before it is
  // sent, so some passes and not others, with the partition named at each loss.
  ASSERT_EQ(launch("R1-R2@0..3:1000", "random").exit_code, 0);
  const json random = read_json(out / "random" / "results.json")["points"][0];
  const int passes = random["measures"]["pass_success"]["count"];
  EXPECT_GT(passes, 0);
  EXPECT_LT(passes, 20);
  EXPECT_EQ(random["messages"]["dropped"].get<int>(), 20 - passes);
  EXPECT_NE(slurp(out / "random" / "traces" / "R2.jsonl")
                .find("\"reason\":\"partition R1-R2@0..3:1000\""),
            std::string::npos);
}

// A 2 s partition between R1 and R2 at the start of every episode, in real time: R2 sends its
// announcement into the cut; its liveness monitor, which hears no heartbeat of R1 over the cut
// link, reports R1 lost within 1 s of the cut (trace: a `liveness` line and R2LostR1 true), the
// plan takes its communication-failure path (R2 stops waiting for the ball), R1 is heard again
// once the cut is over and R2 announces once more: every episode passes and the launch ends
// with nothing left running.
TEST(Launch, APartitionIsReportedAndThePlanTakesItsFailurePath) {
  const fs::path out = fresh_dir("partition_liveness");
  const testing::DdsDomains dds;
  const int domain = dds.id();
  const auto run = testing::run_process({TASKNET_BINARY,
                                         "launch",
                                         kSource + "/configs/network/pass_partition.yaml",
                                         "--mode",
                                         "realtime",
                                         "--partition",
                                         "R1-R2@0:2",
                                         "--episodes",
                                         "5",
                                         "--seed",
                                         "3",
                                         "--until",
                                         "pass_success",
                                         "--max-time",
                                         "20",
                                         "--domain",
                                         std::to_string(domain),
                                         "-q",
                                         "--out",
                                         out.string()},
                                        120s);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(team_processes(domain), 0) << "processes left behind";
  const json point = read_json(out / "results.json")["points"][0];
  EXPECT_EQ(point["measures"]["pass_success"]["count"], 5) << point.dump();
  // Per episode, from R2's trace: when R1 was reported lost and back, and what the plan did.
  struct Episode {
    std::optional<double> lost, back, failure_path, announced_again;
    bool cut = false;  // an announcement was lost to the partition
  };
  std::map<int, Episode> episodes;
  std::istringstream r2(slurp(out / "traces" / "R2.jsonl"));
  for (std::string line; std::getline(r2, line);) {
    const json e = json::parse(line);
    Episode& x = episodes[e["episode"].get<int>()];
    const double t = e["t"];
    if (e["ev"] == "liveness" && e["robot"] == "R1") (e["alive"] ? x.back : x.lost) = t;
    if (e["ev"] == "fired" && e["transition"] == "R2CoordinatedReceiveOverPartitions.lost")
      x.failure_path = t;
    if (e["ev"] == "fired" && e["transition"] == "R2CoordinatedReceiveOverPartitions.back")
      x.announced_again = t;
    if (e["ev"] == "comm" && e["kind"] == "dropped" && e["reason"] == "partition R1-R2@0:2")
      x.cut = true;
  }
  int cut = 0;
  for (const auto& [number, x] : episodes) {
    if (number == 0) continue;  // the start line
    SCOPED_TRACE("episode " + std::to_string(number));
    ASSERT_TRUE(x.lost && x.back);
    EXPECT_LE(*x.lost, 1.0) << "R1 reported lost more than 1 s into the cut";
    EXPECT_GE(*x.back, 2.0) << "R1 reported back before the cut ended";
    EXPECT_LE(*x.back, 3.0);
    if (!x.cut) continue;
    ++cut;
    ASSERT_TRUE(x.failure_path && x.announced_again);
    EXPECT_GE(*x.failure_path, *x.lost);
    EXPECT_EQ(*x.announced_again, *x.back);
  }
  EXPECT_GE(cut, 3) << "too few announcements fell into the cut to see the failure path";
  const auto check = testing::run_process({TASKNET_BINARY, "trace", "check", out.string()});
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
}

// --burst: the robots lose messages in bursts (a Gilbert chain per link stepping once per
// message, started afresh in every episode), and the prediction models the same chain. In the
// PASS whose receiver announces twice, the pass fails when both messages are lost: 0.3 · 2/3 =
// 0.2 of the episodes under bursts 0.3:3, against 0.3² = 0.09 with independent loss 0.3. The
// run lies inside the 99 % Wilson interval of the burst-aware prediction 0.8 and rejects the
// independent-loss 0.91; within an episode the second message is lost after the first with
// P(bad → bad) = 2/3, while the episodes are independent of each other.
TEST(Launch, BurstyLossIsPredictedAndLosesTheRepeatedMessageToo) {
  const testing::DdsDomains dds;
  const fs::path out = fresh_dir("burst");
  const std::string twice = kSource + "/configs/network/pass_twice.yaml";
  const auto both = testing::run_process({TASKNET_BINARY, "launch", twice, "--burst", "0.3:3",
                                          "--loss", "0.2", "--out", (out / "both").string()});
  EXPECT_EQ(both.exit_code, 1);
  EXPECT_EQ(both.err, "--burst: error: gives the mean loss itself; leave --loss out\n");
  EXPECT_FALSE(fs::exists(out / "both"));
  const auto run =
      testing::run_process({TASKNET_BINARY, "launch", twice, "--burst", "0.3:3", "--episodes",
                            "300", "--seed", "5", "--until", "pass_success", "--max-time", "20",
                            "--domain", dds.text(), "-q", "--out", (out / "run").string()},
                           300s);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json point = read_json(out / "run" / "results.json")["points"][0];
  EXPECT_FALSE(point.contains("prediction_error")) << point.dump();
  EXPECT_EQ(read_json(out / "run" / "config.json")["burst"], "0.3:3");
  const json& m = point["measures"]["pass_success"];
  ASSERT_EQ(m["n"], 300);
  EXPECT_NEAR(m["eventual"].get<double>(), 1 - 0.3 * 2 / 3, 1e-12);
  const auto [lo, hi] = runtime::wilson_interval(m["count"], m["n"], 2.5758293035489004);
  EXPECT_LE(lo, 0.8) << m.dump();
  EXPECT_GE(hi, 0.8) << m.dump();
  EXPECT_LT(hi, 1 - 0.3 * 0.3) << "the independent-loss prediction is not rejected: " << m.dump();
  // The fate of each episode's first and second message, from R2's trace.
  std::map<int, std::vector<bool>> lost;  // episode → lost, in sending order
  std::istringstream r2(slurp(out / "run" / "traces" / "R2.jsonl"));
  for (std::string line; std::getline(r2, line);) {
    const json e = json::parse(line);
    if (e.value("ev", "") != "comm" || e.value("message", "") != "Ready2ReceiveBall") continue;
    if (e["kind"] == "dropped") EXPECT_EQ(e["reason"], "burst") << line;
    lost[e["episode"].get<int>()].push_back(e["kind"] == "dropped");
  }
  ASSERT_EQ(lost.size(), 300u);
  int first_lost = 0, second_too = 0, after_first_lost = 0, next_first_lost = 0;
  for (auto it = lost.begin(); it != lost.end(); ++it) {
    ASSERT_EQ(it->second.size(), 2u) << "episode " << it->first;
    if (!it->second[0]) continue;
    ++first_lost;
    second_too += it->second[1];
    if (auto next = std::next(it); next != lost.end()) {
      ++after_first_lost;
      next_first_lost += next->second[0];
    }
  }
  // About 90 first messages lost: the second too with 2/3 ± 0.05 (independent: 0.3); the bound
  // 0.5 lies 3.4 sd below 2/3 and 4 sd above 0.3. The next episode's first message is lost with
  // 0.3 ± 0.05, the chain's stationary share, not 2/3 (the chain starts every episode afresh).
  ASSERT_GT(first_lost, 60);
  EXPECT_GT(second_too / static_cast<double>(first_lost), 0.5) << second_too << "/" << first_lost;
  EXPECT_LT(next_first_lost / static_cast<double>(after_first_lost), 0.5)
      << next_first_lost << "/" << after_first_lost;
  // Both messages lost exactly in the episodes without a pass.
  int both_lost = 0;
  for (const auto& [episode, fates] : lost) both_lost += fates[0] && fates[1];
  EXPECT_EQ(both_lost, 300 - m["count"].get<int>());
}

// --no-prediction measures only: no prediction in the results, and the report says why there is
// no verdict instead of judging nothing.
TEST(Launch, NoPredictionMeasuresOnlyAndTheReportSaysWhy) {
  const testing::DdsDomains dds;
  const fs::path out = fresh_dir("no_prediction");
  const std::string pass = kSource + "/configs/thesis/pass.yaml";
  const auto both = testing::run_process({TASKNET_BINARY, "launch", pass, "--no-prediction",
                                          "--identified", pass, "--out", out.string()});
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_EQ(both.err,
            "--identified excludes --no-prediction\nRun with --help for more information.\n");
  const auto run =
      testing::run_process({TASKNET_BINARY, "launch", pass, "--no-prediction", "--episodes", "5",
                            "--domain", dds.text(), "-q", "--out", out.string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json point = read_json(out / "results.json")["points"][0];
  EXPECT_EQ(point["episodes"], 5);
  EXPECT_EQ(point["prediction_error"], "not computed (--no-prediction)");
  EXPECT_FALSE(point["measures"]["pass_success"].contains("prediction"));
  EXPECT_FALSE(point["measures"]["pass_success"].contains("inside"));
  const auto report = testing::run_process({TASKNET_BINARY, "report", out.string()});
  ASSERT_EQ(report.exit_code, 0) << report.err;
  std::ifstream md(out / "report.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("No verdict: no measure has a prediction to judge. point-0 has no "
                      "hand-written prediction: not computed (--no-prediction).\n"),
            std::string::npos)
      << text;
}

// The soccer plays on until --max-time: every episode is cut after the robots' last events, and
// the traces still replay (the stop line once came before the last episode's end).
TEST(Launch, EpisodesCutAtTheMaximumTimeLeaveTracesThatReplay) {
  const testing::DdsDomains dds;
  const fs::path out = fresh_dir("max_time");
  const std::string soccer = kSource + "/configs/thesis/coordinated_soccer.yaml";
  const auto run = testing::run_process(
      {TASKNET_BINARY, "launch", soccer, "--set", "robots=2", "--world", "gspn", "--episodes", "2",
       "--max-time", "3", "--seed", "5", "--domain", dds.text(), "-q", "--out", out.string()},
      120s);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto check = testing::run_process(
      {TASKNET_BINARY, "trace", "check", (out / "traces/R1.jsonl").string(),
       (out / "traces/R2.jsonl").string(), (out / "traces/world.jsonl").string(), "--scenario",
       soccer, "--set", "robots=2"},
      60s);
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  // The run directory itself: its traces, with the scenario and overrides config.json records.
  const auto by_dir = testing::run_process({TASKNET_BINARY, "trace", "check", out.string()}, 60s);
  EXPECT_EQ(by_dir.exit_code, 0) << by_dir.out << by_dir.err;
  for (const char* file : {"R1.jsonl: ok", "R2.jsonl: ok", "world.jsonl: ok"})
    EXPECT_NE(by_dir.out.find(file), std::string::npos) << by_dir.out;
  // A trace file needs the scenario; a directory that holds no run is named.
  const auto no_scenario = testing::run_process(
      {TASKNET_BINARY, "trace", "check", (out / "traces/R1.jsonl").string()}, 60s);
  EXPECT_EQ(no_scenario.exit_code, 1);
  EXPECT_EQ(no_scenario.err,
            "--scenario: error: needed for trace files (a run directory names its own)\n");
  const auto not_a_run =
      testing::run_process({TASKNET_BINARY, "trace", "check", (out / "traces").string()}, 60s);
  EXPECT_EQ(not_a_run.exit_code, 1);
  EXPECT_EQ(not_a_run.err, "files: error: '" + (out / "traces").string() +
                               "' holds no run: expected a tasknet launch directory (config.json, "
                               "traces/) or a tasknet experiment directory (point-*/)\n");
}

// Two launches never meet on one DDS domain: a domain given explicitly is refused while another
// launch holds it, and a launch left to choose takes a free one; both count only their own team.
// A launch passes the transport and DDS Security to every process of the team; security needs
// the team the certificates were made for.
TEST(Launch, AnEncryptedTeamOverUdpRunsThePass) {
  const fs::path out = fresh_dir("secure");
  const fs::path certs = fresh_dir("secure_certs");
  const auto made = testing::run_process({kSource + "/scripts/make-certs", certs.string(), "--team",
                                          "secure-pass", "--participants", "R1,R2,world"},
                                         60s);
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const std::string pass = kSource + "/configs/thesis/pass.yaml";
  const auto r = testing::run_process(
      {TASKNET_BINARY, "launch", pass, "--loss", "0", "--episodes", "3", "--until", "pass_success",
       "--security", certs.string(), "--team", "secure-pass", "--transport", "udp", "-q", "-o",
       (out / "run").string()},
      180s);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("pass_success: measured 1.000 (3/3)"), std::string::npos) << r.out;
  const json config = read_json(out / "run" / "config.json");
  EXPECT_EQ(config["team"], "secure-pass");
  EXPECT_EQ(config["transport"], "udp");
  EXPECT_EQ(config["security"], true);
  expect_launch_refused({pass, "--security", certs.string()}, out / "x",
                        "--security: error: needs --team: the certificates name the team's topics "
                        "(scripts/make-certs DIR --team NAME --participants R1,R2,world)\n");
}

// A delay law given without --loss changes the delay only: the robots keep the scenario's loss
// (0.5 in pass.yaml), as the prediction does. (They used to run with loss 0: 30 of 30 passes.)
TEST(Launch, ADelayAloneKeepsTheScenariosLoss) {
  const fs::path out = fresh_dir("delay_alone");
  const auto r = testing::run_process(
      {TASKNET_BINARY, "launch", kSource + "/configs/thesis/pass.yaml", "--delay", "fixed:0.1",
       "--episodes", "30", "--until", "pass_success", "-q", "-o", (out / "run").string()},
      300s);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const json results = read_json(out / "run" / "results.json");
  const json& m = results["points"][0]["measures"]["pass_success"];
  ASSERT_EQ(m["n"], 30) << m.dump();
  // With loss 0.5, 30 of 30 has probability 1e-9; the prediction inside the 99 % interval.
  EXPECT_LT(m["count"].get<int>(), 30) << m.dump();
  const auto [lo, hi] = runtime::wilson_interval(m["count"], m["n"], 2.5758293035489004);
  EXPECT_GE(m["prediction"].get<double>(), lo) << m.dump();
  EXPECT_LE(m["prediction"].get<double>(), hi) << m.dump();
  // The versions are those of the libraries, not literals: the loaded Fast DDS is the one whose
  // headers the test was built with.
  EXPECT_EQ(results["versions"]["fastdds"], FASTRTPS_VERSION_STR);
  EXPECT_TRUE(std::regex_match(results["versions"]["ode"].get<std::string>(),
                               std::regex(R"(0\.16\.[0-9]+ \((single|double) precision\))")))
      << results["versions"];
}

// A plan in which a robot waits for a message no robot sends would only wait: the launch refuses
// it before anything starts, saying which message (tasknet lint's finding).
TEST(Launch, APlanWaitingForAMessageNobodySendsIsRefused) {
  const std::string mistakes = kSource + "/tests/data/lint/mistakes.yaml";
  const fs::path out = fresh_dir("never_sent");
  const auto r = testing::run_process(
      {TASKNET_BINARY, "launch", mistakes, "--out", (out / "run").string()}, 60s);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(mistakes +
                       ":1: error: R3 waits for 'Go' from R1, which R1 never sends: the run would "
                       "wait for it and mean nothing (tasknet lint shows why; --force runs it "
                       "anyway)\n"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out / "run"));
}

TEST(Launch, TwoLaunchesNeverShareADomain) {
  const fs::path a = fresh_dir("domain_a"), b = fresh_dir("domain_b"), c = fresh_dir("domain_c");
  const std::string pass = kSource + "/configs/thesis/pass.yaml";
  const testing::DdsDomains dds;
  const int domain = dds.id();
  const auto child = endless_pass(a, domain);
  Child& first = *child;
  ASSERT_TRUE(wait_for([&] { return lines_in(a / "logs" / "world.out") >= 3; })) << first.err();

  const auto refused =
      testing::run_process({TASKNET_BINARY, "launch", pass, "--episodes", "5", "--domain",
                            std::to_string(domain), "--out", (b / "run").string(), "--no-progress"},
                           30s);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_EQ(refused.err, "--domain: error: DDS domain " + std::to_string(domain) +
                             " is in use by another tasknet launch on this machine; choose "
                             "another or leave --domain out\n");
  EXPECT_FALSE(fs::exists(b / "run"));

  const auto moved = testing::run_process(
      {TASKNET_BINARY, "launch", pass, "--episodes", "20", "--out", c.string()}, 120s);
  ASSERT_EQ(moved.exit_code, 0) << moved.err;
  // Progress off a terminal ends with the final counts, not a line seconds old.
  EXPECT_NE(moved.err.find("pass: episode 20/20 · pass_success "), std::string::npos) << moved.err;
  const json config_a = read_json(a / "config.json"), config_c = read_json(c / "config.json");
  EXPECT_NE(config_c["domain"], domain);
  EXPECT_NE(config_c["team"], config_a["team"]);
  const json point = read_json(c / "results.json")["points"][0];
  EXPECT_TRUE(point["complete"].get<bool>());
  EXPECT_EQ(point["episodes"], 20);
  // One Ready2ReceiveBall per episode, delivered exactly in the episodes whose pass succeeded:
  // nothing of the other team is counted.
  const json& messages = point["messages"];
  EXPECT_EQ(messages["sent"], 20) << messages.dump();
  EXPECT_EQ(messages["delivered"].get<int>() + messages["dropped"].get<int>(), 20)
      << messages.dump();
  EXPECT_EQ(messages["delivered"], point["measures"]["pass_success"]["count"]) << point.dump();
  EXPECT_EQ(messages["rejected"], 0);

  first.signal(SIGINT);
  EXPECT_EQ(first.wait(20s), 130) << first.err();
  const json interrupted = read_json(a / "results.json")["points"][0];
  const int episodes = interrupted["episodes"];
  EXPECT_GE(interrupted["messages"]["sent"].get<int>(), episodes) << interrupted.dump();
  EXPECT_LE(interrupted["messages"]["sent"].get<int>(), episodes + 1) << interrupted.dump();
  EXPECT_EQ(team_processes(domain), 0) << "processes left behind";
}

// A robot killed mid-run never writes its stop line: its messages are counted from its trace's
// comm events (they used to vanish: "sent 0, delivered 29"), and the run is a failure.
TEST(Launch, AKilledRobotsMessagesAreStillCounted) {
  const fs::path out = fresh_dir("killed_robot");
  const testing::DdsDomains dds;
  const int domain = dds.id();
  const auto child = endless_pass(out, domain, {"--loss", "0"});
  Child& launch = *child;
  ASSERT_TRUE(wait_for([&] { return lines_in(out / "logs" / "world.out") >= 5; })) << launch.err();
  const auto killed = testing::run_process(
      {"/usr/bin/pkill", "-KILL", "-f", "robot R2 --domain " + std::to_string(domain) + " "}, 10s);
  ASSERT_EQ(killed.exit_code, 0) << "no R2 to kill";
  EXPECT_EQ(launch.wait(60s), 4) << launch.err();
  EXPECT_EQ(team_processes(domain), 0) << "processes left behind";
  const json point = read_json(out / "results.json")["points"][0];
  EXPECT_FALSE(point["complete"].get<bool>());
  EXPECT_NE(point.value("failure", "").find("R2 exited with status 137"), std::string::npos)
      << point.dump();
  // R2 sends one Ready2ReceiveBall per episode, all delivered (loss 0); R1 received them.
  const json& messages = point["messages"];
  EXPECT_EQ(messages["counted_from_trace_events"], json::array({"R2"})) << messages.dump();
  const int episodes = point["episodes"];
  EXPECT_GE(messages["sent"].get<int>(), episodes) << messages.dump();
  EXPECT_LE(messages["sent"].get<int>(), episodes + 1) << messages.dump();
  EXPECT_GE(messages["delivered"].get<int>(), episodes) << messages.dump();
  EXPECT_EQ(messages["dropped"], 0) << messages.dump();
}

// A launcher SIGKILLed mid-run leaves the episodes it finished in results.json and episodes.csv,
// marked unfinished (they used to survive only in logs/world.out: "no results here").
TEST(Launch, AKilledLauncherLeavesReadableResults) {
  const fs::path out = fresh_dir("killed_launcher");
  const testing::DdsDomains dds;
  const int domain = dds.id();
  const auto child = endless_pass(out, domain);
  Child& launch = *child;
  // results.json is there (unfinished) from the start and rewritten every 10 s or more while the
  // run goes: kill the launcher once a rewrite holds episodes.
  auto episodes_written = [&] {
    if (!fs::exists(out / "results.json")) return false;
    try {
      return read_json(out / "results.json")["points"][0].value("episodes", 0) > 0;
    } catch (const json::exception&) {
      return false;
    }
  };
  ASSERT_TRUE(wait_for(episodes_written, 90s)) << launch.err();
  launch.signal(SIGKILL);
  launch.wait(10s);
  // The team stops when its launcher dies.
  EXPECT_TRUE(wait_for([&] { return team_processes(domain) == 0; }, 20s))
      << "processes left behind";

  const json point = read_json(out / "results.json")["points"][0];
  EXPECT_FALSE(point["complete"].get<bool>());
  EXPECT_EQ(point["failure"],
            "unfinished: written while the run was going; if its launcher was killed, these are "
            "the episodes it finished");
  const int episodes = point["episodes"];
  EXPECT_GT(episodes, 0);
  EXPECT_EQ(point["measures"]["pass_success"]["n"], episodes);
  EXPECT_EQ(lines_in(out / "episodes.csv"), static_cast<std::size_t>(episodes) + 1);
  const auto report = testing::run_process({TASKNET_BINARY, "report", out.string()}, 60s);
  EXPECT_EQ(report.exit_code, 0) << report.err;
  EXPECT_NE(slurp(out / "report.md").find("no verdict: the run did not finish"), std::string::npos)
      << slurp(out / "report.md");
}

TEST(Launch, BadOptionsAreRefusedBeforeAnythingStarts) {
  const fs::path out = fresh_dir("bad");
  const auto r =
      testing::run_process({TASKNET_BINARY, "launch", kSource + "/configs/thesis/pass.yaml",
                            "--delay", "gamma:2", "--out", (out / "run").string()},
                           30s);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(
      r.err,
      "--delay: error: 'gamma:2'; expected none, fixed:D, exponential:MEAN or uniform:MIN:MAX\n");
  EXPECT_FALSE(fs::exists(out / "run"));
  // A mistyped measure is named as one, not as an unknown place.
  expect_launch_refused(
      {kSource + "/configs/thesis/pass.yaml", "--until", "pass_sucess"}, out / "run",
      "--until: error: 'pass_sucess' is neither a measure of the scenario (pass_success) nor "
      "a place; give a measure's name or a condition such as '#pass_sucess > 0'\n");
}

// The loss and delay a launch gives the model are the numbers given, to the last digit (the
// prediction of --delay exponential:0.7 uses the rate 1/0.7, not 1.428571), and the scenario's
// path is written as a reader expects it.
TEST(Launch, TheModelGetsTheFaultsToTheLastDigit) {
  const fs::path out = fresh_dir("fault_digits");
  const auto r = testing::run_process(
      {TASKNET_BINARY, "launch", kSource + "/configs/../configs/thesis/pass.yaml", "--world",
       "gspn", "--episodes", "3", "--loss", "0.3", "--delay", "exponential:0.7", "--until",
       "pass_success", "--no-prediction", "-q", "--out", out.string()},
      120s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string config = read_json(out / "config.json").dump();
  EXPECT_NE(config.find("\"comm.loss=0.3\""), std::string::npos) << config;
  EXPECT_NE(config.find("\"comm.delay_rate=1.4285714285714286\""), std::string::npos) << config;
  EXPECT_EQ(config.find("0.300000"), std::string::npos) << config;
  // Paths are written normalised: no "configs/../".
  EXPECT_EQ(read_json(out / "config.json")["scenario"], kSource + "/configs/thesis/pass.yaml");
  // The run checks as a whole; without one robot's trace it is no longer "ok".
  const auto whole = testing::run_process({TASKNET_BINARY, "trace", "check", out.string()}, 60s);
  EXPECT_EQ(whole.exit_code, 0) << whole.out << whole.err;
  fs::remove(out / "traces" / "R2.jsonl");
  const auto partial = testing::run_process({TASKNET_BINARY, "trace", "check", out.string()}, 60s);
  EXPECT_NE(partial.exit_code, 0);
  EXPECT_NE(partial.out.find((out / "traces" / "R2.jsonl").string() + ": missing\n"),
            std::string::npos)
      << partial.out;
  EXPECT_NE(partial.err.find("R2.jsonl: error: missing: the run's config.json names its writer"),
            std::string::npos)
      << partial.err;
  // A label with a line break and a '|' (a sweep value can hold them) stays in its table cell.
  json results = read_json(out / "results.json");
  results["points"][0]["parameters"]["comm.loss"] = "0.3\n# injected | cell";
  std::ofstream(out / "results.json") << results.dump();
  const auto report = testing::run_process({TASKNET_BINARY, "report", out.string()}, 60s);
  ASSERT_EQ(report.exit_code, 0) << report.err;
  const std::string md = slurp(out / "report.md");
  EXPECT_EQ(md.find("\n# injected"), std::string::npos) << md;
  EXPECT_NE(md.find("0.3 # injected \\| cell"), std::string::npos) << md;
}

// Beside the end probability, the time to the end is judged: a Kolmogorov–Smirnov test of the
// measured P(end by t) against each predicted curve, said in the console and the report. A model
// whose pass is ten times slower predicts the same end probability (inside) and a curve that the
// 200 episodes refuse; the GSPN world's own model agrees. No share-of-time table is drawn for a
// plan whose episodes end when it does; one sentence says why.
TEST(Launch, TheTimeToTheEndIsJudgedBesideTheEndProbability) {
  const fs::path out = fresh_dir("timing_verdict");
  std::string slow = slurp(kSource + "/configs/thesis/pass.yaml");
  const std::string models = kSource + "/configs/thesis/models/";
  slow.replace(slow.find("[models/multi_robot") + 1, 7, models);
  slow.replace(slow.find(", models/pass_tasks") + 2, 7, models);
  slow += "rates: {R1PassBallToR2.s1: 0.1}\n";
  std::ofstream(out / "slow.yaml") << slow;
  const auto r = testing::run_process(
      {TASKNET_BINARY, "launch", kSource + "/configs/thesis/pass.yaml", "--world", "gspn",
       "--episodes", "200", "--until", "pass_success", "--identified", (out / "slow.yaml").string(),
       "--seed", "3", "--max-time", "60", "-q", "--out", (out / "run").string()},
      300s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("predicted 0.500: inside, identified 0.500: inside"), std::string::npos)
      << r.out;
  const std::string condition = "timing: P(#action.R2StandBy > 0 by t), ";
  EXPECT_NE(r.out.find(condition + "predicted: largest gap 0.0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("critical 0.114 at 99 % for 200 episodes: agrees\n"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(condition + "identified: largest gap 0.1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("critical 0.114 at 99 % for 200 episodes: DIFFERS\n"), std::string::npos)
      << r.out;
  const json tests = read_json(out / "run" / "results.json")["points"][0]["curve"]["ks_test"];
  EXPECT_TRUE(tests["handwritten"]["agrees"].get<bool>());
  EXPECT_FALSE(tests["identified"]["agrees"].get<bool>());
  // 1.6276 / (√200 + 0.12 + 0.11/√200), the test's critical distance at 99 %.
  EXPECT_NEAR(tests["identified"]["critical"].get<double>(), 0.11403, 1e-4);
  const auto report = testing::run_process({TASKNET_BINARY, "report", (out / "run").string()}, 60s);
  ASSERT_EQ(report.exit_code, 0) << report.err;
  const std::string md = slurp(out / "run" / "report.md");
  EXPECT_NE(md.find("Timing: 1 of 1 hand-written P(end by t) curves agree"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| differs (critical 0.114 at 99 %, 200 episodes) |"), std::string::npos) << md;
  const std::string html = slurp(out / "run" / "report.html");
  EXPECT_NE(html.find("id='time-share-none'"), std::string::npos);
  EXPECT_EQ(html.find("<table id='time-share'>"), std::string::npos);
}

// A launch tells its user what happens through its observer alone: run in this process with an
// observer that collects, it writes nothing to stderr, and its progress arrives, the last line
// with every episode.
TEST(Launch, ALaunchReportsThroughItsObserverAndWritesNothingToStderr) {
  struct Collected : RunObserver {
    void progress(const std::string& line) override { lines.push_back(line); }
    void end_progress() override { ++ends; }
    void message(const std::string& text) override { messages.push_back(text); }
    void warning(const std::string& line) override { warnings.push_back(line); }
    std::vector<std::string> lines, messages, warnings;
    int ends = 0;
  };
  const testing::DdsDomains dds;
  const auto seen = std::make_shared<Collected>();
  runtime::LaunchOptions o;
  o.scenario = kSource + "/configs/thesis/pass.yaml";
  o.episode.episodes = 3;
  o.out = (fresh_dir("observed") / "run").string();
  o.dds.domain = dds.id();
  o.observer = seen;
  // In this process the launcher finds the team's programs as tasknet does beside its own binary.
  ::setenv("TASKNET_ROBOT", TASKNET_ROBOT, 1);
  ::setenv("TASKNET_SIM", TASKNET_SIM, 1);
  const std::atomic<bool> interrupted{false};
  ::testing::internal::CaptureStderr();
  const runtime::LaunchReport r = runtime::launch_point(o, interrupted);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.status, 0) << r.message;
  EXPECT_EQ(err, "");
  ASSERT_FALSE(seen->lines.empty());
  EXPECT_EQ(seen->lines.back().rfind("pass: episode 3/3 · ", 0), 0u) << seen->lines.back();
  EXPECT_GE(seen->ends, 1);
  EXPECT_TRUE(seen->messages.empty()) << seen->messages.front();
  EXPECT_TRUE(seen->warnings.empty()) << seen->warnings.front();
}

// A launch file holds the team's run: scenario, a robot's parameters, faults on every link and
// on one, the programs' log level. --dry-run prints the processes and writes nothing; the file's
// mistakes are refused at their lines.
TEST(Launch, ALaunchFileDescribesTheTeamAndADryRunShowsItsProcesses) {
  const fs::path dir = fresh_dir("launch_file");
  const fs::path file = dir / "team.yaml";
  std::ofstream(file) << "format: tasknet-launch/1\nscenario: " << kSource
                      << "/configs/thesis/pass.yaml\nepisodes: 5\nseed: 11\nuntil: pass_success\n"
                         "robots:\n  R1:\n    rates: {PassBallToR2.s1: 2}\n"
                         "faults:\n  loss: 0.2\n  links:\n    R1-R2: {cut: \"20:5\"}\n"
                         "log_level: debug\nout: run\n";
  const auto dry = testing::run_process({TASKNET_BINARY, "launch", file.string(), "--dry-run"});
  ASSERT_EQ(dry.exit_code, 0) << dry.err;
  EXPECT_NE(dry.out.find("dry run: 3 processes, nothing started or written\n"), std::string::npos)
      << dry.out;
  for (const char* robot : {"\nR1     ", "\nR2     ", "\nworld  "})
    EXPECT_NE(dry.out.find(robot), std::string::npos) << robot << dry.out;
  for (const char* arg :
       {"--set rates.R1PassBallToR2.s1=2", "--set comm.loss=0.2", "--partition R1-R2@20:5",
        "--log-level debug", "--episodes 5", "--seed 11", "--until '#action.R2StandBy > 0'"})
    EXPECT_NE(dry.out.find(arg), std::string::npos) << arg << "\n" << dry.out;
  EXPECT_FALSE(fs::exists(dir / "run"));
  // The command line wins over the file.
  const auto run = testing::run_process(
      {TASKNET_BINARY, "launch", file.string(), "--episodes", "3", "-q"}, 120s);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json config = read_json(dir / "run" / "config.json");
  EXPECT_EQ(config["episodes"], 3);
  EXPECT_EQ(config["seed"], 11);
  EXPECT_NE(config.dump().find("rates.R1PassBallToR2.s1=2"), std::string::npos);
  // Under the default (warnings only) a robot logs no "info" line; at debug it does.
  EXPECT_NE(slurp(dir / "run" / "logs" / "R1.log").find(" info R1 ready"), std::string::npos);

  auto refused = [&](const std::string& text) {
    std::ofstream(file) << "format: tasknet-launch/1\nscenario: " << kSource
                        << "/configs/thesis/pass.yaml\n"
                        << text;
    return testing::run_process(
        {TASKNET_BINARY, "launch", file.string(), "--out", (dir / "bad").string(), "--dry-run"});
  };
  auto expect_refused = [&](const std::string& text, const std::string& message) {
    const auto r = refused(text);
    EXPECT_EQ(r.exit_code, 1) << text;
    EXPECT_EQ(r.err, file.string() + message + "\n") << text;
  };
  expect_refused("episode: 5\n",
                 ":3: error: unknown key 'episode' in the launch file; expected one of: delay, "
                 "episodes, faults, field, format, hosts, log_level, loss, max_time, mode, "
                 "monitor, out, restart, robots, scenario, seed, set, transport, until, world");
  expect_refused("robots:\n  R9: {rates: {PassBallToR2.s1: 2}}\n",
                 ":4: error: robot 'R9' is not one of the scenario's (R1, R2)");
  expect_refused("robots:\n  R1: {rates: {PassBallToR2.s9: 2}}\n",
                 ":4: error: 'rates.R1PassBallToR2.s9' names no transition of any model "
                 "(expected rates.MODEL.TRANSITION) (did you mean R1PassBallToR2.s1?)");
  expect_refused("faults: {loss: 2}\n",
                 ":3: error: 'faults.loss' must be a probability in [0, 1], not '2'");
  expect_refused("faults:\n  delay: gaussian:0.1\n",
                 ":4: error: 'gaussian:0.1'; expected none, fixed:D, exponential:MEAN or "
                 "uniform:MIN:MAX");
  expect_refused("world: odee\n", ":3: error: 'odee'; expected gspn or ode");
  expect_refused("loss: 0.2\n", ":3: error: 'loss' goes under 'faults:' (faults: {loss: ...})");
  expect_refused("hosts: cloud\n",
                 ":3: error: 'hosts' must be local (one machine, the default) or namespaces (a "
                 "network namespace per process, needs root)");
  const auto level =
      testing::run_process({TASKNET_BINARY, "launch", kSource + "/configs/thesis/pass.yaml",
                            "--out", (dir / "lvl").string(), "--log-level", "loud", "--dry-run"});
  EXPECT_EQ(level.exit_code, 1);
  EXPECT_EQ(level.err,
            "--log-level: error: 'loud'; expected trace, debug, info, warn, error or off\n");
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

// A plan that reads a predicate the ODE field does not compute would run on a constant: refused
// before anything starts, naming it; --force runs it.
TEST(Launch, APredicateTheFieldCannotComputeIsRefused) {
  const fs::path out = fresh_dir("field_predicates");
  const std::string scenario = kSource + "/tests/data/phases/still.yaml";
  const auto r = testing::run_process(
      {TASKNET_BINARY, "launch", scenario, "--world", "ode", "--out", (out / "run").string()}, 30s);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(
      r.err,
      scenario +
          ":1: error: the ODE field computes no predicate named There, which the plan or a measure "
          "reads: it would keep its initial value and the run would mean nothing (docs/world.md "
          "lists the field's predicates; --force runs it anyway); also Ready, Abort, Away\n");
  EXPECT_FALSE(fs::exists(out / "run"));
  // Forced, it runs with a warning that names no command (identify and experiment print it too).
  const auto forced = testing::run_process(
      {TASKNET_BINARY, "launch", scenario, "--world", "ode", "--force", "--episodes", "1",
       "--max-time", "0.5", "--no-prediction", "-q", "--out", (out / "forced").string()},
      60s);
  EXPECT_NE(
      forced.err.find(scenario + ":1: warning: the ODE field computes no predicate named There; "
                                 "also Ready, Abort, Away (kept at their initial values)\n"),
      std::string::npos)
      << forced.err;
  // --strict: the warning is an error, before anything is written.
  const auto strict = testing::run_process(
      {TASKNET_BINARY, "launch", scenario, "--world", "ode", "--force", "--strict", "--episodes",
       "1", "--no-prediction", "-q", "--out", (out / "strict").string()},
      60s);
  EXPECT_EQ(strict.exit_code, 1);
  EXPECT_EQ(strict.err, scenario +
                            ":1: error: the ODE field computes no predicate named There; also "
                            "Ready, Abort, Away (kept at their initial values) (a warning; "
                            "--strict makes it an error)\n");
  EXPECT_FALSE(fs::exists(out / "strict"));
  // Without --force the refusal offers no --force, which --strict would refuse too.
  const auto strict_only =
      testing::run_process({TASKNET_BINARY, "launch", scenario, "--world", "ode", "--strict",
                            "--out", (out / "strict_only").string()},
                           30s);
  EXPECT_EQ(strict_only.exit_code, 1);
  EXPECT_EQ(strict_only.err.find("--force"), std::string::npos) << strict_only.err;
}

// A run directory whose files were edited or damaged — a value of the wrong type where tasknet
// wrote a number, a list or a text — is refused naming the file (and the key where the reader
// knows it), exit 1, and the old report stays as it was; a launch file with a list for a key the
// same, with its line.
TEST(Report, DamagedRunFilesAreRefusedNamingTheFile) {
  const testing::DdsDomains dds;
  const fs::path out = fresh_dir("damaged");
  ASSERT_EQ(testing::run_process(
                {TASKNET_BINARY, "launch", kSource + "/configs/thesis/pass.yaml", "--episodes", "3",
                 "--domain", dds.text(), "-q", "--out", (out / "run").string()},
                120s)
                .exit_code,
            0);
  ASSERT_EQ(testing::run_process({TASKNET_BINARY, "report", (out / "run").string()}).exit_code, 0);
  const std::string report = slurp(out / "run" / "report.html");
  auto damage = [&](const std::string& file, const std::function<void(json&)>& change) {
    json j = read_json(out / "run" / file);
    change(j);
    std::ofstream(out / "run" / file) << j.dump(2);
  };
  damage("results.json", [](json& j) { j["points"][0]["episodes"] = "three"; });
  const auto r = testing::run_process({TASKNET_BINARY, "report", (out / "run").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, (out / "run" / "results.json").string() +
                       ": error: a value is missing or of the wrong type (type must be number, "
                       "but is string); the file was edited or damaged — run the launch or "
                       "experiment again\n");
  EXPECT_EQ(slurp(out / "run" / "report.html"), report);
  // A trace of no robot the run names is no part of it; traces that do not replay are not shown.
  fs::copy_file(out / "run" / "traces" / "R2.jsonl", out / "run" / "traces" / "R9.jsonl");
  const auto stranger =
      testing::run_process({TASKNET_BINARY, "trace", "check", (out / "run").string()});
  EXPECT_EQ(stranger.exit_code, 1);
  EXPECT_NE(stranger.err.find((out / "run" / "traces" / "R9.jsonl").string() +
                              ": error: not a trace of this run: its config.json names no such "
                              "robot\n"),
            std::string::npos)
      << stranger.err;
  fs::remove(out / "run" / "traces" / "R9.jsonl");
  fs::copy(out / "run", out / "broken", fs::copy_options::recursive);
  std::string world = slurp(out / "broken" / "traces" / "world.jsonl");
  const std::size_t t = world.find("\"t\":", world.find('\n', world.find('\n') + 1));
  ASSERT_NE(t, std::string::npos);
  world.replace(t, 4, "\"t\":\"soon\",\"was\":");
  std::ofstream(out / "broken" / "traces" / "world.jsonl") << world;
  const auto replay = testing::run_process(
      {TASKNET_BINARY, "monitor", (out / "broken").string(), "--port", "0"}, 30s);
  EXPECT_EQ(replay.exit_code, 1);
  EXPECT_NE(replay.err.find((out / "broken").string() +
                            ": error: its traces do not replay (1 error(s) above): nothing is "
                            "served\n"),
            std::string::npos)
      << replay.err;
  damage("config.json", [](json& j) { j["robots"] = "R1"; });
  const std::string robots = (out / "run" / "config.json").string() +
                             ": error: 'robots' must be a list of texts, got string\n";
  const auto check =
      testing::run_process({TASKNET_BINARY, "trace", "check", (out / "run").string()});
  EXPECT_EQ(check.exit_code, 1);
  EXPECT_EQ(check.err, robots);
  const auto identify = testing::run_process(
      {TASKNET_BINARY, "identify", kSource + "/configs/thesis/pass.yaml", "--from",
       (out / "run").string(), "--out", (out / "identified").string()});
  EXPECT_EQ(identify.exit_code, 1);
  EXPECT_EQ(identify.err, robots);
  EXPECT_FALSE(fs::exists(out / "identified"));
  std::ofstream(out / "launch.yaml") << "format: tasknet-launch/1\n[episodes]: 3\n";
  const auto launch =
      testing::run_process({TASKNET_BINARY, "launch", (out / "launch.yaml").string(), "--dry-run"});
  EXPECT_EQ(launch.exit_code, 1);
  EXPECT_EQ(launch.err,
            (out / "launch.yaml").string() + ":2: error: a key must be a text value, got a list\n");
}

// A run's lock file lives in the shared temporary directory: one that is a symbolic link (which
// anyone could plant there, pointing at a file of yours) is refused, never followed, and the
// file it points at is left as it was.
TEST(Launch, ALockFileThatIsASymbolicLinkIsNotFollowed) {
  const testing::DdsDomains dds;
  const fs::path out = fresh_dir("lock_link");
  const std::vector<std::string> argv = {TASKNET_BINARY,
                                         "launch",
                                         kSource + "/configs/thesis/pass.yaml",
                                         "--episodes",
                                         "1",
                                         "--domain",
                                         dds.text(),
                                         "-q",
                                         "--out",
                                         (out / "run").string()};
  Child first(argv);
  const std::string pid = std::to_string(first.pid()) + "\n";
  ASSERT_EQ(first.wait(60s), 0) << first.err();
  fs::path lock;  // the one that holds the launch's process id
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    if (e.path().filename().string().rfind("tasknet-out-", 0) == 0 && e.is_regular_file() &&
        slurp(e.path()) == pid)
      lock = e.path();
  ASSERT_FALSE(lock.empty());
  std::ofstream(out / "victim") << "precious\n";
  fs::permissions(out / "victim", fs::perms::owner_read | fs::perms::owner_write);
  fs::remove(lock);
  fs::create_symlink(out / "victim", lock);
  const auto again = testing::run_process(argv, 60s);
  fs::remove(lock);  // nothing of the test stays behind in the shared directory
  EXPECT_EQ(again.exit_code, 3);
  EXPECT_EQ(again.err, "tasknet: error: cannot open " + lock.string() + " to reserve " +
                           (out / "run").string() + ": it is a symbolic link (remove it)\n");
  EXPECT_EQ(slurp(out / "victim"), "precious\n");
  EXPECT_EQ(fs::status(out / "victim").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
}

// The same episodes given twice under two names — a copied run directory — would count twice in
// an identification; a run missing one of its robots' traces would be identified from the others.
// Both are refused naming what is wrong, and nothing is written.
TEST(Identify, ACopiedRunOrAMissingTraceIsRefused) {
  const testing::DdsDomains dds;
  const fs::path out = fresh_dir("copied_run");
  const std::string pass = kSource + "/configs/thesis/pass.yaml";
  ASSERT_EQ(testing::run_process({TASKNET_BINARY, "launch", pass, "--episodes", "3", "--domain",
                                  dds.text(), "-q", "--out", (out / "run").string()},
                                 120s)
                .exit_code,
            0);
  fs::copy(out / "run", out / "copy", fs::copy_options::recursive);
  const auto twice =
      testing::run_process({TASKNET_BINARY, "identify", pass, "--from", (out / "run").string(),
                            (out / "copy").string(), "--out", (out / "identified").string()});
  EXPECT_EQ(twice.exit_code, 1);
  const std::string team = read_json(out / "run" / "config.json")["team"];
  EXPECT_EQ(twice.err, "--from: error: the runs '" + (out / "run").string() + "' and '" +
                           (out / "copy").string() + "' hold the same episodes (one team, " + team +
                           ": a copy of one run?): they would count twice\n");
  fs::remove(out / "copy" / "traces" / "R2.jsonl");
  const auto missing =
      testing::run_process({TASKNET_BINARY, "identify", pass, "--from", (out / "copy").string(),
                            "--out", (out / "identified").string()});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(missing.err, (out / "copy" / "traces" / "R2.jsonl").string() +
                             ": error: missing: the run's config.json names its writer, and its "
                             "trace is not there\n");
  EXPECT_FALSE(fs::exists(out / "identified"));
}

// An experiment names the files it needs and the directory it writes: a missing identified file is
// given at the experiment's line before anything is written, and a launch into an experiment's
// directory (or an experiment into a launch's) is refused rather than mixed with it.
TEST(Experiment, FilesAndDirectoriesAreCheckedBeforeAnythingIsWritten) {
  const fs::path dir = fresh_dir("experiment_files");
  std::ofstream(dir / "sweep.yaml") << "format: tasknet-experiment/1\nscenario: " << kSource
                                    << "/configs/thesis/pass.yaml\nworld: gspn\nepisodes: 2\n"
                                       "identified: nope.yaml\nsweep:\n  loss: [0, 0.5]\n";
  const auto r = testing::run_process({TASKNET_BINARY, "experiment", (dir / "sweep.yaml").string(),
                                       "--out", (dir / "out").string(), "-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, (dir / "sweep.yaml").string() + ":5: error: 'identified' " +
                       (dir / "nope.yaml").string() + ": cannot open file\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::create_directories(dir / "experiment" / "point-0");
  const auto launch =
      testing::run_process({TASKNET_BINARY, "launch", kSource + "/configs/thesis/pass.yaml",
                            "--episodes", "1", "-q", "--out", (dir / "experiment").string()});
  EXPECT_EQ(launch.exit_code, 1);
  EXPECT_EQ(launch.err, "--out: error: '" + (dir / "experiment").string() +
                            "' holds an experiment (point-*/): a launch there would mix with it; "
                            "give another --out\n");
  EXPECT_FALSE(fs::exists(dir / "experiment" / "config.json"));
}

// A disk that fills up during a run ends it with exit 4 naming the file that could not be written;
// results.json is the last one written whole, marked unfinished, and a robot that could not write
// its trace is named too. On a 64 kB file system of the test's own (mounting needs root, as CI is).
TEST(Launch, AFullDiskEndsTheRunKeepingItsLastResults) {
  if (::geteuid() != 0) {
    if (std::getenv("TASKNET_SKIP_NETNS")) GTEST_SKIP() << "TASKNET_SKIP_NETNS is set";
    FAIL() << "mounting a small file system needs root (TASKNET_SKIP_NETNS=1 skips this test)";
  }
  const testing::DdsDomains dds;
  const fs::path small = fresh_dir("full_disk") / "small";
  fs::create_directories(small);
  ASSERT_EQ(testing::run_process(
                {"/usr/bin/mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", small.string()})
                .exit_code,
            0);
  struct Unmount {
    fs::path at;
    ~Unmount() { testing::run_process({"/usr/bin/umount", "-l", at.string()}); }
  } unmount{small};
  const auto r = testing::run_process(
      {TASKNET_BINARY, "launch", kSource + "/configs/thesis/pass.yaml", "--episodes", "100000",
       "--domain", dds.text(), "-q", "--out", (small / "run").string()},
      120s);
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("results.json is the last one written, marked unfinished"),
            std::string::npos)
      << r.err;
  ASSERT_TRUE(fs::exists(small / "run" / "results.json")) << r.err;
  const json point = read_json(small / "run" / "results.json")["points"][0];
  EXPECT_FALSE(point.value("complete", true));
  EXPECT_EQ(team_processes(dds.id()), 0) << "processes left behind";
}

TEST(Report, WilsonIntervalsAreExactAtTheEnds) {
  EXPECT_EQ(runtime::wilson_interval(400, 400, 1.96).second, 1.0);
  EXPECT_EQ(runtime::wilson_interval(0, 50, 1.96).first, 0.0);
  const auto [lo, hi] = runtime::wilson_interval(70, 100, 1.959963984540054);
  EXPECT_NEAR(lo, 0.6041, 1e-4);  // the textbook values for 70/100
  EXPECT_NEAR(hi, 0.7810, 1e-4);
}

// Newcombe (1998), Statistics in Medicine 17:873, Table II, example (a): 56/70 against 48/80,
// method 10 gives 0.0524 to 0.3339 for the difference 0.2 at 95 %.
TEST(Report, NewcombeIntervalIsThePublishedOne) {
  const auto [lo, hi] = runtime::newcombe_interval(48, 80, 56, 70, 1.959963984540054);
  EXPECT_NEAR(lo, 0.0524, 1e-4);
  EXPECT_NEAR(hi, 0.3339, 1e-4);
}

}  // namespace
}  // namespace tasknet
