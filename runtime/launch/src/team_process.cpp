#include "team_process.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace tasknet::runtime {

namespace fs = std::filesystem;

std::string find_executable(const std::string& name, const std::string& env) {
  if (const char* v = std::getenv(env.c_str()); v && *v) return v;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    // The programs are installed and built side by side (build/bin).
    if (const fs::path beside = self.parent_path() / name; fs::exists(beside))
      return beside.string();
  }
  if (const char* path = std::getenv("PATH")) {
    std::string p = path;
    for (std::size_t start = 0; start <= p.size();) {
      const std::size_t end = p.find(':', start);
      const fs::path candidate = fs::path(p.substr(start, end - start)) / name;
      if (fs::exists(candidate)) return candidate.string();
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  throw std::runtime_error("cannot find the executable " + name + " (set " + env + ")");
}

}  // namespace tasknet::runtime
