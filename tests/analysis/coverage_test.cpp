// The statistical engine's intervals mean what they say: over the differential corpus (the 200
// random GSPNs of differential_test.cpp) and the thesis scenarios, 99 % intervals contain the
// exact analysis's value in at least 97 % of more than a thousand checks — transient and
// steady-state measures, throughputs of exponential and immediate transitions, bounded and
// unbounded reachability, cumulative rewards and mean times. The exact values are TaskNet's own,
// which the differential test checks against a dense solver to 1e-9.
//
// Nominal coverage is 99 %; 97 % leaves room for the approximations that are not exact (the
// normal approximation of means from 4000 paths, batch means over 32 batches after a warm-up)
// while a wrong engine falls far below it: the same checks with one weight or rate of every net
// off by 10 % (the engine misreading one number) must fail.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "random_nets.hpp"
#include "tasknet/analysis/analyse.hpp"
#include "tasknet/analysis/queries.hpp"
#include "tasknet/framework/scenario.hpp"
#include "tasknet/statistical/simulate.hpp"
#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

using namespace random_nets;

struct Coverage {
  int checks = 0, inside = 0;
  std::vector<std::string> misses;

  void check(double exact, const Estimate& e, const std::string& what) {
    ++checks;
    // The exact values carry the solvers' error (1e-9 at most).
    constexpr double kSlack = 1e-9;
    const bool in = e.infinite ? std::isinf(exact)
                               : exact >= e.low - kSlack * std::max(1.0, std::fabs(exact)) &&
                                     exact <= e.high + kSlack * std::max(1.0, std::fabs(exact));
    if (in) {
      ++inside;
    } else if (misses.size() < 20) {
      char text[256];
      std::snprintf(text, sizeof text, "%s: exact %.9g, simulated %.6g [%.6g, %.6g]", what.c_str(),
                    exact, e.value, e.low, e.high);
      misses.emplace_back(text);
    }
  }
  double share() const { return checks ? static_cast<double>(inside) / checks : 0; }
  std::string report() const {
    std::string out = std::to_string(inside) + " of " + std::to_string(checks) + " inside";
    for (const std::string& m : misses) out += "\n  " + m;
    return out;
  }
};

SimulationOptions coverage_options(std::uint64_t seed) {
  SimulationOptions o;
  o.confidence = 0.99;
  o.paths = 20000;
  o.width = 0.02;  // the steady state's batches
  o.seed = seed;
  o.threads = 2;
  o.horizon = 20;
  return o;
}

// Every measure (at each time and in the long run) and query of `request`, exact against
// simulated on `simulated` (the same net, or a wrong one).
void compare(const Net& exact_net, const Net& simulated, AnalysisRequest request,
             const std::vector<std::string>& query_texts, const SimulationOptions& options,
             Coverage& coverage, const std::string& name) {
  std::vector<Query> queries;
  for (const std::string& q : query_texts)
    queries.push_back(parse_query(q, exact_net, {"coverage", 0}, request.measures));
  request.solver.tolerance = 1e-14;
  request.transient.epsilon = 1e-12;
  request.semiflows = false;
  const AnalysisResult exact = analyse(exact_net, request);
  ASSERT_TRUE(exact.chain) << name << ": " << exact.ctmc_error;
  ASSERT_TRUE(!exact.steady || exact.steady->converged()) << name;
  SimulationRequest sim;
  sim.steady = request.steady;
  sim.times = request.times;
  // The measures and queries parsed on the simulated net (its places and transitions are the
  // exact net's, in the same order).
  for (const Measure& m : request.measures)
    sim.measures.push_back(parse_measure(m.name, m.definition, simulated));
  for (const std::string& q : query_texts)
    sim.queries.push_back(parse_query(q, simulated, {"coverage", 0}, sim.measures));
  const SimulationResult r = simulate(simulated, sim, options);
  ASSERT_TRUE(r.error.empty()) << name << ": " << r.error;
  for (std::size_t i = 0; i < exact.measures.size(); ++i) {
    const MeasureResult& e = exact.measures[i];
    const SimulatedMeasure& s = r.measures[i];
    if (e.values.empty()) {
      if (request.steady)
        coverage.check(e.steady[0], s.steady[0], name + " " + e.measure.name + " steady");
      for (std::size_t t = 0; t < request.times.size(); ++t)
        coverage.check(e.transient[0][t], s.transient[0][t],
                       name + " " + e.measure.name + " t=" + std::to_string(request.times[t]));
    }
  }
  for (std::size_t q = 0; q < queries.size(); ++q) {
    const QueryResult v =
        evaluate_query(queries[q], exact.graph, *exact.chain, request.solver, request.transient,
                       exact.steady ? &*exact.steady : nullptr);
    coverage.check(v.value, r.queries[q].estimate, name + " " + queries[q].text);
  }
}

// The number of a net that an engine misreading it would get wrong visibly: the weight of the
// first immediate transition that shares an input place with another one of its priority (the
// weights of a conflict), or else the first exponential rate.
RandomTransition& wrong_number(RandomNet& net) {
  for (RandomTransition& t : net.transitions)
    for (const RandomTransition& u : net.transitions) {
      if (&t == &u || !t.immediate || !u.immediate || t.priority != u.priority) continue;
      for (const random_nets::Arc& a : t.in)
        for (const random_nets::Arc& b : u.in)
          if (a.place == b.place) return t;
    }
  for (RandomTransition& t : net.transitions)
    if (!t.immediate) return t;
  return net.transitions.front();
}

// The corpus, with one number of each net off by `error` (1: as written, wrong_number).
Coverage random_corpus(double error) {
  Coverage coverage;
  int nets = 0;
  for (std::uint64_t seed = 1; nets < kNets && seed < 100000; ++seed) {
    const RandomNet random = generate(seed);
    Dense dense(random);
    try {
      dense.explore();
    } catch (const Unsuitable&) {
      continue;  // the differential test's selection: the same 200 nets
    }
    ++nets;
    RandomNet wrong = random;
    wrong_number(wrong).rate *= error;
    const Net net = testing::net_from_yaml(to_yaml(random));
    const Net simulated = testing::net_from_yaml(to_yaml(wrong));
    AnalysisRequest request;
    std::vector<std::string> measures = {"tokens=E[#p0]", "marked=#p1 >= 1"};
    for (std::size_t t = 0; t < random.transitions.size(); ++t)
      measures.push_back("x" + std::to_string(t) + "=T(t" + std::to_string(t) + ")");
    for (const auto& m : measures) request.measures.push_back(parse_measure_assignment(m, net));
    request.times = kTimes;
    compare(net, simulated, request,
            {"P=? [F<=1 #p0 >= 1]", "P=? [#p1 < 2 U<=2 #p0 >= 2]", "P=? [F #p1 >= 1]",
             "R{\"tokens\"}=? [C<=2]", "P=? [G<=1.5 #p0 < 2]", "P=? [F[0.5,1.5] #p1 >= 1]",
             "P=? [#p0 < 2 U[0.5,2] #p1 >= 1]", "P=? [X #p0 >= 1]", "R{\"tokens\"}=? [I=1]"},
            coverage_options(seed), coverage, "seed " + std::to_string(seed));
  }
  EXPECT_EQ(nets, kNets);
  return coverage;
}

TEST(Coverage, AnEngineWithOneWeightOffByTenPercentFailsTheCheck) {
  const Coverage c = random_corpus(1.1);
  std::printf("random corpus, one weight or rate ×1.1: %.4f inside (%d checks)\n", c.share(),
              c.checks);
  EXPECT_LT(c.share(), 0.97);
}

// The thesis's scenarios: the PASS over rows of Table 6.2 and with bursts of loss, Score_Goal,
// the coordinated soccer in its three cases, each with its own measures (steady state and
// transient) and queries.
Coverage thesis_scenarios() {
  Coverage coverage;
  struct Case {
    std::string file;
    std::vector<std::string> sets;
    std::vector<double> times;
    std::vector<std::string> queries;
  };
  const std::vector<Case> cases = {
      {"pass.yaml", {"row=1"}, {1, 5}, {"P=? [F<=5 #action.R2StandBy > 0]"}},
      {"pass.yaml",
       {"row=3"},
       {2, 4},
       {"T=? [F #action.R2StandBy > 0]", "P=? [F #action.R2StandBy > 0]"}},
      {"pass.yaml", {"row=5", "comm.loss=0.3"}, {1, 3}, {}},
      {"pass.yaml", {"comm.burst=0.3:3"}, {2}, {"P=? [F<=3 #action.R2StandBy > 0]"}},
      {"pass_probabilistic.yaml", {}, {2, 6}, {}},
      {"score_goal.yaml", {}, {5, 20}, {}},
      {"score_goal_observation.yaml", {}, {10}, {}},
      {"coordinated_soccer.yaml", {"case=A"}, {}, {}},
      {"coordinated_soccer.yaml", {"case=B"}, {10}, {}},
      {"coordinated_soccer.yaml", {"case=C"}, {5}, {}},
      {"coordinated_soccer.yaml", {"case=B", "robots=2"}, {}, {}},
  };
  std::uint64_t seed = 700;
  for (const Case& c : cases) {
    const Scenario scenario =
        load_scenario(std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/" + c.file, c.sets);
    const ScenarioNet net = build_scenario(scenario);
    AnalysisRequest request;
    request.measures = net.measures;
    request.times = c.times;
    SimulationOptions options = coverage_options(++seed);
    options.paths.reset();
    options.width = 0.005;
    std::string name = c.file;
    for (const std::string& set : c.sets) name += " " + set;
    compare(net.expanded.net, net.expanded.net, request, c.queries, options, coverage, name);
  }
  return coverage;
}

TEST(Coverage, NinetyNinePercentIntervalsHoldTheExactValueOverTheCorpusAndTheThesisScenarios) {
  const Coverage corpus = random_corpus(1.0);
  const Coverage thesis = thesis_scenarios();
  std::printf("random corpus: %s\nthesis scenarios: %s\n", corpus.report().c_str(),
              thesis.report().c_str());
  const int checks = corpus.checks + thesis.checks;
  const double share = static_cast<double>(corpus.inside + thesis.inside) / checks;
  std::printf("together: %.4f of %d checks inside\n", share, checks);
  EXPECT_GE(checks, 1000);
  EXPECT_GE(thesis.checks, 50);
  EXPECT_GE(share, 0.97);
}

}  // namespace
}  // namespace tasknet::analysis
