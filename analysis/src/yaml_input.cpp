#include "tasknet/analysis/yaml_input.hpp"

#include "tasknet/analysis/file_io.hpp"
#include "tasknet/analysis/text.hpp"

namespace tasknet::analysis {
namespace {

std::string quoted(std::string_view s) {
  return "'" + std::string(s) + "'";
}

YamlDocument parse(const std::string& text, const std::string& name) {
  try {
    return YamlDocument{name, YAML::Load(text)};
  } catch (const YAML::ParserException& e) {
    throw InputError({name, e.mark.line >= 0 ? e.mark.line + 1 : 0}, "malformed YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError({name, e.mark.line >= 0 ? e.mark.line + 1 : 0}, "malformed YAML: " + e.msg);
  }
}

}  // namespace

YamlDocument load_yaml_file(const std::string& path) {
  return parse(read_text_file(path), path);
}

YamlDocument load_yaml_string(const std::string& text, const std::string& name) {
  return parse(text, name);
}

SourceLocation location_of(const std::string& file, const YAML::Node& node) {
  if (!node.IsDefined()) return {file, 0};
  const YAML::Mark mark = node.Mark();
  return {file, mark.line >= 0 ? mark.line + 1 : 0};
}

std::string describe_node(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a mapping";
  if (node.IsSequence()) return "a list";
  return quoted(node.Scalar());
}

std::string scalar_string(const std::string& file, const YAML::Node& node, std::string_view what) {
  if (!node.IsDefined() || !node.IsScalar())
    throw InputError(location_of(file, node),
                     std::string(what) + " must be a text value, got " + describe_node(node));
  return node.Scalar();
}

double scalar_double(const std::string& file, const YAML::Node& node, std::string_view what) {
  if (node.IsDefined() && node.IsScalar()) {
    if (auto v = parse_double(node.Scalar())) return *v;
  }
  throw InputError(location_of(file, node),
                   std::string(what) + " must be a number, got " + describe_node(node));
}

long long scalar_integer(const std::string& file, const YAML::Node& node, std::string_view what) {
  if (node.IsDefined() && node.IsScalar()) {
    if (auto v = parse_integer(node.Scalar())) return *v;
  }
  throw InputError(location_of(file, node),
                   std::string(what) + " must be a whole number, got " + describe_node(node));
}

bool scalar_bool(const std::string& file, const YAML::Node& node, std::string_view what) {
  if (node.IsDefined() && node.IsScalar()) {
    const std::string& s = node.Scalar();
    if (s == "true" || s == "yes" || s == "on") return true;
    if (s == "false" || s == "no" || s == "off") return false;
  }
  throw InputError(location_of(file, node),
                   std::string(what) + " must be true or false, got " + describe_node(node));
}

MapReader::MapReader(const std::string& file, const YAML::Node& node, std::string context,
                     std::string key_noun)
    : file_(file), node_(node), context_(std::move(context)) {
  if (!node.IsDefined() || !node.IsMap())
    throw InputError(location_of(file, node),
                     context_ + " must be a mapping, got " + describe_node(node));
  std::set<std::string, std::less<>> seen;
  for (const auto& kv : node) {
    if (!kv.first.IsScalar())
      throw InputError(location_of(file, kv.first), "keys in " + context_ + " must be text");
    if (!seen.insert(kv.first.Scalar()).second)
      throw InputError(location_of(file, kv.first),
                       key_noun == "key"
                           ? "duplicate key " + quoted(kv.first.Scalar()) + " in " + context_
                           : "duplicate " + key_noun + " " + quoted(kv.first.Scalar()));
  }
}

bool MapReader::has(std::string_view key) const {
  for (const auto& kv : node_)
    if (kv.first.Scalar() == key) return true;
  return false;
}

YAML::Node MapReader::get(std::string_view key) {
  known_.emplace(key);
  for (const auto& kv : node_)
    if (kv.first.Scalar() == key) return kv.second;
  return YAML::Node(YAML::NodeType::Undefined);
}

YAML::Node MapReader::required(std::string_view key) {
  YAML::Node n = get(key);
  if (!n.IsDefined()) throw InputError(where(), context_ + " needs the key " + quoted(key));
  return n;
}

std::optional<std::string> MapReader::optional_string(std::string_view key) {
  YAML::Node n = get(key);
  if (!n.IsDefined()) return std::nullopt;
  return scalar_string(file_, n, "'" + std::string(key) + "' in " + context_);
}

std::optional<double> MapReader::optional_double(std::string_view key) {
  YAML::Node n = get(key);
  if (!n.IsDefined()) return std::nullopt;
  return scalar_double(file_, n, "'" + std::string(key) + "' in " + context_);
}

std::optional<long long> MapReader::optional_integer(std::string_view key) {
  YAML::Node n = get(key);
  if (!n.IsDefined()) return std::nullopt;
  return scalar_integer(file_, n, "'" + std::string(key) + "' in " + context_);
}

std::optional<bool> MapReader::optional_bool(std::string_view key) {
  YAML::Node n = get(key);
  if (!n.IsDefined()) return std::nullopt;
  return scalar_bool(file_, n, "'" + std::string(key) + "' in " + context_);
}

std::vector<std::pair<std::string, YAML::Node>> MapReader::entries() const {
  std::vector<std::pair<std::string, YAML::Node>> out;
  for (const auto& kv : node_) out.emplace_back(kv.first.Scalar(), kv.second);
  return out;
}

void MapReader::allow(std::string_view key) {
  known_.emplace(key);
}

void MapReader::finish() const {
  for (const auto& kv : node_) {
    const std::string& key = kv.first.Scalar();
    if (known_.count(key)) continue;
    std::string expected;
    for (const auto& k : known_) expected += (expected.empty() ? "" : ", ") + k;
    throw InputError(location_of(file_, kv.first), "unknown key " + quoted(key) + " in " +
                                                       context_ + "; expected one of: " + expected);
  }
}

}  // namespace tasknet::analysis
