// The statistical engine's contract besides its coverage (coverage_test.cpp): the same answer on
// any number of threads, the number of paths its bounds promise, and clear ends where the paths
// cannot go on.
#include "tasknet/statistical/simulate.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "support/expect_error.hpp"
#include "tasknet/statistical/intervals.hpp"
#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

const char* kRollingBall = R"(
places: {fast: 1, slow: 0, stopped: 0, seen: 0}
transitions:
  slow_down: {rate: 0.1, in: {fast: 1}, out: {slow: 1}}
  stop: {rate: 0.1, in: {slow: 1}, out: {stopped: 1}}
  notice: {rate: 1.0, in: {stopped: 1}, out: {stopped: 1, seen: 1}, inhibit: {seen: 1}}
)";

SimulationRequest rolling_ball_request(const Net& net) {
  SimulationRequest r;
  r.measures.push_back(parse_measure_assignment("stopped=#stopped > 0", net));
  r.measures.push_back(parse_measure_assignment("noticed=T(notice)", net));
  r.times = {5, 20};
  r.queries.push_back(parse_query("P=? [F<=30 seen]", net));
  r.queries.push_back(parse_query("T=? [F seen]", net));
  return r;
}

void expect_same(const Estimate& a, const Estimate& b, const std::string& what) {
  EXPECT_EQ(a.value, b.value) << what;
  EXPECT_EQ(a.low, b.low) << what;
  EXPECT_EQ(a.high, b.high) << what;
  EXPECT_EQ(a.samples, b.samples) << what;
}

// Every path draws from the stream of (seed, its index), and the paths are merged in index order:
// one thread and two give the same numbers to the last bit.
TEST(Simulate, TheSameAnswerToTheLastBitOnOneAndTwoThreads) {
  const Net net = testing::net_from_yaml(kRollingBall);
  SimulationOptions o;
  o.width = 0.004;
  o.seed = 42;
  o.threads = 1;
  const SimulationResult one = simulate(net, rolling_ball_request(net), o);
  o.threads = 2;
  const SimulationResult two = simulate(net, rolling_ball_request(net), o);
  ASSERT_TRUE(one.error.empty()) << one.error;
  EXPECT_EQ(one.paths, two.paths);
  EXPECT_EQ(one.events, two.events);
  for (std::size_t m = 0; m < one.measures.size(); ++m) {
    expect_same(one.measures[m].steady[0], two.measures[m].steady[0],
                "steady " + std::to_string(m));
    for (std::size_t t = 0; t < 2; ++t)
      expect_same(one.measures[m].transient[0][t], two.measures[m].transient[0][t],
                  "transient " + std::to_string(m));
  }
  for (std::size_t q = 0; q < one.queries.size(); ++q)
    expect_same(one.queries[q].estimate, two.queries[q].estimate, one.queries[q].query.text);
  // Another seed draws other paths.
  o.seed = 43;
  const SimulationResult other = simulate(net, rolling_ball_request(net), o);
  EXPECT_NE(other.queries[1].estimate.value, one.queries[1].estimate.value);
}

void expect_same_results(const SimulationResult& one, const SimulationResult& two) {
  ASSERT_TRUE(one.error.empty()) << one.error;
  ASSERT_TRUE(two.error.empty()) << two.error;
  EXPECT_EQ(one.paths, two.paths);
  EXPECT_EQ(one.batches, two.batches);
  EXPECT_EQ(one.batch_time, two.batch_time);
  EXPECT_EQ(one.mean_warm_up, two.mean_warm_up);
  EXPECT_EQ(one.events, two.events);
  EXPECT_EQ(one.path_method, two.path_method);
  EXPECT_EQ(one.batch_method, two.batch_method);
  ASSERT_EQ(one.measures.size(), two.measures.size());
  for (std::size_t m = 0; m < one.measures.size(); ++m) {
    for (std::size_t row = 0; row < one.measures[m].steady.size(); ++row)
      expect_same(one.measures[m].steady[row], two.measures[m].steady[row],
                  "steady " + std::to_string(m));
    for (std::size_t row = 0; row < one.measures[m].transient.size(); ++row)
      for (std::size_t t = 0; t < one.measures[m].transient[row].size(); ++t)
        expect_same(one.measures[m].transient[row][t], two.measures[m].transient[row][t],
                    "transient " + std::to_string(m));
  }
  for (std::size_t q = 0; q < one.queries.size(); ++q)
    expect_same(one.queries[q].estimate, two.queries[q].estimate, one.queries[q].query.text);
}

// Drawn elsewhere (a cluster's tasks) in pieces, each answered as text, the paths and batches are
// those drawn here and merge by the same rules: the same answer to the last bit — for the
// sequential rule's rounds, a fixed number of paths, and batch means whose rounds lengthen the
// batches and double their number.
TEST(Simulate, PiecesDrawnElsewhereGiveTheAnswerDrawnHereToTheLastBit) {
  const Net net = testing::net_from_yaml(kRollingBall);
  const SimulationRequest request = rolling_ball_request(net);
  for (const bool fixed : {false, true}) {
    SimulationOptions o;
    o.width = 0.004;
    o.seed = 7;
    o.threads = 2;
    if (fixed) o.paths = 3000;  // not whole slices
    const SimulationResult here = simulate(net, request, o);
    const SimulationPieces pieces(net, request, o);
    std::size_t asked = 0, rounds = 0;
    o.remote = [&](const std::vector<std::string>& work) {
      ++rounds;
      std::vector<std::string> answers;
      for (const std::string& piece : work) answers.push_back(pieces.run(piece));
      asked += work.size();
      return answers;
    };
    const SimulationResult there = simulate(net, request, o);
    expect_same_results(here, there);
    EXPECT_GT(rounds, 2u);  // the warm-ups, then rounds of batches (and of path slices)
    EXPECT_GT(asked, there.paths / 512);
  }
  // A coin tossed once, then a walk on the side it fell: batches stay in different closed
  // classes, so longer batches do not narrow the interval and the rounds double the batches
  // instead; the new ones replay fewer lengths.
  const Net coin = testing::net_from_yaml(R"(
places: {start: 1, h1: 0, h2: 0, t1: 0, t2: 0}
transitions:
  heads_up: {rate: 1, in: {start: 1}, out: {h1: 1}}
  tails_up: {rate: 1, in: {start: 1}, out: {t1: 1}}
  h12: {rate: 1, in: {h1: 1}, out: {h2: 1}}
  h21: {rate: 0.5, in: {h2: 1}, out: {h1: 1}}
  t12: {rate: 1, in: {t1: 1}, out: {t2: 1}}
  t21: {rate: 9, in: {t2: 1}, out: {t1: 1}}
)");
  SimulationRequest toss;
  toss.measures.push_back(parse_measure_assignment("up=#h2 + #t2 > 0", coin));
  SimulationOptions c;
  c.width = 0.08;
  const SimulationResult here = simulate(coin, toss, c);
  EXPECT_GE(here.batches, 128u);
  const SimulationPieces coin_pieces(coin, toss, c);
  c.remote = [&](const std::vector<std::string>& work) {
    std::vector<std::string> answers;
    for (const std::string& piece : work) answers.push_back(coin_pieces.run(piece));
    return answers;
  };
  expect_same_results(here, simulate(coin, toss, c));

  // Fewer answers than pieces: the work was stopped.
  SimulationOptions o;
  o.remote = [](const std::vector<std::string>&) { return std::vector<std::string>(); };
  EXPECT_TRUE(simulate(net, request, o).cancelled);
  const SimulationPieces pieces(net, request, o);
  tasknet::testing::expect_input_error(
      [&] { pieces.run("walk 3"); },
      "--slurm-task: error: 'walk 3' is not a piece of a simulation");
}

// Closed forms: P(stopped at t) for two stages of rate 0.1 is 1 − e^{−t/10}(1 + t/10); the mean
// time to notice is 10 + 10 + 1.
TEST(Simulate, IntervalsAsNarrowAsAskedAroundTheClosedForms) {
  const Net net = testing::net_from_yaml(kRollingBall);
  SimulationOptions o;
  o.width = 0.003;
  const SimulationResult r = simulate(net, rolling_ball_request(net), o);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(r.width_reached);
  EXPECT_EQ(r.paths % 512, 0u);  // whole slices
  for (std::size_t t = 0; t < 2; ++t) {
    const double time = t == 0 ? 5 : 20;
    const Estimate& e = r.measures[0].transient[0][t];
    EXPECT_LE(e.half_width(), 0.003);
    const double exact = 1 - std::exp(-time / 10) * (1 + time / 10);
    EXPECT_LE(e.low, exact);
    EXPECT_GE(e.high, exact);
  }
  const Estimate& mean = r.queries[1].estimate;
  EXPECT_LE(mean.half_width(), 0.003 * 21);
  EXPECT_LE(mean.low, 21.0);
  EXPECT_GE(mean.high, 21.0);
  // In the long run everything has stopped: no batch sees anything else.
  EXPECT_EQ(r.measures[0].steady[0].value, 1.0);
  EXPECT_EQ(r.measures[1].steady[0].value, 0.0);
}

TEST(Simulate, ChernoffHoeffdingFixesThePathsInAdvance) {
  const Net net = testing::net_from_yaml(kRollingBall);
  SimulationRequest request;
  request.steady = false;
  request.queries.push_back(parse_query("P=? [F<=30 seen]", net));
  SimulationOptions o;
  o.width = 0.02;
  o.bound = WidthBound::kChernoff;
  const SimulationResult r = simulate(net, request, o);
  // ⌈ln(2 / 0.01) / (2 · 0.02²)⌉
  EXPECT_EQ(r.paths, 6623u);
  EXPECT_EQ(r.paths, chernoff_hoeffding_paths(0.02, 0.99));
  const Estimate& e = r.queries[0].estimate;
  EXPECT_NEAR(e.value - e.low, std::sqrt(std::log(200.0) / (2 * 6623.0)), 1e-12);
}

// A loop of immediate transitions that never lets time pass: the paths cannot go on.
TEST(Simulate, ATimelessTrapStopsThePathsWithAClearReason) {
  const Net net = testing::net_from_yaml(R"(
places: {a: 1, b: 0, c: 0}
transitions:
  go: {rate: 1, in: {a: 1}, out: {b: 1}}
  there: {weight: 1, in: {b: 1}, out: {c: 1}}
  back: {weight: 1, in: {c: 1}, out: {b: 1}}
)");
  SimulationRequest request;
  request.measures.push_back(parse_measure_assignment("b=#b > 0", net));
  request.times = {2};
  const SimulationResult r = simulate(net, request, {});
  EXPECT_EQ(r.error,
            "a path fired 1000000 immediate transitions in a row without time passing: a vanishing "
            "loop it does not leave (a timeless trap)");
  EXPECT_TRUE(r.measures.empty());
}

// P=? [F psi] where psi is never reached and the net never stops: without a horizon the paths
// do not end; with one, every path is cut undecided and the interval says so.
TEST(Simulate, UnboundedQuestionsWhosePathsNeverEndNeedAHorizon) {
  const Net net = testing::net_from_yaml(R"(
places: {a: 1, b: 0, never: 0}
transitions:
  there: {rate: 2, in: {a: 1}, out: {b: 1}}
  back: {rate: 2, in: {b: 1}, out: {a: 1}}
)");
  SimulationRequest request;
  request.steady = false;
  request.queries.push_back(parse_query("P=? [F never]", net));
  SimulationOptions o;
  o.paths = 100;
  o.max_path_events = 10000;
  const SimulationResult r = simulate(net, request, o);
  EXPECT_TRUE(r.needs_horizon);
  EXPECT_EQ(r.error,
            "a path of an unbounded question ran 10000 firings without deciding it: its paths do "
            "not end");
  o.horizon = 5;
  const SimulationResult cut = simulate(net, request, o);
  ASSERT_TRUE(cut.error.empty()) << cut.error;
  const Estimate& e = cut.queries[0].estimate;
  EXPECT_EQ(e.undecided, 100u);
  EXPECT_EQ(e.value, 0.0);
  EXPECT_EQ(e.low, 0.0);
  EXPECT_EQ(e.high, 1.0);
}

// A path that ends in a deadlock without reaching psi: P(F psi) < 1 and the mean time is infinite.
TEST(Simulate, AMeanTimeIsInfiniteWhenSomePathEndsWithoutTheTarget) {
  const Net net = testing::net_from_yaml(R"(
places: {start: 1, goal: 0, dead: 0}
transitions:
  win: {rate: 3, in: {start: 1}, out: {goal: 1}}
  lose: {rate: 1, in: {start: 1}, out: {dead: 1}}
)");
  SimulationRequest request;
  request.steady = false;
  request.queries.push_back(parse_query("T=? [F goal]", net));
  request.queries.push_back(parse_query("P=? [F goal]", net));
  SimulationOptions o;
  o.paths = 2000;
  const SimulationResult r = simulate(net, request, o);
  ASSERT_TRUE(r.error.empty());
  EXPECT_TRUE(r.queries[0].estimate.infinite);
  EXPECT_TRUE(std::isinf(r.queries[0].estimate.value));
  EXPECT_LE(r.queries[1].estimate.low, 0.75);
  EXPECT_GE(r.queries[1].estimate.high, 0.75);
}

TEST(Simulate, OptionsThatMeanNothingAreRefusedNamingTheOption) {
  const auto refused = [](auto change, const std::string& message) {
    SimulationOptions o;
    change(o);
    tasknet::testing::expect_input_error([&] { check_simulation_options(o); }, message);
  };
  refused([](SimulationOptions& o) { o.confidence = 1.5; },
          "--confidence: error: must be a number in (0, 1), such as 0.99; not 1.5");
  refused([](SimulationOptions& o) { o.width = 0; },
          "--width: error: must be a number in (0, 1), such as 0.001; not 0");
  refused([](SimulationOptions& o) { o.paths = 0; }, "--paths: error: must be at least 1");
  refused([](SimulationOptions& o) { o.horizon = std::nan(""); },
          "--horizon: error: must be a finite time > 0; not nan");
  refused([](SimulationOptions& o) { o.batches = 1; },
          "--batches: error: must be at least 2 (an interval needs two batches)");
}

}  // namespace
}  // namespace tasknet::analysis
