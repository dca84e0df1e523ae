// Durations that are not exponential: the two-moment phase-type fits, the Kaplan–Meier moments
// of censored stays, and phase chains in action models — read, written back, expanded and
// analysed against closed forms.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "support/expect_error.hpp"
#include "tasknet/framework/phase_fit.hpp"
#include "tasknet/framework/scenario.hpp"
#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

std::string phases(const std::string& file) {
  return testing::source_dir() + "/tests/data/phases/" + file;
}

TEST(PhaseFit, MatchesBothMomentsBetweenErlangSteps) {
  // c² between 1/k and 1/(k−1) needs k stages; at 1/k exactly the chain is Erlang-k.
  for (double scv : {0.7, 0.5, 0.34, 0.25, 0.13, 0.1, 0.051}) {
    const std::vector<double> rates = fit_phases(4.0, scv, 20);
    EXPECT_EQ(rates.size(), static_cast<std::size_t>(std::ceil(1 / scv - 1e-9))) << scv;
    EXPECT_NEAR(phases_mean(rates), 4.0, 1e-12) << scv;
    EXPECT_NEAR(phases_scv(rates), scv, 1e-12) << scv;
    for (double r : rates) EXPECT_GT(r, 0) << scv;
  }
  const std::vector<double> erlang = fit_phases(2.0, 0.25, 20);
  ASSERT_EQ(erlang.size(), 4u);
  for (double r : erlang) EXPECT_DOUBLE_EQ(r, 2.0);
}

TEST(PhaseFit, BelowTheBoundKeepsTheMeanAtTheMostRegularChain) {
  const std::vector<double> rates = fit_phases(5.0, 0.001, 20);
  ASSERT_EQ(rates.size(), 20u);
  EXPECT_NEAR(phases_mean(rates), 5.0, 1e-12);
  EXPECT_NEAR(phases_scv(rates), 0.05, 1e-12);
  EXPECT_EQ(fit_phases(5.0, 1.0, 20), std::vector<double>{0.2});
  EXPECT_EQ(fit_phases(5.0, 3.0, 20), std::vector<double>{0.2});
  EXPECT_EQ(fit_phases(5.0, 0.1, 1), std::vector<double>{0.2});
}

TEST(KaplanMeier, WithoutCensoringGivesTheSampleMoments) {
  const SojournMoments m = sojourn_moments({{1, true}, {2, true}, {3, true}, {6, true}});
  EXPECT_EQ(m.completed, 4u);
  EXPECT_EQ(m.censored, 0u);
  EXPECT_DOUBLE_EQ(m.mean, 3.0);
  // Population variance (1 + 4 + 9 + 36)/4 − 9 = 3.5.
  EXPECT_NEAR(m.scv, 3.5 / 9, 1e-15);
  EXPECT_DOUBLE_EQ(m.survival_at_end, 0);
}

TEST(KaplanMeier, CensoredStaysStayAtRiskUntilTheyAreCut) {
  // 1, 2 (cut), 3, 4: S drops by 1/4 at 1, by half of the 2 still at risk at 3, to 0 at 4.
  // Jumps 0.25, 0.375, 0.375: mean 0.25 + 1.125 + 1.5 = 2.875.
  const SojournMoments m = sojourn_moments({{3, true}, {1, true}, {2, false}, {4, true}});
  EXPECT_EQ(m.completed, 3u);
  EXPECT_EQ(m.censored, 1u);
  EXPECT_NEAR(m.mean, 2.875, 1e-15);
  const double second = 0.25 * 1 + 0.375 * 9 + 0.375 * 16;
  EXPECT_NEAR(m.scv, (second - 2.875 * 2.875) / (2.875 * 2.875), 1e-14);
  // A cut after the last completion leaves mass unseen.
  const SojournMoments open = sojourn_moments({{1, true}, {5, false}});
  EXPECT_NEAR(open.survival_at_end, 0.5, 1e-15);
  EXPECT_EQ(sojourn_moments({{1, false}}).completed, 0u);
}

AnalysisResult analyse_scenario(const std::string& file, std::vector<double> times) {
  const ScenarioNet net = build_scenario(load_scenario(file));
  AnalysisRequest request;
  request.measures = net.measures;
  request.times = std::move(times);
  request.transient.epsilon = 1e-13;
  return analyse(net.expanded.net, request);
}

TEST(PhaseChains, AnErlangActionTakesAnErlangTime) {
  // Two chain stages and the transition itself, each at rate 3: P(There by t) is the Erlang-3
  // distribution, and the mean time to There is 1.
  const AnalysisResult r = analyse_scenario(phases("still.yaml"), {0.25, 1, 2.5});
  const MeasureResult& there = testing::measure(r, "there");
  for (std::size_t i = 0; i < 3; ++i) {
    const double x = 3 * std::vector<double>{0.25, 1, 2.5}[i];
    EXPECT_NEAR(there.transient[0][i], 1 - std::exp(-x) * (1 + x + x * x / 2), 1e-9);
  }
  ASSERT_TRUE(r.chain.has_value());
  EXPECT_EQ(r.graph.tangible_count(), 4u);  // idle, stage 1, stage 2, There
}

// The chain starts afresh whenever it is interrupted: an attempt of three Exp(3) stages against
// an interruption at rate μ = 0.5 succeeds with q = r³, r = 3/3.5; it lasts (1 + r + r²)/3.5 on
// average; a failed attempt waits Exp(ν = 2) and starts again. Mean time to There:
// T = (E[attempt] + (1 − q)/ν) / q. (A chain that kept its stages would give 1 + 0.5·0.5 = 1.25.)
double restart_mean() {
  const double r = 3 / 3.5, q = r * r * r, attempt = (1 + r + r * r) / 3.5;
  return (attempt + (1 - q) / 2) / q;
}

double mean_time(const AnalysisResult& r) {
  EXPECT_TRUE(r.steady.has_value());
  return r.steady && r.steady->mean_time_to_absorption ? *r.steady->mean_time_to_absorption : -1;
}

TEST(PhaseChains, AFailedConditionStartsTheChainAgain) {
  const AnalysisResult r = analyse_scenario(phases("flip.yaml"), {});
  EXPECT_NEAR(mean_time(r), restart_mean(), 1e-9);
}

TEST(PhaseChains, StoppingTheActionStartsTheChainAgain) {
  const AnalysisResult r = analyse_scenario(phases("abort.yaml"), {});
  EXPECT_NEAR(mean_time(r), restart_mean(), 1e-9);
}

TEST(PhaseChains, AreWrittenBackAsRead) {
  const std::vector<Model> models = read_model_file(phases("models.yaml"));
  const std::vector<Model> again = read_model_text(write_model_file(models), "again.yaml");
  ASSERT_EQ(again.size(), models.size());
  const Model& go = again.front();
  ASSERT_EQ(go.phases.size(), 1u);
  EXPECT_EQ(go.phases[0].name, "w1");
  ASSERT_EQ(go.phases[0].branches.size(), 1u);
  EXPECT_EQ(go.phases[0].branches[0].rates, (std::vector<double>{3, 3}));
  ASSERT_EQ(go.phases[0].conditions.size(), 2u);
  EXPECT_EQ(go.net.place(go.phases[0].conditions[0]).id, "p.r.Ready");
  ASSERT_EQ(go.after.size(), 1u);
  EXPECT_EQ(go.net.transition(go.after.begin()->first).id, "s1");
}

void expect_model_error(const std::string& yaml, const std::string& message) {
  tasknet::testing::expect_input_error([&] { read_model_text(yaml, "m.yaml"); }, message, yaml);
}

const char* const kGo = "name: Go\nkind: action\nplaces: {p.r.Ready: 0, p.Away: 0, p.e.There: 0}\n";

TEST(PhaseChains, BadChainsAreRefusedWithTheirLine) {
  expect_model_error(
      std::string(kGo) +
          "phases:\n  w1: {rates: [3, 0], while: [p.r.Ready]}\n"
          "transitions:\n  s1: {rate: 3, after: w1, test: [p.r.Ready], in: [p.Away], out: "
          "[p.e.There]}\n",
      "m.yaml:5: error: phase chain 'w1': a stage rate must be a number > 0, got '0'");
  expect_model_error(std::string(kGo) +
                         "phases:\n  w1: {rates: [3], while: [p.Gone]}\n"
                         "transitions:\n  s1: {rate: 3, after: w1, test: [p.r.Ready], in: "
                         "[p.Away], out: [p.e.There]}\n",
                     "m.yaml:5: error: phase chain 'w1' refers to unknown place 'p.Gone'");
  expect_model_error(std::string(kGo) +
                         "transitions:\n  s1: {rate: 3, after: w9, test: [p.r.Ready], in: "
                         "[p.Away], out: [p.e.There]}\n",
                     "m.yaml:5: error: transition 's1' comes after phase chain 'w9', which model "
                     "'Go' does not declare in 'phases'");
  expect_model_error(
      std::string(kGo) +
          "phases:\n  w1: {rates: [3], while: [p.r.Ready]}\n"
          "transitions:\n  s1: {rate: 3, test: [p.r.Ready], in: [p.Away], out: [p.e.There]}\n",
      "m.yaml:5: error: action model 'Go': phase chain 'w1' is followed by no transition (give one "
      "'after: w1')");
  expect_model_error(std::string(kGo) +
                         "phases:\n  w1: {rates: [3], while: [p.r.Ready, p.e.There]}\n"
                         "transitions:\n  s1: {rate: 3, after: w1, test: [p.r.Ready], in: "
                         "[p.Away], out: [p.e.There]}\n",
                     "m.yaml:7: error: action model 'Go': transition 's1' comes after phase chain "
                     "'w1' but has no arc from "
                     "'p.e.There', a place the chain runs on");
  expect_model_error(
      "name: Ball\nkind: environment\nplaces: {p.Ready: 0}\nphases:\n  w1: {rates: [1], while: "
      "[p.Ready]}\n",
      "m.yaml:5: error: model 'Ball' is an environment model; only action models have 'phases'");
}

// ---------------------------------------------------------------------------- contests

std::string contest(const std::string& file) {
  return testing::source_dir() + "/tests/data/contest/" + file;
}

// Two robots at rate 1 alone and 0.25 while both work (tests/data/contest/models.yaml): the first
// is done after 1/(2 · 0.25) = 2 s on average, the other 1 s later. Transitions that ignored the
// contest would both run at once (1.25 each: 0.4 + 0.8 = 1.2 s).
TEST(Contests, ARateWhileAnotherRobotRunsTheSameActionIsItsOwn) {
  EXPECT_NEAR(mean_time(analyse_scenario(contest("work.yaml"), {})), 3.0, 1e-9);
}

// The lone work as an Erlang-2 chain of mean 0.5 s that waits while the other robot works: 2 s,
// then 0.5 s. A chain that ran on during the contest would be done, or nearly, when the other
// robot finishes (about 2.1 s in all).
// The same written once as a template: "!RxWork" is the other robot's instance.
TEST(Contests, ATemplatesRivalsAreTheOtherRobotsInstances) {
  EXPECT_NEAR(mean_time(analyse_scenario(contest("template.yaml"), {})), 3.0, 1e-9);
}

TEST(Contests, AChainRunsOnlyWhileItsContestHolds) {
  EXPECT_NEAR(mean_time(analyse_scenario(contest("chained.yaml"), {})), 2.5, 1e-9);
}

// A chain that runs only while R2 does not pester R1 starts again each time R2 starts: the
// restart of AFailedConditionStartsTheChainAgain (a chain that kept its stages: 1.25 s).
TEST(Contests, AChainStartsAgainWhenItsContestEnds) {
  EXPECT_NEAR(mean_time(analyse_scenario(contest("pestered.yaml"), {})), restart_mean(), 1e-9);
}

TEST(Contests, AreWrittenBackAsRead) {
  const std::vector<Model> models = read_model_file(contest("models.yaml"));
  const std::vector<Model> again = read_model_text(write_model_file(models), "again.yaml");
  ASSERT_EQ(again.size(), models.size());
  for (std::size_t m = 0; m < models.size(); ++m) {
    ASSERT_EQ(again[m].contest.size(), models[m].contest.size()) << models[m].name;
    for (const auto& [t, c] : models[m].contest) {
      ASSERT_TRUE(again[m].contest.count(t)) << models[m].name;
      EXPECT_EQ(again[m].contest.at(t).rivals, c.rivals);
      EXPECT_EQ(again[m].contest.at(t).alone, c.alone);
    }
    ASSERT_EQ(again[m].phases.size(), models[m].phases.size());
    for (std::size_t k = 0; k < models[m].phases.size(); ++k)
      EXPECT_EQ(again[m].phases[k].contest.has_value(), models[m].phases[k].contest.has_value());
  }
}

TEST(Contests, BadContestsAreRefusedWithTheirLine) {
  expect_model_error(std::string(kGo) +
                         "transitions:\n  s1: {rate: 3, alone: [R2Go], contested: [R2Go], test: "
                         "[p.r.Ready], in: [p.Away], out: [p.e.There]}\n",
                     "m.yaml:5: error: transition 's1' has both 'alone' and 'contested'; give one");
  expect_model_error(std::string(kGo) +
                         "transitions:\n  s1: {rate: 3, alone: [], test: [p.r.Ready], in: "
                         "[p.Away], out: [p.e.There]}\n",
                     "m.yaml:5: error: transition 's1': 'alone' must be a non-empty list of "
                     "action models, got an empty list");
  expect_model_error(std::string(kGo) +
                         "phases:\n  w1: {rates: [3], while: [p.r.Ready], contested: R2Go}\n"
                         "transitions:\n  s1: {rate: 3, after: w1, test: [p.r.Ready], in: "
                         "[p.Away], out: [p.e.There]}\n",
                     "m.yaml:5: error: phase chain 'w1': 'contested' must be a non-empty list of "
                     "action models, got 'R2Go'");
  expect_model_error(std::string(kGo) +
                         "transitions:\n  s1: {rate: 3, contested: [Go], test: [p.r.Ready], in: "
                         "[p.Away], out: [p.e.There]}\n",
                     "m.yaml:5: error: action model 'Go' names itself as a rival; a contest is "
                     "with other robots' actions");
  expect_model_error(
      "name: Ball\nkind: environment\nplaces: {p.Ready: 0, p.NOT_Ready: 0}\ntransitions:\n  t1: "
      "{rate: 1, alone: [R2Go], in: [p.Ready], out: [p.NOT_Ready]}\n",
      "m.yaml:5: error: unknown key 'alone' in transition 't1'; expected one of: decision, in, "
      "inhibit, "
      "kind, label, out, priority, rate, server, test, weight");
}

TEST(Contests, ARivalThatIsNoActionModelIsAnError) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("tasknet_contest_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ifstream in(contest("template_models.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string from = "alone: [\"!RxWork\"]";
  text.replace(text.find(from), from.size(), "alone: [RxField]");
  std::ofstream(dir / "template_models.yaml") << text;
  std::filesystem::copy_file(contest("template.yaml"), dir / "template.yaml");
  tasknet::testing::expect_input_error(
      [&] { build_scenario(load_scenario((dir / "template.yaml").string())); },
      (dir / "template_models.yaml").string() +
          ":21: error: action model 'R1Work' competes with 'R1Field', which is no action model");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tasknet::analysis
