#pragma once
// The one diagnostic type every reader of user input throws: "file:line: error: message".

#include <stdexcept>
#include <string>

namespace tasknet::analysis {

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

// Formats "file:line: error: message", omitting the parts that are unknown.
std::string format_diagnostic(const SourceLocation& where, const std::string& message);

}  // namespace tasknet::analysis
