// Team identification with real processes over real DDS (domains from the test support): a team
// whose models are known (the GSPN world) is identified from its own traces, and the PASS
// identified on the ODE field predicts fresh runs at every loss level (a system test, minutes
// long).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

#include "support/dds_domain.hpp"
#include "support/process.hpp"
#include "tasknet/launch/launch.hpp"

namespace tasknet {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

const std::string kSource = TASKNET_SOURCE_DIR;
constexpr double kZ99 = 2.5758293035489004;

json read_json(const fs::path& f) {
  std::ifstream in(f);
  return json::parse(in);
}

// The PASS in the GSPN world: every action rate is 1 (Table 6.2 row 1), the world fires the
// hand-written models. Identified from 400 episodes, every event seen at least 30 times must be a
// hand-written transition, its rate within four standard errors (λ/√n for n events) of that
// transition's rate.
TEST(TeamIdentify, AKnownTeamsRatesAreRecovered) {
  const testing::DdsDomains dds;
  const fs::path out = testing::fresh_directory("team_identify_gspn");
  const std::string pass = kSource + "/configs/thesis/pass.yaml";
  const auto run =
      testing::run_process({TASKNET_BINARY, "launch", pass, "--world", "gspn", "--episodes", "400",
                            "--loss", "0.3", "--until", "pass_success", "--seed", "4", "--domain",
                            dds.text(), "--out", (out / "run").string(), "--no-progress"},
                           300s);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto id =
      testing::run_process({TASKNET_BINARY, "identify", pass, "--from", (out / "run").string(),
                            "--out", (out / "ident").string(), "--no-progress"},
                           120s);
  ASSERT_EQ(id.exit_code, 0) << id.err;
  // GSPN-world runs are not the field: the departures are said to be from what was run.
  EXPECT_NE(id.out.find("where the hand-written models depart most from the GSPN world's runs:\n"),
            std::string::npos)
      << id.out;
  EXPECT_EQ(id.out.find("from the field"), std::string::npos) << id.out;
  const json results = read_json(out / "ident" / "results.json");
  const json& ident = results["identification"];
  EXPECT_TRUE(ident["team"].get<bool>());
  EXPECT_EQ(ident["options"]["joint_min_count"], 2);  // the default, recorded with the results
  std::size_t checked = 0;
  for (const json& a : ident["actions"])
    for (const json& e : a["events"]) {
      const double n = e["count"];
      if (n < 30) continue;
      ASSERT_TRUE(e["handwritten"].is_object()) << a["name"] << " " << e.dump();
      const double expected = e["handwritten"]["rate"], rate = e["rate"];
      EXPECT_NEAR(rate, expected, 4 * expected / std::sqrt(n)) << a["name"] << " " << e.dump();
      ++checked;
    }
  EXPECT_GE(checked, 4u);  // Go2ReceiverPosture, Dribble2KickerPosture, PassBallToR2 from two zones
  // The channel the robots saw is the model's (loss 0.3, mean delay 0.5 s).
  ASSERT_EQ(ident["channel"].size(), 1u);
  for (const json& m : ident["channel"][0]["messages"])
    EXPECT_TRUE(m["agrees"].get<bool>()) << m.dump();
  // The identified scenario is an ordinary one: its measure by name, comm.loss as an override.
  const auto analyse =
      testing::run_process({TASKNET_BINARY, "analyse", (out / "ident" / "scenario.yaml").string(),
                            "--set", "comm.loss=0.3"},
                           120s);
  ASSERT_EQ(analyse.exit_code, 0) << analyse.err;
  EXPECT_NE(analyse.out.find("pass_success"), std::string::npos);
}

// Two robots of one template that get in each other's way (tests/data/contest): each finishes
// at rate 1 alone and 0.25 while the other works too. Identified from 400 GSPN-world episodes,
// the contest test rejects equal rates and each robot's two rates are recovered within four
// standard errors; the identified scenario writes the contests and analyses (mean time to both
// done within 10 % of the 3 s of the written model: about 400 events of each kind).
TEST(TeamIdentify, RatesThatDependOnAnotherRobotsActionAreRecovered) {
  const testing::DdsDomains dds;
  const fs::path out = testing::fresh_directory("team_identify_contest");
  const std::string scenario = kSource + "/tests/data/contest/template.yaml";
  const auto run = testing::run_process(
      {TASKNET_BINARY, "launch", scenario, "--world", "gspn", "--episodes", "400", "--seed", "5",
       "--domain", dds.text(), "--out", (out / "run").string(), "--no-progress", "--no-prediction"},
      300s);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // The contested copies the GSPN world fired are the net's: the traces replay.
  const auto check =
      testing::run_process({TASKNET_BINARY, "trace", "check", (out / "run").string()}, 60s);
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  const auto id =
      testing::run_process({TASKNET_BINARY, "identify", scenario, "--from", (out / "run").string(),
                            "--out", (out / "ident").string(), "--no-progress"},
                           120s);
  ASSERT_EQ(id.exit_code, 0) << id.err;
  EXPECT_NE(id.out.find("RxWork: rates differ while another robot runs it too"), std::string::npos)
      << id.out;
  const json ident = read_json(out / "ident" / "results.json")["identification"];
  // RxRest, the other template, changes nothing: nothing to compare.
  ASSERT_EQ(ident["contests"].size(), 2u);
  for (const json& t : ident["contests"])
    EXPECT_EQ(t["contested"].get<bool>(), t["model"] == "RxWork") << t.dump();
  std::size_t checked = 0;
  for (const json& a : ident["actions"]) {
    if (a["model"] != "RxWork") continue;
    const std::string contested = a["name"].get<std::string>() + ".contested";
    EXPECT_EQ(a["variables"].back(), contested);
    for (const json& e : a["events"]) {
      const std::vector<std::string> from = a["stays"][e["state"].get<std::size_t>()]["true"];
      const bool rival = std::find(from.begin(), from.end(), contested) != from.end();
      const double n = e["count"], expected = rival ? 0.25 : 1.0;
      EXPECT_NEAR(e["rate"].get<double>(), expected, 4 * expected / std::sqrt(n)) << e.dump();
      ++checked;
    }
  }
  EXPECT_EQ(checked, 4u);  // two robots, alone and contested
  std::ifstream models(out / "ident" / "identified-models.yaml");
  const std::string text((std::istreambuf_iterator<char>(models)), {});
  EXPECT_NE(text.find("contested: [R2Work]"), std::string::npos) << text;
  EXPECT_NE(text.find("alone: [R1Work]"), std::string::npos) << text;
  // The report shows the test per template.
  const auto report =
      testing::run_process({TASKNET_BINARY, "report", (out / "ident").string()}, 60s);
  ASSERT_EQ(report.exit_code, 0) << report.err;
  std::ifstream page(out / "ident" / "report.html");
  const std::string html((std::istreambuf_iterator<char>(page)), {});
  // Its rows, in the table of contests: the decision for each template.
  auto row = [&](const std::string& model) {
    const std::size_t table = html.find("id='contests'");
    const std::size_t at = html.find("<tr><td>" + model + "</td>", table);
    return table == std::string::npos || at == std::string::npos
               ? std::string()
               : html.substr(at, html.find("</tr>", at) - at);
  };
  EXPECT_NE(row("RxWork").find("<td>rates depend on the contest</td>"), std::string::npos)
      << row("RxWork");
  EXPECT_NE(row("RxRest").find("<td>nothing to compare</td>"), std::string::npos) << row("RxRest");
  const auto analyse =
      testing::run_process({TASKNET_BINARY, "analyse", (out / "ident" / "scenario.yaml").string(),
                            "--json", (out / "analysis.json").string()},
                           120s);
  ASSERT_EQ(analyse.exit_code, 0) << analyse.err;
  const json r = read_json(out / "analysis.json");
  EXPECT_NEAR(r["absorption"]["mean_time"].get<double>(), 3.0, 0.3) << analyse.out;
  fs::remove_all(out);
}

// The PASS identified on the field from runs at loss 0 and 0.5 with the scenario's delay only
// (exponential, mean 0.5 s), then fresh runs (seeds never used for identification), 300
// episodes each: at loss 0 and 0.3, and at a loss level and two delay laws the fit never saw,
// drawn at random (printed, replayable): an exponential delay of mean 0.7–1.5 s and a uniform one
// 2–2.5 s wide starting at 0.2–0.6 s. Every identified prediction of pass_success inside the
// measured 99 % Wilson interval, and the largest gap between the identified P(pass by t) and the
// measured share (Kolmogorov–Smirnov, on the report's grid) at most 0.10. (A fixed delay is left
// out: its timing is still off by more, docs/identification.md §3.)
TEST(TeamIdentify, ThePassIdentifiedOnTheFieldPredictsFreshRuns) {
  const testing::DdsDomains dds;
  const fs::path out = testing::fresh_directory("team_identify_field");
  const std::string pass = kSource + "/configs/thesis/pass.yaml";
  const auto id = testing::run_process(
      {TASKNET_BINARY, "identify", pass, "--collect-set", "comm.loss=0", "--collect-set",
       "comm.loss=0.5", "--episodes", "300", "--seed", "101", "--max-time", "30", "--domain",
       dds.text(), "--out", (out / "ident").string(), "--no-progress"},
      1200s);
  ASSERT_EQ(id.exit_code, 0) << id.err;
  // Conditions the fit never saw, drawn anew each run but replayable: the seed is printed, and
  // TASKNET_TEST_SEED=S draws the same again. The loss is never one of the fixed levels.
  const char* given = std::getenv("TASKNET_TEST_SEED");
  const std::uint64_t seed = given ? std::strtoull(given, nullptr, 10) : std::random_device{}();
  std::mt19937_64 draw(seed);
  auto uniform = [&](double a, double b, double step) {
    return std::round(std::uniform_real_distribution<double>(a, b)(draw) / step) * step;
  };
  double level = 0;
  for (const std::set<double> fixed = {0, 0.3, 0.5}; fixed.count(level);)
    level = uniform(0.05, 0.6, 0.01);
  const double mean = uniform(0.7, 1.5, 0.1), start = uniform(0.2, 0.6, 0.1);
  const double width = uniform(2.0, 2.5, 0.1);
  std::ostringstream exponential, flat;
  exponential << "exponential:" << mean;
  flat << "uniform:" << start << ":" << start + width;
  std::cout << "the randomly chosen conditions: loss " << level << ", delays " << exponential.str()
            << " and " << flat.str() << " (TASKNET_TEST_SEED=" << seed << ")" << std::endl;
  RecordProperty("random_conditions",
                 std::to_string(level) + " " + exponential.str() + " " + flat.str());
  auto experiment = [&](const std::string& name, const std::string& sweep) {
    std::ofstream(out / (name + ".yaml"))
        << "format: tasknet-experiment/1\nscenario: " << pass
        << "\nworld: ode\nepisodes: 300\nseed: 201\ndomain: " << dds.text() << "\n"
        << "until: pass_success\nmax_time: 30\nidentified: "
        << (out / "ident" / "scenario.yaml").string() << "\nsweep:\n"
        << sweep;
    const auto run =
        testing::run_process({TASKNET_BINARY, "experiment", (out / (name + ".yaml")).string(),
                              "--out", (out / name).string(), "--no-progress"},
                             2400s);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    return read_json(out / name / "results.json");
  };
  std::vector<json> points;
  for (const json& r : {experiment("losses", "  loss: [0, 0.3]\n"),
                        experiment("unseen", "  loss: [" + std::to_string(level) + "]\n  delay: [" +
                                                 exponential.str() + ", " + flat.str() + "]\n")})
    for (const json& p : r["points"]) points.push_back(p);
  ASSERT_EQ(points.size(), 4u);
  for (const json& p : points) {
    const json& m = p["measures"]["pass_success"];
    ASSERT_EQ(m["n"], 300) << p["label"];
    const auto [lo, hi] = runtime::wilson_interval(m["count"], m["n"], kZ99);
    const double predicted = m["identified_prediction"];
    EXPECT_GE(predicted, lo) << p["label"] << ": " << m.dump();
    EXPECT_LE(predicted, hi) << p["label"] << ": " << m.dump();
    EXPECT_LE(p["curve"]["ks"]["identified"].get<double>(), 0.10) << p["label"];
    std::cout << p["label"] << ": identified " << predicted << ", measured " << m["proportion"]
              << " [" << lo << ", " << hi << "], KS identified " << p["curve"]["ks"]["identified"]
              << ", hand-written " << p["curve"]["ks"]["handwritten"] << std::endl;
  }
}

}  // namespace
}  // namespace tasknet
