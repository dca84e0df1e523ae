// PNML: the ISO/IEC 15909-2 P/T grammar (as in the Model Checking Contest) and the PIPE GSPN
// dialect, which stores values in <value> instead of <text> and adds <rate>, <timed>, <priority>
// and <infiniteServer> to transitions.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <pugixml.hpp>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include "tasknet/analysis/file_io.hpp"
#include "tasknet/analysis/net_io.hpp"
#include "tasknet/core/text.hpp"

namespace tasknet::analysis {
namespace {

constexpr const char* kPtNetType = "http://www.pnml.org/version-2009/grammar/ptnet";
constexpr const char* kToolName = "tasknet";

class LineTable {
 public:
  explicit LineTable(const std::string& text) {
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') newlines_.push_back(i);
  }
  int line_of(std::ptrdiff_t offset) const {
    if (offset < 0) return 0;
    auto it =
        std::lower_bound(newlines_.begin(), newlines_.end(), static_cast<std::size_t>(offset));
    return static_cast<int>(it - newlines_.begin()) + 1;
  }

 private:
  std::vector<std::size_t> newlines_;
};

struct Reader {
  const std::string& file;
  LineTable lines;
  const NetReadOptions& options;
  // XML id -> the net's id, where TaskNet's <toolspecific id="..."> gives one (an id that is not
  // an XML name, written escaped); arcs name their ends by XML id.
  mutable std::map<std::string, std::string> net_id;
  std::string id_of(const std::string& xml_id) const {
    auto it = net_id.find(xml_id);
    return it == net_id.end() ? xml_id : it->second;
  }

  SourceLocation at(const pugi::xml_node& node) const {
    return {file, lines.line_of(node.offset_debug())};
  }

  // The text of a PNML annotation: <x><text>…</text></x> (ISO) or <x><value>…</value></x> (PIPE).
  std::optional<std::string> annotation(const pugi::xml_node& node, const char* name) const {
    pugi::xml_node child = node.child(name);
    if (!child) return std::nullopt;
    if (pugi::xml_node text = child.child("text")) return std::string(trim(text.child_value()));
    if (pugi::xml_node value = child.child("value")) return std::string(trim(value.child_value()));
    return std::string(trim(child.child_value()));
  }

  // "5", or PIPE's "Default,5" (only the default token colour is supported).
  Tokens token_count(const pugi::xml_node& where, const std::string& text,
                     const std::string& what) const {
    std::string_view value = trim(text);
    if (value.find(',') != std::string_view::npos) {
      std::vector<std::string_view> parts;
      std::size_t start = 0;
      for (std::size_t i = 0; i <= value.size(); ++i) {
        if (i == value.size() || value[i] == ',') {
          parts.push_back(trim(value.substr(start, i - start)));
          start = i + 1;
        }
      }
      if (parts.size() % 2 != 0)
        throw InputError(at(where), what + " '" + text + "' is not a list of colour,count pairs");
      long long total = 0;
      for (std::size_t i = 0; i < parts.size(); i += 2) {
        auto n = parse_integer(parts[i + 1]);
        if (!n || *n < 0)
          throw InputError(at(where), what + " '" + text + "'; expected a whole number >= 0");
        if (parts[i] != "Default" && *n != 0)
          throw InputError(at(where), what + " '" + text + "' with token colour '" +
                                          std::string(parts[i]) +
                                          "'; only the Default colour is supported");
        total += *n;
      }
      return static_cast<Tokens>(total);
    }
    auto n = parse_integer(value);
    if (!n || *n < 0 || *n > 0xFFFFFFFFLL)
      throw InputError(at(where), what + " '" + text + "'; expected a whole number >= 0");
    return static_cast<Tokens>(*n);
  }

  double number(const pugi::xml_node& where, const std::string& text,
                const std::string& what) const {
    auto v = parse_double(text);
    if (!v) throw InputError(at(where), what + " '" + text + "'; expected a number");
    return *v;
  }

  // A priority: a whole number a transition's priority can hold (a larger one would wrap).
  int priority(const pugi::xml_node& where, const std::string& text,
               const std::string& what) const {
    const double v = number(where, text, what);
    constexpr double kLimit = 1e6;
    if (!(std::fabs(v) <= kLimit) || std::floor(v) != v)
      throw InputError(at(where), what + " '" + text +
                                      "'; expected a whole number from -1000000 "
                                      "to 1000000");
    return static_cast<int>(v);
  }

  bool boolean(const pugi::xml_node& where, const std::string& text,
               const std::string& what) const {
    if (text == "true") return true;
    if (text == "false") return false;
    throw InputError(at(where), what + " '" + text + "'; expected true or false");
  }
};

constexpr int kMaxPageNesting = 64;

// What a reader passes over is said, not dropped in silence.
void warn(const Reader& r, const pugi::xml_node& node, const std::string& message) {
  if (r.options.warnings) {
    r.options.warnings->warn(r.at(node), message);
  } else {
    WarningPolicy to_stderr;
    to_stderr.warn(r.at(node), message);
  }
}

// Elements of a <net> or <page> other than those the reader knows (ISO PNML, PIPE), on every page.
void warn_unknown_elements(const Reader& r, const pugi::xml_node& container, int depth = 0) {
  static const std::set<std::string_view> kKnown = {
      "name",         "page",     "place", "transition", "arc",
      "toolspecific", "graphics", "token", "labels",     "declaration"};
  for (pugi::xml_node child : container.children()) {
    if (child.type() != pugi::node_element) continue;
    const std::string_view name = child.name();
    if (name == "page" && depth < kMaxPageNesting) warn_unknown_elements(r, child, depth + 1);
    if (!kKnown.count(name))
      warn(r, child,
           "<" + std::string(name) + "> in <" + container.name() +
               "> is not read (expected place, transition, arc, page); it is ignored");
  }
}

void collect(const Reader& r, const pugi::xml_node& container, const char* element,
             std::vector<pugi::xml_node>& out, int depth = 0) {
  for (pugi::xml_node child : container.children()) {
    if (std::string_view(child.name()) == element) out.push_back(child);
    if (std::string_view(child.name()) == "page") {
      if (depth >= kMaxPageNesting)
        throw InputError(r.at(child), "pages nested more than " + std::to_string(kMaxPageNesting) +
                                          " levels deep");
      collect(r, child, element, out, depth + 1);
    }
  }
}

// An XML name (the ASCII letters, digits and punctuation of the XML 1.0 production; bytes of
// multi-byte UTF-8 characters are let through).
bool is_xml_name(std::string_view id) {
  if (id.empty()) return false;
  auto start = [](unsigned char c) { return std::isalpha(c) || c == '_' || c == ':' || c >= 0x80; };
  if (!start(static_cast<unsigned char>(id.front()))) return false;
  return std::all_of(id.begin(), id.end(), [&](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    return start(c) || std::isdigit(c) || c == '-' || c == '.';
  });
}

void check_id(const Reader& r, const pugi::xml_node& node, const std::string& id) {
  if (!is_xml_name(id))
    throw InputError(r.at(node), "<" + std::string(node.name()) + "> id '" + id +
                                     "' is not an XML name (a letter, '_' or ':' followed by "
                                     "letters, digits, '-', '.', '_' or ':')");
}

// The element's one <toolspecific tool="tasknet"> (or none); two would leave one unread.
pugi::xml_node tasknet_tool(const Reader& r, const pugi::xml_node& node) {
  pugi::xml_node found;
  for (pugi::xml_node tool : node.children("toolspecific")) {
    if (std::string_view(tool.attribute("tool").value()) != kToolName) continue;
    if (found)
      throw InputError(r.at(tool), "a second <toolspecific tool=\"" + std::string(kToolName) +
                                       "\"> in <" + node.name() + ">; expected one");
    found = tool;
  }
  return found;
}

// XML forbids an attribute written twice on one element; the parser keeps the first silently.
void refuse_duplicate_attributes(const Reader& r, const pugi::xml_document& doc) {
  std::vector<pugi::xml_node> stack{doc.document_element()};
  std::set<std::string_view> seen;
  while (!stack.empty()) {
    const pugi::xml_node node = stack.back();
    stack.pop_back();
    seen.clear();
    for (pugi::xml_attribute a : node.attributes())
      if (!seen.insert(a.name()).second)
        throw InputError(
            r.at(node), "attribute '" + std::string(a.name()) + "' twice in <" + node.name() + ">");
    for (pugi::xml_node child : node.children())
      if (child.type() == pugi::node_element) stack.push_back(child);
  }
}

// The net's id of a place or transition: TaskNet's <toolspecific id="..."> when the net's id is
// not an XML name (so the XML id is an escaped form of it), else the XML id.
std::string original_id(const Reader& r, const pugi::xml_node& node, const std::string& xml_id) {
  pugi::xml_node tool = tasknet_tool(r, node);
  pugi::xml_attribute id = tool ? tool.attribute("id") : pugi::xml_attribute();
  if (!id) return xml_id;
  if (std::string_view(id.value()).empty())
    throw InputError(r.at(tool), "<toolspecific> id of '" + xml_id + "' is empty");
  r.net_id[xml_id] = id.value();
  return id.value();
}

// The document may not declare entities (a DOCTYPE with <!ENTITY> is how "billion laughs"
// attacks start) nor refer to any entity but XML's five predefined ones.
void refuse_entities(const std::string& text, const std::string& file, const LineTable& lines) {
  static const char* const kPredefined[] = {"lt", "gt", "amp", "apos", "quot"};
  const std::size_t declaration = text.find("<!ENTITY");
  if (declaration != std::string::npos)
    throw InputError({file, lines.line_of(static_cast<std::ptrdiff_t>(declaration))},
                     "entity declarations are not supported in PNML");
  for (std::size_t at = text.find('&'); at != std::string::npos; at = text.find('&', at + 1)) {
    const std::size_t end = text.find(';', at);
    if (end == std::string::npos || end - at > 64) continue;
    const std::string name = text.substr(at + 1, end - at - 1);
    if (name.empty() || name.front() == '#' || !is_xml_name(name)) continue;
    if (std::find(std::begin(kPredefined), std::end(kPredefined), name) != std::end(kPredefined))
      continue;
    throw InputError({file, lines.line_of(static_cast<std::ptrdiff_t>(at))},
                     "undefined entity '&" + name + ";' (only &lt; &gt; &amp; &apos; &quot;)");
  }
}

// The document's one <net>, of a type this reader knows; `pipe` says it is PIPE's dialect.
pugi::xml_node the_net(const Reader& r, const pugi::xml_document& doc, bool& pipe) {
  pugi::xml_node pnml = doc.document_element();
  if (std::string_view(pnml.name()) != "pnml")
    throw InputError(r.at(pnml),
                     std::string("expected a <pnml> document, found <") + pnml.name() + ">");
  std::vector<pugi::xml_node> nets;
  for (pugi::xml_node n : pnml.children("net")) nets.push_back(n);
  if (nets.empty()) throw InputError(r.at(pnml), "the PNML document has no <net>");
  if (nets.size() > 1) throw InputError(r.at(nets[1]), "only one <net> per PNML file is supported");
  const pugi::xml_node net = nets.front();
  const std::string type = net.attribute("type").value();
  pipe = type == "P/T net" || !net.child("token").empty();
  if (!pipe && type != kPtNetType)
    throw InputError(r.at(net), "unsupported net type '" + type + "'; expected '" + kPtNetType +
                                    "' (P/T) or PIPE's 'P/T net'");
  return net;
}

std::string net_name(const Reader& r, const pugi::xml_node& net) {
  std::string name = net.attribute("id").value();
  if (!name.empty()) check_id(r, net, name);
  if (auto n = r.annotation(net, "name")) name = *n;
  if (name.empty()) name = std::filesystem::path(r.file).stem().string();
  return name;
}

void read_place(const Reader& r, const pugi::xml_node& p, NetBuilder& builder) {
  std::string id = p.attribute("id").value();
  if (id.empty()) throw InputError(r.at(p), "<place> without an id");
  check_id(r, p, id);
  id = original_id(r, p, id);
  Tokens initial = 0;
  if (auto m = r.annotation(p, "initialMarking"); m && !m->empty())
    initial =
        r.token_count(p.child("initialMarking"), *m, "place '" + id + "' has initial marking");
  std::optional<std::string> label;
  if (auto n = r.annotation(p, "name"); n && !n->empty() && *n != id) label = *n;
  if (pugi::xml_node tool = tasknet_tool(r, p))
    if (pugi::xml_attribute l = tool.attribute("label")) label = l.value();
  if (auto cap = r.annotation(p, "capacity"); cap && !cap->empty() && *cap != "0")
    warn(r, p.child("capacity"),
         "place '" + id + "' has capacity " + *cap + "; capacities are not supported (ignored)");
  builder.add_place(id, initial, r.at(p), label);
}

// TaskNet's own <toolspecific> timing: immediate (weight, priority) or exponential (rate,
// server).
void read_tasknet_timing(const Reader& r, const pugi::xml_node& tool, Transition& tr) {
  const std::string timing = tool.attribute("timing").value();
  if (timing == "immediate") {
    tr.timing = Timing::kImmediate;
    tr.weight = r.number(tool, tool.attribute("weight").as_string("1"),
                         "transition '" + tr.id + "' has weight");
    tr.priority = r.priority(tool, tool.attribute("priority").as_string("0"),
                             "transition '" + tr.id + "' has priority");
    if (pugi::xml_attribute d = tool.attribute("decision")) {
      if (!is_decision_name(d.value()))
        throw InputError(r.at(tool), "transition '" + tr.id + "' has decision '" +
                                         printable(d.value()) +
                                         "'; expected a name without spaces, control "
                                         "characters, ',', '=' or '~'");
      tr.decision = d.value();
    }
  } else if (timing == "exponential" || timing.empty()) {
    tr.rate = r.number(tool, tool.attribute("rate").as_string("1"),
                       "transition '" + tr.id + "' has rate");
    const std::string server = tool.attribute("server").as_string("single");
    if (server != "single" && server != "infinite")
      throw InputError(r.at(tool), "server '" + server + "'; expected 'single' or 'infinite'");
    tr.server = server == "infinite" ? Server::kInfinite : Server::kSingle;
  } else {
    throw InputError(r.at(tool), "timing '" + timing + "'; expected 'exponential' or 'immediate'");
  }
  if (!tr.immediate() && tool.attribute("decision"))
    throw InputError(r.at(tool), "'decision' applies to immediate transitions only (transition '" +
                                     tr.id + "' is exponential)");
  if (pugi::xml_attribute l = tool.attribute("label")) tr.label = l.value();
}

// PIPE's timing: <timed>, <rate> (an immediate transition's weight), <infiniteServer>,
// <priority>.
void read_pipe_timing(const Reader& r, const pugi::xml_node& t, Transition& tr) {
  const bool timed = r.boolean(t, r.annotation(t, "timed").value_or("true"),
                               "transition '" + tr.id + "' has <timed>");
  const double value =
      r.number(t, r.annotation(t, "rate").value_or("1"), "transition '" + tr.id + "' has rate");
  // A timed transition has no priority in the GSPN; its value is still checked, so that a file
  // whose priorities are damaged is said so wherever they are.
  const int priority = r.priority(t, r.annotation(t, "priority").value_or("1"),
                                  "transition '" + tr.id + "' has priority");
  if (timed) {
    tr.rate = value;
    tr.server = r.boolean(t, r.annotation(t, "infiniteServer").value_or("false"),
                          "transition '" + tr.id + "' has <infiniteServer>")
                    ? Server::kInfinite
                    : Server::kSingle;
  } else {
    tr.timing = Timing::kImmediate;
    tr.weight = value;
    tr.priority = priority;
  }
}

void read_transition(const Reader& r, const pugi::xml_node& t, bool pipe, NetBuilder& builder) {
  Transition tr;
  tr.id = t.attribute("id").value();
  if (tr.id.empty()) throw InputError(r.at(t), "<transition> without an id");
  check_id(r, t, tr.id);
  tr.id = original_id(r, t, tr.id);
  tr.origin = r.at(t);
  if (auto n = r.annotation(t, "name"); n && !n->empty()) tr.label = *n;
  tr.timing = Timing::kExponential;
  tr.rate = r.options.default_rate;
  if (pugi::xml_node tool = tasknet_tool(r, t))
    read_tasknet_timing(r, tool, tr);
  else if (pipe)
    read_pipe_timing(r, t, tr);
  builder.add_transition(std::move(tr));
}

// normal, or (from a place) inhibitor — PIPE writes "inhibitor", Storm "inhibition" — or test.
NetBuilder::ArcKind arc_kind(const Reader& r, const pugi::xml_node& a, const std::string& arc_name,
                             bool from_place) {
  std::string type = "normal";
  if (pugi::xml_node ty = a.child("type")) type = ty.attribute("value").as_string("normal");
  if (pugi::xml_node tool = tasknet_tool(r, a)) type = tool.attribute("type").as_string("normal");
  if (type == "normal")
    return from_place ? NetBuilder::ArcKind::kInput : NetBuilder::ArcKind::kOutput;
  if (type == "inhibitor" || type == "inhibition" || type == "test" || type == "read") {
    if (!from_place)
      throw InputError(r.at(a), "arc '" + arc_name + "' of type " + type +
                                    " must go from a place to a transition");
    return type == "inhibitor" || type == "inhibition" ? NetBuilder::ArcKind::kInhibitor
                                                       : NetBuilder::ArcKind::kTest;
  }
  throw InputError(r.at(a), "arc '" + arc_name + "' has type '" + type +
                                "'; expected normal, inhibitor (or inhibition), test or read");
}

void read_arc(const Reader& r, const pugi::xml_node& a, NetBuilder& builder) {
  const std::string id = a.attribute("id").value();
  const std::string source = r.id_of(a.attribute("source").value());
  const std::string target = r.id_of(a.attribute("target").value());
  const std::string arc_name = id.empty() ? source + " -> " + target : id;
  auto sp = builder.find_place(source), tp = builder.find_place(target);
  auto st = builder.find_transition(source), tt = builder.find_transition(target);
  if (!sp && !st)
    throw InputError(r.at(a), "arc '" + arc_name + "' has unknown source '" + source + "'");
  if (!tp && !tt)
    throw InputError(r.at(a), "arc '" + arc_name + "' has unknown target '" + target + "'");
  if (sp && tp) throw InputError(r.at(a), "arc '" + arc_name + "' connects two places");
  if (st && tt) throw InputError(r.at(a), "arc '" + arc_name + "' connects two transitions");
  Tokens multiplicity = 1;
  if (auto m = r.annotation(a, "inscription"); m && !m->empty())
    multiplicity =
        r.token_count(a.child("inscription"), *m, "arc '" + arc_name + "' has inscription");
  if (multiplicity == 0)
    throw InputError(r.at(a), "arc '" + arc_name + "' has multiplicity 0; it must be at least 1");
  const NetBuilder::ArcKind kind = arc_kind(r, a, arc_name, sp.has_value());
  builder.add_arc(sp ? *tt : *st, kind, sp ? *sp : *tp, multiplicity, r.at(a));
}

}  // namespace

Net read_pnml(const std::string& text, const std::string& file, const NetReadOptions& options) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(text.data(), text.size());
  Reader r{file, LineTable(text), options};
  refuse_entities(text, file, r.lines);
  if (!parsed)
    throw InputError({file, r.lines.line_of(parsed.offset)},
                     std::string("malformed XML: ") + parsed.description());
  refuse_duplicate_attributes(r, doc);
  bool pipe = false;
  const pugi::xml_node net = the_net(r, doc, pipe);
  NetBuilder builder(net_name(r, net), r.at(net));

  std::vector<pugi::xml_node> places, transitions, arcs;
  collect(r, net, "place", places);
  warn_unknown_elements(r, net);
  collect(r, net, "transition", transitions);
  collect(r, net, "arc", arcs);
  for (const pugi::xml_node& p : places) read_place(r, p, builder);
  for (const pugi::xml_node& t : transitions) read_transition(r, t, pipe, builder);
  for (const pugi::xml_node& a : arcs) read_arc(r, a, builder);
  Net built = std::move(builder).build();
  check_decisions(built);
  return built;
}

Net read_net_file(const std::string& path, const NetReadOptions& options) {
  const std::string extension = std::filesystem::path(path).extension().string();
  if (extension == ".yaml" || extension == ".yml") return read_yaml_net(read_text_file(path), path);
  if (extension == ".pnml" || extension == ".xml")
    return read_pnml(read_text_file(path), path, options);
  throw InputError(
      {path, 0}, "unknown net file type '" + extension + "'; expected .yaml, .yml, .pnml or .xml");
}

namespace {

std::string xml_escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// The XML ids of a net's places and transitions: an id that is not an XML name (the expansion's
// '+', '~', '#') is written with each such byte as _xHH_, made unique with a .N suffix where that
// meets another id; the reader takes the net's id back from <toolspecific id="...">.
class XmlIds {
 public:
  explicit XmlIds(const Net& net) {
    std::set<std::string> taken;
    for (const Place& p : net.places()) taken.insert(p.id);
    for (const Transition& t : net.transitions()) taken.insert(t.id);
    for (const std::string& id : taken) {
      if (is_xml_name(id)) continue;
      std::string x = escaped(id), unique = x;
      for (int n = 2; taken.count(unique) || used_.count(unique); ++n)
        unique = x + "." + std::to_string(n);
      used_.insert(unique);
      xml_[id] = unique;
    }
  }
  // The XML id of `id`, and whether it differs (then <toolspecific id> carries `id`).
  const std::string& of(const std::string& id) const {
    auto it = xml_.find(id);
    return it == xml_.end() ? id : it->second;
  }
  bool escaped_id(const std::string& id) const { return xml_.count(id) > 0; }

  static std::string escaped(std::string_view id) {
    static const char* const kHex = "0123456789ABCDEF";
    std::string out;
    for (std::size_t i = 0; i < id.size(); ++i) {
      const auto c = static_cast<unsigned char>(id[i]);
      const bool start_ok = std::isalpha(c) || c == '_' || c == ':' || c >= 0x80;
      const bool ok = start_ok || (i > 0 && (std::isdigit(c) || c == '-' || c == '.'));
      if (ok) {
        out += static_cast<char>(c);
      } else {
        out += "_x";
        out += kHex[c >> 4];
        out += kHex[c & 15];
        out += '_';
      }
    }
    return out.empty() ? "_" : out;
  }

 private:
  std::map<std::string, std::string> xml_;
  std::set<std::string> used_;
};

template <class WriteArc>
void for_each_arc(const Net& net, WriteArc write) {
  for (const Transition& t : net.transitions()) {
    for (const Arc& a : t.inputs) write(net.place(a.place).id, t.id, a.multiplicity, "normal");
    for (const Arc& a : t.outputs) write(t.id, net.place(a.place).id, a.multiplicity, "normal");
    for (const Arc& a : t.inhibitors)
      write(net.place(a.place).id, t.id, a.multiplicity, "inhibitor");
    for (const Arc& a : t.tests) write(net.place(a.place).id, t.id, a.multiplicity, "test");
  }
}

}  // namespace

std::string write_pnml(const Net& net) {
  const XmlIds ids(net);
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<pnml xmlns=\"http://www.pnml.org/version-2009/grammar/pnml\">\n"
      << "  <net id=\"" << xml_escape(XmlIds::escaped(net.name())) << "\" type=\"" << kPtNetType
      << "\">\n"
      << "    <name><text>" << xml_escape(net.name()) << "</text></name>\n"
      << "    <page id=\"page0\">\n";
  for (const Place& p : net.places()) {
    out << "      <place id=\"" << xml_escape(ids.of(p.id)) << "\">\n"
        << "        <name><text>" << xml_escape(p.label) << "</text></name>\n";
    if (p.initial)
      out << "        <initialMarking><text>" << p.initial << "</text></initialMarking>\n";
    if (p.label != p.id || ids.escaped_id(p.id)) {
      out << "        <toolspecific tool=\"" << kToolName << "\" version=\"1\"";
      if (ids.escaped_id(p.id)) out << " id=\"" << xml_escape(p.id) << "\"";
      if (p.label != p.id) out << " label=\"" << xml_escape(p.label) << "\"";
      out << "/>\n";
    }
    out << "      </place>\n";
  }
  for (const Transition& t : net.transitions()) {
    out << "      <transition id=\"" << xml_escape(ids.of(t.id)) << "\">\n"
        << "        <name><text>" << xml_escape(t.label) << "</text></name>\n"
        << "        <toolspecific tool=\"" << kToolName << "\" version=\"1\"";
    if (ids.escaped_id(t.id)) out << " id=\"" << xml_escape(t.id) << "\"";
    if (t.immediate()) {
      out << " timing=\"immediate\" weight=\"" << format_double(t.weight) << "\" priority=\""
          << t.priority << "\"";
      if (!t.decision.empty()) out << " decision=\"" << xml_escape(t.decision) << "\"";
    } else {
      out << " timing=\"exponential\" rate=\"" << format_double(t.rate) << "\" server=\""
          << (t.server == Server::kInfinite ? "infinite" : "single") << "\"";
    }
    out << "/>\n      </transition>\n";
  }
  int arc_id = 0;
  for_each_arc(
      net, [&](const std::string& from, const std::string& to, Tokens m, const char* type) {
        out << "      <arc id=\"a" << arc_id++ << "\" source=\"" << xml_escape(ids.of(from))
            << "\" target=\"" << xml_escape(ids.of(to)) << "\">\n";
        if (m != 1) out << "        <inscription><text>" << m << "</text></inscription>\n";
        if (std::string_view(type) != "normal")
          out << "        <toolspecific tool=\"" << kToolName << "\" version=\"1\" type=\"" << type
              << "\"/>\n";
        out << "      </arc>\n";
      });
  out << "    </page>\n  </net>\n</pnml>\n";
  return out.str();
}

std::string write_pipe_pnml(const Net& net) {
  // PIPE has no place for the net's own ids: one that is not an XML name is written escaped.
  const XmlIds ids(net);
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>\n<pnml>\n"
      << "<net id=\"" << xml_escape(XmlIds::escaped(net.name())) << "\" type=\"P/T net\">\n"
      << "<token id=\"Default\" enabled=\"true\" red=\"0\" green=\"0\" blue=\"0\"/>\n";
  for (const Place& p : net.places()) {
    out << "<place id=\"" << xml_escape(ids.of(p.id)) << "\">\n"
        << "<name><value>" << xml_escape(p.label) << "</value></name>\n"
        << "<initialMarking><value>Default," << p.initial << "</value></initialMarking>\n"
        << "<capacity><value>0</value></capacity>\n</place>\n";
  }
  for (const Transition& t : net.transitions()) {
    out << "<transition id=\"" << xml_escape(ids.of(t.id)) << "\">\n"
        << "<name><value>" << xml_escape(t.label) << "</value></name>\n"
        << "<rate><value>" << format_double(t.immediate() ? t.weight : t.rate)
        << "</value></rate>\n"
        << "<timed><value>" << (t.immediate() ? "false" : "true") << "</value></timed>\n"
        << "<infiniteServer><value>" << (t.server == Server::kInfinite ? "true" : "false")
        << "</value></infiniteServer>\n"
        << "<priority><value>" << (t.immediate() ? t.priority : 0) << "</value></priority>\n"
        << "</transition>\n";
  }
  for_each_arc(net,
               [&](const std::string& from, const std::string& to, Tokens m, const char* type) {
                 out << "<arc id=\"" << xml_escape(ids.of(from)) << " to " << xml_escape(ids.of(to))
                     << "\" source=\"" << xml_escape(ids.of(from)) << "\" target=\""
                     << xml_escape(ids.of(to)) << "\">\n"
                     << "<inscription><value>Default," << m << "</value></inscription>\n"
                     << "<type value=\"" << type << "\"/>\n</arc>\n";
               });
  out << "</net>\n</pnml>\n";
  return out.str();
}

std::string write_dot(const Net& net) {
  std::ostringstream out;
  out << "digraph \"" << xml_escape(net.name()) << "\" {\n  rankdir=LR;\n";
  for (std::size_t i = 0; i < net.place_count(); ++i) {
    const Place& p = net.place(static_cast<PlaceIndex>(i));
    out << "  p" << i << " [shape=circle, label=\"" << xml_escape(p.label);
    if (p.initial) out << "\\n" << p.initial;
    out << "\"];\n";
  }
  for (std::size_t i = 0; i < net.transition_count(); ++i) {
    const Transition& t = net.transition(static_cast<TransitionIndex>(i));
    out << "  t" << i << " [shape=box, ";
    if (t.immediate()) {
      out << "style=filled, fillcolor=black, fontcolor=white, height=0.2, label=\""
          << xml_escape(t.label) << "\\nw=" << format_double(t.weight) << " π=" << t.priority;
    } else {
      out << "label=\"" << xml_escape(t.label) << "\\nλ=" << format_double(t.rate);
      if (t.server == Server::kInfinite) out << " (∞)";
    }
    out << "\"];\n";
    auto label = [](Tokens m) {
      return m == 1 ? std::string() : "label=\"" + std::to_string(m) + "\"";
    };
    auto join = [](std::string a, const std::string& b) {
      if (a.empty()) return b;
      return b.empty() ? a : a + ", " + b;
    };
    auto edge = [&](const std::string& from, const std::string& to, const std::string& attrs) {
      out << "  " << from << " -> " << to;
      if (!attrs.empty()) out << " [" << attrs << "]";
      out << ";\n";
    };
    const std::string ti = "t" + std::to_string(i);
    for (const Arc& a : t.inputs) edge("p" + std::to_string(a.place), ti, label(a.multiplicity));
    for (const Arc& a : t.outputs) edge(ti, "p" + std::to_string(a.place), label(a.multiplicity));
    for (const Arc& a : t.inhibitors)
      edge("p" + std::to_string(a.place), ti, join("arrowhead=odot", label(a.multiplicity)));
    for (const Arc& a : t.tests)
      edge("p" + std::to_string(a.place), ti,
           join("style=dashed, dir=both", label(a.multiplicity)));
  }
  out << "}\n";
  return out.str();
}

}  // namespace tasknet::analysis
