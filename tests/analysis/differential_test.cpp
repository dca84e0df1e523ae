// A differential test that keeps catching analysis bugs: small random GSPNs (exponential
// transitions with single and infinite servers, immediate transitions with weights and
// priorities, inhibitor and test arcs, multiplicities) solved by TaskNet and by a dense solver
// written here from the definitions of App. B alone:
//   - a marking is vanishing when an immediate transition is enabled; then only the enabled
//     immediates of the highest priority fire, each with probability weight / Σ weights;
//   - a tangible marking's exponential transitions race, rate λ (single server) or λ·degree
//     (infinite server), and the marking reached is resolved through the vanishing ones;
//   - the CTMC over the tangible markings is solved densely: transients by uniformization,
//     the long-run distribution as the limit of the uniformized chain's powers (repeated
//     squaring), throughputs as expected firings per unit time.
// Both must agree to 1e-9 on state counts, long-run and transient measures. The seed is printed on
// failure (TASKNET_DIFFERENTIAL_SEED=S reruns one net).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "random_nets.hpp"
#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

using namespace random_nets;

// ------------------------------------------------------------------ the comparison

// The measures compared: E[#p0], P(#p1 ≥ 1) (a condition), and the throughput of every transition.
struct Expected {
  double tokens, marked;
  std::vector<double> throughput;
};

Expected evaluate(const Dense& d, const std::vector<double>& pi, std::size_t transitions) {
  Expected e{0, 0, std::vector<double>(transitions, 0)};
  for (std::size_t i = 0; i < d.size(); ++i) {
    e.tokens += pi[i] * static_cast<double>(d.state(i)[0]);
    e.marked += pi[i] * (d.state(i)[1] >= 1 ? 1 : 0);
    for (std::size_t t = 0; t < transitions; ++t) e.throughput[t] += pi[i] * d.firing_rate(i, t);
  }
  return e;
}

// Values up to about 10 (tokens, rates): agreement to 1e-9 relative to max(1, |value|).
void expect_close(double tasknet, double dense, const std::string& what) {
  EXPECT_NEAR(tasknet, dense, 1e-9 * std::max(1.0, std::abs(dense))) << what;
}

// Compares one net; false when the net is not one the dense solver handles. `order` says how
// TaskNet explores the immediate transitions; `reduced` counts the nets where one order visits
// fewer vanishing markings than all of them.
bool compare(std::uint64_t seed, Interleavings order = Interleavings::kAll,
             int* reduced = nullptr) {
  const RandomNet random = order == Interleavings::kAll ? generate(seed) : generate_pair(seed);
  Dense dense(random);
  try {
    dense.explore();
  } catch (const Unsuitable&) {
    return false;
  }
  const std::string yaml = to_yaml(random);
  SCOPED_TRACE("seed " + std::to_string(seed) +
               " (TASKNET_DIFFERENTIAL_SEED=" + std::to_string(seed) + ")\n" + yaml);
  const Net net = testing::net_from_yaml(yaml);
  std::vector<std::string> measures = {"tokens=E[#p0]", "marked=#p1 >= 1"};
  for (std::size_t t = 0; t < random.transitions.size(); ++t)
    measures.push_back("x" + std::to_string(t) + "=T(t" + std::to_string(t) + ")");
  AnalysisRequest request;
  for (const auto& m : measures) request.measures.push_back(parse_measure_assignment(m, net));
  request.times = kTimes;
  request.solver.method = LinearMethod::kDirect;
  request.solver.tolerance = 1e-14;
  request.transient.epsilon = 1e-13;
  request.exploration.interleavings = order;
  const AnalysisResult r = analyse(net, request);
  EXPECT_TRUE(r.ctmc_error.empty()) << r.ctmc_error;
  // The dense solver solved it: TaskNet refusing it (a false "unbounded", a lost chain) is the
  // very bug this test looks for, not a net to pass over.
  EXPECT_EQ(r.status, ExplorationStatus::kComplete);
  if (!r.chain) {
    ADD_FAILURE() << "TaskNet has no chain for a net the dense solver solves";
    return true;
  }
  if (order == Interleavings::kOneOrder) {
    const ExplorationResult all = explore(net);
    EXPECT_EQ(r.graph.tangible_count(), all.graph.tangible_count());
    EXPECT_LE(r.graph.vanishing_count(), all.graph.vanishing_count());
    if (reduced && r.graph.vanishing_count() < all.graph.vanishing_count()) ++*reduced;
  }
  EXPECT_EQ(r.chain->size(), dense.size());
  auto check = [&](const Expected& e, auto value_of, const std::string& when) {
    expect_close(value_of(testing::measure(r, "tokens")), e.tokens, "E[#p0] " + when);
    expect_close(value_of(testing::measure(r, "marked")), e.marked, "P(#p1>=1) " + when);
    for (std::size_t t = 0; t < random.transitions.size(); ++t)
      expect_close(value_of(testing::measure(r, "x" + std::to_string(t))), e.throughput[t],
                   "T(t" + std::to_string(t) + ") " + when);
  };
  check(
      evaluate(dense, dense.long_run(), random.transitions.size()),
      [](const MeasureResult& m) { return m.steady.at(0); }, "in the long run");
  for (std::size_t k = 0; k < kTimes.size(); ++k)
    check(
        evaluate(dense, dense.transient(kTimes[k]), random.transitions.size()),
        [k](const MeasureResult& m) { return m.transient.at(0).at(k); },
        "at t=" + std::to_string(kTimes[k]));
  return true;
}

TEST(Differential, TwoHundredRandomGspnsAgreeWithADenseSolverToOneInABillion) {
  if (const char* one = std::getenv("TASKNET_DIFFERENTIAL_SEED")) {
    EXPECT_TRUE(compare(std::strtoull(one, nullptr, 10))) << "the dense solver cannot take it";
    return;
  }
  int compared = 0, immediates = 0, inhibitors = 0;
  for (std::uint64_t seed = 1; compared < kNets && seed < 100000; ++seed) {
    if (!compare(seed)) continue;
    ++compared;
    const RandomNet n = generate(seed);
    for (const auto& t : n.transitions) {
      immediates += t.immediate;
      inhibitors += !t.inhibit.empty();
    }
    if (HasFailure()) break;  // the first failing net, with its seed, is enough to read
  }
  EXPECT_EQ(compared, kNets);
  // The nets exercise what they are meant to.
  EXPECT_GT(immediates, kNets / 2);
  EXPECT_GT(inhibitors, kNets / 2);
}

// Pairs of random nets, often coupled by one transition, explored in one order of independent
// immediate transitions: the same tangible markings and every value as the definition gives it
// — also the throughputs of immediate transitions — while many nets visit fewer vanishing
// markings.
TEST(Differential, OneOrderOfIndependentImmediatesAgreesWithADenseSolverToo) {
  int compared = 0, reduced = 0;
  for (std::uint64_t seed = 1; compared < kNets && seed < 100000; ++seed) {
    if (!compare(seed, Interleavings::kOneOrder, &reduced)) continue;
    ++compared;
    if (HasFailure()) break;
  }
  EXPECT_EQ(compared, kNets);
  EXPECT_GE(reduced, 10) << "too few nets where the order matters to the exploration";
}

}  // namespace
}  // namespace tasknet::analysis
