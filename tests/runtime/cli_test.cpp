// The `tasknet` command as a user runs it: a real process, its output, its exit status.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "support/dds_domain.hpp"
#include "support/process.hpp"

namespace tasknet {
namespace {

using testing::run_process;

const std::string kData = std::string(TASKNET_SOURCE_DIR) + "/tests/data";

testing::ProcessResult tasknet(std::vector<std::string> args,
                               std::chrono::milliseconds timeout = std::chrono::seconds(120),
                               std::chrono::milliseconds interrupt = std::chrono::milliseconds(0)) {
  args.insert(args.begin(), TASKNET_BINARY);
  return run_process(args, timeout, interrupt);
}

std::string temp_path(const std::string& name) {
  static const auto dir = testing::fresh_directory("cli");
  return (dir / name).string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A scenario is counted as the GSPN the analyser solves (3,511 markings for the coordinated
// soccer, as `expand --states` says); --pt gives the untimed P/T count.
TEST(Statespace, AScenarioCountsItsGspnByDefault) {
  const std::string soccer =
      std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml";
  const auto gspn = tasknet({"statespace", soccer, "--quiet"});
  ASSERT_EQ(gspn.exit_code, 0) << gspn.err;
  EXPECT_EQ(gspn.out.substr(0, gspn.out.find('\n')), "STATE_SPACE STATES 3511 TECHNIQUES EXPLICIT");
  const auto pt = tasknet({"statespace", soccer, "--pt", "--quiet"});
  ASSERT_EQ(pt.exit_code, 0) << pt.err;
  EXPECT_EQ(pt.out.substr(0, pt.out.find('\n')), "STATE_SPACE STATES 1085188 TECHNIQUES EXPLICIT");
}

class StatespaceOracle : public ::testing::TestWithParam<std::string> {};

TEST_P(StatespaceOracle, PrintsTheContestLinesExactly) {
  const std::string dir = kData + "/mcc/" + GetParam();
  const auto r = tasknet({"statespace", dir + "/model.pnml", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream expected(slurp(dir + "/StateSpace.out")), actual(r.out);
  std::vector<std::string> want, got;
  const std::regex strip(R"( TECHNIQUES.*$)");
  for (std::string line; std::getline(expected, line);)
    if (line.rfind("STATE_SPACE", 0) == 0) want.push_back(std::regex_replace(line, strip, ""));
  for (std::string line; std::getline(actual, line);)
    got.push_back(std::regex_replace(line, strip, ""));
  EXPECT_EQ(got, want);
}

std::vector<std::string> models() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(kData + "/mcc"))
    if (e.is_directory()) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

INSTANTIATE_TEST_SUITE_P(Mcc, StatespaceOracle, ::testing::ValuesIn(models()),
                         [](const auto& info) {
                           std::string n = info.param;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

const char* kAbsorbing = R"(
places: {S: 1, X: 0, Y: 0}
transitions:
  toX: {rate: 1, in: [S], out: [X]}
  toY: {rate: 3, in: [S], out: [Y]}
)";

TEST(Analyse, JsonHasTheDocumentedShape) {
  const std::string net = temp_path("absorbing.yaml");
  std::ofstream(net) << kAbsorbing;
  const std::string json = temp_path("absorbing.json");
  const auto r = tasknet({"analyse", net, "--measure", "x=X", "--measure", "n=E[#Y]", "--steady",
                          "--times", "0:1:0.5", "--json", json, "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["format"], "tasknet-analysis/1");
  EXPECT_EQ(j["states"]["tangible"], 3);
  EXPECT_EQ(j["states"]["vanishing"], 0);
  EXPECT_NEAR(j["measures"]["x"]["steady"].get<double>(), 0.25, 1e-12);
  EXPECT_NEAR(j["measures"]["n"]["steady"].get<double>(), 0.75, 1e-12);
  const auto& curve = j["measures"]["x"]["transient"];
  ASSERT_EQ(curve.size(), 3u);
  EXPECT_EQ(curve[1]["t"], 0.5);
  EXPECT_NEAR(curve[1]["value"].get<double>(), 0.25 * (1 - std::exp(-4 * 0.5)), 1e-10);
  EXPECT_NEAR(j["absorption"]["mean_time"].get<double>(), 0.25, 1e-12);
  EXPECT_EQ(j["absorption"]["classes"].size(), 2u);
  EXPECT_EQ(j["qualitative"]["deadlocks"], 2);
  EXPECT_TRUE(j["qualitative"]["safe"]);
  EXPECT_NEAR(j["solver"]["probability_sum"].get<double>(), 1.0, 1e-12);
  EXPECT_NE(r.out.find("deadlocks    2; closest [X] after toX"), std::string::npos) << r.out;
}

TEST(Analyse, BadInputExitsOneWithTheDiagnostic) {
  const auto r = tasknet({"analyse", kData + "/bad/zero_rate.yaml"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, kData +
                       "/bad/zero_rate.yaml:4: error: transition 't' has rate 0; a rate must be a "
                       "finite number > 0\n");
  EXPECT_EQ(r.out, "");
}

TEST(Analyse, BadMeasureExitsOne) {
  const std::string net = temp_path("m.yaml");
  std::ofstream(net) << kAbsorbing;
  const auto r = tasknet({"analyse", net, "-m", "x=#Z > 0"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "--measure: error: in expression '#Z > 0' at column 2: unknown place 'Z'\n");
}

// Every option error names the option first, as every other diagnostic names its file:
// "--tolerance: error: must be > 0" (seven of them used to read "error: --tolerance must ...").
TEST(Analyse, OptionErrorsNameTheOptionFirst) {
  const std::string net = temp_path("options.yaml");
  std::ofstream(net) << kAbsorbing;
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"analyse", net, "--tolerance", "0"}, "--tolerance: error: must be > 0\n"},
      {{"analyse", net, "--epsilon", "2"}, "--epsilon: error: must be in (0, 1)\n"},
      {{"analyse", net, "--method", "lu"},
       "--method: error: 'lu'; expected auto, direct, gauss-seidel or jacobi\n"},
      {{"analyse", net, "--relaxation", "3"},
       "--relaxation: error: must be auto or a number in (0, 2), not '3'\n"},
      {{"statespace", net, "--default-rate", "0"}, "--default-rate: error: must be > 0\n"},
      {{"export", net, "--to", "svg"},
       "--to: error: 'svg'; expected pnml, pipe, yaml, dot, rg-dot or prism\n"},
      {{"export", net, "--to", "prism"},
       "--to: error: prism needs -o BASE (writes BASE.sta, BASE.tra, BASE.lab)\n"}};
  for (const auto& [args, message] : cases) {
    const auto r = tasknet(args);
    EXPECT_EQ(r.exit_code, 1) << args[2];
    EXPECT_EQ(r.err, message);
  }
}

TEST(Analyse, UnboundedNetIsReportedWithItsWitness) {
  const std::string net = temp_path("unbounded.yaml");
  std::ofstream(net)
      << "places: {a: 1, heap: 0}\ntransitions:\n  grow: {rate: 1, in: [a], out: [a, heap]}\n";
  const auto r = tasknet({"analyse", net, "--quiet"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.out.find("the net is unbounded: place 'heap' grows without limit"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("repeat: grow"), std::string::npos);
  EXPECT_NE(r.out.find("heap=ω"), std::string::npos);
}

// A state space past --max-memory stops with the figures and exit 3, instead of filling the
// machine; the automatic engine simulates instead and says why.
TEST(Analyse, AStateSpacePastItsMemoryLimitStopsWithItsFigures) {
  // A token walks 2,000 places and marks each it leaves: a marking of step k has k + 1 marked
  // places among 3,999, so the markings are bit-packed (63 words each).
  const std::string net = temp_path("chain.yaml");
  {
    std::ofstream out(net);
    out << "places: {p0: 1";
    for (int i = 1; i < 2000; ++i) out << ", p" << i << ": 0, seen" << i - 1 << ": 0";
    out << "}\ntransitions:\n";
    for (int i = 0; i + 1 < 2000; ++i)
      out << "  t" << i << ": {rate: 1, in: [p" << i << "], out: [p" << i + 1 << ", seen" << i
          << "]}\n";
  }
  const auto stopped = tasknet({"analyse", net, "--quiet", "--max-memory", "256K"});
  EXPECT_EQ(stopped.exit_code, 3) << stopped.err;
  EXPECT_TRUE(std::regex_match(
      stopped.err,
      std::regex(
          "tasknet: error: the state space passed its memory limit of 256.0 KiB after "
          "[0-9]+ markings \\([0-9.]+ (B|KiB) per marking with its index and edges\\); raise "
          "--max-memory\n")))
      << stopped.err;
  EXPECT_EQ(stopped.out, "");
  const auto automatic =
      tasknet({"analyse", net, "--quiet", "--max-memory", "256K", "--engine", "auto"});
  EXPECT_EQ(automatic.exit_code, 3) << automatic.err;  // it has no measure to simulate
  EXPECT_NE(automatic.out.find("auto: the exact analysis passed its memory limit of 256.0 KiB at "),
            std::string::npos)
      << automatic.out;
  // Nothing to estimate is said, not printed as an empty estimate with exit 0.
  EXPECT_NE(automatic.out.find("simulation   nothing to estimate: the net has no measures and no "
                               "queries (ask one with -Q)\n"),
            std::string::npos)
      << automatic.out;
  const auto whole = tasknet({"analyse", net, "--quiet", "--max-memory", "64M"});
  EXPECT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_NE(whole.out.find("markings     2000 ("), std::string::npos) << whole.out;
  // Where nothing is explored a bound would be ignored: refused, naming what does explore.
  const std::string pass = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml";
  const auto expand = tasknet({"expand", pass, "--max-memory", "1G"});
  EXPECT_EQ(expand.exit_code, 1);
  EXPECT_EQ(expand.err,
            "--max-memory: error: has no effect: expand explores nothing without --states\n");
  const auto exported = tasknet({"export", net, "--to", "pnml", "--max-states", "10"});
  EXPECT_EQ(exported.exit_code, 1);
  EXPECT_EQ(exported.err,
            "--max-states: error: has no effect: export --to pnml explores no state space (rg-dot "
            "and prism do)\n");
  EXPECT_EQ(exported.out, "");
  EXPECT_EQ(tasknet({"expand", pass, "--states", "--max-memory", "1G"}).exit_code, 0);
}

// statespace and analyse say the same bytes per marking: the graph with its index and edges, the
// figure the memory limit is checked against.
TEST(Cli, StatespaceAndAnalyseSayTheSameBytesPerMarking) {
  const std::string net = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/score_goal.yaml";
  const auto statespace = tasknet({"statespace", net});
  const auto analyse = tasknet({"analyse", net, "--steady"});
  ASSERT_EQ(statespace.exit_code, 0) << statespace.err;
  ASSERT_EQ(analyse.exit_code, 0) << analyse.err;
  std::smatch a, b;
  ASSERT_TRUE(std::regex_search(statespace.err, a,
                                std::regex("([0-9.]+) B/marking with its index and edges\\)")))
      << statespace.err;
  ASSERT_TRUE(std::regex_search(analyse.out, b,
                                std::regex(", ([0-9.]+) B/marking with its index and edges\\n")))
      << analyse.out;
  EXPECT_EQ(a[1], b[1]);
}

// tasknet optimise gives the weights of Score_Goal's switch whose value `tasknet analyse --set`
// gives at those weights, to the digits both print.
TEST(Cli, OptimiseGivesTheValueTheAnalysisGivesAtItsWeights) {
  const std::string scenario = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/score_goal.yaml";
  const auto o = tasknet({"optimise", scenario, "--switch", "Score_Goal.t3,Score_Goal.t4",
                          "--minimise", "T=? [F goal]", "--grid", "4", "-q"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  std::smatch best;
  ASSERT_TRUE(std::regex_search(
      o.out, best,
      std::regex("\\nbest         share ([0-9.]+) \\(weights Score_Goal.t3=([0-9.]+), "
                 "Score_Goal.t4=([0-9.]+)\\): ([0-9.]+)\\n")))
      << o.out;
  const auto a = tasknet({"analyse", scenario, "--set", "weights.Score_Goal.t3=" + best[2].str(),
                          "--set", "weights.Score_Goal.t4=" + best[3].str(), "-Q", "T=? [F goal]"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.out.find("query        T=? [F goal] = " + best[4].str()), std::string::npos) << a.out;
  const auto none = tasknet({"optimise", scenario, "--switch", "Score_Goal.t3,Score_Goal.t4"});
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_EQ(none.err, "--maximise: error: give one objective: --maximise Q or --minimise Q\n");
}

// The plan's decisions: the best policy written as a scenario, which `tasknet analyse` values at
// the optimum the decision process gave.
TEST(Cli, OptimiseWritesThePlanOfTheBestPolicy) {
  const std::string scenario =
      std::string(TASKNET_SOURCE_DIR) + "/configs/examples/team_attack.yaml";
  const std::filesystem::path dir = testing::fresh_directory("optimise_write");
  const std::string written = (dir / "best.yaml").string();
  const auto o = tasknet({"optimise", scenario, "--maximise", "goal", "--write", written, "-q"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  std::smatch best;
  ASSERT_TRUE(std::regex_search(o.out, best, std::regex("\\nbest         ([0-9.]+)\\n"))) << o.out;
  EXPECT_NE(o.out.find("best policy  the same alternative in every marking where the decision is "
                       "open: a plan the robots run as written\n"),
            std::string::npos)
      << o.out;
  const auto a = tasknet({"analyse", written, "-Q", "P=? [F goal]"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.out.find("query        P=? [F goal] = " + best[1].str().substr(0, 10)),
            std::string::npos)
      << a.out;
  // --write keeps nothing of --set, so the two are not given together; a time bound is no
  // objective of the decision process.
  const auto with_set = tasknet({"optimise", scenario, "--maximise", "goal", "--write", written,
                                 "--set", "policy=kick", "-q"});
  EXPECT_EQ(with_set.exit_code, 1);
  EXPECT_EQ(with_set.err,
            "--write: error: writes the scenario as its file has it, so the --set overrides "
            "would be lost; put them in a copy of the scenario and optimise that\n");
  const auto bounded = tasknet({"optimise", scenario, "--maximise", "P=? [F<=5 goal]", "-q"});
  EXPECT_EQ(bounded.exit_code, 1);
  EXPECT_EQ(bounded.err.rfind("--maximise: error: 'P=? [F<=5 goal]': an MDP here answers ", 0), 0u)
      << bounded.err;
}

TEST(Cli, UsageErrorsExitTwoAndHelpWorks) {
  EXPECT_EQ(tasknet({}).exit_code, 2);
  EXPECT_EQ(tasknet({"frobnicate"}).exit_code, 2);
  EXPECT_EQ(tasknet({"analyse"}).exit_code, 2);
  for (const char* sub : {"statespace", "analyse", "export"}) {
    const auto r = tasknet({sub, "--help"});
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub;
  }
  const auto top = tasknet({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("statespace"), std::string::npos);
}

// A file that does not exist is bad usage (exit 2) for every command that reads one, said the same
// way, with nothing on stdout.
TEST(Cli, AMissingFileExitsTwoInEveryCommand) {
  const std::string missing = "/nonexistent/plan.yaml";
  const std::vector<std::vector<std::string>> commands = {
      {"analyse", missing},
      {"statespace", missing},
      {"expand", missing},
      {"export", missing, "--to", "prism", "-o", temp_path("never")},
      {"launch", missing, "--out", temp_path("never-run")},
      {"identify", missing, "--out", temp_path("never-identified")},
      {"experiment", missing},
      {"trace", "check", missing},
      {"report", "/nonexistent/run"}};
  for (const auto& c : commands) {
    const auto r = tasknet(c);
    EXPECT_EQ(r.exit_code, 2) << c[0] << ": " << r.err;
    EXPECT_NE(r.err.find("does not exist: /nonexistent/"), std::string::npos)
        << c[0] << ": " << r.err;
    EXPECT_EQ(r.out, "") << c[0];
  }
  for (const std::vector<std::string>& program :
       {std::vector<std::string>{TASKNET_ROBOT, "--scenario", missing, "--robot", "R1"},
        std::vector<std::string>{TASKNET_SIM, "--scenario", missing}}) {
    const auto r = run_process(program, std::chrono::seconds(30));
    EXPECT_EQ(r.exit_code, 2) << program[0] << ": " << r.err;
    EXPECT_NE(r.err.find("File does not exist: " + missing), std::string::npos) << r.err;
  }
  // Without their required options the programs exit 2 as well (CLI11's own codes were 105, 106).
  for (const char* program : {TASKNET_ROBOT, TASKNET_SIM}) {
    const auto r = run_process({program}, std::chrono::seconds(30));
    EXPECT_EQ(r.exit_code, 2) << program << ": " << r.err;
    EXPECT_NE(r.err.find("--scenario is required"), std::string::npos) << r.err;
  }
}

// `tasknet lint` prints its findings on stdout with a count; --strict makes any of them exit 1;
// a net file is no scenario.
// A steady state whose solve stopped before converging is no result: every value says so, and
// the exit status is 3 (incomplete).
TEST(Cli, AnUnconvergedSteadyStateIsMarkedOnEveryValue) {
  const auto r = tasknet(
      {"analyse", std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml",
       "--set", "robots=2", "--method", "gauss-seidel", "--max-iterations", "1", "--quiet"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  std::size_t values = 0, marked = 0;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("  steady state  ", 0) != 0) continue;
    ++values;
    marked += std::regex_search(
        line, std::regex(R"(  NOT CONVERGED \(residual [0-9.]+; see 'solver'\)$)"));
  }
  EXPECT_EQ(values, 5u) << r.out;
  EXPECT_EQ(marked, values) << r.out;
  // The JSON result flags the same values.
  const std::filesystem::path json_file = temp_path("unconverged.json");
  const auto j = tasknet(
      {"analyse", std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml",
       "--set", "robots=2", "--method", "gauss-seidel", "--max-iterations", "1", "--quiet",
       "--json", json_file.string()});
  EXPECT_EQ(j.exit_code, 3) << j.err;
  const nlohmann::json result = nlohmann::json::parse(std::ifstream(json_file));
  std::filesystem::remove(json_file);
  ASSERT_EQ(result["measures"].size(), 5u);
  for (const auto& [name, m] : result["measures"].items()) {
    EXPECT_EQ(m.value("steady_converged", true), false) << name;
    EXPECT_TRUE(m["steady"].is_number()) << name;
  }
}

// The coordinated soccer's three robots are one template: the analysis explores one marking per
// orbit of their permutations and gives the values of the whole chain (to the solver's 1e-12
// residual; 1e-9 asked); --no-symmetry explores every marking. A measure that names one robot
// keeps that robot apart.
TEST(Analyse, InterchangeableRobotsAreReducedWithTheSameValues) {
  const std::string soccer =
      std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml";
  for (const std::string case_name : {"B", "C"}) {
    SCOPED_TRACE("case " + case_name);
    const std::string reduced_json = temp_path("soccer_reduced.json");
    const std::string full_json = temp_path("soccer_full.json");
    const std::vector<std::string> common = {
        "analyse", soccer, "--set", "case=" + case_name, "-m", "r1=#action.R1CatchBall > 0", "-q"};
    std::vector<std::string> reduced_args = common, full_args = common;
    reduced_args.insert(reduced_args.end(), {"--json", reduced_json});
    full_args.insert(full_args.end(), {"--json", full_json, "--no-symmetry"});
    // Without the measure naming R1: all three robots are interchanged.
    std::vector<std::string> s3_args(common.begin(), common.end() - 3);
    s3_args.push_back("-q");
    const auto s3 = tasknet(s3_args);
    ASSERT_EQ(s3.exit_code, 0) << s3.err;
    EXPECT_NE(s3.out.find("symmetry     S3 on {R1, R2, R3} (order 6): the states are orbits"),
              std::string::npos)
        << s3.out;
    const auto reduced = tasknet(reduced_args);
    ASSERT_EQ(reduced.exit_code, 0) << reduced.err;
    EXPECT_NE(reduced.out.find("symmetry     S2 on {R2, R3} (order 2)"), std::string::npos)
        << reduced.out;
    EXPECT_NE(reduced.out.find("             R1 and R2 are not interchanged: measure r1 tells "
                               "them apart\n"),
              std::string::npos)
        << reduced.out;
    const auto full = tasknet(full_args);
    ASSERT_EQ(full.exit_code, 0) << full.err;
    EXPECT_EQ(full.out.find("symmetry"), std::string::npos) << full.out;
    const auto r = nlohmann::json::parse(slurp(reduced_json));
    const auto f = nlohmann::json::parse(slurp(full_json));
    EXPECT_FALSE(f["states"].contains("symmetry"));
    EXPECT_EQ(r["states"]["symmetry"]["represented_markings"].get<double>(),
              f["states"]["total"].get<double>());
    EXPECT_EQ(r["states"]["symmetry"]["represented_tangible"].get<double>(),
              f["states"]["tangible"].get<double>());
    EXPECT_LT(r["states"]["tangible"].get<double>(), f["states"]["tangible"].get<double>());
    ASSERT_EQ(r["measures"].size(), 6u);
    for (const auto& [name, m] : f["measures"].items())
      EXPECT_NEAR(r["measures"][name]["steady"].get<double>(), m["steady"].get<double>(), 1e-9)
          << name;
    // And the three-robot group itself, against the same full chain.
    const std::string s3_json = temp_path("soccer_s3.json");
    s3_args.insert(s3_args.end(), {"--json", s3_json});
    ASSERT_EQ(tasknet(s3_args).exit_code, 0);
    const auto g = nlohmann::json::parse(slurp(s3_json));
    EXPECT_EQ(g["states"]["symmetry"]["represented_markings"].get<double>(),
              f["states"]["total"].get<double>());
    EXPECT_LT(g["states"]["total"].get<double>(), r["states"]["total"].get<double>());
    for (const auto& [name, m] : g["measures"].items())
      EXPECT_NEAR(m["steady"].get<double>(), f["measures"][name]["steady"].get<double>(), 1e-9)
          << name;
  }
}

// --one-order fires the robots' independent immediate transitions in one order: the three-robot
// soccer's tangible markings (orbits), measures, bounds and dead transitions are those of the
// whole chain explored with every interleaving and no symmetry; fewer vanishing markings.
TEST(Analyse, OneOrderOfIndependentImmediatesGivesTheWholeChainsValues) {
  const std::string soccer =
      std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml";
  const std::string one_json = temp_path("soccer_one_order.json");
  const std::string full_json = temp_path("soccer_every_order.json");
  const auto one = tasknet({"analyse", soccer, "--set", "case=B", "--one-order", "--json", one_json,
                            "-q", "--no-semiflows"});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_NE(one.out.find("markings     21369 (3335 tangible, 18034 vanishing in one order of "
                         "independent immediates)"),
            std::string::npos)
      << one.out;
  EXPECT_NE(one.out.find("symmetry     S3 on {R1, R2, R3} (order 6): the states are orbits, "
                         "standing for 121975 markings of that order (18243 tangible)"),
            std::string::npos)
      << one.out;
  const auto full = tasknet({"analyse", soccer, "--set", "case=B", "--no-symmetry", "--json",
                             full_json, "-q", "--no-semiflows"});
  ASSERT_EQ(full.exit_code, 0) << full.err;
  const auto o = nlohmann::json::parse(slurp(one_json));
  const auto f = nlohmann::json::parse(slurp(full_json));
  EXPECT_EQ(o["states"]["interleavings"], "one order");
  EXPECT_EQ(f["states"]["interleavings"], "all");
  EXPECT_EQ(o["states"]["symmetry"]["represented_tangible"].get<double>(),
            f["states"]["tangible"].get<double>());
  EXPECT_LT(o["states"]["symmetry"]["represented_markings"].get<double>(),
            f["states"]["total"].get<double>());
  for (const char* key :
       {"bounds", "max_bound", "deadlocks", "dead_transitions", "non_live_transitions", "live"})
    EXPECT_EQ(o["qualitative"][key], f["qualitative"][key]) << key;
  ASSERT_EQ(f["measures"].size(), 5u);
  for (const auto& [name, m] : f["measures"].items())
    EXPECT_NEAR(o["measures"][name]["steady"].get<double>(), m["steady"].get<double>(), 1e-9)
        << name;
}

// SOR at ω = 1.2 loses all the iterate's mass on FMS-PT-00002: no value at all, said as such on
// the console and as null in the JSON result.
TEST(Cli, ASolveThatLeftNoValueGivesNone) {
  const std::filesystem::path json_file = temp_path("no_value.json");
  const auto r = tasknet({"analyse", kData + "/mcc/FMS-PT-00002/model.pnml", "--method",
                          "gauss-seidel", "--relaxation", "1.2", "-m", "p=#P1 > 0",
                          "--no-semiflows", "--quiet", "--json", json_file.string()});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.out.find("  steady state  none: the solver failed (see 'solver')\n"),
            std::string::npos)
      << r.out;
  const nlohmann::json result = nlohmann::json::parse(std::ifstream(json_file));
  std::filesystem::remove(json_file);
  EXPECT_TRUE(result["measures"]["p"]["steady"].is_null()) << result["measures"].dump();
  EXPECT_EQ(result["solver"]["solves"].back().value("has_value", true), false);
}

TEST(Cli, LintCountsItsWarningsAndStrictFailsOnThem) {
  const std::string mistakes = kData + "/lint/mistakes.yaml";
  const auto r = tasknet({"lint", mistakes});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("lint: 6 warnings in " + mistakes + "\n"), std::string::npos) << r.out;
  EXPECT_EQ(tasknet({"lint", mistakes, "--strict"}).exit_code, 1);
  const std::string pass = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml";
  const auto clean = tasknet({"lint", pass, "--strict"});
  EXPECT_EQ(clean.exit_code, 0);
  EXPECT_EQ(clean.out, "lint: 0 warnings in " + pass + "\n");
  const auto net = tasknet({"lint", kData + "/bad/zero_rate.yaml"});
  EXPECT_EQ(net.exit_code, 1);
  // A field file without the ODE world would be ignored: refused before anything runs.
  const std::filesystem::path dir = temp_path("field_gspn");
  const auto field =
      tasknet({"launch", pass, "--field",
               std::string(TASKNET_SOURCE_DIR) + "/configs/field/msl_omnidirectional.yaml", "--out",
               dir.string()});
  EXPECT_EQ(field.exit_code, 1);
  EXPECT_EQ(field.err,
            "--field: error: a field file is for the ODE world; add --world ode (the gspn world "
            "has no field)\n");
  EXPECT_FALSE(std::filesystem::exists(dir));
  // Identification fits hand_over runs only: a rendezvous is refused before anything is written.
  const auto rendezvous =
      tasknet({"identify", pass, "--set", "comm.semantics=rendezvous", "--out", dir.string()});
  EXPECT_EQ(rendezvous.exit_code, 1);
  EXPECT_EQ(rendezvous.err, pass +
                                ":19: error: communication semantics rendezvous: tasknet identify "
                                "records and fits hand_over runs only (--set "
                                "comm.semantics=hand_over)\n");
  EXPECT_FALSE(std::filesystem::exists(dir));
  // Also a run recorded with a rendezvous, and its later tries cannot follow a fixed law.
  const std::filesystem::path run = temp_path("rendezvous_run");
  std::filesystem::create_directories(run);
  std::ofstream(run / "config.json")
      << R"({"name": "pass", "sets": ["comm.semantics=rendezvous"]})";
  const auto from = tasknet({"identify", pass, "--from", run.string(), "--out", dir.string()});
  EXPECT_EQ(from.exit_code, 1);
  EXPECT_EQ(from.err, (run / "config.json").string() +
                          ":1: error: this run's robots ran comm.semantics rendezvous: tasknet "
                          "identify fits hand_over runs only\n");
  EXPECT_FALSE(std::filesystem::exists(dir));
  const auto fixed = tasknet({"launch", pass, "--set", "comm.semantics=rendezvous", "--delay",
                              "fixed:0.2", "--out", dir.string()});
  EXPECT_EQ(fixed.exit_code, 1);
  EXPECT_EQ(fixed.err,
            "--delay: error: a fixed delay with comm.semantics rendezvous: the robots' later tries "
            "would follow that law and the model's its exponential last stage; give an "
            "exponential delay\n");
  EXPECT_FALSE(std::filesystem::exists(dir));
  const auto world = tasknet({"lint", pass, "--world", "moon"});
  EXPECT_EQ(world.exit_code, 2);  // a usage error, as in launch and tasknet-sim
  EXPECT_EQ(
      world.err,
      "--world: error: 'moon'; expected gspn or ode\nRun with --help for more information.\n");
  // analyse prints the static findings on stderr before its results.
  const auto analysed = tasknet({"analyse", mistakes, "--quiet"});
  EXPECT_NE(analysed.err.find("warning: measure 'both_stand_by' names R1, R2 but not R3"),
            std::string::npos)
      << analysed.err;
}

// --version works in every program, without the options a run needs.
TEST(Cli, EveryProgramSaysItsVersion) {
  for (const auto& [program, name] :
       std::vector<std::pair<std::string, std::string>>{{TASKNET_BINARY, "tasknet"},
                                                        {TASKNET_ROBOT, "tasknet-robot"},
                                                        {TASKNET_SIM, "tasknet-sim"}}) {
    const auto r = testing::run_process({program, "--version"});
    EXPECT_EQ(r.exit_code, 0) << program << r.err;
    EXPECT_EQ(r.out, name + " " + TASKNET_VERSION_TEXT + "\n") << program;
  }
}

// A robot runs the executor and talks DDS: its program links none of the operator's side (the
// monitor's Graphviz and HTTP server) and no physics; `tasknet` checks field files without ODE.
// `tasknet` has the monitor's libraries and tasknet-sim has ODE, which shows that the check sees
// them where they are.
TEST(Cli, TheRobotProgramLinksNoneOfTheOperatorsLibraries) {
  const std::vector<std::string> monitor = {"libgvc.so", "libcgraph.so", "libcpp-httplib.so"};
  const auto libraries = [](const std::string& program) {
    const auto r = run_process({"ldd", program});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out;
  };
  const std::string robot = libraries(TASKNET_ROBOT), tasknet = libraries(TASKNET_BINARY),
                    sim = libraries(TASKNET_SIM);
  EXPECT_NE(robot.find("libfastrtps.so"), std::string::npos) << robot;
  for (const std::string& library : monitor) {
    EXPECT_EQ(robot.find(library), std::string::npos) << library << " in\n" << robot;
    EXPECT_NE(tasknet.find(library), std::string::npos) << library << " not in\n" << tasknet;
  }
  EXPECT_EQ(robot.find("libode.so"), std::string::npos) << robot;
  EXPECT_EQ(tasknet.find("libode.so"), std::string::npos) << tasknet;
  EXPECT_NE(sim.find("libode.so"), std::string::npos) << sim;
}

// Numbers out of their range are refused as bad usage naming the option, not taken: a domain or
// port of -1, a negative payload, NaN seconds, no episodes, markings below 0.
// --largest-class: the class of A and B (its exit to D cut) has the steady state 3/5, 2/5; the
// statistical engine, which has no classes, refuses it.
TEST(Cli, LargestClassGivesTheSteadyStateWithItsExitsCut) {
  const std::string net = temp_path("leak.yaml");
  std::ofstream(net) << "places: {A: 1, B: 0, D: 0}\n"
                        "transitions:\n"
                        "  ab: {rate: 2, in: [A], out: [B]}\n"
                        "  ba: {rate: 3, in: [B], out: [A]}\n"
                        "  bd: {rate: 0.5, in: [B], out: [D]}\n";
  const std::string json = temp_path("leak.json");
  const auto r = tasknet({"analyse", net, "-m", "a=A", "--largest-class", "--json", json});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("steady class the largest communicating class alone, its exits cut: 2 of 3 "
                       "tangible states (66.7 %), transient, one of 2 classes; e.g. [A]\n"),
            std::string::npos)
      << r.out;
  const nlohmann::json j = nlohmann::json::parse(slurp(json));
  EXPECT_NEAR(j["measures"]["a"]["steady"].get<double>(), 0.6, 1e-12);
  EXPECT_EQ(j["steady_class"]["states"], 2);
  EXPECT_FALSE(j.contains("absorption"));
  const auto whole = tasknet({"analyse", net, "-m", "a=A", "--json", json});
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(json))["measures"]["a"]["steady"].get<double>(), 0.0);
  // A throughput would count the firings the cut removes (bd's: 0.4 · 0.5 = 0.2, not 0).
  const auto throughput = tasknet({"analyse", net, "-m", "tbd=T(bd)", "--largest-class"});
  EXPECT_EQ(throughput.exit_code, 1);
  EXPECT_EQ(throughput.err,
            "--largest-class: error: measure 'tbd' is a throughput: --largest-class cuts the "
            "firings that leave the class, which it would count; analyse it without "
            "--largest-class\n");
  // Two classes of two states and nothing larger: no class to pick.
  const std::string tie = temp_path("tie.yaml");
  std::ofstream(tie) << "places: {S: 1, B1: 0, B2: 0, C1: 0, C2: 0}\n"
                        "transitions:\n"
                        "  sb: {rate: 1, in: [S], out: [B1]}\n"
                        "  sc: {rate: 1, in: [S], out: [C1]}\n"
                        "  b12: {rate: 1, in: [B1], out: [B2]}\n"
                        "  b21: {rate: 2, in: [B2], out: [B1]}\n"
                        "  c12: {rate: 5, in: [C1], out: [C2]}\n"
                        "  c21: {rate: 1, in: [C2], out: [C1]}\n";
  const auto tied = tasknet({"analyse", tie, "--largest-class"});
  EXPECT_EQ(tied.exit_code, 1);
  EXPECT_EQ(tied.err,
            "--largest-class: error: the chain has 2 communicating classes of 2 states, none "
            "larger: which one's steady state to give is not defined\n");
  const auto refused = tasknet({"analyse", net, "--largest-class", "--engine", "simulate"});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_EQ(refused.err,
            "--largest-class: error: cuts a class out of the exact chain: give --engine exact (the "
            "default)\n");
}

TEST(Cli, NumbersOutOfTheirRangeAreRefusedNamingTheOption) {
  const std::string pass = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml";
  const std::string out = temp_path("range_out");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{TASKNET_BINARY, "launch", pass, "--domain", "-1", "--out", out, "--dry-run"}, "--domain"},
      {{TASKNET_BINARY, "launch", pass, "--monitor", "-1", "--out", out, "--dry-run"}, "--monitor"},
      {{TASKNET_BINARY, "analyse", pass, "--max-states", "-1"}, "--max-states"},
      {{TASKNET_BINARY, "analyse", pass, "--max-memory", "12Q"}, "--max-memory"},
      {{TASKNET_BINARY, "analyse", pass, "--max-memory", "-1"}, "--max-memory"},  // was no limit
      {{TASKNET_BINARY, "statespace", pass, "--max-memory", "-5M"}, "--max-memory"},
      // A domain out of range was exit 1 in the robot and the world, exit 2 in tasknet.
      {{TASKNET_SIM, "--scenario", pass, "--domain", "-1"}, "--domain"},
      {{TASKNET_ROBOT, "--scenario", pass, "--robot", "R1", "--domain", "233"}, "--domain"},
      {{TASKNET_BINARY, "comm", "ping", "--domain", "1e3"}, "--domain"},
      {{TASKNET_BINARY, "comm", "ping", "--size", "-1"}, "--size"},
      {{TASKNET_BINARY, "monitor", out, "--wait", "nan"}, "--wait"},
      {{TASKNET_SIM, "--scenario", pass, "--episodes", "0"}, "--episodes"},
      // Timeouts a clock cannot hold (1e308 s overflowed the deadline), below zero or NaN.
      {{TASKNET_SIM, "--scenario", pass, "--start-timeout", "1e308"}, "--start-timeout"},
      {{TASKNET_SIM, "--scenario", pass, "--ack-timeout", "-1"}, "--ack-timeout"},
      {{TASKNET_ROBOT, "--scenario", pass, "--robot", "R1", "--flush-timeout", "nan"},
       "--flush-timeout"},
      {{TASKNET_BINARY, "launch", pass, "--robots", "0", "--out", out, "--dry-run"}, "--robots"},
      {{TASKNET_BINARY, "analyse", pass, "--robots", "65"}, "--robots"},
      {{TASKNET_SIM, "--scenario", pass, "--stall-time", "-1"}, "--stall-time"},
      {{TASKNET_SIM, "--scenario", pass, "--stall-time", "nan"}, "--stall-time"},
      // Counts below their range ran 20 s and ended with exit 3 and no word.
      {{TASKNET_BINARY, "comm", "stream", "--count", "-5"}, "--count"},
      {{TASKNET_BINARY, "comm", "stream", "--burst", "-1"}, "--burst"},
      {{TASKNET_BINARY, "comm", "collect", "--count", "0"}, "--count"}};
  for (const auto& [argv, option] : cases) {
    const auto r = testing::run_process(argv, std::chrono::seconds(20));
    EXPECT_EQ(r.exit_code, 2) << argv[1] << " " << option << ": " << r.err;
    EXPECT_EQ(r.err.rfind(option + ":", 0), 0u) << r.err;
    EXPECT_EQ(r.err.find("179769"), std::string::npos) << r.err;  // no DBL_MAX in the message
  }
  // A negative size is said as one, not as a size that overflows its unit.
  EXPECT_EQ(testing::run_process({TASKNET_BINARY, "statespace", pass, "--max-memory", "-5M"}).err,
            "--max-memory: a size is not negative: '-5M'\nRun with --help for more information.\n");
  const auto timeout = testing::run_process(
      {TASKNET_SIM, "--scenario", pass, "--start-timeout", "1e308"}, std::chrono::seconds(20));
  EXPECT_EQ(timeout.err,
            "--start-timeout: error: must be a number of seconds above 0 to 86400; not '1e308'\n"
            "Run with --help for more information.\n");
  EXPECT_FALSE(std::filesystem::exists(out));
}

// Every `tasknet comm` verb stopped by Ctrl-C exits 130, as every other program.
TEST(Cli, CommVerbsStoppedByASignalExit130) {
  const testing::DdsDomains dds;
  const std::vector<std::vector<std::string>> verbs = {
      {"comm", "listen", "--domain", dds.text()},
      {"comm", "pong", "--domain", dds.text()},
      {"comm", "heartbeat", "--domain", dds.text(), "--robot", "R1"},
      {"comm", "monitor", "--domain", dds.text(), "--expect", "R1"}};
  for (const auto& v : verbs) {
    const auto r = tasknet(v, std::chrono::seconds(30), std::chrono::milliseconds(1500));
    EXPECT_EQ(r.exit_code, 130) << v[1] << ": " << r.err;
  }
}

// A query prints one line and lands in the JSON; an infinite mean time is said as PRISM says it.
TEST(Analyse, QueriesPrintTheirValueAndGoIntoTheJson) {
  const std::string pass = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml";
  const std::string json = temp_path("queries.json");
  const auto r = tasknet({"analyse", pass, "--quiet", "-Q", "P=? [F<=5 #action.R2StandBy > 0]",
                          "-Q", "T=? [F #action.R2StandBy > 0]", "--json", json});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("query        P=? [F<=5 #action.R2StandBy > 0] = 0.4662875650  "
                       "(uniformisation, "),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("query        T=? [F #action.R2StandBy > 0] = Infinity  (mean time to "
                       "absorption)\n"),
            std::string::npos)
      << r.out;
  // pass.yaml's own queries come first, then those of -Q.
  EXPECT_NE(r.out.find("query        R{\"pass_success\"}=? [C<=20] = 8.7500000431  (cumulative "
                       "uniformisation, "),
            std::string::npos)
      << r.out;
  // The -Q that repeats the scenario's first query is answered once.
  const auto j = nlohmann::json::parse(slurp(json));
  ASSERT_EQ(j["queries"].size(), 3u);
  EXPECT_NEAR(j["queries"][0]["value"].get<double>(), 0.4662875650, 1e-10);
  EXPECT_EQ(j["queries"][1]["query"], "R{\"pass_success\"}=? [C<=20]");
  EXPECT_TRUE(j["queries"][2]["value"].is_null());
  EXPECT_TRUE(j["queries"][2]["infinite"].get<bool>());
  const auto bad = tasknet({"analyse", pass, "-Q", "P=? [W done]"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(bad.err,
            "--query: error: in query 'P=? [W done]': expected F psi, G phi, X psi or phi U psi "
            "(with a time bound <=t, >=t or [t1,t2]) inside P[ ]\n");
}

// A plan's intended ends are dead markings too: the deadlocks line tells them from the others
// (the PASS at loss 0.3: two where the pass is done, one where the team waits for a lost message).
TEST(Analyse, DeadlocksAreToldApartFromThePlansEnds) {
  const std::string pass = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml";
  const auto r = tasknet({"analyse", pass, "--quiet", "--set", "comm.loss=0.3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("deadlocks    3, 2 of them the plan's ends (episodes.end holds there), 1 "
                       "not; closest "),
            std::string::npos)
      << r.out;
}

// A property file: one property a line, comments skipped, each printed with its value (and its
// verdict for a comparison) after the scenario's own; the JSON has the verdicts. The values are
// those PRISM gives on the exported model (tests/data/prism/score_goal.prism) where it has them.
TEST(Analyse, PropertyFilesGiveEveryPropertyWithItsVerdict) {
  const std::string root = TASKNET_SOURCE_DIR;
  const std::string scenario = root + "/configs/examples/score_goal_properties.yaml";
  const std::string json = temp_path("props.json");
  const auto r = tasknet({"analyse", scenario, "--quiet", "--steady", "-P",
                          root + "/configs/examples/score_goal.props", "--json", json});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* line :
       {"query        R{\"cost\"}=? [F \"scored\"] = 5.6904933629  (expected reward until "
        "absorption)\n",
        "query        P=? [F \"goal\"] = 0.8511410",
        "query        P>=0.9 [G<=10 !\"own_goal\"] = false, 0.8955608574  (1 − uniformisation",
        "query        T=? [F \"scored\"] = 8.46296630",
        "query        R{\"effort\"}=? [F \"scored\"] = 5.8928539",
        "query        R{\"cost\"}<6 [F \"scored\"] = true, 5.6904933629",
        "query        filter(max, P=? [F<=10 \"goal\"], \"holding\") = 0.8145796506  (filter "
        "over 5 states)\n"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  const auto j = nlohmann::json::parse(slurp(json));
  ASSERT_EQ(j["queries"].size(), 13u);  // 3 of the scenario, 10 of the file
  EXPECT_EQ(j["queries"][5]["query"], "P>=0.9 [G<=10 !\"own_goal\"]");
  EXPECT_FALSE(j["queries"][5]["holds"].get<bool>());
  EXPECT_TRUE(j["queries"][11]["holds"].get<bool>());
  EXPECT_FALSE(j["queries"][3].contains("holds"));

  // The scenario's own query given again with -Q is answered once.
  const auto again = tasknet({"analyse", scenario, "--quiet", "-Q", "P=? [F<=30 \"goal\"]"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const std::string line = "query        P=? [F<=30 \"goal\"] = ";
  EXPECT_NE(again.out.find(line), std::string::npos) << again.out;
  EXPECT_EQ(again.out.find(line, again.out.find(line) + 1), std::string::npos) << again.out;

  const std::string bad = temp_path("bad.props");
  std::ofstream(bad) << "// a comment\n\nP=? [F \"goal\"]  // fine\nP=? [F \"nothere\"]\n";
  const auto b = tasknet({"analyse", scenario, "--quiet", "-P", bad});
  EXPECT_EQ(b.exit_code, 1);
  EXPECT_EQ(b.err, bad +
                       ":4: error: in query 'P=? [F \"nothere\"]': no label or measure named "
                       "\"nothere\" (expected one of scored, holding, goal, own_goal)\n");
  const std::string empty = temp_path("empty.props");
  std::ofstream(empty) << "# nothing but comments\n";
  const auto e = tasknet({"analyse", scenario, "--quiet", "-P", empty});
  EXPECT_EQ(e.exit_code, 1);
  EXPECT_EQ(e.err, empty + ":1: error: the property file holds no property\n");
}

// A comparison answered by simulation has a verdict only when its whole interval is on one side
// of the bound: P(F<=10 goal) = 0.6032 (exact), so with 20,000 paths (half-width about 0.009)
// the bound 0.5 holds, 0.9 fails and 0.6 is inside the interval.
TEST(Analyse, SimulatedComparisonsAreDecidedOnlyByTheirWholeInterval) {
  const std::string scenario =
      std::string(TASKNET_SOURCE_DIR) + "/configs/examples/score_goal_properties.yaml";
  const std::string json = temp_path("simulated_verdicts.json");
  const auto r = tasknet({"analyse", scenario, "--quiet", "--engine", "simulate", "--paths",
                          "20000", "-Q", "P>=0.5 [F<=10 \"goal\"]", "-Q", "P>=0.9 [F<=10 \"goal\"]",
                          "-Q", "P>=0.6 [F<=10 \"goal\"]", "--json", json});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("query        P>=0.5 [F<=10 \"goal\"] = true, 0.5"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("query        P>=0.9 [F<=10 \"goal\"] = false, 0.5"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("query        P>=0.6 [F<=10 \"goal\"] = undecided, 0."), std::string::npos)
      << r.out;
  const auto j = nlohmann::json::parse(slurp(json));
  const auto& q = j["queries"];
  ASSERT_EQ(q.size(), 6u);
  EXPECT_TRUE(q[3]["holds"].get<bool>());
  EXPECT_FALSE(q[4]["holds"].get<bool>());
  EXPECT_TRUE(q[5]["holds"].is_null());
  EXPECT_FALSE(q[0].contains("holds"));
}

// --plot draws a sweep: in a real browser every panel has one point per swept value, placed by the
// value (pass_success = 1 - loss falls as the loss grows), and no two labels overlap. The
// pixel tolerance of 5 per unit of loss is half a pixel per step of 0.1 (rounding).
TEST(Analyse, ASweepPlotShowsEveryValueInABrowser) {
  const std::string pass = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml";
  const std::filesystem::path dir = testing::fresh_directory("sweep_plot");
  const std::string svg = (dir / "loss.svg").string();
  const auto r =
      tasknet({"analyse", pass, "--set", "comm.loss=0,0.1,0.3,0.5", "--quiet", "--plot", svg});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "wrote " + svg + " (3 panels over 4 values of comm.loss)\n");
  std::ofstream(dir / "page.html")
      << "<!DOCTYPE html><html><body>" << slurp(svg).substr(slurp(svg).find("<svg")) << R"(<script>
const out = [];
for (const g of document.querySelectorAll('g.panel')) {
  const points = [...g.querySelectorAll('circle.point')].map(c =>
      [c.getBoundingClientRect().x, c.getBoundingClientRect().y, +c.dataset.value].join(':'));
  const boxes = [...g.querySelectorAll('text')].map(t => t.getBoundingClientRect());
  let overlaps = 0;
  for (let i = 0; i < boxes.length; ++i) for (let j = i + 1; j < boxes.length; ++j) {
    const a = boxes[i], b = boxes[j];
    if (a.left < b.right - 1 && b.left < a.right - 1 && a.top < b.bottom - 1 && b.top < a.bottom - 1)
      ++overlaps;
  }
  out.push(g.dataset.column + '|' + overlaps + '|' + points.join(' '));
}
const pre = document.createElement('pre');
pre.id = 'panel' + 's';
pre.textContent = out.join('\n');
document.body.appendChild(pre);
</script></body></html>)";
  const auto dom = testing::run_process(
      {"/usr/bin/chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
       "--no-first-run", "--disable-background-networking", "--disable-component-update",
       "--disable-sync", "--user-data-dir=" + (dir / "profile").string(), "--dump-dom",
       "file://" + (dir / "page.html").string()},
      std::chrono::seconds(120));
  ASSERT_EQ(dom.exit_code, 0) << dom.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dom.out, m, std::regex("<pre id=\"panels\">([^<]*)</pre>")))
      << dom.out.substr(0, 400);
  std::istringstream panels(m[1].str());
  std::vector<std::string> lines;
  for (std::string line; std::getline(panels, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 3u) << m[1];
  EXPECT_EQ(lines[0].substr(0, lines[0].find('|')), "pass_success");
  EXPECT_EQ(lines[2].substr(0, lines[2].find('|')), "R{\"pass_success\"}=? [C&lt;=20]");
  for (const std::string& line : lines) {
    const std::size_t bar = line.find('|'), bar2 = line.find('|', bar + 1);
    EXPECT_EQ(line.substr(bar + 1, bar2 - bar - 1), "0") << "overlapping labels: " << line;
    std::istringstream points(line.substr(bar2 + 1));
    std::vector<std::array<double, 3>> xyv;
    for (std::string p; points >> p;) {
      std::array<double, 3> a{};
      ASSERT_EQ(std::sscanf(p.c_str(), "%lf:%lf:%lf", &a[0], &a[1], &a[2]), 3) << p;
      xyv.push_back(a);
    }
    ASSERT_EQ(xyv.size(), 4u) << line;
    for (std::size_t k = 1; k < xyv.size(); ++k) {
      // To scale: the distance across is proportional to the step in loss (0.1, 0.2, 0.2).
      const double step = k == 1 ? 0.1 : 0.2;
      EXPECT_NEAR((xyv[k][0] - xyv[k - 1][0]) / step, (xyv[1][0] - xyv[0][0]) / 0.1, 5) << line;
      EXPECT_GT(xyv[k][0], xyv[k - 1][0]) << line;
      EXPECT_GT(xyv[k][1], xyv[k - 1][1]) << line;  // lower on the page: a smaller value
      EXPECT_LT(xyv[k][2], xyv[k - 1][2]) << line;
    }
  }
  EXPECT_NEAR(std::stod(lines[0].substr(lines[0].rfind(':') + 1)), 0.5, 1e-6);
  const auto alone = tasknet({"analyse", pass, "--plot", svg});
  EXPECT_EQ(alone.exit_code, 1);
  EXPECT_EQ(
      alone.err,
      "--plot: error: draws a sweep: give a --set KEY=START:STOP:STEP or KEY=A,B,C as well\n");
}

// --set KEY=A:B:STEP or KEY=A,B,C runs the analysis at each value and prints one table: Table 6.2's
// rows 1-3 are P(pass) = 1/2, 1/11, 10/11.
TEST(Analyse, ASweptSetPrintsOneRowPerValue) {
  const std::string pass = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml";
  const std::string json = temp_path("sweep.json");
  const auto rows = tasknet({"analyse", pass, "--set", "row=1,2,3", "--quiet", "--json", json});
  ASSERT_EQ(rows.exit_code, 0) << rows.err;
  EXPECT_EQ(rows.out,
            "sweep        row over 3 points (steady-state values and queries)\n"
            "row  pass_success  P=? [F<=5 #action.R2StandBy > 0]  R{\"pass_success\"}=? [C<=20]\n"
            "1    0.5000000000  0.4662875650                      8.7500000431\n"
            "2    0.0909090909  0.0869337022                      1.6280991781\n"
            "3    0.9090909091  0.8693370218                      16.2809917805\n");
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["points"].size(), 3u);
  EXPECT_NEAR(j["points"][2]["measures"]["pass_success"].get<double>(), 10.0 / 11, 1e-10);
  const auto loss = tasknet({"analyse", pass, "--set", "comm.loss=0:0.5:0.25", "--quiet", "-Q",
                             "S=? [#action.R2StandBy > 0]"});
  ASSERT_EQ(loss.exit_code, 0) << loss.err;
  EXPECT_NE(loss.out.find("comm.loss  pass_success  P=? [F<=5 #action.R2StandBy > 0]  "
                          "R{\"pass_success\"}=? [C<=20]  S=? [#action.R2StandBy > 0]\n"
                          "0          1.0000000000  0.9325751301                      "
                          "17.5000000863                1.0000000000\n"
                          "0.25       0.7500000000  0.6994313476                      "
                          "13.1250000647                0.7500000000\n"
                          "0.5        0.5000000000  0.4662875650                      "
                          "8.7500000431                 0.5000000000\n"),
            std::string::npos)
      << loss.out;
  // Two swept keys: every combination, the first key slowest, one column per key (the JSON
  // names both at every point).
  const std::string both_json = temp_path("sweep2.json");
  const auto two = tasknet({"analyse", pass, "--set", "row=1,2", "--set", "comm.loss=0,0.5",
                            "--quiet", "--json", both_json});
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(two.out,
            "sweep        row, comm.loss over 4 points (steady-state values and queries)\n"
            "row  comm.loss  pass_success  P=? [F<=5 #action.R2StandBy > 0]  "
            "R{\"pass_success\"}=? [C<=20]\n"
            "1    0          1.0000000000  0.9325751301                      17.5000000863\n"
            "1    0.5        0.5000000000  0.4662875650                      8.7500000431\n"
            "2    0          1.0000000000  0.9562707240                      17.9090909586\n"
            "2    0.5        0.5000000000  0.4781353620                      8.9545454793\n");
  const auto j2 = nlohmann::json::parse(slurp(both_json));
  EXPECT_EQ(j2["keys"], nlohmann::json({"row", "comm.loss"}));
  ASSERT_EQ(j2["points"].size(), 4u);
  EXPECT_EQ(j2["points"][3]["values"], nlohmann::json({{"row", "2"}, {"comm.loss", "0.5"}}));
  const auto plot = tasknet({"analyse", pass, "--set", "row=1,2", "--set", "comm.loss=0,0.5",
                             "--plot", temp_path("two.svg")});
  EXPECT_EQ(plot.exit_code, 1);
  EXPECT_EQ(plot.err,
            "--plot: error: draws a sweep over one key; this one sweeps row, comm.loss (the JSON "
            "has every point)\n");
  const auto twice = tasknet({"analyse", pass, "--set", "row=1,2", "--set", "row=3,4"});
  EXPECT_EQ(twice.exit_code, 1);
  EXPECT_EQ(twice.err, "--set: error: 'row' is swept twice; give its values once\n");
  const auto many = tasknet({"analyse", pass, "--set", "comm.loss=0:1:0.0001"});
  EXPECT_EQ(many.exit_code, 1);
  EXPECT_EQ(many.err, "--set: error: the sweep over comm.loss has 10001 points; at most 1000\n");
  const auto product =
      tasknet({"analyse", pass, "--set", "row=1,2,3", "--set", "comm.loss=0:1:0.001"});
  EXPECT_EQ(product.exit_code, 1);
  EXPECT_EQ(product.err,
            "--set: error: the sweep over row, comm.loss has 3003 points; at most 1000\n");
}

TEST(Export, WritesPrismFilesAndNetFormats) {
  const std::string net = temp_path("e.yaml");
  std::ofstream(net) << kAbsorbing;
  const std::string base = temp_path("e-prism");
  const auto r = tasknet({"export", net, "--to", "prism", "-o", base, "--label", "x=X", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(base + ".tra"), "3 2\n0 1 1\n0 2 3\n");
  EXPECT_EQ(slurp(base + ".lab"), "0=\"init\" 1=\"deadlock\" 2=\"x\"\n0: 0\n1: 1 2\n2: 1\n");
  for (const char* to : {"pnml", "pipe", "yaml", "dot", "rg-dot"}) {
    const auto e = tasknet({"export", net, "--to", to, "--quiet"});
    EXPECT_EQ(e.exit_code, 0) << to << e.err;
    EXPECT_FALSE(e.out.empty()) << to;
  }
  EXPECT_EQ(tasknet({"export", net, "--to", "svg"}).exit_code, 1);
}

TEST(Analyse, InterruptStopsCleanlyWithoutWritingResults) {
  const std::string json = temp_path("interrupted.json");
  std::filesystem::remove(json);
  const auto started = std::chrono::steady_clock::now();
  // An unreachable tolerance keeps the solver busy until the interrupt.
  const auto r = tasknet(
      {"analyse", kData + "/mcc/Philosophers-PT-000010/model.pnml", "--method", "gauss-seidel",
       "--tolerance", "1e-300", "--max-iterations", "100000000", "--json", json, "--quiet"},
      std::chrono::seconds(60), std::chrono::milliseconds(1500));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_EQ(r.exit_code, 130) << r.err;
  EXPECT_LT(seconds, 10.0);
  EXPECT_FALSE(std::filesystem::exists(json));
  EXPECT_NE(r.err.find("interrupted"), std::string::npos);
}

}  // namespace
}  // namespace tasknet

namespace tasknet {
namespace {

const std::string kThesis = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis";

TEST(Scenario, AnalyseThePassReproducesTable6_2) {
  const std::string json = temp_path("pass.json");
  const auto r = tasknet(
      {"analyse", kThesis + "/pass.yaml", "--set", "row=2", "--steady", "--json", json, "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_NEAR(j["measures"]["pass_success"]["steady"].get<double>(), 1.0 / 11, 1e-9);
  EXPECT_EQ(j["scenario"]["overrides"][0], "row=2");
  EXPECT_TRUE(j["scenario"]["thesis_checks"][0]["holds"]);
  EXPECT_NE(r.out.find("thesis check every predicate pair is a P-invariant (Def. 2.4.2): holds"),
            std::string::npos);
  const auto loss = tasknet({"analyse", kThesis + "/pass.yaml", "--set", "comm.loss=0.3",
                             "--steady", "--json", json, "--quiet"});
  ASSERT_EQ(loss.exit_code, 0) << loss.err;
  EXPECT_NEAR(
      nlohmann::json::parse(slurp(json))["measures"]["pass_success"]["steady"].get<double>(), 0.7,
      1e-9);
}

TEST(Scenario, ExpandWritesTheComposedNetAndCountsStates) {
  const std::string out = temp_path("soccer.yaml");
  const auto r = tasknet({"expand", kThesis + "/coordinated_soccer.yaml", "--set", "case=A", "-o",
                          out, "--states", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("markings 3511 (351 tangible, 3160 vanishing)"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("wrote " + out), std::string::npos);
  // Every model instance is listed, not only the tasks.
  for (const char* line :
       {"\ntask        R1Get_Ball                   robot R1    priority -3, 2 active markings\n",
        "\naction      R1CatchBall#2                robot R1 (model R1CatchBall)\n",
        "\nenvironment BallReset                    robot -\n"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << r.out;
  // The written net is an ordinary TaskNet net with the same state space.
  const auto again = tasknet({"statespace", out, "--gspn", "--quiet"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("STATE_SPACE STATES 3511"), std::string::npos) << again.out;
}

TEST(Scenario, BadOverridesAreReported) {
  const auto r = tasknet({"analyse", kThesis + "/coordinated_soccer.yaml", "--set", "case=D"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err,
            "--set: error: no variant 'D' of 'case'; expected one of: A, B, C, A_literal, "
            "B_literal, C_literal\n");
  const auto net = tasknet({"analyse", kData + "/mcc/ERK-PT-000001/model.pnml", "--set", "row=1"});
  EXPECT_EQ(net.exit_code, 1);
  EXPECT_EQ(net.err, "--set: error: --set applies to scenarios; '" + kData +
                         "/mcc/ERK-PT-000001/model.pnml' is a net\n");
}

}  // namespace
}  // namespace tasknet

namespace tasknet {
namespace {

// The statistical engine from the command line (docs/statistical.md): the console and JSON say
// the method, paths, level and half-width of every value.
TEST(Simulate, TheConsoleAndTheJsonSayHowEachValueWasEstimated) {
  const std::string json = temp_path("simulated.json");
  const auto r = tasknet(
      {"analyse", std::string(TASKNET_SOURCE_DIR) + "/configs/nets/rolling_ball.yaml", "--engine",
       "simulate", "-m", "stopped=BallStopped", "--times", "30", "-Q", "P=? [F<=30 R1BallStopped]",
       "--width", "0.01", "--seed", "5", "--json", json, "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("engine       simulation: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" seed 5, 99 % intervals\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" paths, added 512 at a time until every half-width is at most ±0.01\n"),
            std::string::npos)
      << r.out;
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["format"], "tasknet-analysis/1");
  EXPECT_EQ(j["engine"], "simulation");
  EXPECT_EQ(j["simulation"]["confidence"], 0.99);
  EXPECT_EQ(j["simulation"]["seed"], 5);
  EXPECT_TRUE(j["simulation"]["width_reached"]);
  const auto& at30 = j["measures"]["stopped"]["transient"][0];
  EXPECT_LE(at30["half_width"].get<double>(), 0.01);
  // 1 − e^{−3}(1 + 3), the exact value, inside the interval.
  const double exact = 1 - std::exp(-3.0) * 4;
  EXPECT_LE(at30["low"].get<double>(), exact);
  EXPECT_GE(at30["high"].get<double>(), exact);
  EXPECT_EQ(j["queries"][0]["interval"], "Wilson");
  EXPECT_EQ(j["queries"][0]["samples"], j["simulation"]["paths"]);
}

// Options that mean nothing are usage errors: "--option: error: …", exit 2, nothing written.
TEST(Simulate, BadOptionsExitTwoNamingTheOptionAndWriteNothing) {
  const std::string net = std::string(TASKNET_SOURCE_DIR) + "/configs/nets/rolling_ball.yaml";
  const std::string json = temp_path("never.json");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--width", "0"}, "--width: error: must be a half-width in (0, 1), such as 0.001; not '0'"},
      {{"--confidence", "1.5"},
       "--confidence: error: must be a level in (0, 1), such as 0.99; not '1.5'"},
      {{"--paths", "-3"}, "--paths: error: must be a whole number of paths ≥ 1; not '-3'"},
      {{"--horizon", "nan"}, "--horizon: error: must be a finite time > 0; not 'nan'"},
      {{"--times", "nan"}, ""}};
  for (const auto& [option, message] : cases) {
    std::vector<std::string> args = {"analyse", net, "--engine", "simulate", "--json", json, "-q"};
    args.insert(args.end(), option.begin(), option.end());
    const auto r = tasknet(args);
    if (message.empty()) {
      EXPECT_NE(r.exit_code, 0) << option[0];
      EXPECT_NE(r.err.find("--times: error: "), std::string::npos) << r.err;
    } else {
      EXPECT_EQ(r.exit_code, 2) << option[0];
      EXPECT_EQ(r.err, message + "\nRun with --help for more information.\n");
    }
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(std::filesystem::exists(json));
  }
}

// A question whose paths never end (the target is out of reach and the team plays on) cannot be
// estimated without a horizon: said, with the remedy; with --horizon every path is cut undecided.
TEST(Simulate, AQuestionWhosePathsNeverEndAsksForAHorizon) {
  const std::string soccer =
      std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml";
  const std::string json = temp_path("endless.json");
  const auto r = tasknet({"analyse", soccer, "--engine", "simulate", "-Q",
                          "P=? [F #action.R1CatchBall > 5]", "--json", json, "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "--horizon: error: a path of an unbounded question ran 10000000 firings without "
            "deciding it: its paths do not end; give --horizon T to cut the paths at time T (the "
            "interval then covers the paths cut undecided)\n");
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(std::filesystem::exists(json));
  const auto cut =
      tasknet({"analyse", soccer, "--engine", "simulate", "-Q", "P=? [F #action.R1CatchBall > 5]",
               "--horizon", "50", "--paths", "600", "--no-semiflows", "-q"});
  ASSERT_EQ(cut.exit_code, 0) << cut.err;
  EXPECT_NE(cut.out.find("query        P=? [F #action.R1CatchBall > 5] = 0.00 ± 0.50  "
                         "[0.00, 1.00]  (Wilson, 600 paths; 600 cut at the horizon undecided, "
                         "the interval covers them)"),
            std::string::npos)
      << cut.out;
}

// --engine auto: the exact analysis within its budget, the simulation beyond it, and the output
// says which one answered.
TEST(Simulate, AutoSaysWhichEngineAnswered) {
  const std::string soccer =
      std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml";
  const auto small = tasknet({"analyse", soccer, "--engine", "auto", "-q"});
  ASSERT_EQ(small.exit_code, 0) << small.err;
  // 742 orbits of the robots' symmetry (3511 markings).
  EXPECT_NE(small.out.find("engine       auto: the exact analysis fit its budget (742 of 5000000 "
                           "markings)"),
            std::string::npos)
      << small.out;
  const auto large = tasknet(
      {"analyse", soccer, "--engine", "auto", "--state-budget", "100", "--width", "0.01", "-q"});
  ASSERT_EQ(large.exit_code, 0) << large.err;
  EXPECT_NE(large.out.find("engine       auto: the exact analysis stopped at its budget of 100 "
                           "markings ("),
            std::string::npos)
      << large.out;
  EXPECT_NE(large.out.find("the simulation answered\nengine       simulation: "), std::string::npos)
      << large.out;
}

}  // namespace
}  // namespace tasknet

namespace tasknet {
namespace {

// A seed is a whole number a seed can hold: one past 2^64 − 1, or a negative one, would wrap
// around into another run's seed.
TEST(Cli, ASeedThatWouldWrapAroundIsRefusedByEveryProgram) {
  const std::string pass = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml";
  const std::string out = temp_path("seeded");
  for (const std::string seed : {"18446744073709551616", "-1", "1e3"}) {
    const std::string message =
        "--seed: error: must be a seed, a whole number from 0 to "
        "18446744073709551615; not '" +
        seed + "'\nRun with --help for more information.\n";
    const std::vector<std::vector<std::string>> commands = {
        {TASKNET_BINARY, "launch", pass, "--out", out, "--seed=" + seed},
        {TASKNET_BINARY, "identify", pass, "--out", out, "--seed=" + seed},
        {TASKNET_BINARY, "analyse", pass, "--engine", "simulate", "--seed=" + seed},
        {TASKNET_ROBOT, "--scenario", pass, "--robot", "R1", "--seed=" + seed},
        {TASKNET_SIM, "--scenario", pass, "--seed=" + seed}};
    for (const auto& argv : commands) {
      const auto r = testing::run_process(argv, std::chrono::seconds(30));
      EXPECT_EQ(r.exit_code, 2) << argv[1] << " " << seed;
      EXPECT_EQ(r.err, message) << argv[1];
    }
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  // The largest one is a seed like any other.
  const auto largest = tasknet({"analyse", pass, "--engine", "simulate", "--paths", "10", "--seed",
                                "18446744073709551615", "-q"});
  EXPECT_EQ(largest.exit_code, 0) << largest.err;
}

// A report is written over a regular file only: over a device or a pipe it would replace the
// device (as root) or wait for a reader for ever.
// A results.json far larger than a run writes (100,000 measures took 46 s and ignored Ctrl-C) is
// refused at once, before it is rendered, and no report is written.
TEST(Cli, AReportOfMoreRowsThanItCanShowIsRefused) {
  const std::string dir = temp_path("report_rows");
  std::filesystem::create_directories(dir);
  nlohmann::json measures = nlohmann::json::object();
  for (int i = 0; i <= 10000; ++i) measures["m" + std::to_string(i)] = {{"count", 1}, {"n", 2}};
  std::ofstream(dir + "/results.json") << nlohmann::json{
      {"format", "tasknet-results/1"},
      {"name", "x"},
      {"points", {{{"measures", measures}}}}}.dump();
  const auto r = tasknet({"report", dir}, std::chrono::seconds(20));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, dir +
                       "/results.json: error: holds 10001 measure results (points × measures); "
                       "a report shows at most 10000: report a smaller experiment, or fewer "
                       "measures\n");
  EXPECT_FALSE(std::filesystem::exists(dir + "/report.html"));
}

TEST(Cli, AReportIsNotWrittenOverAPipeOrADevice) {
  const std::string dir = temp_path("report_device");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/results.json")
      << R"({"format": "tasknet-results/1", "name": "x", "points": []})";
  const std::string pipe = dir + "/report.html";
  ASSERT_EQ(::mkfifo(pipe.c_str(), 0600), 0);
  const auto r = tasknet({"report", dir, "-o", pipe}, std::chrono::seconds(20));
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 4);  // a result that could not be written
  EXPECT_EQ(r.err, "tasknet: error: " + pipe + ": cannot write: not a regular file\n");
  EXPECT_TRUE(std::filesystem::is_fifo(pipe));
  // Of the two files, neither is written when one cannot be: no new HTML beside an old summary.
  const auto half = tasknet({"report", dir, "-o", dir + "/new.html", "--markdown", pipe},
                            std::chrono::seconds(20));
  EXPECT_EQ(half.exit_code, 4);
  EXPECT_EQ(half.err, "tasknet: error: " + pipe + ": cannot write: not a regular file\n");
  EXPECT_FALSE(std::filesystem::exists(dir + "/new.html"));
}

}  // namespace
}  // namespace tasknet

namespace tasknet {
namespace {

// Readers refuse what is not a regular file before they open it: a pipe would block them for
// ever, /dev/zero never end.
TEST(Cli, ReadersRefuseAPipeOrADeviceAtOnce) {
  const std::string pass = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml";
  const std::string pipe = temp_path("trace.fifo");
  ASSERT_EQ(::mkfifo(pipe.c_str(), 0600), 0);
  for (const std::string& file : {pipe, std::string("/dev/zero")}) {
    const auto r = tasknet({"trace", "check", file, "--scenario", pass}, std::chrono::seconds(20));
    EXPECT_FALSE(r.timed_out) << file;
    EXPECT_EQ(r.exit_code, 1) << file;
    EXPECT_EQ(r.err, file + ": error: is not a regular file (a device, pipe or socket)\n");
  }
  // A net or scenario name (.yaml) on a pipe, or linked to /dev/zero, is refused the same way by
  // every command that reads one, before anything tries to tell which kind of file it is.
  const std::string net_pipe = temp_path("net.yaml");
  ASSERT_EQ(::mkfifo(net_pipe.c_str(), 0600), 0);
  const std::string zero = temp_path("zero.yaml");
  std::filesystem::create_symlink("/dev/zero", zero);
  for (const std::string& file : {net_pipe, zero})
    for (const char* command : {"analyse", "statespace", "lint", "expand"}) {
      const auto r = tasknet({command, file}, std::chrono::seconds(20));
      EXPECT_FALSE(r.timed_out) << command << " " << file;
      EXPECT_EQ(r.exit_code, 1) << command << " " << file;
      EXPECT_EQ(r.err, file + ": error: is not a regular file (a device, pipe or socket)\n")
          << command;
    }
}

}  // namespace
}  // namespace tasknet
