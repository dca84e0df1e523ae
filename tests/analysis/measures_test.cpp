#include <gtest/gtest.h>

#include "support/expect_error.hpp"
#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

const char* kNet = R"(
places:
  p.BallOppGoal: 0
  p.NOT_BallOppGoal: 1
  action.R1CatchBall: 1
  a.R2CatchBall: 1
  queue: 3
transitions:
  score: {rate: 1, in: [p.NOT_BallOppGoal], out: [p.BallOppGoal]}
)";

double eval(const std::string& text, const Net& net) {
  const Expression e = Expression::parse(text, net);
  const Marking m = net.initial_marking();
  return e.evaluate(m.data());
}

TEST(Expression, CountsComparisonsAndLogic) {
  const Net net = testing::net_from_yaml(kNet);
  EXPECT_EQ(eval("#queue", net), 3);
  EXPECT_EQ(eval("#queue * 2 - 1", net), 5);
  EXPECT_EQ(eval("#queue >= 3", net), 1);
  EXPECT_EQ(eval("#queue == 2", net), 0);
  EXPECT_EQ(eval("#queue != 2 && !BallOppGoal", net), 1);
  EXPECT_EQ(eval("BallOppGoal || NOT_BallOppGoal", net), 1);
  // PRISM's spellings: '&', '|' and '='.
  EXPECT_EQ(eval("#queue = 3 & !BallOppGoal", net), 1);
  EXPECT_EQ(eval("BallOppGoal & NOT_BallOppGoal", net), 0);
  EXPECT_EQ(eval("BallOppGoal | NOT_BallOppGoal & #queue = 2", net), 0);
  EXPECT_EQ(eval("BallOppGoal | NOT_BallOppGoal", net), 1);
  EXPECT_EQ(eval("#action.R1CatchBall + #action.R2CatchBall >= 2", net), 1);
  EXPECT_EQ(eval("#p.BallOppGoal > 0", net), 0);
  EXPECT_EQ(eval("-#queue < 0", net), 1);
  EXPECT_EQ(eval("(#queue - 1) * (#queue - 3) == 0", net), 1);
  EXPECT_TRUE(Expression::parse("#queue > 1", net).is_condition());
  EXPECT_FALSE(Expression::parse("#queue + 1", net).is_condition());
}

void expect_error(const std::string& text, const std::string& message) {
  const Net net = testing::net_from_yaml(kNet);
  tasknet::testing::expect_input_error(
      [&] {
        Expression::parse(text, net, {"--measure", 0});
      },
      message, text);
}

TEST(Expression, RejectsMalformedInputWithPosition) {
  expect_error("#qeue > 0",
               "--measure: error: in expression '#qeue > 0' at column 2: unknown place 'qeue' "
               "(did you mean queue?)");
  // Nothing is suggested for a name that shares too little with any place.
  expect_error("#zz > 0",
               "--measure: error: in expression '#zz > 0' at column 2: unknown place 'zz'");
  expect_error(
      "#queue >",
      "--measure: error: in expression '#queue >' at column 9: unexpected end of expression");
  expect_error("#queue && BallOppGoal",
               "--measure: error: in expression '#queue && BallOppGoal' at column 22: '&&' needs "
               "conditions on both "
               "sides, not numbers");
  expect_error("(#queue > 1",
               "--measure: error: in expression '(#queue > 1' at column 12: expected ')'");
  expect_error("#queue > 1 )",
               "--measure: error: in expression '#queue > 1 )' at column 12: unexpected ')'");
  expect_error(
      "CatchBall",
      "--measure: error: in expression 'CatchBall' at column 1: unknown place 'CatchBall'");
}

// The place ids the output prints (an expanded net's "R1Command:a.R1StandBy") are names a measure
// can use as they are.
TEST(Expression, APrintedPlaceIdWithItsInstancePrefixIsAName) {
  const Net net = testing::net_from_yaml(R"(
places:
  R1Command:a.R1StandBy: 1
  R1Command:a.R1Go: 0
transitions:
  go: {rate: 1, in: [R1Command:a.R1StandBy], out: [R1Command:a.R1Go]}
)");
  EXPECT_EQ(eval("R1Command:a.R1StandBy", net), 1);
  EXPECT_EQ(eval("#R1Command:a.R1Go + #R1Command:a.R1StandBy", net), 1);
  EXPECT_EQ(eval("R1Command:a.R1Go || !R1Command:a.R1StandBy", net), 0);
}

TEST(Expression, DeepNestingAndHugeExpressionsAreRefusedNotAStackOverflow) {
  // 10,000 parentheses or 100,000 '!' used to overflow the stack (exit 139).
  const std::string parens = std::string(10000, '(') + "BallOppGoal" + std::string(10000, ')');
  expect_error(parens, "--measure: error: in expression '" + std::string(77, '(') +
                           "...' at column 202: nested more than 200 levels deep");
  const std::string nots = std::string(100000, '!') + "BallOppGoal";
  expect_error(nots, "--measure: error: in expression '" + std::string(77, '!') +
                         "...' at column 202: nested more than 200 levels deep");
  expect_error(std::string(100000, '-') + "#queue > 0",
               "--measure: error: in expression '" + std::string(77, '-') +
                   "...' at column 202: nested more than 200 levels deep");
  std::string sum = "#queue";
  for (int i = 0; i < 20000; ++i) sum += "+#queue";
  expect_error(sum + " > 0", "--measure: error: in expression '" + sum.substr(0, 77) +
                                 "...' at column 70001: more than 10000 terms; split the measure");
  // Within the limits both are fine: 200 levels, 10,000 terms.
  const Net net = testing::net_from_yaml(kNet);
  EXPECT_EQ(eval(std::string(199, '(') + "#queue" + std::string(199, ')'), net), 3);
  std::string fine = "#queue";
  for (int i = 1; i < 10000; ++i) fine += "+#queue";
  EXPECT_EQ(eval(fine, net), 30000);
}

TEST(Measure, ParsesKindsAndRejectsNumbersAsConditions) {
  const Net net = testing::net_from_yaml(kNet);
  EXPECT_EQ(parse_measure_assignment("g=BallOppGoal", net).kind, MeasureKind::kProbability);
  EXPECT_EQ(parse_measure_assignment("n=E[#queue]", net).kind, MeasureKind::kExpectation);
  EXPECT_EQ(parse_measure_assignment("d=D[#queue]", net).kind, MeasureKind::kDistribution);
  EXPECT_EQ(parse_measure_assignment("t=T(score)", net).kind, MeasureKind::kThroughput);
  const Measure m = parse_measure_assignment("two=#queue==2", net);
  EXPECT_EQ(m.name, "two");
  EXPECT_EQ(m.definition, "#queue==2");
  tasknet::testing::expect_input_error(
      [&] {
        parse_measure_assignment("n=#queue + 1", net, {"--measure", 0});
      },
      "--measure: error: measure 'n' is a number, not a condition; write E[#queue + 1] "
      "for its expected value");
  tasknet::testing::expect_input_error(
      [&] {
        parse_measure_assignment("t=T(kick)", net, {"--measure", 0});
      },
      "--measure: error: measure 't': unknown transition 'kick'");
  tasknet::testing::expect_input_error(
      [&] {
        parse_measure_assignment("no definition", net, {"--measure", 0});
      },
      "--measure: error: measure 'no definition' must be written NAME=DEFINITION");
}

TEST(Measure, ALabelCountsEveryPlaceWithIt) {
  // Two instances of one action (in two tasks) are distinct places with the same label.
  const Net net = testing::net_from_yaml(
      "places:\n  x: {initial: 1, label: a.R1StandBy}\n  y: {initial: 1, label: "
      "action.R1StandBy}\n  z: 0\n");
  EXPECT_EQ(eval("#action.R1StandBy", net), 2);
  EXPECT_EQ(eval("#a.R1StandBy", net), 2);
  EXPECT_EQ(eval("#x", net), 1);
}

TEST(TimeGrid, ParsesRangesAndLists) {
  EXPECT_EQ(parse_time_grid("0:1:0.25"), (std::vector<double>{0, 0.25, 0.5, 0.75, 1}));
  EXPECT_EQ(parse_time_grid("1,2,5"), (std::vector<double>{1, 2, 5}));
  tasknet::testing::expect_input_error(
      [&] {
        parse_time_grid("0:10", {"--times", 0});
      },
      "--times: error: time grid '0:10' must be START:STOP:STEP");
  tasknet::testing::expect_input_error(
      [&] {
        parse_time_grid("1,x", {"--times", 0});
      },
      "--times: error: time 'x' in '1,x' is not a number >= 0");
}

}  // namespace
}  // namespace tasknet::analysis
