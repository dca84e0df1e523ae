// README.md as a user runs it: every `sh` block but the first (scripts/demo and scripts/test, which
// CI itself runs) is one bash script, run in a folder holding a copy of configs/ and the tests'
// data, with the programs on the PATH. Each must exit 0, and every number of ten or more digits
// that a comment of the block shows ("# 0.4662875650") must be printed by it. What differs from
// the README, as it says: DDS domains 7 and 9 become two the test support gives this test, and
// episode counts
// (`--episodes N`, `--compare N`, and `episodes:` of the experiment files in the copy) are at most
// 10, so that the blocks take a minute, not the half hour they take as written.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "support/dds_domain.hpp"
#include "support/process.hpp"

namespace tasknet {
namespace {

namespace fs = std::filesystem;
const std::string kSource = TASKNET_SOURCE_DIR;
constexpr int kMaxEpisodes = 10;

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Block {
  int line = 0;  // of the opening ```sh
  std::string text;
};

std::vector<Block> sh_blocks(const std::string& markdown) {
  std::vector<Block> blocks;
  std::istringstream in(markdown);
  int number = 0;
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (!inside && line == "```sh") {
      inside = true;
      blocks.push_back({number, ""});
    } else if (inside && line == "```") {
      inside = false;
    } else if (inside) {
      blocks.back().text += line + "\n";
    }
  }
  return blocks;
}

// `text` with every "OPTION N" (N a number) limited to `most`.
std::string cap(const std::string& text, const std::string& option, int most) {
  const std::regex pattern(option + R"((\s+)([0-9]+))");
  std::string out;
  auto begin = std::sregex_iterator(text.begin(), text.end(), pattern);
  std::size_t at = 0;
  for (auto it = begin; it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    out += text.substr(at, m.position(0) - at);
    out += option + m[1].str() + std::to_string(std::min(most, std::stoi(m[2].str())));
    at = m.position(0) + m.length(0);
  }
  return out + text.substr(at);
}

std::string with_test_domains(std::string text, const testing::DdsDomains& domains) {
  text = std::regex_replace(text, std::regex(R"(--domain 7\b)"), "--domain " + domains.text(0));
  return std::regex_replace(text, std::regex(R"(--domain 9\b)"), "--domain " + domains.text(1));
}

// The long numbers a block's comments promise.
std::vector<std::string> promised_numbers(const std::string& block) {
  std::vector<std::string> out;
  std::istringstream in(block);
  const std::regex number(R"([0-9]+\.[0-9]{8,})");
  for (std::string line; std::getline(in, line);) {
    const std::size_t hash = line.find(" # ");
    if (hash == std::string::npos) continue;
    const std::string comment = line.substr(hash);
    for (auto it = std::sregex_iterator(comment.begin(), comment.end(), number);
         it != std::sregex_iterator(); ++it)
      out.push_back(it->str());
  }
  return out;
}

// configs/ copied, the experiment files' episodes capped; tests/data as the README names it.
fs::path working_folder() {
  const fs::path dir = testing::fresh_directory("readme");
  fs::copy(kSource + "/configs", dir / "configs", fs::copy_options::recursive);
  for (const auto& e : fs::directory_iterator(dir / "configs" / "experiments")) {
    const std::string yaml = slurp(e.path());
    std::ofstream(e.path()) << cap(yaml, "episodes:", kMaxEpisodes);
  }
  fs::create_directories(dir / "tests");
  fs::create_directory_symlink(kSource + "/tests/data", dir / "tests" / "data");
  return dir;
}

TEST(Readme, EveryExampleRunsAsShown) {
  const std::vector<Block> blocks = sh_blocks(slurp(kSource + "/README.md"));
  ASSERT_GE(blocks.size(), 7u);
  const testing::DdsDomains domains(2);
  const fs::path dir = working_folder();
  const std::string path = fs::path(TASKNET_BINARY).parent_path().string() + ":" +
                           fs::path(TASKNET_ROBOT).parent_path().string() + ":" +
                           fs::path(TASKNET_SIM).parent_path().string();
  for (std::size_t b = 1; b < blocks.size(); ++b) {
    const Block& block = blocks[b];
    const std::string body =
        cap(cap(with_test_domains(block.text, domains), "--episodes", kMaxEpisodes), "--compare",
            kMaxEpisodes);
    const fs::path script = dir / ("block" + std::to_string(block.line) + ".sh");
    // Background commands of a block (a pong, a receiver, robots) are stopped when it ends.
    std::ofstream(script) << "set -euo pipefail\ncd '" << dir.string() << "'\nexport PATH='" << path
                          << "':$PATH\n"
                          << "trap 'kill $(jobs -p) 2>/dev/null || true; wait || true' EXIT\n"
                          << body;
    const auto r = testing::run_process({"/bin/bash", script.string()}, std::chrono::seconds(240));
    EXPECT_EQ(r.exit_code, 0) << "README.md:" << block.line << "\n"
                              << body << "--- stdout:\n"
                              << r.out << "--- stderr:\n"
                              << r.err;
    for (const std::string& n : promised_numbers(block.text))
      EXPECT_NE(r.out.find(n), std::string::npos)
          << "README.md:" << block.line << " promises " << n << "\n"
          << r.out;
  }
}

}  // namespace
}  // namespace tasknet
