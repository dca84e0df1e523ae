#include "tasknet/analysis/yaml_input.hpp"

#include <sys/stat.h>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cstdio>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

#include "tasknet/analysis/file_io.hpp"
#include "tasknet/core/text.hpp"

namespace tasknet::analysis {
namespace {

std::string quoted(std::string_view s) {
  return "'" + std::string(s) + "'";
}

// Aliases let a small file stand for an enormous tree ("a: &a [x, x], b: &b [*a, *a], ...") or
// an endless one (an alias inside its own anchor: "r: &r [R1, *r]"); every reader walks the tree,
// so a document of more nodes than this, or nested deeper, aliases counted, is refused before any
// of them does. The walk keeps its own stack: no document can exhaust the program's.
constexpr long kMaxNodes = 1000000;
constexpr std::size_t kMaxDepth = 256;

int line_of(const YAML::Node& node) {
  return node.Mark().line >= 0 ? node.Mark().line + 1 : 1;
}

// yaml-cpp keeps the first of two equal keys; a file that says a thing twice is refused instead.
void refuse_duplicate_keys(const YAML::Node& root, const std::string& name) {
  std::vector<std::pair<YAML::Node, std::size_t>> stack{{root, 1}};
  long nodes = 0;
  while (!stack.empty()) {
    const auto [node, depth] = stack.back();
    stack.pop_back();
    if (++nodes > kMaxNodes)
      throw InputError(
          {name, line_of(node)},
          "the document has more than " + std::to_string(kMaxNodes) + " nodes (aliases counted)");
    if (depth > kMaxDepth)
      throw InputError({name, line_of(node)},
                       "the document nests more than " + std::to_string(kMaxDepth) +
                           " levels deep (aliases counted: an alias inside its own anchor nests "
                           "for ever)");
    if (node.IsSequence()) {
      for (const YAML::Node& item : node) stack.emplace_back(item, depth + 1);
    } else if (node.IsMap()) {
      std::map<std::string, int> seen;
      for (const auto& kv : node) {
        if (kv.first.IsScalar()) {
          const int line = kv.first.Mark().line + 1;
          const auto [it, fresh] = seen.emplace(kv.first.Scalar(), line);
          if (!fresh)
            throw InputError({name, line}, "key '" + kv.first.Scalar() +
                                               "' appears twice (first on line " +
                                               std::to_string(it->second) + ")");
        } else {
          stack.emplace_back(kv.first, depth + 1);
        }
        stack.emplace_back(kv.second, depth + 1);
      }
    }
  }
}

// Counts the document's nodes as the parser reads them, before any is built: yaml-cpp's tree
// costs over a kilobyte a node, so a net of 300,000 places took 1.7 GB before the walk below
// refused it. Aliases count once here (the walk counts what they stand for).
class NodeCounter : public YAML::EventHandler {
 public:
  explicit NodeCounter(const std::string& name) : name_(name) {}
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { count(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { count(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string&) override {
    count(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    count(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    count(mark);
  }
  void OnMapEnd() override {}

 private:
  void count(const YAML::Mark& mark) {
    if (++nodes_ > kMaxNodes)
      throw InputError(
          {name_, mark.line >= 0 ? mark.line + 1 : 1},
          "the document has more than " + std::to_string(kMaxNodes) + " nodes (aliases counted)");
  }
  const std::string& name_;
  long nodes_ = 0;
};

void count_nodes(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  NodeCounter counter(name);
  while (parser.HandleNextDocument(counter)) {
  }
}

YamlDocument parse(const std::string& text, const std::string& name) {
  try {
    count_nodes(text, name);
    YamlDocument doc{name, YAML::Load(text)};
    refuse_duplicate_keys(doc.root, name);
    return doc;
  } catch (const YAML::DeepRecursion& e) {
    throw InputError(
        {name, e.mark.line >= 0 ? e.mark.line + 1 : 1},
        "malformed YAML: nested more than " + std::to_string(e.depth() - 1) + " levels deep");
  } catch (const YAML::ParserException& e) {
    throw InputError({name, e.mark.line >= 0 ? e.mark.line + 1 : 0},
                     "malformed YAML: " + printable(e.msg));
  } catch (const YAML::Exception& e) {
    throw InputError({name, e.mark.line >= 0 ? e.mark.line + 1 : 0},
                     "malformed YAML: " + printable(e.msg));
  }
}

}  // namespace

YamlDocument load_yaml_file(const std::string& path) {
  return parse(read_text_file(path), path);
}

YamlDocument load_yaml_string(const std::string& text, const std::string& name) {
  return parse(text, name);
}

namespace {

// The file's first bytes as ASCII-compatible text: a UTF-8 byte-order mark dropped, UTF-16 (with
// its mark) narrowed by dropping the high bytes of the characters that are ASCII.
std::string head_as_utf8(std::string bytes) {
  if (bytes.rfind("\xEF\xBB\xBF", 0) == 0) return bytes.substr(3);
  const bool little = bytes.rfind("\xFF\xFE", 0) == 0, big = bytes.rfind("\xFE\xFF", 0) == 0;
  if (!little && !big) return bytes;
  std::string out;
  for (std::size_t i = 2; i + 1 < bytes.size(); i += 2) {
    const char low = little ? bytes[i] : bytes[i + 1], high = little ? bytes[i + 1] : bytes[i];
    out += high == 0 ? low : '?';
  }
  return out;
}

}  // namespace

std::string yaml_format_line(const std::string& path) {
  // A pipe would block the open and a device never end: those are left to the reader's refusal.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return "";
  std::FILE* in = std::fopen(path.c_str(), "rb");
  if (!in) return "";
  std::string head(64 * 1024, '\0');
  head.resize(std::fread(head.data(), 1, head.size(), in));
  std::fclose(in);
  const std::string text = head_as_utf8(std::move(head));
  std::size_t at = 0;
  for (int i = 0; i < 50 && at < text.size(); ++i) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string line = text.substr(at, end - at);
    at = end + 1;
    if (line.rfind("format:", 0) != 0) continue;
    std::string value = line.substr(7);
    if (const auto hash = value.find(" #"); hash != std::string::npos) value.erase(hash);
    const auto first = value.find_first_not_of(" \t\r\"'");
    const auto last = value.find_last_not_of(" \t\r\"'");
    return first == std::string::npos ? "" : value.substr(first, last - first + 1);
  }
  return "";
}

namespace {
// Where a node stands in its file, kept as a private tag on nodes the program makes: yaml-cpp's
// Clone and a node built from a --set value carry no mark of their own. The trees that carry
// these tags are read into structs and never written out. Line 0: the command line's --set.
constexpr std::string_view kLineTag = "!tasknet-line:";

void tag_line(YAML::Node node, long long line) {
  node.SetTag(std::string(kLineTag) + std::to_string(line));
}

long long written_line(const YAML::Node& node) {
  const std::string& tag = node.Tag();
  // A file's own tag of that spelling is not ours unless it is a line number.
  if (tag.rfind(kLineTag, 0) == 0) {
    long long line = -1;
    const char* first = tag.data() + kLineTag.size();
    const char* last = tag.data() + tag.size();
    const auto [end, error] = std::from_chars(first, last, line);
    if (error == std::errc() && end == last && line >= 0 && line <= INT_MAX) return line;
  }
  // A node without a mark is the document itself when the file is empty: that is line 1.
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 1;
}

void copy_lines(const YAML::Node& from, YAML::Node to) {
  tag_line(to, written_line(from));
  if (from.IsSequence())
    for (std::size_t i = 0; i < from.size(); ++i) copy_lines(from[i], to[i]);
  if (from.IsMap()) {
    auto f = from.begin();
    for (auto t = to.begin(); f != from.end() && t != to.end(); ++f, ++t)
      copy_lines(f->second, t->second);
  }
}
}  // namespace

void mark_as_override(YAML::Node node) {
  if (!node.IsDefined()) return;
  tag_line(node, 0);
  if (node.IsSequence())
    for (YAML::Node item : node) mark_as_override(item);
  if (node.IsMap())
    for (auto entry : node) mark_as_override(entry.second);
}

YAML::Node clone_keeping_lines(const YAML::Node& node) {
  YAML::Node copy = YAML::Clone(node);
  if (node.IsDefined()) copy_lines(node, copy);
  return copy;
}

void mark_as_written_at(YAML::Node node, const SourceLocation& where) {
  if (node.IsDefined()) tag_line(node, where.file == "--set" ? 0 : where.line);
}

SourceLocation location_of(const std::string& file, const YAML::Node& node) {
  if (!node.IsDefined()) return {file, 0};
  const long long line = written_line(node);
  if (line == 0) return {"--set", 0};
  return {file, static_cast<int>(line)};
}

std::string describe_node(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a mapping";
  if (node.IsSequence()) return "a list";
  // A long text is not echoed: when a path names some other file (/etc/passwd), its content
  // stays out of the message.
  const std::string& text = node.Scalar();
  if (text.size() > 40 || text.find('\n') != std::string::npos)
    return "a text of " + std::to_string(text.size()) + " characters";
  return quoted(text);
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
