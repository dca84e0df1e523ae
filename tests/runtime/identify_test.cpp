// The data collection experiment's action choice (§7.1) and tasknet identify end to end: real
// tasknet-robot --collect and tasknet-sim processes on the ODE field over real DDS (a domain from
// the test support).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "support/dds_domain.hpp"
#include "support/process.hpp"
#include "tasknet/executor/collector.hpp"
#include "tasknet/executor/trace.hpp"
#include "tasknet/framework/identification.hpp"
#include "tasknet/launch/launch.hpp"

namespace tasknet {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using runtime::DataCollector;
using namespace std::chrono_literals;

const std::string kSource = TASKNET_SOURCE_DIR;

std::vector<analysis::CollectionAction> two_actions() {
  return {{"Catch", {{"SeeBall", true}}, {{"HasBall", true}}}, {"Stop", {}, {{"Stopped", true}}}};
}

TEST(DataCollector, OnlyActionsWhoseRunningConditionsHoldAndWhoseEffectsDoNotAreChosen) {
  DataCollector c(two_actions(), 3);
  // No ball in sight: only Stop can run; once stopped, nothing can.
  EXPECT_EQ(c.update({{"SeeBall", false}, {"Stopped", false}}).action, "Stop");
  EXPECT_EQ(c.update({{"SeeBall", false}, {"Stopped", false}}).selected, false);
  const DataCollector::Decision none = c.update({{"SeeBall", false}, {"Stopped", true}});
  EXPECT_EQ(none.action, "");
  EXPECT_FALSE(none.selected);
  // Stopped and the ball in sight: Catch, until the ball is held or out of sight.
  const DataCollector::Decision catching = c.update({{"SeeBall", true}, {"Stopped", true}});
  EXPECT_EQ(catching.action, "Catch");
  EXPECT_TRUE(catching.selected);
  EXPECT_EQ(c.update({{"SeeBall", true}, {"Stopped", true}, {"HasBall", true}}).action, "");
  EXPECT_EQ(c.selections(), (std::vector<std::uint64_t>{1, 1}));
}

// After Catch was chosen 9 times and Stop never, Stop's weight is 1 against Catch's 1/10: it must
// come up with probability 10/11. Over 4000 fresh collectors the share lies within four
// binomial standard errors of that.
TEST(DataCollector, LessChosenActionsAreFavoured) {
  const double expected = 10.0 / 11.0;
  const int trials = 4000;
  int stop_first = 0;
  for (int seed = 0; seed < trials; ++seed) {
    DataCollector c(two_actions(), static_cast<std::uint64_t>(seed));
    for (int i = 0; i < 9; ++i) {
      c.start_episode();
      ASSERT_EQ(c.update({{"SeeBall", true}, {"Stopped", true}}).action, "Catch");
    }
    c.start_episode();
    stop_first += c.update({{"SeeBall", true}, {"Stopped", false}}).action == "Stop";
  }
  const double se = std::sqrt(expected * (1 - expected) / trials);
  EXPECT_NEAR(static_cast<double>(stop_first) / trials, expected, 4 * se);
}

json read_json(const fs::path& f) {
  std::ifstream in(f);
  return json::parse(in);
}

// A short identification of §7.3 on the ODE field: the collection runs through the robot process,
// its trace passes the checker, the estimated rates are the record's occurrences over exposure,
// the identified scenario loads, and the comparison and the report section are there.
TEST(Identify, CollectsEstimatesAndComparesOnTheOdeField) {
  const testing::DdsDomains dds;
  const fs::path out = testing::fresh_directory("identify");
  const std::string scenario = kSource + "/configs/thesis/identification.yaml";
  const auto r = testing::run_process({TASKNET_BINARY,
                                       "identify",
                                       scenario,
                                       "--field",
                                       kSource + "/configs/field/identification.yaml",
                                       "--episodes",
                                       "12",
                                       "--compare",
                                       "8",
                                       "--compare-set",
                                       "task=Shoot_Later",
                                       "--compare-set",
                                       "task=Shoot_First",
                                       "--max-time",
                                       "60",
                                       "--domain",
                                       dds.text(),
                                       "--out",
                                       out.string(),
                                       "--no-progress"},
                                      240s);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("identified from 12 episodes"), std::string::npos) << r.out;

  const analysis::Scenario original = analysis::load_scenario(scenario);
  const analysis::ScenarioNet net = analysis::build_scenario(original);
  const runtime::TraceCheckResult check =
      runtime::check_trace((out / "collect/traces/R1.jsonl").string(), original, net.expanded);
  EXPECT_TRUE(check.errors.empty()) << check.errors.front();
  EXPECT_EQ(check.episodes, 12u);

  // Recompute one action's rates from the trace: occurrences of each change over the time spent
  // in its first state while the action ran.
  const json results = read_json(out / "results.json");
  const json& id = results["identification"];
  EXPECT_EQ(id["episodes"], 12);
  const std::vector<std::string> predicates = id["predicates"];
  std::map<std::string, double> exposure;
  std::map<std::pair<std::string, std::string>, int> count;
  std::ifstream trace(out / "collect/traces/R1.jsonl");
  json previous;
  auto key = [&](const json& line) {
    std::string k;
    for (const std::string& p : predicates) {
      bool v = false;
      for (const json& s : line["state"]) v = v || s == p;
      k += v ? '1' : '0';
    }
    return k;
  };
  for (std::string text; std::getline(trace, text);) {
    const json line = json::parse(text);
    if (line["ev"] != "observe") continue;
    if (!previous.is_null() && previous["episode"] == line["episode"] &&
        previous["action"] == "Dribble2Goal") {
      exposure[key(previous)] += line["t"].get<double>() - previous["t"].get<double>();
      if (key(previous) != key(line)) ++count[{key(previous), key(line)}];
    }
    previous = line;
  }
  const json* dribble = nullptr;
  for (const json& a : id["actions"])
    if (a["name"] == "Dribble2Goal") dribble = &a;
  ASSERT_NE(dribble, nullptr);
  ASSERT_GT((*dribble)["events"].size(), 0u);
  // Each event is matched with its own change in the trace: the same predicates changing from
  // the same values to the same values, out of a state with the same exposure.
  auto literals = [&](const std::string& k, const std::string& other) {
    std::set<std::string> out;
    for (std::size_t i = 0; i < predicates.size(); ++i)
      if (k[i] != other[i]) out.insert((k[i] == '1' ? "" : "NOT_") + predicates[i]);
    return out;
  };
  std::size_t checked = 0;
  for (const json& e : (*dribble)["events"]) {
    const std::set<std::string> changes = e["changes"], to = e["to"];
    std::size_t matches = 0;
    for (const auto& [k, n] : count) {
      if (literals(k.first, k.second) != changes || literals(k.second, k.first) != to) continue;
      if (std::abs(exposure[k.first] - e["exposure"].get<double>()) > 1e-9) continue;
      ++matches;
      EXPECT_EQ(n, e["count"].get<int>()) << e.dump();
      EXPECT_NEAR(n / exposure[k.first], e["rate"].get<double>(), 1e-9) << e.dump();
    }
    EXPECT_EQ(matches, 1u) << e.dump();
    ++checked;
  }
  EXPECT_EQ(checked, count.size());

  // Coverage: per action, never more distinct changes than changes, both growing with the episodes.
  for (const json& a : id["actions"]) {
    std::uint64_t fired = 0, distinct = 0;
    for (const json& c : a["coverage"]) {
      EXPECT_GE(c[2].get<std::uint64_t>(), fired);
      EXPECT_GE(c[3].get<std::uint64_t>(), distinct);
      fired = c[2];
      distinct = c[3];
      EXPECT_LE(distinct, fired);
    }
  }

  const analysis::Scenario identified =
      analysis::load_scenario((out / "scenario.yaml").string(), {"task=Shoot_Later"});
  EXPECT_NO_THROW(analysis::build_scenario(identified));
  ASSERT_EQ(id["comparisons"].size(), 2u);
  EXPECT_EQ(results["points"].size(), 2u);
  EXPECT_EQ(id["comparisons"][1]["label"], "task=Shoot_First");
  const json& c = id["comparisons"][0];
  EXPECT_EQ(c["episodes"], 8);
  // The area between each predicted curve and the measured one, recomputed from the curves the
  // results hold (trapezoids on the grid), and the largest difference.
  ASSERT_EQ(c["measured_curve"].size(), c["times"].size());
  for (const char* k : {"handwritten", "identified"}) {
    ASSERT_EQ(c[k]["curve"].size(), c["times"].size());
    double area = 0, largest = 0;
    for (std::size_t i = 0; i < c["times"].size(); ++i) {
      const double d =
          std::abs(c[k]["curve"][i].get<double>() - c["measured_curve"][i].get<double>());
      largest = std::max(largest, d);
      if (i > 0) {
        const double before =
            std::abs(c[k]["curve"][i - 1].get<double>() - c["measured_curve"][i - 1].get<double>());
        area +=
            0.5 * (d + before) * (c["times"][i].get<double>() - c["times"][i - 1].get<double>());
      }
    }
    EXPECT_NEAR(c[k]["curve_area"].get<double>(), area, 1e-9 * std::max(1.0, area)) << k;
    EXPECT_NEAR(c[k]["curve_largest"].get<double>(), largest, 1e-12) << k;
    EXPECT_GT(area, 0.0) << k;  // the field is not the model
  }
  // Even a dozen episodes get the time to a goal closer than the hand-written rates do (§7.3.4).
  EXPECT_LT(c["identified"]["curve_area"].get<double>(),
            c["handwritten"]["curve_area"].get<double>());
  runtime::write_report(out.string(), (out / "report.html").string(), (out / "report.md").string());
  std::ifstream html(out / "report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  for (const char* needle :
       {"id='identification'", "id='identified-actions'", "id='identification-comparison'",
        "class='coverage-curve'", "class='identified-curve'", "class='handwritten-curve'"})
    EXPECT_NE(page.find(needle), std::string::npos) << needle;
}

TEST(Identify, AScenarioWithoutCollectionActionsIsRefused) {
  const fs::path out = testing::fresh_directory("identify_refused");
  const auto r =
      testing::run_process({TASKNET_BINARY, "identify", kSource + "/configs/thesis/score_goal.yaml",
                            "--out", out.string()},
                           60s);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, kSource +
                       "/configs/thesis/score_goal.yaml:1: error: the scenario lists no "
                       "'episodes.actions' for the data "
                       "collection experiment (§7.1)\n");
  EXPECT_FALSE(fs::exists(out / "collect"));
  // A team's bad options are refused before anything runs, and nothing is written.
  const std::string pass = kSource + "/configs/thesis/pass.yaml";
  const auto not_a_run = testing::run_process(
      {TASKNET_BINARY, "identify", pass, "--from", out.string(), "--out", (out / "a").string()},
      60s);
  EXPECT_EQ(not_a_run.exit_code, 1);
  EXPECT_EQ(
      not_a_run.err,
      "--from: error: '" + out.string() +
          "' holds no run: expected a tasknet launch directory (config.json, traces/) or a tasknet "
          "experiment directory (point-*/)\n");
  const auto stages = testing::run_process(
      {TASKNET_BINARY, "identify", pass, "--max-stages", "0", "--out", (out / "b").string()}, 60s);
  EXPECT_EQ(stages.exit_code, 1);
  EXPECT_EQ(stages.err, "--max-stages: error: must be in 1..1000\n");
  const auto joint = testing::run_process(
      {TASKNET_BINARY, "identify", pass, "--joint-min-count", "-1", "--out", (out / "b").string()},
      60s);
  EXPECT_EQ(joint.exit_code, 1);
  EXPECT_EQ(joint.err, "--joint-min-count: error: must be ≥ 0\n");
  const auto setting = testing::run_process({TASKNET_BINARY, "identify", pass, "--collect-set",
                                             "comm.los=0", "--out", (out / "c").string()},
                                            60s);
  EXPECT_EQ(setting.exit_code, 1);
  // The value came with --collect-set, and the message says so.
  EXPECT_EQ(setting.err.find("--collect-set: error: unknown key 'comm.los' (did you mean "
                             "comm.loss?)"),
            0u)
      << setting.err;
  for (const char* d : {"a", "b", "c"}) EXPECT_FALSE(fs::exists(out / d)) << d;
  const std::string s7 = kSource + "/configs/thesis/identification.yaml";
  const auto variant =
      testing::run_process({TASKNET_BINARY, "identify", s7, "--compare", "5", "--compare-set",
                            "task=Shoot_Never", "--out", out.string()},
                           60s);
  EXPECT_EQ(variant.exit_code, 1);
  EXPECT_NE(variant.err.find("Shoot_Never"), std::string::npos) << variant.err;
  const auto measure = testing::run_process(
      {TASKNET_BINARY, "identify", s7, "--measure", "score", "--out", out.string()}, 60s);
  EXPECT_EQ(measure.exit_code, 1);
  EXPECT_EQ(measure.err, "--measure: error: 'score' is not a measure of the scenario\n");
  EXPECT_FALSE(fs::exists(out / "collect"));
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The pipeline of scripts/table-7-3 and scripts/table-7-4 (docs/thesis-results.md) at a small
// scale, on configs/field/scoring.yaml, into a page of its own. Table 7.3: models identified
// without filling from 10 episodes leave Shoot_First a deadlock that is no goal (P = 0.2 on the
// development machine), from 100 episodes less (0 there). Table 7.4: the three tasks'
// predictions (steady state of the largest class) and measured shares differ where the tasks
// differ — Shoot_Later dribbles longer than Shoot_First, in the prediction and on the field.
TEST(Identify, TheTables7_3And7_4PipelineAtASmallScale) {
  const testing::DdsDomains dds;
  const fs::path out = testing::fresh_directory("table7");
  const fs::path page = out / "page.md";
  std::ofstream(page) << "# page\n\n<!-- table-7-4 -->\n<!-- /table-7-4 -->\n";
  const std::vector<std::string> env = {"/usr/bin/env", std::string("TASKNET=") + TASKNET_BINARY,
                                        "TABLE7_DOC=" + page.string(),
                                        "TABLE7_DOMAIN=" + dds.text()};
  auto script = [&](std::vector<std::string> settings, const std::string& name,
                    const fs::path& work) {
    std::vector<std::string> argv = env;
    argv.insert(argv.end(), settings.begin(), settings.end());
    argv.push_back(kSource + "/scripts/" + name);
    argv.push_back(work.string());
    return testing::run_process(argv, 280s);
  };
  const auto t73 = script({"TABLE73_SIZES=10 100", "TABLE73_FRESH=5"}, "table-7-3", out / "t73");
  ASSERT_EQ(t73.exit_code, 0) << t73.out << t73.err;
  auto no_goal = [&](const std::string& size) {
    const json j = read_json(out / "t73" / ("data-" + size) / "Shoot_First.json");
    return 1 - j["measures"]["goal"]["steady"].get<double>() -
           j["measures"]["own_goal"]["steady"].get<double>();
  };
  EXPECT_GT(no_goal("10"), 0.05);
  EXPECT_LT(no_goal("100"), no_goal("10"));
  EXPECT_NE(slurp(page).find("| Shoot_First | 10 | "), std::string::npos) << slurp(page);

  const auto t74 = script({"TABLE74_EPISODES=12", "TABLE74_RUNS=1", "TABLE74_PLAY_TIME=600"},
                          "table-7-4", out / "t74");
  ASSERT_EQ(t74.exit_code, 0) << t74.out << t74.err;
  auto predicted = [&](const std::string& task) {
    return read_json(out / "t74" / (task + ".json"))["measures"]["action_Dribble2Goal"]["steady"]
        .get<double>();
  };
  auto measured = [&](const std::string& task) {
    return read_json(
               out / "t74" / task /
               "results.json")["points"][0]["measures"]["action_Dribble2Goal"]["time_share"]["mean"]
        .get<double>();
  };
  EXPECT_GT(predicted("Shoot_Later"), predicted("Shoot_First") + 0.02);
  EXPECT_GT(measured("Shoot_Later"), measured("Shoot_First") + 0.02);
  const std::string text = slurp(page);
  for (const char* row : {"| Shoot_First | 2.61E-02 | ", "| Shoot_50_50 | 1.62E-02 | ",
                          "| Shoot_Later | 1.20E-02 | ", "differences inside"})
    EXPECT_NE(text.find(row), std::string::npos) << row << "\n" << text;
  EXPECT_NE(text.find("<!-- table-7-3 -->"), std::string::npos);
}

}  // namespace
}  // namespace tasknet
