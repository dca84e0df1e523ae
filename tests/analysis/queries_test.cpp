// CSL queries against closed forms. The chain: a -2-> b -3-> c, a -1-> d; and the same with the
// choice between b and d made by immediate transitions (weights 3 : 1) in a vanishing marking.
// Tolerance 1e-9: uniformisation is truncated at 1e-13 of probability mass per value, the linear
// solves converge to 1e-14 in the 1-norm, far below it; the closed forms are exact.
#include "tasknet/analysis/queries.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "support/expect_error.hpp"
#include "tasknet/framework/scenario.hpp"
#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

const char* kBranch = R"(
places: {a: 1, b: 0, c: 0, d: 0}
transitions:
  ab: {rate: 2, in: [a], out: [b]}
  bc: {rate: 3, in: [b], out: [c]}
  ad: {rate: 1, in: [a], out: [d]}
)";

const char* kImmediateChoice = R"(
places: {a: 1, v: 0, b: 0, c: 0, d: 0}
transitions:
  leave: {rate: 3, in: [a], out: [v]}
  tob: {weight: 3, in: [v], out: [b]}
  tod: {weight: 1, in: [v], out: [d]}
  bc: {rate: 3, in: [b], out: [c]}
)";

double query(const Net& net, const std::string& text,
             const std::vector<std::string>& measures = {}) {
  const AnalysisResult r = testing::run(net, {});
  TransientOptions t;
  t.epsilon = 1e-13;
  SolverOptions s;
  s.method = LinearMethod::kDirect;
  s.tolerance = 1e-14;
  std::vector<Measure> rewards;
  for (const std::string& m : measures) rewards.push_back(parse_measure_assignment(m, net));
  return evaluate_query(parse_query(text, net, {}, rewards), r.graph, *r.chain, s, t).value;
}

TEST(Queries, BoundedAndUnboundedReachabilityMatchTheirClosedForms) {
  const Net net = testing::net_from_yaml(kBranch);
  // Leaving a takes Exp(3); b is chosen with probability 2/3; b -> c takes Exp(3).
  const double t = 1.0;
  EXPECT_NEAR(query(net, "P=? [F<=1 c]"), 2.0 / 3 * (1 - std::exp(-3 * t) * (1 + 3 * t)), 1e-9);
  EXPECT_NEAR(query(net, "P=? [F<=1 b]"), 2.0 / 3 * (1 - std::exp(-3 * t)), 1e-9);
  EXPECT_NEAR(query(net, "P=? [F b]"), 2.0 / 3, 1e-9);
  EXPECT_NEAR(query(net, "P=? [F<=0 a]"), 1.0, 1e-12);
  EXPECT_NEAR(query(net, "P=? [a U<=1 b]"), 2.0 / 3 * (1 - std::exp(-3 * t)), 1e-9);
  EXPECT_NEAR(query(net, "P=? [!b U c]"), 0.0, 1e-12);  // c is reached only through b
  EXPECT_NEAR(query(net, "P=? [(a || b) U c]"), 2.0 / 3, 1e-9);
  EXPECT_NEAR(query(net, "S=? [d]"), 1.0 / 3, 1e-9);
}

TEST(Queries, MeanTimeIsFiniteOnlyWhenTheTargetIsSure) {
  const Net net = testing::net_from_yaml(kBranch);
  EXPECT_TRUE(std::isinf(query(net, "T=? [F c]")));  // P(F c) = 2/3
  EXPECT_NEAR(query(net, "T=? [F c || d]"), 1.0 / 3 + 2.0 / 3 * (1.0 / 3), 1e-9);
  EXPECT_NEAR(query(net, "T=? [F a]"), 0.0, 1e-12);
}

TEST(Queries, AChoiceInAVanishingMarkingIsWeighed) {
  const Net net = testing::net_from_yaml(kImmediateChoice);
  EXPECT_NEAR(query(net, "P=? [F b]"), 0.75, 1e-9);
  EXPECT_NEAR(query(net, "P=? [F<=2 c]"), 0.75 * (1 - std::exp(-6.0) * (1 + 6.0)), 1e-9);
  EXPECT_NEAR(query(net, "T=? [F c || d]"), 1.0 / 3 + 0.75 / 3, 1e-9);
  // The vanishing marking is left in zero time: a condition true only there is never seen.
  EXPECT_NEAR(query(net, "P=? [F v]"), 0.0, 1e-12);
}

// The thesis PASS ends when R2 stands by (an absorbing success): P(F<=t success) is the transient
// probability of the success measure at t, which the analysis computes another way.
TEST(Queries, ThePassEventuallyEqualsItsTransientMeasure) {
  const Scenario s = load_scenario(testing::source_dir() + "/configs/thesis/pass.yaml");
  const ScenarioNet sn = build_scenario(s);
  const Net& net = sn.expanded.net;
  const AnalysisResult r = testing::run(net, {"ok=#action.R2StandBy > 0"}, {2.5, 5.0});
  const MeasureResult& ok = testing::measure(r, "ok");
  EXPECT_NEAR(query(net, "P=? [F<=2.5 #action.R2StandBy > 0]"), ok.transient[0][0], 1e-9);
  EXPECT_NEAR(query(net, "P=? [F<=5 #action.R2StandBy > 0]"), ok.transient[0][1], 1e-9);
  EXPECT_NEAR(query(net, "P=? [F #action.R2StandBy > 0]"), 0.5, 1e-9);  // Table 6.2, row 1
}

// Rewards: P(in b at s) = 2s e^(-3s), so E[#b] accumulates to (2/9)(1 - e^(-3t)(1 + 3t)); the
// firings of bc by t are P(c by t); the immediate tob fires once with probability 3/4 by t.
TEST(Queries, RewardsMatchTheirClosedForms) {
  const Net net = testing::net_from_yaml(kBranch);
  const std::vector<std::string> m = {"inb=E[#b]", "fires=T(bc)", "ind=d", "dist=D[#b]"};
  const double t = 1.0;
  EXPECT_NEAR(query(net, "R{\"inb\"}=? [C<=1]", m), 2.0 / 9 * (1 - std::exp(-3 * t) * (1 + 3 * t)),
              1e-9);
  EXPECT_NEAR(query(net, "R{\"inb\"}=? [I=1]", m), 2 * t * std::exp(-3 * t), 1e-9);
  EXPECT_NEAR(query(net, "R{\"fires\"}=? [C<=1]", m), query(net, "P=? [F<=1 c]"), 1e-9);
  EXPECT_NEAR(query(net, "R{fires}=? [C<=0]", m), 0.0, 1e-12);
  // Long run: in d with probability 1/3; d's time share grows as t/3 for large t.
  EXPECT_NEAR(query(net, "R{\"ind\"}=? [S]", m), 1.0 / 3, 1e-9);
  EXPECT_NEAR(query(net, "R{\"ind\"}=? [C<=2]", m), 1.0 / 3 * (2 - (1 - std::exp(-6.0)) / 3), 1e-9);
  const Net choice = testing::net_from_yaml(kImmediateChoice);
  EXPECT_NEAR(query(choice, "R{\"tob\"}=? [C<=2]", {"tob=T(tob)"}), 0.75 * (1 - std::exp(-6.0)),
              1e-9);
}

TEST(Queries, AMalformedRewardQuerySaysWhatWasExpected) {
  const Net net = testing::net_from_yaml(kBranch);
  const std::vector<Measure> m = {parse_measure_assignment("inb=E[#b]", net),
                                  parse_measure_assignment("dist=D[#b]", net)};
  auto expect_refused = [&](const std::string& text, const std::string& message) {
    tasknet::testing::expect_input_error(
        [&] {
          parse_query(text, net, {"--query", 0}, m);
        },
        message, text);
  };
  expect_refused(
      "R=? [C<=1]",
      "--query: error: in query 'R=? [C<=1]': name the reward: R{\"NAME\"}=? [...], NAME a "
      "reward structure or measure (one of inb)");
  expect_refused(
      "R{\"x\"}=? [C<=1]",
      "--query: error: in query 'R{\"x\"}=? [C<=1]': no reward structure or measure named "
      "'x' (one of inb)");
  expect_refused(
      "R{\"dist\"}=? [S]",
      "--query: error: in query 'R{\"dist\"}=? [S]': 'dist' is a distribution; a reward is "
      "a condition, E[expr] or T(t)");
  expect_refused("R{\"inb\"}=? [G b]",
                 "--query: error: in query 'R{\"inb\"}=? [G b]': R takes C<=t, I=t, S or F psi");
  expect_refused(
      "R{\"inb\"}=? [C b]",
      "--query: error: in query 'R{\"inb\"}=? [C b]': expected C<=t: a cumulative reward "
      "needs a time bound");
  expect_refused("R{\"inb\"}=? [I=2 x]",
                 "--query: error: in query 'R{\"inb\"}=? [I=2 x]': unexpected 'x' after the time");
}

void expect_error(const std::string& text, const std::string& message) {
  const Net net = testing::net_from_yaml(kBranch);
  tasknet::testing::expect_input_error(
      [&] {
        parse_query(text, net, {"--query", 0});
      },
      message, text);
}

TEST(Queries, MalformedQueriesAreRefusedWithWhatWasExpected) {
  expect_error("Q=? [F b]",
               "--query: error: in query 'Q=? [F b]': expected P=? [...], S=? [...], T=? [F ...], "
               "R{\"reward\"}=? [...], a comparison such as P>=0.9 [...], or filter(op, property)");
  expect_error("P [F b]",
               "--query: error: in query 'P [F b]': expected '=?' or a comparison (<, <=, >, >= "
               "and a number) after P");
  expect_error("P=? F b",
               "--query: error: in query 'P=? F b': expected the path formula in brackets: P=? [ "
               "... ]");
  expect_error("P=? [b]",
               "--query: error: in query 'P=? [b]': expected F psi, G phi, X psi or phi U psi "
               "(with a time bound <=t, >=t or [t1,t2]) inside P[ ]");
  expect_error("P=? [F<=-1 b]",
               "--query: error: in query 'P=? [F<=-1 b]': the time bound '-1' must be a finite "
               "number >= 0");
  expect_error("P=? [F #b + 1]",
               "--query: error: in query 'P=? [F #b + 1]': '#b + 1' is not a condition (compare "
               "counts: #p > 0)");
  expect_error("T=? [F<=3 b]",
               "--query: error: in query 'T=? [F<=3 b]': T=? takes no time bound: T=? [F psi]");
  expect_error("P=? [F zz]", "--query: error: in expression 'zz' at column 1: unknown place 'zz'");
}

}  // namespace
}  // namespace tasknet::analysis
