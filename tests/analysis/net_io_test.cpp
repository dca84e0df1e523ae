#include <gtest/gtest.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>

#include "support/expect_error.hpp"
#include "support/process.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/analysis/yaml_input.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/framework/scenario.hpp"
#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

const char* kSample = R"(
format: tasknet-net/1
name: sample
description: every element kind once
places:
  p.SeeBall: 1
  p.NOT_SeeBall: 0
  queue: {initial: 2, label: buffer}
  a.R1StandBy: 1
transitions:
  lose: {rate: 0.25, in: [p.SeeBall], out: [p.NOT_SeeBall]}
  find: {rate: 1.5, server: infinite, in: {p.NOT_SeeBall: 1}, out: [p.SeeBall]}
  pick: {weight: 2, priority: 3, in: {queue: 2}, out: [queue], test: [a.R1StandBy], inhibit: {p.NOT_SeeBall: 1}}
)";

TEST(YamlNet, ReadsEveryElement) {
  const Net net = testing::net_from_yaml(kSample);
  EXPECT_EQ(net.name(), "sample");
  ASSERT_EQ(net.place_count(), 4u);
  EXPECT_EQ(net.place(0).parsed.kind, PlaceKind::kPredicate);
  EXPECT_TRUE(net.place(1).parsed.negated);
  EXPECT_EQ(net.place(2).label, "buffer");
  EXPECT_EQ(net.place(2).initial, 2u);
  EXPECT_EQ(net.place(3).parsed.kind, PlaceKind::kAction);
  const Transition& find = net.transition(*net.find_transition("find"));
  EXPECT_EQ(find.server, Server::kInfinite);
  EXPECT_EQ(find.rate, 1.5);
  const Transition& pick = net.transition(*net.find_transition("pick"));
  EXPECT_TRUE(pick.immediate());
  EXPECT_EQ(pick.weight, 2);
  EXPECT_EQ(pick.priority, 3);
  EXPECT_EQ(pick.inputs, (std::vector<Arc>{{2, 2}}));
  EXPECT_EQ(pick.tests, (std::vector<Arc>{{3, 1}}));
  EXPECT_EQ(pick.inhibitors, (std::vector<Arc>{{1, 1}}));
}

void expect_same_net(const Net& a, const Net& b) {
  ASSERT_EQ(a.place_count(), b.place_count());
  ASSERT_EQ(a.transition_count(), b.transition_count());
  for (PlaceIndex p = 0; p < a.place_count(); ++p) {
    EXPECT_EQ(a.place(p).id, b.place(p).id);
    EXPECT_EQ(a.place(p).label, b.place(p).label);
    EXPECT_EQ(a.place(p).initial, b.place(p).initial);
  }
  for (TransitionIndex t = 0; t < a.transition_count(); ++t) {
    const Transition &x = a.transition(t), &y = b.transition(t);
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.timing, y.timing);
    EXPECT_EQ(x.rate, y.rate);
    EXPECT_EQ(x.server, y.server);
    EXPECT_EQ(x.weight, y.weight);
    EXPECT_EQ(x.priority, y.priority);
    EXPECT_EQ(x.inputs, y.inputs);
    EXPECT_EQ(x.outputs, y.outputs);
    EXPECT_EQ(x.inhibitors, y.inhibitors);
    EXPECT_EQ(x.tests, y.tests);
  }
}

TEST(YamlNet, RoundTripsThroughEveryWriter) {
  const Net net = testing::net_from_yaml(kSample);
  expect_same_net(net, read_yaml_net(write_yaml_net(net), "again.yaml"));
  expect_same_net(net, read_pnml(write_pnml(net), "again.pnml"));
  expect_same_net(net, read_pnml(write_pipe_pnml(net), "again-pipe.pnml"));
}

TEST(YamlNet, RoundTripKeepsRatesExact) {
  const Net net =
      testing::net_from_yaml("places: {a: 1}\ntransitions:\n  t: {rate: 0.1, in: [a], out: [a]}\n");
  const Net again = read_pnml(write_pnml(net), "x.pnml");
  EXPECT_EQ(again.transition(0).rate, 0.1);
}

const char* kDecision = R"(
format: tasknet-net/1
name: choose
places: {ball: 1, near: 0, far: 0}
transitions:
  kick: {weight: 1, decision: shoot, in: [ball], out: [near]}
  dribble: {weight: 3, decision: shoot, in: [ball], out: [far]}
)";

// A decision is part of the net: TaskNet's PNML keeps it as YAML does (optimise reads either).
TEST(Pnml, KeepsDecisions) {
  const Net net = testing::net_from_yaml(kDecision);
  for (const Net& again : {read_yaml_net(write_yaml_net(net), "again.yaml"),
                           read_pnml(write_pnml(net), "again.pnml")}) {
    expect_same_net(net, again);
    EXPECT_EQ(again.transition(*again.find_transition("kick")).decision, "shoot");
    EXPECT_EQ(again.transition(*again.find_transition("dribble")).decision, "shoot");
  }
}

// An expanded scenario's ids are not XML names ('+', '~', '#'): TaskNet's PNML writes them
// escaped with the id itself in its <toolspecific>, so they read back unchanged; an escaped form
// that meets another id gets a suffix. PIPE keeps the escaped ids (and the ids as names).
TEST(Pnml, IdsThatAreNotXmlNamesReadBack) {
  const Net net = testing::net_from_yaml(R"(
format: tasknet-net/1
name: R1Team+R2Team
places: {"R1Get_Ball#2:a.R1Move2Ball": 1, "a+b": 0, a_x2B_b: 0, "1st": 0}
transitions:
  "Score_Goal.t3~1": {weight: 1, in: ["R1Get_Ball#2:a.R1Move2Ball"], out: ["a+b"]}
  t: {rate: 1, in: ["a+b"], out: [a_x2B_b, "1st"]}
)");
  const std::string pnml = write_pnml(net);
  EXPECT_NE(pnml.find("<place id=\"a_x2B_b.2\">"), std::string::npos) << pnml;
  EXPECT_NE(pnml.find("<place id=\"_x31_st\">"), std::string::npos) << pnml;
  const Net again = read_pnml(pnml, "again.pnml");
  expect_same_net(net, again);
  EXPECT_EQ(again.name(), "R1Team+R2Team");
  const Net pipe = read_pnml(write_pipe_pnml(net), "again-pipe.pnml");
  ASSERT_EQ(pipe.place_count(), 4u);
  EXPECT_EQ(pipe.place(0).id, "R1Get_Ball_x23_2:a.R1Move2Ball");
  EXPECT_EQ(pipe.place(0).label, "R1Get_Ball#2:a.R1Move2Ball");
  EXPECT_EQ(pipe.transition(0).outputs, net.transition(0).outputs);
}

TEST(Pnml, RefusesABadDecision) {
  const Net net = testing::net_from_yaml(kDecision);
  std::string one = write_pnml(net);
  const std::size_t second = one.rfind(" decision=\"shoot\"");
  ASSERT_NE(second, std::string::npos);
  one.erase(second, std::string(" decision=\"shoot\"").size());
  tasknet::testing::expect_input_error(
      [&] { read_pnml(one, "one.pnml"); },
      "one.pnml:16: error: decision 'shoot' has one alternative ('kick'); a decision chooses "
      "among two or more transitions");
  std::string spaced = write_pnml(net);
  spaced.replace(spaced.find("decision=\"shoot\""), 16, "decision=\"a b\"");
  tasknet::testing::expect_input_error(
      [&] { read_pnml(spaced, "spaced.pnml"); },
      "spaced.pnml:18: error: transition 'kick' has decision 'a b'; expected a name without "
      "spaces, control characters, ',', '=' or '~'");
  std::string twice = write_pnml(net);
  twice.replace(twice.find("decision=\"shoot\""), 16, "decision=\"shoot\" decision=\"other\"");
  tasknet::testing::expect_input_error([&] { read_pnml(twice, "twice.pnml"); },
                                       "twice.pnml:18: error: attribute 'decision' twice in "
                                       "<toolspecific>");
  std::string two_tools = write_pnml(net);
  const std::string tool = "<toolspecific tool=\"tasknet\" version=\"1\" decision=\"other\"/>";
  two_tools.insert(two_tools.find("</transition>"), tool);
  tasknet::testing::expect_input_error(
      [&] { read_pnml(two_tools, "second.pnml"); },
      "second.pnml:19: error: a second <toolspecific tool=\"tasknet\"> in <transition>; expected "
      "one");
  std::string timed = write_pnml(net);
  timed.replace(timed.find("timing=\"immediate\""), 18, "timing=\"exponential\"");
  tasknet::testing::expect_input_error(
      [&] { read_pnml(timed, "timed.pnml"); },
      "timed.pnml:18: error: 'decision' applies to immediate transitions only (transition 'kick' "
      "is exponential)");
}

TEST(Pnml, ReadsTheMccGrammarWithDefaultRate) {
  NetReadOptions options;
  options.default_rate = 2.5;
  const Net net = read_net_file(testing::data_dir() + "/mcc/Kanban-PT-00005/model.pnml", options);
  EXPECT_EQ(net.place_count(), 16u);
  EXPECT_EQ(net.transition_count(), 16u);
  for (const Transition& t : net.transitions()) {
    EXPECT_EQ(t.timing, Timing::kExponential);
    EXPECT_EQ(t.rate, 2.5);
  }
  EXPECT_EQ(net.place(*net.find_place("P1")).initial, 5u);
}

TEST(Pnml, ReadsPipeGspnDialect) {
  const std::string pipe = R"(<?xml version="1.0" encoding="ISO-8859-1"?>
<pnml>
<net id="Net-One" type="P/T net">
<token id="Default" enabled="true" red="0" green="0" blue="0"/>
<place id="P0"><name><value>P0</value></name><initialMarking><value>Default,2</value></initialMarking></place>
<place id="P1"><name><value>P1</value></name><initialMarking><value>Default,0</value></initialMarking></place>
<transition id="T0"><name><value>T0</value></name><rate><value>0.5</value></rate><timed><value>true</value></timed>
<infiniteServer><value>true</value></infiniteServer><priority><value>1</value></priority></transition>
<transition id="T1"><name><value>T1</value></name><rate><value>3</value></rate><timed><value>false</value></timed>
<infiniteServer><value>false</value></infiniteServer><priority><value>4</value></priority></transition>
<arc id="P0 to T0" source="P0" target="T0"><inscription><value>Default,1</value></inscription><type value="normal"/></arc>
<arc id="T0 to P1" source="T0" target="P1"><inscription><value>Default,1</value></inscription><type value="normal"/></arc>
<arc id="P1 to T1" source="P1" target="T1"><inscription><value>Default,2</value></inscription><type value="normal"/></arc>
<arc id="P0 to T1" source="P0" target="T1"><inscription><value>Default,1</value></inscription><type value="inhibitor"/></arc>
</net>
</pnml>)";
  const Net net = read_pnml(pipe, "pipe.xml");
  EXPECT_EQ(net.place(0).initial, 2u);
  const Transition& t0 = net.transition(0);
  EXPECT_EQ(t0.timing, Timing::kExponential);
  EXPECT_EQ(t0.rate, 0.5);
  EXPECT_EQ(t0.server, Server::kInfinite);
  const Transition& t1 = net.transition(1);
  EXPECT_EQ(t1.timing, Timing::kImmediate);
  EXPECT_EQ(t1.weight, 3);
  EXPECT_EQ(t1.priority, 4);
  EXPECT_EQ(t1.inputs, (std::vector<Arc>{{1, 2}}));
  EXPECT_EQ(t1.inhibitors, (std::vector<Arc>{{0, 1}}));
}

TEST(Dot, DrawsPlacesTransitionsAndArcKinds) {
  const std::string dot = write_dot(testing::net_from_yaml(kSample));
  EXPECT_NE(dot.find("digraph \"sample\""), std::string::npos);
  EXPECT_NE(dot.find("p2 -> t2 [label=\"2\"]"), std::string::npos);
  EXPECT_NE(dot.find("arrowhead=odot"), std::string::npos);
  EXPECT_NE(dot.find("style=dashed, dir=both"), std::string::npos);
  EXPECT_NE(dot.find("fillcolor=black"), std::string::npos);
}

// What the PNML reader passes over goes through the warning policy, with its line; strict makes
// the first one an error.
TEST(Pnml, UnknownElementsAreWarnedAboutNotDropped) {
  const std::string text = R"(<?xml version="1.0"?>
<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml">
  <net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet">
    <page id="p">
      <place id="a"><initialMarking><text>1</text></initialMarking></place>
      <referencePlace id="r" ref="a"/>
      <transition id="t"/>
      <arc id="e" source="a" target="t"/>
    </page>
    <fancyStuff/>
  </net>
</pnml>
)";
  std::vector<std::string> lines;
  WarningPolicy collect(false, [&](const std::string& line) { lines.push_back(line); });
  NetReadOptions options;
  options.warnings = &collect;
  const Net net = read_pnml(text, "w.pnml", options);
  EXPECT_EQ(net.place_count(), 1u);
  EXPECT_EQ(lines, (std::vector<std::string>{
                       "w.pnml:6: warning: <referencePlace> in <page> is not read (expected "
                       "place, transition, arc, page); it is ignored\n",
                       "w.pnml:10: warning: <fancyStuff> in <net> is not read (expected place, "
                       "transition, arc, page); it is ignored\n"}));
  EXPECT_EQ(collect.count(), 2u);
  WarningPolicy strict(true);
  options.warnings = &strict;
  tasknet::testing::expect_input_error(
      [&] { read_pnml(text, "w.pnml", options); },
      "w.pnml:6: error: <referencePlace> in <page> is not read (expected place, transition, arc, "
      "page); it is ignored (a warning; --strict makes it an error)");
}

TEST(NetFile, UnknownExtensionIsRejected) {
  tasknet::testing::expect_input_error(
      [&] { read_net_file("model.txt"); },
      "model.txt: error: unknown net file type '.txt'; expected .yaml, .yml, .pnml or .xml");
}

TEST(NetFile, MissingFileIsRejected) {
  tasknet::testing::expect_input_error([&] { read_net_file("/nonexistent/net.yaml"); },
                                       "/nonexistent/net.yaml: error: cannot open file");
}

// A file's format line is found whatever its encoding marks: the tools choose the scenario reader
// for a scenario saved with a byte-order mark or in UTF-16 (an editor's choice), as for plain.
TEST(YamlFormatLine, IsReadThroughByteOrderMarksAndUtf16) {
  const std::filesystem::path dir = tasknet::testing::fresh_directory("format_line");
  const std::string text = "# a comment\nformat: \"tasknet-scenario/1\"  # why\nname: x\n";
  auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    return (dir / name).string();
  };
  auto utf16 = [&](bool little) {
    std::string out = little ? "\xFF\xFE" : "\xFE\xFF";
    for (char c : text) out += little ? std::string{c, '\0'} : std::string{'\0', c};
    return out;
  };
  for (const std::string& file :
       {write("plain.yaml", text), write("bom.yaml", "\xEF\xBB\xBF" + text),
        write("le.yaml", utf16(true)), write("be.yaml", utf16(false))}) {
    EXPECT_EQ(yaml_format_line(file), "tasknet-scenario/1") << file;
    EXPECT_TRUE(is_scenario_file(file)) << file;
  }
  EXPECT_EQ(yaml_format_line(write("none.yaml", "name: x\n  format: inner\n")), "");
  EXPECT_FALSE(is_scenario_file(write("net.yaml", "format: tasknet-net/1\n")));
  EXPECT_EQ(yaml_format_line((dir / "missing.yaml").string()), "");
}

// A document of more nodes than any reader takes is refused while it is parsed, before yaml-cpp
// builds its tree (over a kilobyte a node: a net of 300,000 places took 1.7 GB before it was
// refused). 1.2 million list items must be refused without the process growing by 200 MB.
TEST(YamlInput, AHugeDocumentIsRefusedBeforeItIsBuilt) {
  std::string text = "items: [";
  for (int i = 0; i < 1200000; ++i) text += "0,";
  text += "0]\n";
  rusage before{};
  ::getrusage(RUSAGE_SELF, &before);
  tasknet::testing::expect_input_error(
      [&] { load_yaml_string(text, "huge.yaml"); },
      "huge.yaml:1: error: the document has more than 1000000 nodes (aliases counted)");
  rusage after{};
  ::getrusage(RUSAGE_SELF, &after);
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 200 * 1024) << "kB grown";
}

TEST(Text, FormatsShortestRoundTrip) {
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(3), "3");
  EXPECT_EQ(format_double(1e-6), "1e-06");
  EXPECT_EQ(parse_double("1e-06"), 1e-6);
  EXPECT_FALSE(parse_double("1.0x"));
  EXPECT_FALSE(parse_integer("1.5"));
}

// ---- The malformed-input corpus: tests/data/bad/NAME with the exact message in NAME.expected.

std::vector<std::string> bad_inputs() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(testing::data_dir() + "/bad"))
    if (e.path().extension() != ".expected") out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

class BadInput : public ::testing::TestWithParam<std::string> {};

TEST_P(BadInput, IsRejectedWithTheExactMessage) {
  const std::string path = testing::data_dir() + "/bad/" + GetParam();
  std::string expected(trim(read_text_file(path + ".expected")));
  expected.replace(expected.find("{file}"), 6, path);
  tasknet::testing::expect_input_error([&] { read_net_file(path); }, expected);
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(bad_inputs()), [](const auto& info) {
  std::string name = info.param;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
});

TEST(BadInput, CorpusHasAtLeastTwentyFiles) {
  EXPECT_GE(bad_inputs().size(), 20u);
}

}  // namespace
}  // namespace tasknet::analysis
