// docs/tutorial.md as a user follows it: its files are configs/tutorial/'s, and each command of
// its console blocks, run in a copy of that folder, prints the lines the document shows (in
// order; a line "…" stands for any lines, a line ending in "…" for any line that starts so).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/process.hpp"

namespace tasknet {
namespace {

namespace fs = std::filesystem;
const std::string kSource = TASKNET_SOURCE_DIR;

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

struct FileBlock {
  std::string path, text;
};
struct Command {
  std::string line;  // after "$ "
  std::vector<std::string> expected;
};

// The document's `<!-- file: PATH -->` yaml blocks and its console blocks.
void parse_tutorial(std::vector<FileBlock>& files, std::vector<Command>& commands) {
  const std::vector<std::string> doc = lines_of(slurp(kSource + "/docs/tutorial.md"));
  for (std::size_t i = 0; i < doc.size(); ++i) {
    const std::string marker = "<!-- file: ";
    if (doc[i].rfind(marker, 0) == 0) {
      FileBlock f{doc[i].substr(marker.size(), doc[i].size() - marker.size() - 4), ""};
      ASSERT_EQ(doc.at(i + 1), "```yaml") << "line " << i + 2;
      for (i += 2; i < doc.size() && doc[i] != "```"; ++i) f.text += doc[i] + "\n";
      files.push_back(f);
    } else if (doc[i] == "```console") {
      for (++i; i < doc.size() && doc[i] != "```"; ++i) {
        if (doc[i].rfind("$ ", 0) == 0)
          commands.push_back({doc[i].substr(2), {}});
        else
          commands.back().expected.push_back(doc[i]);
      }
    }
  }
}

// Whether `expected` appears in `actual` in order, with the "…" rules above.
std::string missing_line(const std::vector<std::string>& expected,
                         const std::vector<std::string>& actual) {
  std::size_t at = 0;
  for (const std::string& e : expected) {
    if (e == "…") continue;
    const bool prefix = e.size() >= 3 && e.compare(e.size() - 3, 3, "…") == 0;
    const std::string want = prefix ? e.substr(0, e.size() - 3) : e;
    while (at < actual.size() && !(prefix ? actual[at].rfind(want, 0) == 0 : actual[at] == want))
      ++at;
    if (at == actual.size()) return e;
    ++at;
  }
  return "";
}

TEST(Tutorial, ItsFilesAreTheOnesInConfigsTutorial) {
  std::vector<FileBlock> files;
  std::vector<Command> commands;
  parse_tutorial(files, commands);
  ASSERT_EQ(files.size(), 3u);
  for (const FileBlock& f : files)
    EXPECT_EQ(f.text, slurp(kSource + "/configs/tutorial/" + f.path)) << f.path;
}

TEST(Tutorial, EveryCommandPrintsWhatTheTutorialShows) {
  std::vector<FileBlock> files;
  std::vector<Command> commands;
  parse_tutorial(files, commands);
  ASSERT_EQ(commands.size(), 6u);
  const fs::path dir = testing::fresh_directory("tutorial");
  fs::copy(kSource + "/configs/tutorial", dir, fs::copy_options::recursive);
  const std::string bin = fs::path(TASKNET_BINARY).parent_path().string();
  for (const Command& c : commands) {
    // The user's shell, in the tutorial's folder, with `tasknet` on the PATH.
    const auto r = testing::run_process(
        {"/bin/sh", "-c", "cd '" + dir.string() + "' && PATH='" + bin + "':$PATH exec " + c.line},
        std::chrono::seconds(240));
    ASSERT_EQ(r.exit_code, 0) << c.line << "\n" << r.out << r.err;
    const std::string missing = missing_line(c.expected, lines_of(r.out));
    EXPECT_EQ(missing, "") << c.line << "\n--- printed:\n" << r.out;
  }
  EXPECT_TRUE(fs::exists(dir / "run" / "report.html"));
}

}  // namespace
}  // namespace tasknet
