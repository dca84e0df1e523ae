// Closed-form checks of the CTMC pipeline. Direct solves are compared at 1e-12 (UMFPACK on chains
// of a few states is exact to rounding); transient values use a truncation bound of 1e-13 and are
// compared at 1e-11; iterative solves with residual 1e-14 are compared at 1e-10.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numeric>
#include <unsupported/Eigen/MatrixFunctions>

#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

using testing::measure;
using testing::net_from_yaml;
using testing::run;

constexpr double kDirect = 1e-12;
constexpr double kTransient = 1e-11;

double probability_sum(const AnalysisResult& r) {
  return std::accumulate(r.steady->distribution.begin(), r.steady->distribution.end(), 0.0);
}

// Stiff but inside the bound: 1e6 per second over 20 s is 2e7 steps.
const char* kStiffButFine = R"(
places: {up: 1, down: 0}
transitions:
  fail: {rate: 0.3, in: [up], out: [down]}
  repair: {rate: 1e6, in: [down], out: [up]}
)";

TEST(Ctmc, TwoStateChainSteadyAndTransient) {
  const Net net = net_from_yaml(R"(
places: {up: 1, down: 0}
transitions:
  fail: {rate: 0.3, in: [up], out: [down]}
  repair: {rate: 2.0, in: [down], out: [up]}
)");
  const std::vector<double> times{0.0, 0.1, 1.0, 2.5, 10.0};
  const AnalysisResult r = run(net, {"up=up"}, times);
  const double a = 0.3, b = 2.0;
  EXPECT_EQ(r.graph.tangible_count(), 2u);
  EXPECT_NEAR(measure(r, "up").steady[0], b / (a + b), kDirect);
  for (std::size_t i = 0; i < times.size(); ++i)
    EXPECT_NEAR(measure(r, "up").transient[0][i],
                b / (a + b) + a / (a + b) * std::exp(-(a + b) * times[i]), kTransient)
        << "t=" << times[i];
  EXPECT_NEAR(probability_sum(r), 1.0, 1e-12);
}

// A rate far above the horizon (1e12 per second over 20 s) would need 2e13 uniformised steps, and
// one of 1e308 gave NaN at every time: both are refused with the numbers, not run or printed.
TEST(Ctmc, ATransientTooStiffForItsHorizonIsRefused) {
  for (const char* rate : {"1e12", "1e308"}) {
    const Net net = net_from_yaml(std::string(R"(
places: {up: 1, down: 0}
transitions:
  fail: {rate: 0.3, in: [up], out: [down]}
  repair: {rate: )") + rate + R"(, in: [down], out: [up]}
)");
    try {
      run(net, {"up=up"}, {0.5, 20.0});
      ADD_FAILURE() << rate << ": solved";
    } catch (const std::runtime_error& e) {
      const std::string text = e.what();
      EXPECT_EQ(text.rfind("the transient solution at t = 20 needs about ", 0), 0u) << text;
      EXPECT_NE(text.find("the chain is too stiff for this horizon"), std::string::npos) << text;
    }
  }
  EXPECT_NO_THROW(run(net_from_yaml(kStiffButFine), {"up=up"}, {20.0}));
}

// M/M/1/K with K = 5, λ = 1.5, μ = 2: π_k = ρ^k (1 − ρ) / (1 − ρ^(K+1)).
const char* kMM1K = R"(
places: {queue: 0, free: 5}
transitions:
  arrive: {rate: 1.5, in: [free], out: [queue]}
  serve: {rate: 2.0, in: [queue], out: [free]}
)";

TEST(Ctmc, BirthDeathSteadyStateMatchesClosedForm) {
  const Net net = net_from_yaml(kMM1K);
  const AnalysisResult r = run(net, {"dist=D[#queue]", "mean=E[#queue]", "served=T(serve)"});
  const double rho = 1.5 / 2.0;
  const double norm = (1 - rho) / (1 - std::pow(rho, 6));
  const MeasureResult& dist = measure(r, "dist");
  ASSERT_EQ(dist.values.size(), 6u);
  double mean = 0;
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(dist.values[k], static_cast<long long>(k));
    EXPECT_NEAR(dist.steady[k], std::pow(rho, k) * norm, kDirect) << "k=" << k;
    mean += k * std::pow(rho, k) * norm;
  }
  EXPECT_NEAR(measure(r, "mean").steady[0], mean, kDirect);
  // Throughput of the server: μ · P(queue > 0) = λ · P(queue < K).
  EXPECT_NEAR(measure(r, "served").steady[0], 2.0 * (1 - norm), kDirect);
  EXPECT_NEAR(measure(r, "served").steady[0], 1.5 * (1 - std::pow(rho, 5) * norm), kDirect);
}

TEST(Ctmc, BirthDeathTransientMatchesMatrixExponential) {
  const Net net = net_from_yaml(kMM1K);
  const std::vector<double> times{0.25, 1.0, 3.0, 12.0};
  const AnalysisResult r = run(net, {"dist=D[#queue]"}, times);
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(6, 6);
  for (int k = 0; k < 6; ++k) {
    if (k < 5) q(k, k + 1) = 1.5;
    if (k > 0) q(k, k - 1) = 2.0;
    q(k, k) = -q.row(k).sum();
  }
  for (std::size_t i = 0; i < times.size(); ++i) {
    const Eigen::MatrixXd p = (q * times[i]).exp();
    for (int k = 0; k < 6; ++k)
      EXPECT_NEAR(measure(r, "dist").transient[k][i], p(0, k), kTransient)
          << "t=" << times[i] << " k=" << k;
  }
}

TEST(Ctmc, InfiniteServerScalesWithEnablingDegree) {
  // Up to 4 customers, each served at rate 1 in parallel: π_k ∝ (λ/μ)^k / k!.
  const Net net = net_from_yaml(R"(
places: {busy: 0, idle: 4}
transitions:
  arrive: {rate: 3, in: [idle], out: [busy]}
  serve: {rate: 1, server: infinite, in: [busy], out: [idle]}
)");
  const AnalysisResult r = run(net, {"dist=D[#busy]"});
  double norm = 0;
  for (int k = 0; k <= 4; ++k) norm += std::pow(3.0, k) / std::tgamma(k + 1.0);
  for (int k = 0; k <= 4; ++k)
    EXPECT_NEAR(measure(r, "dist").steady[k], std::pow(3.0, k) / std::tgamma(k + 1.0) / norm,
                kDirect);
}

TEST(Ctmc, ConflictingImmediatesBranchByWeight) {
  const Net net = net_from_yaml(R"(
places: {A: 1, V: 0, B: 0, C: 0}
transitions:
  go: {rate: 1, in: [A], out: [V]}
  toB: {weight: 1, in: [V], out: [B]}
  toC: {weight: 3, in: [V], out: [C]}
  backB: {rate: 2, in: [B], out: [A]}
  backC: {rate: 4, in: [C], out: [A]}
)");
  const AnalysisResult r = run(net, {"A=A", "B=B", "C=C", "tB=T(toB)", "tC=T(toC)", "go=T(go)"});
  EXPECT_EQ(r.graph.tangible_count(), 3u);
  EXPECT_EQ(r.graph.vanishing_count(), 1u);
  EXPECT_NEAR(measure(r, "A").steady[0], 16.0 / 21, kDirect);
  EXPECT_NEAR(measure(r, "B").steady[0], 2.0 / 21, kDirect);
  EXPECT_NEAR(measure(r, "C").steady[0], 3.0 / 21, kDirect);
  EXPECT_NEAR(measure(r, "go").steady[0], 16.0 / 21, kDirect);
  EXPECT_NEAR(measure(r, "tB").steady[0], 4.0 / 21, kDirect);
  EXPECT_NEAR(measure(r, "tC").steady[0], 12.0 / 21, kDirect);
}

TEST(Ctmc, HigherPriorityPreemptsHeavierWeight) {
  const Net net = net_from_yaml(R"(
places: {A: 1, V: 0, B: 0, C: 0}
transitions:
  go: {rate: 1, in: [A], out: [V]}
  high: {weight: 1, priority: 2, in: [V], out: [B]}
  low: {weight: 100, priority: 1, in: [V], out: [C]}
  back: {rate: 3, in: [B], out: [A]}
  backC: {rate: 3, in: [C], out: [A]}
)");
  const AnalysisResult r = run(net, {"B=B", "C=C"});
  EXPECT_EQ(r.graph.size(), 3u);  // C is never marked
  EXPECT_EQ(measure(r, "C").steady[0], 0.0);
  EXPECT_NEAR(measure(r, "B").steady[0], 1.0 / 4, kDirect);
  ASSERT_TRUE(r.logic);
  EXPECT_FALSE(r.logic->fires[*net.find_transition("low")]);
}

TEST(Ctmc, VanishingLoopIsEliminatedExactly) {
  const Net net = net_from_yaml(R"(
places: {A: 1, V1: 0, V2: 0, B: 0, C: 0}
transitions:
  go: {rate: 1, in: [A], out: [V1]}
  loop12: {weight: 1, in: [V1], out: [V2]}
  loop21: {weight: 1, in: [V2], out: [V1]}
  exitB: {weight: 1, in: [V1], out: [B]}
  exitC: {weight: 2, in: [V2], out: [C]}
  backB: {rate: 2, in: [B], out: [A]}
  backC: {rate: 4, in: [C], out: [A]}
)");
  const AnalysisResult r = run(net, {"A=A", "B=B", "C=C", "loops=T(loop12)"});
  EXPECT_EQ(r.graph.vanishing_count(), 2u);
  EXPECT_NEAR(measure(r, "A").steady[0], 5.0 / 7, kDirect);
  EXPECT_NEAR(measure(r, "B").steady[0], 3.0 / 14, kDirect);
  EXPECT_NEAR(measure(r, "C").steady[0], 1.0 / 14, kDirect);
  // Expected firings of loop12 per passage from V1: 1/2 + (1/2)(1/3)·... = 3/5.
  EXPECT_NEAR(measure(r, "loops").steady[0], 5.0 / 7 * 3.0 / 5, kDirect);
}

TEST(Ctmc, InitialVanishingMarkingBecomesADistribution) {
  const Net net = net_from_yaml(R"(
places: {start: 1, A: 0, B: 0}
transitions:
  toA: {weight: 1, in: [start], out: [A]}
  toB: {weight: 3, in: [start], out: [B]}
  ab: {rate: 1, in: [A], out: [B]}
  ba: {rate: 1, in: [B], out: [A]}
)");
  const std::vector<double> times{0.0, 0.5, 2.0};
  const AnalysisResult r = run(net, {"A=A"}, times);
  ASSERT_TRUE(r.chain);
  EXPECT_EQ(r.chain->size(), 2u);
  for (std::size_t i = 0; i < times.size(); ++i)
    EXPECT_NEAR(measure(r, "A").transient[0][i], 0.5 - 0.25 * std::exp(-2 * times[i]), kTransient);
  EXPECT_NEAR(measure(r, "A").steady[0], 0.5, kDirect);
}

const char* kTwoClosedClasses = R"(
places: {S: 1, X1: 0, X2: 0, Y1: 0, Y2: 0}
transitions:
  toX: {rate: 1, in: [S], out: [X1]}
  toY: {rate: 3, in: [S], out: [Y1]}
  x12: {rate: 1, in: [X1], out: [X2]}
  x21: {rate: 2, in: [X2], out: [X1]}
  y12: {rate: 5, in: [Y1], out: [Y2]}
  y21: {rate: 5, in: [Y2], out: [Y1]}
)";

void check_two_closed_classes(const AnalysisResult& r, double tolerance) {
  ASSERT_TRUE(r.steady && r.classes);
  EXPECT_TRUE(r.steady->converged());
  EXPECT_EQ(r.classes->closed_count(), 2u);
  std::vector<double> reached;
  for (std::size_t c = 0; c < r.classes->classes.size(); ++c)
    if (r.classes->classes[c].closed) reached.push_back(r.steady->class_probability[c]);
  std::sort(reached.begin(), reached.end());
  ASSERT_EQ(reached.size(), 2u);
  EXPECT_NEAR(reached[0], 0.25, tolerance);
  EXPECT_NEAR(reached[1], 0.75, tolerance);
  ASSERT_TRUE(r.steady->mean_time_to_absorption);
  EXPECT_NEAR(*r.steady->mean_time_to_absorption, 0.25, tolerance);
  EXPECT_NEAR(measure(r, "X1").steady[0], 0.25 * 2.0 / 3, tolerance);
  EXPECT_NEAR(measure(r, "Y2").steady[0], 0.75 * 0.5, tolerance);
  EXPECT_NEAR(measure(r, "S").steady[0], 0.0, tolerance);
  EXPECT_NEAR(probability_sum(r), 1.0, tolerance);
}

TEST(Ctmc, ReducibleChainWeightsClassesByAbsorption) {
  const Net net = net_from_yaml(kTwoClosedClasses);
  check_two_closed_classes(run(net, {"X1=X1", "Y2=Y2", "S=S"}), kDirect);
}

TEST(Ctmc, ReducibleChainIterativeAgreesWithDirect) {
  const Net net = net_from_yaml(kTwoClosedClasses);
  check_two_closed_classes(
      run(net, {"X1=X1", "Y2=Y2", "S=S"}, {}, LinearMethod::kGaussSeidel, 1e-14), 1e-10);
  // Plain Jacobi cannot converge here: each 2-state class has a periodic embedded chain.
  const AnalysisResult plain = run(net, {"X1=X1"}, {}, LinearMethod::kJacobi, 1e-14);
  EXPECT_FALSE(plain.steady->converged());
  // Damped Jacobi does.
  AnalysisRequest request;
  for (const char* m : {"X1=X1", "Y2=Y2", "S=S"})
    request.measures.push_back(parse_measure_assignment(m, net));
  request.solver.method = LinearMethod::kJacobi;
  request.solver.relaxation = 0.8;
  request.solver.tolerance = 1e-14;
  check_two_closed_classes(analyse(net, request), 1e-10);
}

// A cycle A → B → C → A that leaks into two absorbing states: with its exits cut its steady state
// is proportional to the mean sojourn times 1/1, 1/2, 1/4, i.e. 4/7, 2/7, 1/7.
const char* kLeakingCycle = R"(
places: {A: 1, B: 0, C: 0, D: 0, E: 0}
transitions:
  ab: {rate: 1, in: [A], out: [B]}
  bc: {rate: 2, in: [B], out: [C]}
  ca: {rate: 4, in: [C], out: [A]}
  bd: {rate: 0.3, in: [B], out: [D]}
  ce: {rate: 0.7, in: [C], out: [E]}
)";

AnalysisResult run_largest_class(const Net& net, LinearMethod method) {
  AnalysisRequest request;
  for (const char* m : {"A=A", "B=B", "C=C", "D=D"})
    request.measures.push_back(parse_measure_assignment(m, net));
  request.largest_class = true;
  request.solver.method = method;
  request.solver.tolerance = 1e-14;
  return analyse(net, request);
}

TEST(Ctmc, LargestClassSteadyStateCutsItsExits) {
  const Net net = net_from_yaml(kLeakingCycle);
  for (const auto& [method, tolerance] :
       {std::pair{LinearMethod::kDirect, kDirect}, std::pair{LinearMethod::kGaussSeidel, 1e-10}}) {
    const AnalysisResult r = run_largest_class(net, method);
    ASSERT_TRUE(r.steady && r.steady_class);
    EXPECT_TRUE(r.steady->converged());
    EXPECT_EQ(r.classes->classes[*r.steady_class].states.size(), 3u);
    EXPECT_FALSE(r.classes->classes[*r.steady_class].closed);
    EXPECT_NEAR(measure(r, "A").steady[0], 4.0 / 7, tolerance);
    EXPECT_NEAR(measure(r, "B").steady[0], 2.0 / 7, tolerance);
    EXPECT_NEAR(measure(r, "C").steady[0], 1.0 / 7, tolerance);
    EXPECT_EQ(measure(r, "D").steady[0], 0.0);
    EXPECT_NEAR(probability_sum(r), 1.0, tolerance);
  }
  // Without the option the chain ends in D or E.
  const AnalysisResult whole = run(net, {"A=A", "D=D"});
  EXPECT_FALSE(whole.steady_class);
  EXPECT_EQ(measure(whole, "A").steady[0], 0.0);
  // An irreducible chain is its own largest class: the ordinary steady state.
  const AnalysisResult one = run_largest_class(net_from_yaml(R"(
places: {A: 1, B: 0, C: 0, D: 0}
transitions:
  ab: {rate: 1, in: [A], out: [B]}
  ba: {rate: 3, in: [B], out: [A]}
)"),
                                               LinearMethod::kDirect);
  EXPECT_FALSE(one.steady_class);
  EXPECT_NEAR(measure(one, "A").steady[0], 0.75, kDirect);
}

// A rate of 1e30 beside rates of 1: UMFPACK's factors lose every digit (the absorption into D
// came out 0, its residual 1, and was passed on as converged). The LU solve now says it did not
// converge; Gauss–Seidel gets P(F D) = 1, and auto mode goes on to it by itself.
TEST(Ctmc, AnLuThatLostItsAccuracyIsNotConverged) {
  const Net net = net_from_yaml(R"(
places: {A: 1, B: 0, C: 0, D: 0}
transitions:
  ab: {rate: 2, in: [A], out: [B]}
  bc: {rate: 3, in: [B], out: [C]}
  ca: {rate: 1, in: [C], out: [A]}
  cd: {rate: 1e30, in: [C], out: [D]}
)");
  const AnalysisResult lu = run(net, {"D=D"});
  ASSERT_TRUE(lu.steady);
  EXPECT_FALSE(lu.steady->converged());
  ASSERT_FALSE(lu.steady->solves.empty());
  EXPECT_NE(lu.steady->solves.back().message.find("LU lost its accuracy"), std::string::npos)
      << lu.steady->solves.back().message;
  const AnalysisResult gs = run(net, {"D=D"}, {}, LinearMethod::kGaussSeidel, 1e-14);
  EXPECT_TRUE(gs.steady->converged());
  EXPECT_NEAR(measure(gs, "D").steady[0], 1.0, 1e-12);
  const AnalysisResult automatic = run(net, {"D=D"}, {}, LinearMethod::kAuto, 1e-14);
  EXPECT_TRUE(automatic.steady->converged());
  EXPECT_NEAR(measure(automatic, "D").steady[0], 1.0, 1e-12);
  ASSERT_EQ(automatic.steady->solves.size(), 2u);
  EXPECT_TRUE(automatic.steady->solves[0].superseded);  // the LU, then Gauss–Seidel
  EXPECT_NE(automatic.steady->solves[1].method, "UMFPACK LU");
}

TEST(Ctmc, PeriodicEmbeddedChain) {
  const Net net = net_from_yaml(R"(
places: {A: 1, B: 0, C: 0}
transitions:
  ab: {rate: 1, in: [A], out: [B]}
  bc: {rate: 2, in: [B], out: [C]}
  ca: {rate: 3, in: [C], out: [A]}
)");
  const AnalysisResult r = run(net, {"A=A", "B=B", "C=C"});
  ASSERT_EQ(r.classes->classes.size(), 1u);
  EXPECT_TRUE(r.classes->classes[0].closed);
  EXPECT_EQ(r.classes->classes[0].period, 3u);
  EXPECT_NEAR(measure(r, "A").steady[0], 6.0 / 11, kDirect);
  EXPECT_NEAR(measure(r, "B").steady[0], 3.0 / 11, kDirect);
  EXPECT_NEAR(measure(r, "C").steady[0], 2.0 / 11, kDirect);
}

TEST(Ctmc, AperiodicWhenCyclesOfCoprimeLengthsMeet) {
  const Net net = net_from_yaml(R"(
places: {A: 1, B: 0, C: 0}
transitions:
  ab: {rate: 1, in: [A], out: [B]}
  ba: {rate: 1, in: [B], out: [A]}
  bc: {rate: 1, in: [B], out: [C]}
  ca: {rate: 1, in: [C], out: [A]}
)");
  const AnalysisResult r = run(net, {"A=A"});
  EXPECT_EQ(r.classes->classes[0].period, 1u);  // cycles of length 2 and 3
}

TEST(Ctmc, TimelessTrapIsReportedNotSolved) {
  const Net net = net_from_yaml(R"(
places: {A: 1, V1: 0, V2: 0}
transitions:
  go: {rate: 1, in: [A], out: [V1]}
  a: {weight: 1, in: [V1], out: [V2]}
  b: {weight: 1, in: [V2], out: [V1]}
)");
  const AnalysisResult r = run(net, {"A=A"});
  EXPECT_FALSE(r.chain);
  EXPECT_EQ(
      r.ctmc_error,
      "timeless trap: the vanishing marking [V1] (reached by firing go) can never reach a tangible "
      "marking; the CTMC is undefined");
}

TEST(Ctmc, LargeVanishingLoopUsesSparseElimination) {
  // A ring of 2500 immediate transitions with a small exit at every step: beyond the dense limit.
  std::string yaml = "places:\n  A: 1\n  B: 0\n";
  const int ring = 2500;
  for (int i = 0; i < ring; ++i) yaml += "  r" + std::to_string(i) + ": 0\n";
  yaml +=
      "transitions:\n  go: {rate: 1, in: [A], out: [r0]}\n  back: {rate: 1, in: [B], out: [A]}\n";
  for (int i = 0; i < ring; ++i) {
    yaml += "  n" + std::to_string(i) + ": {weight: 99, in: [r" + std::to_string(i) + "], out: [r" +
            std::to_string((i + 1) % ring) + "]}\n";
    yaml += "  x" + std::to_string(i) + ": {weight: 1, in: [r" + std::to_string(i) + "], out: [" +
            (i % 2 == 0 ? "A" : "B") + "]}\n";
  }
  const Net net = net_from_yaml(yaml);
  const AnalysisResult r = run(net, {"B=B"});
  ASSERT_TRUE(r.chain) << r.ctmc_error;
  // Exit lands on B when taken at an odd step: p_odd = Σ_k odd 0.01·0.99^k / (1 − 0.99^ring).
  double odd = 0, total = 0;
  for (int k = 0; k < ring; ++k) {
    const double p = 0.01 * std::pow(0.99, k);
    total += p;
    if (k % 2) odd += p;
  }
  const double to_b = odd / total;
  // Leaving A at rate 1 goes to B with probability to_b (else straight back to A); B leaves at 1.
  EXPECT_NEAR(measure(r, "B").steady[0], to_b / (1 + to_b), 1e-10);
}

// 17 independent components that fail at rate a_k and are repaired at rate b_k: 131,072 states,
// enough for the column-wise Gauss–Seidel to sweep two blocks, with a product-form steady state.
// Solved to a residual of 1e-12; the probabilities are compared at 1e-9 (the error of a
// component is at most the residual over the smallest exit rate, 0.5, times the chain's
// condition, which the direct solve of smaller instances bounds well below 1e3).
std::string independent_components(int count) {
  std::string yaml = "places:\n";
  for (int k = 0; k < count; ++k)
    yaml += "  up" + std::to_string(k) + ": 1\n  down" + std::to_string(k) + ": 0\n";
  yaml += "transitions:\n";
  for (int k = 0; k < count; ++k) {
    const std::string n = std::to_string(k);
    yaml += "  fail" + n + ": {rate: " + std::to_string(0.5 + 0.1 * k) + ", in: [up" + n +
            "], out: [down" + n + "]}\n";
    yaml += "  repair" + n + ": {rate: " + std::to_string(2.0 + 0.25 * k) + ", in: [down" + n +
            "], out: [up" + n + "]}\n";
  }
  return yaml;
}

TEST(Ctmc, LargeChainSweptByColumnInTwoBlocksMatchesProductForm) {
  const int count = 17;
  const Net net = net_from_yaml(independent_components(count));
  AnalysisRequest request;
  request.measures.push_back(parse_measure_assignment("first=#up0 > 0", net));
  request.measures.push_back(parse_measure_assignment("last=#up16 > 0", net));
  std::string all = "#up0 > 0";
  for (int k = 1; k < count; ++k) all += " && #up" + std::to_string(k) + " > 0";
  request.measures.push_back(parse_measure_assignment("all=" + all, net));
  request.solver.method = LinearMethod::kGaussSeidel;
  request.solver.relaxation = 1.2;
  request.solver.tolerance = 1e-12;
  request.keep_graph = false;  // the chain alone holds its generator: the solver may borrow it
  const AnalysisResult r = analyse(net, request);
  ASSERT_EQ(r.graph.size(), 131072u);
  ASSERT_TRUE(r.steady && r.steady->converged());
  EXPECT_LE(r.steady->solves.back().residual, 1e-12);
  EXPECT_EQ(r.steady->solves.back().method, "SOR by column in 2 blocks");
  auto up = [](int k) { return (2.0 + 0.25 * k) / (2.0 + 0.25 * k + 0.5 + 0.1 * k); };
  double product = 1;
  for (int k = 0; k < count; ++k) product *= up(k);
  EXPECT_NEAR(measure(r, "first").steady[0], up(0), 1e-9);
  EXPECT_NEAR(measure(r, "last").steady[0], up(16), 1e-9);
  EXPECT_NEAR(measure(r, "all").steady[0], product, 1e-9);
  EXPECT_NEAR(probability_sum(r), 1.0, 1e-12);

  // The chain got its generator back: the same entries, each row's now in column order.
  const CtmcBuild fresh = build_ctmc(explore(net).graph);
  const SparseRows& before = fresh.chain->rates;
  const SparseRows& after = r.chain->rates;
  ASSERT_EQ(after.rows(), before.rows());
  ASSERT_EQ(after.entries(), before.entries());
  std::vector<std::pair<std::uint32_t, double>> a, b;
  for (std::uint32_t i = 0; i < before.rows(); ++i) {
    a.clear();
    b.clear();
    for (std::uint64_t e = before.row_begin(i); e < before.row_end(i); ++e)
      a.emplace_back(before.col(e), before.value(e));
    for (std::uint64_t e = after.row_begin(i); e < after.row_end(i); ++e)
      b.emplace_back(after.col(e), after.value(e));
    std::sort(a.begin(), a.end());
    ASSERT_EQ(a, b) << "row " << i;
  }

  // The chain kept by the graph is not borrowed: the scatter sweep gives the same numbers.
  request.keep_graph = true;
  const AnalysisResult kept = analyse(net, request);
  ASSERT_TRUE(kept.steady && kept.steady->converged());
  EXPECT_EQ(kept.steady->solves.back().method, "SOR");
  EXPECT_NEAR(measure(kept, "all").steady[0], product, 1e-9);
  EXPECT_NEAR(measure(kept, "all").steady[0], measure(r, "all").steady[0], 1e-9);
}

TEST(Ctmc, LargeChainUniformisedByColumnMatchesClosedForm) {
  // Component k starts up: P(up at t) = b/(a+b) + a/(a+b)·e^{−(a+b)t}; the components are
  // independent, so the probability that the first two are up is the product of theirs.
  const Net net = net_from_yaml(independent_components(17));
  AnalysisRequest request;
  request.measures.push_back(parse_measure_assignment("first=#up0 > 0", net));
  request.measures.push_back(parse_measure_assignment("both=#up0 > 0 && #up1 > 0", net));
  request.steady = false;
  request.times = {0.25, 1.0, 4.0};
  request.transient.epsilon = 1e-13;
  request.keep_graph = false;  // lent to the uniformisation, which gathers by column in two blocks
  const AnalysisResult r = analyse(net, request);
  ASSERT_TRUE(r.curves);
  auto up = [](int k, double t) {
    const double a = 0.5 + 0.1 * k, b = 2.0 + 0.25 * k;
    return b / (a + b) + a / (a + b) * std::exp(-(a + b) * t);
  };
  for (std::size_t i = 0; i < request.times.size(); ++i) {
    const double t = request.times[i];
    EXPECT_NEAR(measure(r, "first").transient[0][i], up(0, t), kTransient) << "t=" << t;
    EXPECT_NEAR(measure(r, "both").transient[0][i], up(0, t) * up(1, t), kTransient) << "t=" << t;
  }
  EXPECT_EQ(r.chain->rates.entries(), build_ctmc(explore(net).graph).chain->rates.entries());
}

AnalysisResult gauss_seidel(const Net& net, const std::string& measure_text, double relaxation,
                            bool adaptive) {
  AnalysisRequest request;
  request.measures.push_back(parse_measure_assignment(measure_text, net));
  request.solver.method = LinearMethod::kGaussSeidel;
  request.solver.relaxation = relaxation;
  request.solver.adaptive_relaxation = adaptive;
  request.solver.tolerance = 1e-12;
  request.keep_graph = false;
  return analyse(net, request);
}

TEST(Ctmc, RelaxationSearchBacksOffWhereSorBlowsUp) {
  // FMS-PT-00002 (3444 states): SOR with ω = 1.2 loses all positive mass within a few dozen sweeps.
  const Net net = read_net_file(testing::data_dir() + "/mcc/FMS-PT-00002/model.pnml");
  const AnalysisResult fixed = gauss_seidel(net, "p=#P1 > 0", 1.2, false);
  ASSERT_TRUE(fixed.steady);
  EXPECT_FALSE(fixed.steady->converged());
  EXPECT_FALSE(fixed.steady->has_value());
  EXPECT_EQ(fixed.steady->solves.back().message,
            "the iterate lost all its mass (try a smaller relaxation factor)");
  const AnalysisResult searched = gauss_seidel(net, "p=#P1 > 0", 1.0, true);
  ASSERT_TRUE(searched.steady && searched.steady->converged());
  EXPECT_EQ(searched.steady->solves.back().relaxation, 1.0);
  EXPECT_LE(searched.steady->solves.back().residual, 1e-12);
  const AnalysisResult direct = run(net, {"p=#P1 > 0"});
  EXPECT_NEAR(measure(searched, "p").steady[0], measure(direct, "p").steady[0], 1e-9);
}

TEST(Ctmc, RelaxationSearchFindsAFasterFactor) {
  const Net net = net_from_yaml(independent_components(17));
  const AnalysisResult plain = gauss_seidel(net, "first=#up0 > 0", 1.0, false);
  const AnalysisResult searched = gauss_seidel(net, "first=#up0 > 0", 1.0, true);
  ASSERT_TRUE(plain.steady && plain.steady->converged());
  ASSERT_TRUE(searched.steady && searched.steady->converged());
  const SolveReport& found = searched.steady->solves.back();
  EXPECT_GT(found.relaxation, 1.0);
  EXPECT_LT(found.iterations, plain.steady->solves.back().iterations);
  char factor[16];
  std::snprintf(factor, sizeof factor, "%.2f", found.relaxation);
  EXPECT_EQ(found.method, std::string("SOR by column in 2 blocks, ω found ") + factor);
  EXPECT_NEAR(measure(searched, "first").steady[0], 2.0 / 2.5, 1e-9);
}

}  // namespace
}  // namespace tasknet::analysis
