#pragma once
// The one diagnostic type every reader of user input throws: "file:line: error: message", and
// the one channel for warnings, a policy the caller owns:
//
//   WarningPolicy warnings(/*strict=*/false);  // warnings to stderr; strict: the first one throws
//   NetReadOptions options;
//   options.warnings = &warnings;
//   const Net net = read_net_file(path, options);  // "model.pnml:12: warning: ..." on stderr

#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>

namespace tasknet {

struct SourceLocation {
  std::string file;
  int line = 0;  // 1-based; 0 when the input has no line structure (e.g. a command-line value)
};

class InputError : public std::runtime_error {
 public:
  InputError(SourceLocation where, std::string message);

  const SourceLocation& where() const noexcept { return where_; }
  const std::string& message() const noexcept { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

// A file that could not be written (a full disk, a device in its place): a run-time failure,
// exit status 4, not bad input.
struct WriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Formats "file:line: error: message", omitting the parts that are unknown.
std::string format_diagnostic(const SourceLocation& where, const std::string& message);
// The same with "warning:".
std::string format_warning(const SourceLocation& where, const std::string& message);

// What becomes of a warning: written to the sink ("file:line: warning: message\n"; stderr when
// no sink is given), or, when strict, thrown as the InputError it would be.
class WarningPolicy {
 public:
  using Sink = std::function<void(const std::string& line)>;
  explicit WarningPolicy(bool strict = false, Sink sink = {});

  void warn(const SourceLocation& where, const std::string& message);
  std::size_t count() const { return count_; }
  bool strict() const { return strict_; }

 private:
  bool strict_;
  Sink sink_;
  std::size_t count_ = 0;
};

}  // namespace tasknet

// The exit status of every TaskNet program (tasknet, tasknet-robot, tasknet-sim), as the README's
// table gives it: each error channel ends in one of these.
namespace tasknet::exit_status {
inline constexpr int kOk = 0;          // success; a robot or world: stopped at the end of the run
inline constexpr int kBadInput = 1;    // a file, option value or message refused (file:line)
inline constexpr int kBadUsage = 2;    // unknown option, missing argument, no such file
inline constexpr int kIncomplete = 3;  // the work could not complete (analysis, comm exchange)
inline constexpr int kRunFailed = 4;   // a run failed: a process died or was lost, a write failed
inline constexpr int kInterrupted = 130;  // Ctrl-C or SIGTERM
}  // namespace tasknet::exit_status
