// Nets whose boundedness depends on inhibitor arcs: the exploration must not take a growing
// marking for a proof of unboundedness, and every number must equal an independent computation
// (the reachability set and the generator built here from App. B's definitions, solved densely).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <queue>

#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

// produce adds 2 to Buffer unless Buffer ≥ 5; take removes 3 from Buffer while Busy is empty and
// makes Busy; work empties Busy. Buffer never exceeds 6.
const char* const kNet = R"(format: tasknet-net/1
name: inhibited_buffer
places: {Buffer: 0, Busy: 0}
transitions:
  produce: {rate: 1, out: {Buffer: 2}, inhibit: {Buffer: 5}}
  take: {rate: 2, in: {Buffer: 3}, inhibit: [Busy], out: [Busy]}
  work: {rate: 3, in: [Busy]}
)";

struct Independent {
  std::vector<std::pair<int, int>> states;  // (Buffer, Busy)
  Eigen::MatrixXd q;
};

// Breadth-first over (Buffer, Busy) with the three transitions' rules written out.
Independent independent() {
  Independent x;
  std::map<std::pair<int, int>, int> index;
  std::queue<std::pair<int, int>> todo;
  auto add = [&](std::pair<int, int> s) {
    if (index.emplace(s, static_cast<int>(x.states.size())).second) {
      x.states.push_back(s);
      todo.push(s);
    }
  };
  add({0, 0});
  std::vector<std::tuple<int, int, double>> edges;
  while (!todo.empty()) {
    const auto [b, busy] = todo.front();
    todo.pop();
    const int from = index[{b, busy}];
    std::vector<std::pair<std::pair<int, int>, double>> next;
    if (b < 5) next.push_back({{b + 2, busy}, 1.0});
    if (b >= 3 && busy == 0) next.push_back({{b - 3, 1}, 2.0});
    if (busy >= 1) next.push_back({{b, busy - 1}, 3.0});
    for (const auto& [s, rate] : next) {
      add(s);
      edges.emplace_back(from, index[s], rate);
    }
  }
  const int n = static_cast<int>(x.states.size());
  x.q = Eigen::MatrixXd::Zero(n, n);
  for (const auto& [i, j, rate] : edges) {
    x.q(i, j) += rate;
    x.q(i, i) -= rate;
  }
  return x;
}

TEST(InhibitorArcs, ABoundedNetIsNotCalledUnbounded) {
  const Net net = testing::net_from_yaml(kNet);
  const Independent x = independent();
  const std::vector<double> times = {0.5, 2, 10};
  const AnalysisResult r = testing::run(
      net, {"full=#Buffer >= 5", "busy=#Busy > 0", "buffer=E[#Buffer]", "rate=T(take)"}, times);
  ASSERT_EQ(r.status, ExplorationStatus::kComplete);
  EXPECT_FALSE(r.unbounded.has_value());
  EXPECT_EQ(r.graph.size(), x.states.size());
  // Steady state: π Q = 0, Σ π = 1, by a dense solve.
  const int n = static_cast<int>(x.states.size());
  Eigen::MatrixXd a = x.q.transpose();
  a.row(n - 1).setOnes();
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
  rhs(n - 1) = 1;
  const Eigen::VectorXd pi = a.fullPivLu().solve(rhs);
  double full = 0, busy = 0, buffer = 0, take = 0, max_buffer = 0;
  for (int i = 0; i < n; ++i) {
    const auto [b, u] = x.states[i];
    full += b >= 5 ? pi(i) : 0;
    busy += u > 0 ? pi(i) : 0;
    buffer += b * pi(i);
    take += b >= 3 && u == 0 ? 2 * pi(i) : 0;
    max_buffer = std::max<double>(max_buffer, b);
  }
  EXPECT_EQ(max_buffer, 6);
  EXPECT_NEAR(testing::measure(r, "full").steady[0], full, 1e-9);
  EXPECT_NEAR(testing::measure(r, "busy").steady[0], busy, 1e-9);
  EXPECT_NEAR(testing::measure(r, "buffer").steady[0], buffer, 1e-9);
  EXPECT_NEAR(testing::measure(r, "rate").steady[0], take, 1e-9);
  // Transients: p(t) = p(0) e^{Qt}, with e^{Qh} for h = t/4096 from its Taylor series (‖Qh‖ is
  // below 0.02, so 20 terms leave an error far below 1e-15 a step) and 4096 steps.
  for (std::size_t k = 0; k < times.size(); ++k) {
    Eigen::VectorXd p = Eigen::VectorXd::Zero(n);
    p(0) = 1;
    const int steps = 4096;
    const Eigen::MatrixXd qh = x.q * (times[k] / steps);
    Eigen::MatrixXd step = Eigen::MatrixXd::Identity(n, n), term = Eigen::MatrixXd::Identity(n, n);
    for (int j = 1; j <= 20; ++j) {
      term = term * qh / j;
      step += term;
    }
    for (int s = 0; s < steps; ++s) p = step.transpose() * p;
    double f = 0, e = 0;
    for (int i = 0; i < n; ++i) {
      f += x.states[i].first >= 5 ? p(i) : 0;
      e += x.states[i].first * p(i);
    }
    EXPECT_NEAR(testing::measure(r, "full").transient[0][k], f, 1e-9) << times[k];
    EXPECT_NEAR(testing::measure(r, "buffer").transient[0][k], e, 1e-9) << times[k];
  }
}

// An immediate of higher priority that more tokens would enable makes a growing loop no proof:
// `grow` adds a token to P while `stop` (priority 2, needs 3 tokens in P) is disabled; once P
// holds 3 tokens `stop` pre-empts `grow`, so P is bounded by 3.
TEST(InhibitorArcs, PrioritiesThatStopTheGrowthAreNoWitness) {
  const Net net = testing::net_from_yaml(R"(format: tasknet-net/1
name: stopped_by_priority
places: {P: 0, Stopped: 0}
transitions:
  grow: {weight: 1, priority: 1, out: [P], inhibit: [Stopped]}
  stop: {weight: 1, priority: 2, in: {P: 3}, inhibit: [Stopped], out: [Stopped]}
  rest: {rate: 1, in: [Stopped], out: [Stopped]}
)");
  const AnalysisResult r = testing::run(net, {"stopped=#Stopped > 0"});
  ASSERT_EQ(r.status, ExplorationStatus::kComplete);
  EXPECT_NEAR(testing::measure(r, "stopped").steady[0], 1.0, 1e-12);
}

// A truly unbounded net with an inhibitor elsewhere still gets its witness.
TEST(InhibitorArcs, AnUnboundedNetStillGetsItsWitness) {
  const Net net = testing::net_from_yaml(R"(format: tasknet-net/1
name: grows
places: {P: 0, Off: 0}
transitions:
  grow: {rate: 1, out: [P], inhibit: [Off]}
)");
  ExplorationOptions o;
  const ExplorationResult r = explore(net, o);
  EXPECT_EQ(r.status, ExplorationStatus::kUnbounded);
  ASSERT_TRUE(r.unbounded.has_value());
  EXPECT_EQ(net.place(r.unbounded->place).id, "P");
}

}  // namespace
}  // namespace tasknet::analysis
