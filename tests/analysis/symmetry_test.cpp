// Symmetry reduction: lumped values against closed forms and against the unreduced chain, the
// group found for measures that name one agent, and nets that are not symmetric at all.

#include "tasknet/analysis/symmetry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

// n identical machines fail (rate lambda) and wait for one repairman, who takes a waiting machine
// (immediate, chosen at random) and repairs it (rate mu). The number of machines down is a
// birth–death chain: pi_k ∝ n!/(n-k)! (lambda/mu)^k.
std::string machines(int n, double lambda, double mu, double odd_lambda = 0) {
  std::string places = "places:\n  free: 1\n";
  std::string transitions = "transitions:\n";
  for (int i = 1; i <= n; ++i) {
    const std::string m = "M" + std::to_string(i);
    const double rate = (i == n && odd_lambda > 0) ? odd_lambda : lambda;
    places += "  " + m + ".up: 1\n  " + m + ".down: 0\n  " + m + ".repairing: 0\n";
    transitions += "  " + m + ".fail: {rate: " + std::to_string(rate) + ", in: [" + m +
                   ".up], out: [" + m + ".down]}\n";
    transitions +=
        "  " + m + ".start: {weight: 1, in: [" + m + ".down, free], out: [" + m + ".repairing]}\n";
    transitions += "  " + m + ".end: {rate: " + std::to_string(mu) + ", in: [" + m +
                   ".repairing], out: [" + m + ".up, free]}\n";
  }
  return "name: machines\n" + places + transitions;
}

std::vector<std::string> names(int n) {
  std::vector<std::string> out;
  for (int i = 1; i <= n; ++i) out.push_back("M" + std::to_string(i));
  return out;
}

std::string down_count(int n) {
  std::string e;
  for (int i = 1; i <= n; ++i)
    e += (i > 1 ? " + " : "") + std::string("#M") + std::to_string(i) + ".down + #M" +
         std::to_string(i) + ".repairing";
  return e;
}

AnalysisResult analyse_with(const Net& net, const std::vector<Measure>& measures,
                            std::shared_ptr<const Symmetry> symmetry,
                            std::vector<double> times = {}) {
  AnalysisRequest request;
  request.measures = measures;
  request.times = std::move(times);
  request.solver.method = LinearMethod::kDirect;
  request.transient.epsilon = 1e-13;
  request.exploration.symmetry = std::move(symmetry);
  return analyse(net, request);
}

std::shared_ptr<const Symmetry> group_of(const Net& net, int n,
                                         const std::vector<Measure>& measures) {
  SymmetryRequirements keep;
  for (const Measure& m : measures) keep.add(m);
  return std::make_shared<const Symmetry>(Symmetry::find(net, names(n), keep));
}

TEST(Symmetry, RepairableMachinesLumpToTheClosedForm) {
  const int n = 5;
  const double lambda = 0.3, mu = 1.7;
  const Net net = testing::net_from_yaml(machines(n, lambda, mu));
  const std::vector<Measure> measures = {
      parse_measure_assignment("down=D[" + down_count(n) + "]", net)};
  const auto symmetry = group_of(net, n, measures);
  ASSERT_EQ(symmetry->description(), "S5 on {M1, M2, M3, M4, M5}");
  EXPECT_EQ(symmetry->group_order(), 120);
  const AnalysisResult reduced = analyse_with(net, measures, symmetry, {0.5, 2});
  const AnalysisResult full = analyse_with(net, measures, nullptr, {0.5, 2});
  ASSERT_TRUE(reduced.steady && full.steady);

  // Markings: all up; one machine in repair and any set of the others waiting (5·2^4, tangible);
  // the repairman free with 1..4 machines waiting (30 vanishing: a repair has just ended, or the
  // first machine has just failed). Orbits: 1 + 5 tangible (k = 1..5 down, one in repair), 4
  // vanishing.
  EXPECT_EQ(full.graph.size(), 1u + 80u + 30u);
  EXPECT_EQ(reduced.graph.size(), 1u + 5u + 4u);
  EXPECT_EQ(reduced.graph.represented_markings(), static_cast<double>(full.graph.size()));
  EXPECT_EQ(reduced.graph.represented_tangible(), static_cast<double>(full.graph.tangible_count()));

  std::vector<double> pi(n + 1);
  double total = 0;
  for (int k = 0; k <= n; ++k) {
    double falling = 1;
    for (int j = 0; j < k; ++j) falling *= n - j;
    pi[k] = falling * std::pow(lambda / mu, k);
    total += pi[k];
  }
  const MeasureResult& r = testing::measure(reduced, "down");
  const MeasureResult& f = testing::measure(full, "down");
  ASSERT_EQ(r.values.size(), static_cast<std::size_t>(n + 1));
  for (int k = 0; k <= n; ++k) {
    // A direct solve of 11 states: round-off only, far below 1e-12.
    EXPECT_NEAR(r.steady[k], pi[k] / total, 1e-12) << "k=" << k;
    EXPECT_NEAR(r.steady[k], f.steady[k], 1e-12) << "k=" << k;
    // Transient values carry the uniformisation's error bound 1e-13 per value.
    for (std::size_t t = 0; t < 2; ++t)
      EXPECT_NEAR(r.transient[k][t], f.transient[k][t], 1e-12) << "k=" << k << " t=" << t;
  }
}

TEST(Symmetry, AMeasureNamingOneMachineKeepsItApart) {
  const int n = 4;
  const Net net = testing::net_from_yaml(machines(n, 0.5, 2));
  const std::vector<Measure> measures = {
      parse_measure_assignment("first=#M1.down > 0", net),
      parse_measure_assignment("any=D[" + down_count(n) + "]", net)};
  const auto symmetry = group_of(net, n, measures);
  EXPECT_EQ(symmetry->description(), "S3 on {M2, M3, M4}");
  ASSERT_FALSE(symmetry->notes().empty());
  EXPECT_EQ(symmetry->notes()[0], "M1 and M2 are not interchanged: measure first tells them apart");
  const AnalysisResult reduced = analyse_with(net, measures, symmetry);
  const AnalysisResult full = analyse_with(net, measures, nullptr);
  EXPECT_LT(reduced.graph.size(), full.graph.size());
  EXPECT_EQ(reduced.graph.represented_markings(), static_cast<double>(full.graph.size()));
  EXPECT_NEAR(testing::measure(reduced, "first").steady[0],
              testing::measure(full, "first").steady[0], 1e-12);
  for (std::size_t k = 0; k <= static_cast<std::size_t>(n); ++k)
    EXPECT_NEAR(testing::measure(reduced, "any").steady[k], testing::measure(full, "any").steady[k],
                1e-12);
}

TEST(Symmetry, AThroughputOfOneMachineKeepsItApart) {
  const Net net = testing::net_from_yaml(machines(3, 0.5, 2));
  const std::vector<Measure> measures = {parse_measure_assignment("fails=T(M2.fail)", net)};
  const auto symmetry = group_of(net, 3, measures);
  EXPECT_EQ(symmetry->description(), "S2 on {M1, M3}");
  const AnalysisResult reduced = analyse_with(net, measures, symmetry);
  const AnalysisResult full = analyse_with(net, measures, nullptr);
  EXPECT_NEAR(testing::measure(reduced, "fails").steady[0],
              testing::measure(full, "fails").steady[0], 1e-12);
}

TEST(Symmetry, AMachineWithAnotherRateIsNotInterchanged) {
  const Net net = testing::net_from_yaml(machines(3, 0.5, 2, 0.9));
  const auto symmetry = group_of(net, 3, {});
  EXPECT_EQ(symmetry->description(), "S2 on {M1, M2}");
  EXPECT_EQ(symmetry->notes()[0],
            "M1 and M3 are not interchanged: transition M1.fail and M3.fail differ in their "
            "timing");
  const Net uneven = testing::net_from_yaml(machines(2, 0.5, 2, 0.9));
  EXPECT_TRUE(group_of(uneven, 2, {})->trivial());
}

// A transition that names two agents unevenly maps onto itself when they swap and still
// changes: it is named once ("changes its arcs"), not as two that differ.
TEST(Symmetry, ATransitionThatTreatsTwoAgentsUnevenlyIsNamedOnce) {
  const Net net = testing::net_from_yaml(R"(
places: {M1up: 1, M2up: 1, M1down: 0, M2down: 0}
transitions:
  M1.fail: {rate: 1, in: {M1up: 1}, out: {M1down: 1}}
  M2.fail: {rate: 1, in: {M2up: 1}, out: {M2down: 1}}
  watch: {rate: 1, in: {M1down: 1}, test: {M2up: 1}, out: {M1up: 1}}
)");
  const auto symmetry = group_of(net, 2, {});
  EXPECT_TRUE(symmetry->trivial());
  ASSERT_FALSE(symmetry->notes().empty());
  EXPECT_EQ(symmetry->notes()[0],
            "M1 and M2 are not interchanged: transition watch changes its arcs when they swap");
}

// The number of orbits of the graph's markings under every permutation of `agents`, by renaming
// place ids (each agent's name occurs as itself, e.g. "A1sees A2" → "A2seesA1").
std::size_t brute_force_orbits(const Net& net, const StateSpace& graph,
                               std::vector<std::string> agents) {
  std::vector<std::vector<PlaceIndex>> maps;
  std::vector<std::string> image = agents;
  std::sort(image.begin(), image.end());
  do {
    std::vector<PlaceIndex> map(net.place_count());
    for (PlaceIndex p = 0; p < net.place_count(); ++p) {
      std::string id = net.place(p).id, renamed;
      for (std::size_t i = 0; i < id.size();) {
        bool hit = false;
        for (std::size_t a = 0; a < agents.size() && !hit; ++a)
          if (id.compare(i, agents[a].size(), agents[a]) == 0) {
            renamed += image[a];
            i += agents[a].size();
            hit = true;
          }
        if (!hit) renamed += id[i++];
      }
      map[p] = *net.find_place(renamed);
    }
    maps.push_back(map);
  } while (std::next_permutation(image.begin(), image.end()));
  std::set<Marking> orbits;
  for (StateIndex s = 0; s < graph.size(); ++s) {
    const Marking m = graph.marking(s);
    Marking least;
    for (const auto& map : maps) {
      Marking moved(m.size());
      for (PlaceIndex p = 0; p < m.size(); ++p) moved[map[p]] = m[p];
      if (least.empty() || moved < least) least = moved;
    }
    orbits.insert(least);
  }
  return orbits.size();
}

TEST(Symmetry, AnOrderedPairOfAgentsIsPermutedAsAPair) {
  // Each agent watches each other one (places named by two agents, like "R1ObservesR2"): the
  // canonical form must break ties between agents by those places.
  std::string yaml = "name: watchers\nplaces:\n";
  std::string transitions = "transitions:\n";
  const std::vector<std::string> agents = {"A1", "A2", "A3"};
  for (const auto& a : agents) {
    yaml += "  " + a + ".on: 0\n  " + a + ".off: 1\n";
    transitions += "  " + a + ".up: {rate: 1, in: [" + a + ".off], out: [" + a + ".on]}\n";
    transitions += "  " + a + ".down: {rate: 2, in: [" + a + ".on], out: [" + a + ".off]}\n";
    for (const auto& b : agents) {
      if (a == b) continue;
      const std::string w = a + "sees" + b;
      yaml += "  " + w + ": 0\n  not_" + w + ": 1\n";
      transitions += "  " + w + ".look: {rate: 3, in: [not_" + w + "], test: [" + b +
                     ".on], out: [" + w + "]}\n";
      transitions += "  " + w + ".forget: {rate: 1, in: [" + w + "], inhibit: [" + b +
                     ".on], out: [not_" + w + "]}\n";
    }
  }
  const Net net = testing::net_from_yaml(yaml + transitions);
  std::string seen;
  for (const auto& a : agents)
    for (const auto& b : agents)
      if (a != b) seen += (seen.empty() ? "" : " + ") + std::string("#") + a + "sees" + b;
  const std::vector<Measure> measures = {
      parse_measure_assignment("seen=D[" + seen + "]", net),
      parse_measure_assignment("on=D[#A1.on + #A2.on + #A3.on]", net)};
  SymmetryRequirements keep;
  for (const Measure& m : measures) keep.add(m);
  const auto symmetry = std::make_shared<const Symmetry>(Symmetry::find(net, agents, keep));
  ASSERT_EQ(symmetry->description(), "S3 on {A1, A2, A3}");
  const AnalysisResult reduced = analyse_with(net, measures, symmetry);
  const AnalysisResult full = analyse_with(net, measures, nullptr);
  EXPECT_EQ(full.graph.size(), 512u);  // 3 bits per agent and 6 watch bits, all reachable
  // One state per orbit exactly: the orbits counted by renaming every full marking's places under
  // all six permutations (tied agents must be told apart by their watch places).
  EXPECT_EQ(reduced.graph.size(), brute_force_orbits(net, full.graph, agents));
  EXPECT_EQ(reduced.graph.represented_markings(), 512.0);
  for (const char* name : {"seen", "on"}) {
    const MeasureResult& r = testing::measure(reduced, name);
    const MeasureResult& f = testing::measure(full, name);
    ASSERT_EQ(r.values, f.values);
    for (std::size_t k = 0; k < r.steady.size(); ++k)
      EXPECT_NEAR(r.steady[k], f.steady[k], 1e-12) << name << " k=" << r.values[k];
  }
}

TEST(Symmetry, ADeadlockIsReachedByARealFiringSequence) {
  // Machines that break for good: the one deadlock has every machine broken; the reduced graph's
  // witness must be a sequence the real net can fire.
  std::string yaml = "name: wearing\nplaces:\n";
  std::string transitions = "transitions:\n";
  for (int i = 1; i <= 4; ++i) {
    const std::string m = "M" + std::to_string(i);
    yaml += "  " + m + ".new: 1\n  " + m + ".worn: 0\n  " + m + ".broken: 0\n";
    transitions += "  " + m + ".wear: {rate: 1, in: [" + m + ".new], out: [" + m + ".worn]}\n";
    transitions += "  " + m + ".break: {rate: 1, in: [" + m + ".worn], out: [" + m + ".broken]}\n";
  }
  const Net net = testing::net_from_yaml(yaml + transitions);
  const auto symmetry = std::make_shared<const Symmetry>(Symmetry::find(net, names(4), {}));
  AnalysisRequest request;
  request.steady = false;
  request.exploration.symmetry = symmetry;
  const AnalysisResult r = analyse(net, request);
  ASSERT_TRUE(r.logic);
  EXPECT_EQ(r.graph.size(), 15u);  // (new, worn, broken) counts summing to 4
  EXPECT_EQ(r.graph.represented_markings(), 81.0);
  EXPECT_EQ(r.logic->deadlocks, 1u);
  Marking m = net.initial_marking();
  for (TransitionIndex t : r.logic->deadlock_sequence) {
    ASSERT_TRUE(net.locally_enabled(t, m)) << net.transition(t).id;
    m = net.fire(t, m);
  }
  EXPECT_EQ(r.logic->deadlock_sequence.size(), 8u);
  for (int i = 1; i <= 4; ++i)
    EXPECT_EQ(m[*net.find_place("M" + std::to_string(i) + ".broken")], 1u);
}

}  // namespace
}  // namespace tasknet::analysis
