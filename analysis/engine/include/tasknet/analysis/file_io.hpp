#pragma once

#include <stdexcept>
#include <string>

#include "tasknet/core/diagnostic.hpp"  // WriteError

namespace tasknet::analysis {

// Whole file as text; throws InputError("path: error: cannot open file") when unreadable.
std::string read_text_file(const std::string& path);
// Throws InputError naming the path unless it is a regular file (or does not exist): a pipe
// would block a reader for ever and a device (/dev/zero) never end.
void require_regular_file(const std::string& path);

// Throws WriteError unless `path` is a regular file or does not exist: what write_file_atomically
// checks first, for a writer of several files that must write all of them or none.
void require_writable_file(const std::string& path);

// Writes through a temporary file in the same directory and renames it into place, so a reader
// never sees half a file and a failed write leaves the old file untouched. Throws WriteError
// naming the path on failure.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace tasknet::analysis
