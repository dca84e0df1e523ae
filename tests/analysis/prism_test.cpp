// PRISM explicit files, parsed back with the grammar of PRISM's -importmodel format:
//   .sta: "(v1,...,vn)" then "i:(x1,...,xn)";  .tra: "n m" then "i j rate" (m lines, sorted);
//   .lab: 'k="name" ...' then "i: k1 k2".
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <map>
#include <regex>
#include <sstream>
#include <unsupported/Eigen/MatrixFunctions>

#include "tasknet/analysis/export.hpp"
#include "tasknet/analysis/queries.hpp"
#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

TEST(PrismExport, FilesParseBackToTheSameChain) {
  const Net net = testing::net_from_yaml(R"(
places: {queue: 0, free: 3, "odd-name": 1}
transitions:
  arrive: {rate: 1.5, in: [free], out: [queue]}
  serve: {rate: 2.0, in: [queue], out: [free]}
  choose: {weight: 1, in: ["odd-name"], out: [free]}
  hold: {rate: 0.5, in: [queue], out: [queue]}
)");
  AnalysisRequest request;
  request.measures.push_back(parse_measure_assignment("full=#queue == 4", net));
  const AnalysisResult r = analyse(net, request);
  ASSERT_TRUE(r.chain);
  const PrismFiles files = write_prism(r.graph, *r.chain, request.measures);

  std::istringstream sta(files.sta);
  std::string line;
  std::getline(sta, line);
  EXPECT_EQ(line, "(queue,free,odd_name)");
  const std::regex state_line(R"((\d+):\((\d+),(\d+),(\d+)\))");
  std::size_t states = 0;
  while (std::getline(sta, line)) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(line, m, state_line)) << line;
    EXPECT_EQ(std::stoul(m[1]), states);
    const Marking marking =
        r.graph.marking(r.chain->graph_state(static_cast<std::uint32_t>(states)));
    EXPECT_EQ(std::stoul(m[2]), marking[0]);
    EXPECT_EQ(std::stoul(m[3]), marking[1]);
    ++states;
  }
  EXPECT_EQ(states, r.chain->size());

  std::istringstream tra(files.tra);
  std::size_t n = 0, m = 0;
  tra >> n >> m;
  EXPECT_EQ(n, r.chain->size());
  std::vector<double> exit(n, 0.0);
  std::pair<std::size_t, std::size_t> previous{0, 0};
  for (std::size_t k = 0; k < m; ++k) {
    std::size_t i, j;
    double q;
    ASSERT_TRUE(tra >> i >> j >> q);
    EXPECT_NE(i, j);
    EXPECT_GT(q, 0);
    if (k) EXPECT_LT(previous, std::make_pair(i, j));  // sorted and merged
    previous = {i, j};
    exit[i] += q;
  }
  std::string rest;
  EXPECT_FALSE(tra >> rest);
  for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(exit[i], r.chain->exit_rate[i], 1e-12);

  std::istringstream lab(files.lab);
  std::getline(lab, line);
  EXPECT_EQ(line, "0=\"init\" 1=\"deadlock\" 2=\"full\"");
  std::map<std::size_t, std::vector<int>> labels;
  while (std::getline(lab, line)) {
    std::istringstream in(line);
    std::size_t state;
    char colon;
    in >> state >> colon;
    EXPECT_EQ(colon, ':');
    for (int id; in >> id;) labels[state].push_back(id);
  }
  std::size_t inits = 0;
  for (const auto& [s, ids] : labels) {
    if (std::find(ids.begin(), ids.end(), 0) != ids.end()) {
      ++inits;
      EXPECT_GT(r.chain->initial_distribution()[s], 0);
    }
    const bool full = std::find(ids.begin(), ids.end(), 2) != ids.end();
    EXPECT_EQ(full, r.graph.marking(r.chain->graph_state(static_cast<std::uint32_t>(s)))[0] == 4);
  }
  EXPECT_EQ(inits, 1u);
}

// The exported .tra and .srew, read back as PRISM reads them, give the reward queries' values by
// an independent route: the matrix exponential of the generator extended by the reward column,
// exp([[Q, r], [0, 0]] t), whose last column holds the integral of exp(Qs) r over [0, t]
// (Eigen's Padé approximation, accurate to about 1e-13 here; tolerance 1e-9).
TEST(PrismExport, StateRewardsGiveTheRewardQueriesValues) {
  const Net net = testing::net_from_yaml(R"(
places: {queue: 0, free: 3}
transitions:
  arrive: {rate: 1.5, in: [free], out: [queue]}
  serve: {rate: 2.0, in: [queue], out: [free]}
)");
  AnalysisRequest request;
  request.measures = {parse_measure_assignment("waiting=E[#queue]", net),
                      parse_measure_assignment("served=T(serve)", net)};
  const AnalysisResult r = analyse(net, request);
  ASSERT_TRUE(r.chain);
  const PrismFiles files = write_prism(r.graph, *r.chain);
  const std::size_t n = r.chain->size();
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(n, n);
  std::istringstream tra(files.tra);
  std::size_t states = 0, entries = 0;
  tra >> states >> entries;
  ASSERT_EQ(states, n);
  for (std::size_t k = 0; k < entries; ++k) {
    std::size_t i, j;
    double rate;
    ASSERT_TRUE(tra >> i >> j >> rate);
    q(i, j) += rate;
    q(i, i) -= rate;
  }
  Eigen::RowVectorXd initial = Eigen::RowVectorXd::Zero(n);
  initial(r.chain->initial.at(0).first) = 1;  // the "init" label's one state
  for (const Measure& m : request.measures) {
    std::istringstream srew(write_prism_state_rewards(r.graph, *r.chain, m));
    std::string header;
    std::getline(srew, header);
    EXPECT_EQ(header, "# Reward structure \"" + m.name + "\"");
    std::size_t rows = 0, nonzero = 0;
    srew >> rows >> nonzero;
    ASSERT_EQ(rows, n);
    Eigen::MatrixXd extended = Eigen::MatrixXd::Zero(n + 1, n + 1);
    extended.topLeftCorner(n, n) = q;
    for (std::size_t k = 0; k < nonzero; ++k) {
      std::size_t i;
      double value;
      ASSERT_TRUE(srew >> i >> value);
      extended(i, n) = value;
    }
    const double t = 1.5;
    const Eigen::MatrixXd e = (extended * t).exp();
    const double cumulative = (initial * e.topRightCorner(n, 1))(0, 0);
    const double instant = (initial * e.topLeftCorner(n, n) * extended.topRightCorner(n, 1))(0, 0);
    TransientOptions options;
    options.epsilon = 1e-13;
    auto value = [&](const std::string& text) {
      return evaluate_query(parse_query(text, net, {}, request.measures), r.graph, *r.chain, {},
                            options)
          .value;
    };
    EXPECT_NEAR(value("R{\"" + m.name + "\"}=? [C<=1.5]"), cumulative, 1e-9) << m.name;
    EXPECT_NEAR(value("R{\"" + m.name + "\"}=? [I=1.5]"), instant, 1e-9) << m.name;
    EXPECT_GT(cumulative, 0.1) << m.name;  // a check on something
  }
}

TEST(PrismExport, VariableNamesAreIdentifiers) {
  const Net net = testing::net_from_yaml("places: {\"1st\": 0, a.b: 0, a_b: 0}\n");
  EXPECT_EQ(prism_variable_names(net), (std::vector<std::string>{"p_1st", "a_b", "a_b_2"}));
}

TEST(ReachabilityDot, DrawsMarkingsAndRefusesHugeGraphs) {
  const Net net = testing::net_from_yaml(
      "places: {a: 1, b: 0}\ntransitions:\n  t: {rate: 1, in: [a], out: [b]}\n");
  const ExplorationResult r = explore(net);
  const std::string dot = write_reachability_dot(r.graph);
  EXPECT_NE(dot.find("s0 -> s1 [label=\"t\"]"), std::string::npos);
  EXPECT_NE(dot.find("peripheries=2"), std::string::npos);
  EXPECT_THROW(write_reachability_dot(r.graph, 1), std::length_error);
}

}  // namespace
}  // namespace tasknet::analysis
