#include "tasknet/core/diagnostic.hpp"

#include <cstdio>

namespace tasknet {

namespace {

std::string format_with(const SourceLocation& where, const char* kind, const std::string& message) {
  std::string out;
  if (!where.file.empty()) {
    out += where.file;
    if (where.line > 0) out += ":" + std::to_string(where.line);
    out += ": ";
  }
  out += kind;
  out += ": ";
  out += message;
  return out;
}

}  // namespace

std::string format_diagnostic(const SourceLocation& where, const std::string& message) {
  return format_with(where, "error", message);
}

std::string format_warning(const SourceLocation& where, const std::string& message) {
  return format_with(where, "warning", message);
}

WarningPolicy::WarningPolicy(bool strict, Sink sink) : strict_(strict), sink_(std::move(sink)) {}

void WarningPolicy::warn(const SourceLocation& where, const std::string& message) {
  if (strict_) throw InputError(where, message + " (a warning; --strict makes it an error)");
  ++count_;
  const std::string line = format_warning(where, message) + "\n";
  if (sink_)
    sink_(line);
  else
    std::fputs(line.c_str(), stderr);
}

InputError::InputError(SourceLocation where, std::string message)
    : std::runtime_error(format_diagnostic(where, message)),
      where_(std::move(where)),
      message_(std::move(message)) {}

}  // namespace tasknet
