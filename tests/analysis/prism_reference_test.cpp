// Every property form against PRISM 4.10: the cases of tests/data/prism (a model, its labels and
// reward structures, properties) with PRISM's results on the CTMC `tasknet export --to prism`
// writes for the same model (scripts/prism-reference regenerates them). Values agree to 1e-6
// (relative beyond 1): PRISM ran at -epsilon 1e-9 and TaskNet's transient bound is 1e-10 per
// value, its linear solves direct, so 1e-6 leaves a thousandfold margin over either tool's error
// while any wrong semantics (a bound off by one step, a missed vanishing path) moves values by far
// more on these models.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "tasknet/analysis/analyse.hpp"
#include "tasknet/analysis/net_io.hpp"
#include "tasknet/analysis/queries.hpp"
#include "tasknet/framework/scenario.hpp"

namespace tasknet::analysis {
namespace {

const std::string kSource = TASKNET_SOURCE_DIR;

struct Case {
  std::string name;
  std::optional<ScenarioNet> scenario;
  std::optional<Net> plain;
  QueryNames names;
  std::vector<std::string> properties;  // TaskNet's text
  std::vector<std::string> expected;    // PRISM's result, in order
  const Net& net() const { return scenario ? scenario->expanded.net : *plain; }
};

std::vector<std::string> strings(const YAML::Node& node) {
  std::vector<std::string> out;
  if (node)
    for (const auto& item : node) out.push_back(item.as<std::string>());
  return out;
}

// A label or reward written NAME=DEFINITION; a bare NAME is the scenario's own.
void add_names(Case& c, const YAML::Node& node) {
  for (const std::string& label : strings(node["labels"]))
    if (label.find('=') != std::string::npos)
      c.names.labels.push_back(parse_measure_assignment(label, c.net()));
  for (const std::string& reward : strings(node["rewards"]))
    if (reward.find('=') != std::string::npos)
      c.names.measures.push_back(parse_measure_assignment(reward, c.net()));
}

Case load_case(const std::filesystem::path& file) {
  const YAML::Node node = YAML::LoadFile(file.string());
  Case c;
  c.name = file.stem().string();
  const std::string model = kSource + "/" + node["model"].as<std::string>();
  if (is_scenario_file(model)) {
    c.scenario = build_scenario(load_scenario(model, strings(node["set"])));
    c.names = c.scenario->names;
  } else {
    NetReadOptions read;
    if (node["default_rate"]) read.default_rate = node["default_rate"].as<double>();
    c.plain = read_net_file(model, read);
  }
  add_names(c, node);
  for (const auto& p : node["properties"]) c.properties.push_back(p["tasknet"].as<std::string>());
  std::ifstream results(std::filesystem::path(file).replace_extension(".prism"));
  for (std::string line; std::getline(results, line);)
    if (!line.empty() && line[0] != '#') c.expected.push_back(line.substr(0, line.find('\t')));
  return c;
}

std::vector<std::filesystem::path> case_files() {
  std::vector<std::filesystem::path> out;
  for (const auto& entry : std::filesystem::directory_iterator(kSource + "/tests/data/prism"))
    if (entry.path().extension() == ".yaml") out.push_back(entry.path());
  std::sort(out.begin(), out.end());
  return out;
}

// PRISM prints "true"/"false" for a comparison or forall/exists, "Infinity", or a number.
void expect_prism_value(const QueryResult& r, const std::string& prism, const std::string& what) {
  if (prism == "true" || prism == "false") {
    ASSERT_TRUE(r.holds.has_value()) << what << ": PRISM says " << prism << ", TaskNet no verdict";
    EXPECT_EQ(*r.holds, prism == "true") << what;
    return;
  }
  if (prism == "Infinity") {
    EXPECT_TRUE(std::isinf(r.value) && r.value > 0) << what << ": " << r.value;
    return;
  }
  const double expected = std::stod(prism);
  EXPECT_NEAR(r.value, expected, 1e-6 * std::max(1.0, std::abs(expected)))
      << what << " (" << r.method << ")";
}

class PrismReference : public ::testing::TestWithParam<std::filesystem::path> {};

TEST_P(PrismReference, EveryFormGivesPrismsValue) {
  const std::filesystem::path& file = GetParam();
  const Case c = load_case(file);
  ASSERT_EQ(c.properties.size(), c.expected.size())
      << c.name << ": run scripts/prism-reference after changing its properties";
  ASSERT_GE(c.properties.size(), 25u) << c.name;
  AnalysisRequest request;
  request.qualitative = request.semiflows = false;
  const AnalysisResult r = analyse(c.net(), request);
  ASSERT_TRUE(r.chain) << c.name;
  for (std::size_t k = 0; k < c.properties.size(); ++k) {
    const std::string what = c.name + ": " + c.properties[k];
    const Query q = parse_query(c.properties[k], c.net(), {file.string(), 0}, c.names);
    expect_prism_value(evaluate_query(q, r.graph, *r.chain, request.solver, request.transient),
                       c.expected[k], what);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, PrismReference, ::testing::ValuesIn(case_files()),
                         [](const ::testing::TestParamInfo<std::filesystem::path>& info) {
                           return info.param.stem().string();
                         });

// The forms the cases must cover, so that a case edited down cannot leave one unchecked.
TEST(PrismReferenceCases, CoverEveryFormOnFourModels) {
  const auto files = case_files();
  ASSERT_EQ(files.size(), 4u);
  std::string all;
  for (const auto& file : files) {
    for (const std::string& p : load_case(file).properties) all += p + "\n";
  }
  for (const char* form : {"[F \"",
                           "[F<=",
                           "[F>=",
                           "[F[",
                           " U \"",
                           " U<=",
                           " U>=",
                           " U[",
                           "[G \"",
                           "[G<=",
                           "[G>=",
                           "[G[",
                           "[X ",
                           "S=? [",
                           "T=? [F",
                           "=? [C<=",
                           "=? [I=",
                           "=? [S]",
                           "}=? [F",
                           "P>=",
                           "P<",
                           "P>",
                           "S<",
                           "S>",
                           "}<",
                           "filter(max",
                           "filter(min",
                           "filter(avg",
                           "filter(sum",
                           "filter(count",
                           "filter(forall",
                           "filter(exists",
                           "filter(first"})
    EXPECT_NE(all.find(form), std::string::npos) << "no case checks " << form;
}

}  // namespace
}  // namespace tasknet::analysis
