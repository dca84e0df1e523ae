#include "console.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace tasknet::runtime::cli {

ProgressLine::ProgressLine(bool enabled)
    : enabled_(enabled),
      terminal_(::isatty(STDERR_FILENO) != 0),
      last_(std::chrono::steady_clock::now()) {}

ProgressLine::~ProgressLine() {
  finish();
}

void ProgressLine::update(const std::string& text) {
  if (!enabled_) return;
  if (terminal_) {
    std::fprintf(stderr, "\r\033[K%s", text.c_str());
    dirty_ = true;
  } else {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::seconds(5)) return;
    last_ = now;
    std::fprintf(stderr, "%s\n", text.c_str());
  }
  std::fflush(stderr);
}

void ProgressLine::finish() {
  if (dirty_) std::fprintf(stderr, "\r\033[K");
  dirty_ = false;
  std::fflush(stderr);
}

ConsoleObserver::ConsoleObserver() : terminal_(::isatty(STDERR_FILENO) != 0) {}

void ConsoleObserver::progress(const std::string& line) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (terminal_) {
    std::fprintf(stderr, "\r\033[K%s", line.c_str());
    open_ = true;
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

void ConsoleObserver::end_progress() {
  const std::lock_guard<std::mutex> lock(mutex_);
  end_open_line();
}

void ConsoleObserver::message(const std::string& text) {
  const std::lock_guard<std::mutex> lock(mutex_);
  end_open_line();
  std::fprintf(stderr, "%s\n", text.c_str());
  std::fflush(stderr);
}

void ConsoleObserver::warning(const std::string& line) {
  const std::lock_guard<std::mutex> lock(mutex_);
  end_open_line();
  std::fputs(line.c_str(), stderr);
  if (line.empty() || line.back() != '\n') std::fputc('\n', stderr);
  std::fflush(stderr);
}

// The last progress line stays on the screen; what follows starts below it.
void ConsoleObserver::end_open_line() {
  if (open_) std::fputc('\n', stderr);
  open_ = false;
}

std::size_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages_total = 0, pages_resident = 0;
  statm >> pages_total >> pages_resident;
  return pages_resident * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
}

std::string fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

std::string human_bytes(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (bytes >= 1024 && u < 4) {
    bytes /= 1024;
    ++u;
  }
  return fixed(bytes, u == 0 ? 0 : 1) + " " + units[u];
}

std::string human_count(double count) {
  if (count >= 1e9) return fixed(count / 1e9, 2) + " G";
  if (count >= 1e6) return fixed(count / 1e6, 2) + " M";
  if (count >= 1e4) return fixed(count / 1e3, 1) + " k";
  return fixed(count, 0) + " ";
}

}  // namespace tasknet::runtime::cli
