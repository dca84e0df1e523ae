// The hostile-input corpus: malformed, oversized and malicious scenario, model, net, field,
// experiment and trace files, each given to the `tasknet` command a user would run on it. Every
// one must be refused with its file:line and the exact message in NAME.expected ({file} stands for
// the file's path, {dir} for its folder), with a documented exit status, within 1 s and 100 MB,
// leaving nothing behind.
//
// tests/data/bad holds the nets (also read by the analysis unit tests); tests/data/hostile/KIND the
// rest (a folder inside holds files the cases refer to).
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/process.hpp"

namespace tasknet {
namespace {

namespace fs = std::filesystem;

const fs::path kData = fs::path(TASKNET_SOURCE_DIR) / "tests" / "data";
const std::string kPass = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml";

struct Case {
  std::string kind;  // net, scenario, model, field, experiment, trace
  fs::path file;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.kind << " " << c.file.filename().string();
}

std::vector<Case> corpus() {
  std::vector<Case> out;
  auto add = [&](const std::string& kind, const fs::path& dir) {
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().extension() != ".expected")
        out.push_back({kind, fs::canonical(e.path())});
  };
  add("net", kData / "bad");
  for (const char* kind : {"scenario", "model", "field", "experiment", "trace"})
    add(kind, kData / "hostile" / kind);
  std::sort(out.begin(), out.end(), [](const Case& a, const Case& b) {
    return std::tie(a.kind, a.file) < std::tie(b.kind, b.file);
  });
  return out;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// The command a user would run on the file; `work` is an empty directory of the test's own.
std::vector<std::string> command_for(const Case& c, const fs::path& work) {
  const std::string file = c.file.string();
  if (c.kind == "net" || c.kind == "scenario") return {TASKNET_BINARY, "analyse", file};
  if (c.kind == "model") {
    // The model beside a scenario that names it (a model outside the scenario's folder is
    // reported without its content, so the case would not test the model reader).
    const fs::path scenario = work / "scenario.yaml";
    fs::copy_file(c.file, work / c.file.filename());
    std::ofstream(scenario) << "format: tasknet-scenario/1\nmodels: [" << c.file.filename().string()
                            << "]\nbase: M\n";
    return {TASKNET_BINARY, "analyse", scenario.string()};
  }
  if (c.kind == "field")
    return {TASKNET_BINARY,         "launch", kPass, "--world", "ode", "--field", file, "--out",
            (work / "run").string()};
  if (c.kind == "experiment")
    return {TASKNET_BINARY, "experiment", file, "--out", (work / "sweep").string()};
  return {TASKNET_BINARY, "trace", "check", file, "--scenario", kPass};
}

class HostileInput : public ::testing::TestWithParam<Case> {};

TEST_P(HostileInput, IsRefusedWithItsFileAndLineQuicklyAndLeavesNothing) {
  const Case& c = GetParam();
  const fs::path work =
      testing::fresh_directory("hostile-" + c.kind + "-" + c.file.stem().string());
  // A model is read from its copy in `work` (see command_for).
  const fs::path shown = c.kind == "model" ? work / c.file.filename() : c.file;
  std::string expected = trimmed(slurp(c.file.string() + ".expected"));
  ASSERT_FALSE(expected.empty()) << "no " << c.file << ".expected";
  for (std::size_t at; (at = expected.find("{file}")) != std::string::npos;)
    expected.replace(at, 6, shown.string());
  for (std::size_t at; (at = expected.find("{dir}")) != std::string::npos;)
    expected.replace(at, 5, shown.parent_path().string());
  const auto start = std::chrono::steady_clock::now();
  const testing::ProcessResult r =
      testing::run_process(command_for(c, work), std::chrono::seconds(20));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  rusage usage{};
  ::getrusage(RUSAGE_CHILDREN, &usage);  // this test's only child: its peak resident memory

  EXPECT_FALSE(r.timed_out);
  // 1 (bad input), 2 (bad command line) or 3 (could not complete) — never a signal (≥ 128).
  EXPECT_TRUE(r.exit_code >= 1 && r.exit_code <= 3) << "exit " << r.exit_code << "\n" << r.err;
  // The diagnostic is the first line on stderr (a hint may follow).
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')), expected) << r.err;
  EXPECT_LE(seconds, 1.0);
  EXPECT_LE(usage.ru_maxrss, 100 * 1024) << "peak resident kB";  // ru_maxrss is in kB
  // Nothing half-written: no run or sweep directory with results in it.
  EXPECT_FALSE(fs::exists(work / "run" / "results.json"));
  EXPECT_FALSE(fs::exists(work / "run" / "config.json"));
  EXPECT_FALSE(fs::exists(work / "sweep" / "results.json"));
  fs::remove_all(work);
}

INSTANTIATE_TEST_SUITE_P(Corpus, HostileInput, ::testing::ValuesIn(corpus()), [](const auto& info) {
  std::string name = info.param.kind + "_" + info.param.file.filename().string();
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name;
});

// A PNML chain of `places` places with a token at its start; `leaving`: a last transition takes it
// away (the net no longer conserves its tokens).
void write_chain(const fs::path& file, int places, bool leaving) {
  std::ofstream out(file);
  out << "<?xml version=\"1.0\"?>\n<pnml xmlns=\"http://www.pnml.org/version-2009/grammar/pnml\">"
         "<net id=\"chain\" type=\"http://www.pnml.org/version-2009/grammar/ptnet\"><page "
         "id=\"g\">\n<place id=\"p0\"><initialMarking><text>1</text></initialMarking></place>\n";
  for (int i = 1; i < places; ++i) out << "<place id=\"p" << i << "\"/>\n";
  for (int i = 0; i + 1 < places; ++i)
    out << "<transition id=\"t" << i << "\"/><arc id=\"a" << i << "\" source=\"p" << i
        << "\" target=\"t" << i << "\"/><arc id=\"b" << i << "\" source=\"t" << i << "\" target=\"p"
        << i + 1 << "\"/>\n";
  if (leaving)
    out << "<transition id=\"leave\"/><arc id=\"z\" source=\"p" << places - 1
        << "\" target=\"leave\"/>\n";
  out << "</page></net></pnml>\n";
}

// A net too wide for packed markings: 300,000 places and a token walking them (the issue that
// ran out of memory at 4 GB), kept or leaving at the end, is answered within 20 s and 1 GB, and
// PRISM's state file, which would list 9e10 values, is refused rather than written.
TEST(HostileInputSize, AThreeHundredThousandPlaceNetIsAnsweredWithinTwentySecondsAndOneGB) {
  const fs::path work = testing::fresh_directory("wide-net");
  for (const bool leaving : {false, true}) {
    SCOPED_TRACE(leaving ? "leaving" : "kept");
    const fs::path net = work / "chain.pnml";
    write_chain(net, 300000, leaving);
    const auto start = std::chrono::steady_clock::now();
    const testing::ProcessResult r = testing::run_process(
        {TASKNET_BINARY, "analyse", net.string(), "--quiet"}, std::chrono::seconds(20));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_FALSE(r.timed_out);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_LE(seconds, 20.0);
    const std::string markings = leaving ? "300001 (300001" : "300000 (300000";
    const std::string edges = leaving ? "300000" : "299999";
    EXPECT_NE(
        r.out.find("markings     " + markings + " tangible, 0 vanishing), " + edges + " edges"),
        std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("bounds       safe (every place holds at most one token)"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find(std::string("deadlocks    1; closest [") + (leaving ? "" : "p299999") +
                         "] after t0 t1 t2"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("mean time to reach a closed class: " + edges + "\n"), std::string::npos)
        << r.out;
  }
  const testing::ProcessResult prism =
      testing::run_process({TASKNET_BINARY, "export", (work / "chain.pnml").string(), "--quiet",
                            "--to", "prism", "-o", (work / "chain").string()},
                           std::chrono::seconds(20));
  rusage usage{};
  ::getrusage(RUSAGE_CHILDREN, &usage);  // the largest of the runs' peaks
  EXPECT_LE(usage.ru_maxrss, 1024 * 1024) << "peak resident kB";
  EXPECT_EQ(prism.exit_code, 3) << prism.err;
  EXPECT_EQ(prism.err,
            "tasknet: error: PRISM's state file (.sta) lists every place of every state: 300001 "
            "states × 300000 places is 9e+10 values, more than the 2.5e+08 written at most\n");
  EXPECT_FALSE(fs::exists(work / "chain.sta"));
  fs::remove_all(work);
}

TEST(HostileInputCorpus, HasAtLeastSixtyFilesOfEveryKind) {
  const std::vector<Case> all = corpus();
  EXPECT_GE(all.size(), 60u);
  for (const char* kind : {"net", "scenario", "model", "field", "experiment", "trace"})
    EXPECT_GE(std::count_if(all.begin(), all.end(), [&](const Case& c) { return c.kind == kind; }),
              5)
        << kind;
}

}  // namespace
}  // namespace tasknet
