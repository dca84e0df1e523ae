#include "tasknet/analysis/file_io.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "tasknet/core/diagnostic.hpp"

namespace tasknet::analysis {

void require_regular_file(const std::string& path) {
  // Only regular files: a directory reads as nothing and a device (/dev/zero) never ends.
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (!error && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw InputError({path, 0}, std::filesystem::is_directory(status)
                                    ? "is a directory, not a file"
                                    : "is not a regular file (a device, pipe or socket)");
}

std::string read_text_file(const std::string& path) {
  require_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path, 0}, "cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void require_writable_file(const std::string& path) {
  // A device, a pipe or a folder in its place would be replaced by the file (or, as root, a
  // device such as /dev/full would): only a regular file is written over.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw WriteError(path + ": cannot write: not a regular file");
}

void write_file_atomically(const std::string& path, const std::string& text) {
  require_writable_file(path);
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  {
    std::FILE* f = std::fopen(temporary.c_str(), "wb");
    if (!f) throw WriteError(path + ": cannot write: " + std::strerror(errno));
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() &&
                    std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
    const int saved = errno;
    std::fclose(f);
    if (!ok) {
      std::remove(temporary.c_str());
      throw WriteError(path + ": cannot write: " + std::strerror(saved));
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int saved = errno;
    std::remove(temporary.c_str());
    throw WriteError(path + ": cannot write: " + std::strerror(saved));
  }
}

}  // namespace tasknet::analysis
