#pragma once
// Strict reading of YAML input: every value is checked for its type, every mapping for unknown
// keys, and every problem becomes an InputError with the file and line of the offending node.

#include <yaml-cpp/yaml.h>

#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "tasknet/core/diagnostic.hpp"

namespace tasknet::analysis {

struct YamlDocument {
  std::string file;  // as given by the caller; used in diagnostics
  YAML::Node root;
};

// Throws InputError when the file cannot be read or is not well-formed YAML.
YamlDocument load_yaml_file(const std::string& path);
YamlDocument load_yaml_string(const std::string& text, const std::string& name);

// The value of a YAML file's top-level `format:` line ("tasknet-scenario/1"), found without
// reading the whole file (a net of a million places is then read once): one of the first 50
// lines, in UTF-8 with or without a byte-order mark or in UTF-16 with one; "" when the file has
// no such line or cannot be read. For choosing a reader; the reader checks the format again.
std::string yaml_format_line(const std::string& path);

// The file and line of a node; a node that a `--set KEY=VALUE` wrote (tagged by
// mark_as_override) is the command line's: "--set".
SourceLocation location_of(const std::string& file, const YAML::Node& node);
// Tags `node` and everything in it as written by `--set`, so that an error in it names the option
// rather than line 1 of the file it was put into.
void mark_as_override(YAML::Node node);
// YAML::Clone(node), whose nodes keep the lines of the ones they copy (yaml-cpp's copies have
// none).
YAML::Node clone_keeping_lines(const YAML::Node& node);
// `node` (alone, not what it holds) is said to stand at `where` (a line of the file, or --set).
void mark_as_written_at(YAML::Node node, const SourceLocation& where);

// Human description of a node's type for messages: "a mapping", "a list", "'abc'", "nothing".
std::string describe_node(const YAML::Node& node);

std::string scalar_string(const std::string& file, const YAML::Node& node, std::string_view what);
double scalar_double(const std::string& file, const YAML::Node& node, std::string_view what);
long long scalar_integer(const std::string& file, const YAML::Node& node, std::string_view what);
bool scalar_bool(const std::string& file, const YAML::Node& node, std::string_view what);

// Reads a mapping and remembers which keys were used; finish() rejects any other key, naming the
// keys that are allowed. Duplicate keys are rejected on construction.
class MapReader {
 public:
  // `key_noun` names the keys in the duplicate-key message ("duplicate place id 'a'").
  MapReader(const std::string& file, const YAML::Node& node, std::string context,
            std::string key_noun = "key");

  bool has(std::string_view key) const;
  // Marks the key as known and returns its node (undefined node if absent).
  YAML::Node get(std::string_view key);
  YAML::Node required(std::string_view key);

  std::optional<std::string> optional_string(std::string_view key);
  std::optional<double> optional_double(std::string_view key);
  std::optional<long long> optional_integer(std::string_view key);
  std::optional<bool> optional_bool(std::string_view key);

  // Keys of the mapping in document order, with their nodes (for maps keyed by id).
  std::vector<std::pair<std::string, YAML::Node>> entries() const;

  // Declares keys that are valid but read elsewhere.
  void allow(std::string_view key);
  void finish() const;

  const std::string& file() const { return file_; }
  const std::string& context() const { return context_; }
  SourceLocation where() const { return location_of(file_, node_); }

 private:
  std::string file_;
  YAML::Node node_;
  std::string context_;
  std::set<std::string, std::less<>> known_;
};

}  // namespace tasknet::analysis
