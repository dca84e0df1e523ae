// The native YAML net format; see docs/net-format.md.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <functional>
#include <sstream>

#include "tasknet/analysis/net_io.hpp"
#include "tasknet/analysis/yaml_input.hpp"
#include "tasknet/analysis/yaml_net_body.hpp"
#include "tasknet/core/text.hpp"

namespace tasknet::analysis {
namespace {

constexpr std::string_view kFormatTag = "tasknet-net/1";

Tokens read_tokens(const std::string& file, const YAML::Node& node, const std::string& place) {
  if (node.IsNull()) return 0;
  const long long value =
      scalar_integer(file, node, "the initial marking of place '" + place + "'");
  if (value < 0 || value > 0xFFFFFFFFLL)
    throw InputError(location_of(file, node), "place '" + place + "' has initial marking " +
                                                  std::to_string(value) +
                                                  "; expected a whole number >= 0");
  return static_cast<Tokens>(value);
}

void read_arcs(const std::string& file, const YAML::Node& node, NetBuilder& builder,
               TransitionIndex t, NetBuilder::ArcKind kind, const std::string& key,
               const std::string& transition) {
  auto add = [&](const YAML::Node& place_node, Tokens multiplicity) {
    const std::string id = scalar_string(file, place_node, "a place id in '" + key + "'");
    auto p = builder.find_place(id);
    if (!p)
      throw InputError(
          location_of(file, place_node),
          "transition '" + transition + "' refers to unknown place '" + id + "' in '" + key + "'");
    builder.add_arc(t, kind, *p, multiplicity, location_of(file, place_node));
  };
  if (node.IsSequence()) {
    for (const auto& item : node) add(item, 1);
  } else if (node.IsMap()) {
    MapReader arcs(file, node, "'" + key + "' of transition '" + transition + "'");
    for (const auto& [id, value] : arcs.entries()) {
      const long long m =
          scalar_integer(file, value, "the multiplicity of the arc to '" + id + "'");
      if (m < 1 || m > 0xFFFFFFFFLL)
        throw InputError(location_of(file, value), "arc between '" + id + "' and '" + transition +
                                                       "' has multiplicity " + std::to_string(m) +
                                                       "; it must be in 1..4294967295");
      YAML::Node key_node;
      for (const auto& kv : node)
        if (kv.first.Scalar() == id) key_node = kv.first;
      add(key_node, static_cast<Tokens>(m));
    }
  } else {
    throw InputError(location_of(file, node),
                     "'" + key + "' of transition '" + transition +
                         "' must be a list of place ids or a mapping place: multiplicity, got " +
                         describe_node(node));
  }
}

void read_places(const std::string& file, MapReader& top, NetBuilder& builder) {
  const YAML::Node places = top.required("places");
  MapReader place_map(file, places, "'places'", "place id");
  for (const auto& [id, value] : place_map.entries()) {
    SourceLocation where = location_of(file, value);
    if (value.IsMap()) {
      MapReader place(file, value, "place '" + id + "'");
      const YAML::Node initial = place.get("initial");
      const Tokens tokens = initial.IsDefined() ? read_tokens(file, initial, id) : 0;
      auto label = place.optional_string("label");
      place.finish();
      builder.add_place(id, tokens, where, label);
    } else {
      builder.add_place(id, read_tokens(file, value, id), where);
    }
  }
}

// The keys action models give a transition (`after`, `alone`/`contested`), collected into
// `defaults` when it asks for them.
void collect_model_keys(const std::string& file, MapReader& tr, const std::string& id,
                        const NetBodyDefaults& defaults) {
  if (defaults.after && tr.has("after")) (*defaults.after)[id] = tr.get("after");
  if (defaults.contest)
    for (const char* key : {"alone", "contested"})
      if (tr.has(key)) {
        if (defaults.contest->count(id))
          throw InputError(location_of(file, tr.get(key)),
                           "transition '" + id + "' has both 'alone' and 'contested'; give one");
        (*defaults.contest)[id] = {key, tr.get(key)};
      }
}

void read_immediate_timing(const std::string& file, MapReader& tr, const std::string& id,
                           const std::optional<double>& weight, Transition& t) {
  t.timing = Timing::kImmediate;
  t.weight = weight.value_or(1.0);
  if (auto priority = tr.optional_integer("priority")) {
    // A transition's priority is an int: a larger number would wrap around.
    if (*priority < -1000000 || *priority > 1000000)
      throw InputError(location_of(file, tr.get("priority")),
                       "transition '" + id + "' has priority " + std::to_string(*priority) +
                           "; expected a whole number from -1000000 to 1000000");
    t.priority = static_cast<int>(*priority);
  }
  if (tr.has("server"))
    throw InputError(
        location_of(file, tr.get("server")),
        "'server' applies to exponential transitions only (transition '" + id + "' is immediate)");
  if (auto decision = tr.optional_string("decision")) {
    if (!is_decision_name(*decision))
      throw InputError(
          location_of(file, tr.get("decision")),
          "transition '" + id + "' has decision '" + printable(*decision) +
              "'; expected a name without spaces, control characters, ',', '=' or '~'");
    t.decision = *decision;
  }
}

void read_exponential_timing(const std::string& file, MapReader& tr, const std::string& id,
                             double rate, Transition& t) {
  t.timing = Timing::kExponential;
  t.rate = rate;
  for (const char* key : {"priority", "decision"})
    if (tr.has(key))
      throw InputError(location_of(file, tr.get(key)),
                       std::string("'") + key +
                           "' applies to immediate transitions only (transition '" + id +
                           "' is exponential)");
  if (auto server = tr.optional_string("server")) {
    if (*server == "single") {
      t.server = Server::kSingle;
    } else if (*server == "infinite") {
      t.server = Server::kInfinite;
    } else {
      throw InputError(
          location_of(file, tr.get("server")),
          "transition '" + id + "' has server '" + *server + "'; expected 'single' or 'infinite'");
    }
  }
}

// The transition `id` (`value`, read by `tr`) without its arcs.
Transition read_transition(const std::string& file, MapReader& tr, const std::string& id,
                           const YAML::Node& value, const NetBodyDefaults& defaults) {
  Transition t;
  t.id = id;
  t.origin = location_of(file, value);
  t.label = tr.optional_string("label").value_or(id);
  const auto rate = tr.optional_double("rate");
  const auto weight = tr.optional_double("weight");
  const auto kind = tr.optional_string("kind");
  if (kind && *kind != "exponential" && *kind != "immediate")
    throw InputError(
        location_of(file, tr.get("kind")),
        "transition '" + id + "' has kind '" + *kind + "'; expected 'exponential' or 'immediate'");
  if (rate && weight)
    throw InputError(t.origin, "transition '" + id +
                                   "' has both 'rate' (exponential) and 'weight' (immediate); "
                                   "give one");
  const bool immediate = weight.has_value() || (kind && *kind == "immediate") ||
                         (!rate && !kind && defaults.immediate_unless_rated);
  if (immediate && rate)
    throw InputError(t.origin, "transition '" + id + "' is immediate and cannot have a 'rate'");
  if (!immediate && !rate)
    throw InputError(t.origin,
                     "transition '" + id + "' needs 'rate' (exponential) or 'weight' (immediate)");
  if (immediate)
    read_immediate_timing(file, tr, id, weight, t);
  else
    read_exponential_timing(file, tr, id, *rate, t);
  return t;
}

void read_transition_arcs(const std::string& file, MapReader& tr, NetBuilder& builder,
                          TransitionIndex index, const std::string& id) {
  const std::pair<const char*, NetBuilder::ArcKind> arc_keys[] = {
      {"in", NetBuilder::ArcKind::kInput},
      {"out", NetBuilder::ArcKind::kOutput},
      {"inhibit", NetBuilder::ArcKind::kInhibitor},
      {"test", NetBuilder::ArcKind::kTest}};
  for (const auto& [key, arc_kind] : arc_keys) {
    const YAML::Node arcs = tr.get(key);
    if (arcs.IsDefined() && !arcs.IsNull())
      read_arcs(file, arcs, builder, index, arc_kind, key, id);
  }
}

void read_transitions(const std::string& file, MapReader& top, NetBuilder& builder,
                      const NetBodyDefaults& defaults) {
  const YAML::Node transitions = top.get("transitions");
  if (transitions.IsDefined() && !transitions.IsNull()) {
    MapReader transition_map(file, transitions, "'transitions'", "transition id");
    for (const auto& [id, value] : transition_map.entries()) {
      MapReader tr(file, value, "transition '" + id + "'");
      for (const char* key : {"priority", "server", "decision", "in", "out", "inhibit", "test"})
        tr.allow(key);
      collect_model_keys(file, tr, id, defaults);
      const Transition t = read_transition(file, tr, id, value, defaults);
      const TransitionIndex index = builder.add_transition(t);
      read_transition_arcs(file, tr, builder, index, id);
      tr.finish();
    }
  }
}

}  // namespace

Net read_net_body(const std::string& file, MapReader& top, const std::string& name,
                  const NetBodyDefaults& defaults) {
  NetBuilder builder(name, top.where());
  read_places(file, top, builder);
  read_transitions(file, top, builder, defaults);
  return defaults.allow_empty ? std::move(builder).build_allow_empty() : std::move(builder).build();
}

Net read_yaml_net(const std::string& text, const std::string& file) {
  const YamlDocument doc = load_yaml_string(text, file);
  MapReader top(file, doc.root, "the net file");
  if (auto format = top.optional_string("format"); format && *format != kFormatTag)
    throw InputError(
        location_of(file, top.get("format")),
        "unsupported format '" + *format + "'; expected '" + std::string(kFormatTag) + "'");
  // A scenario whose format line is missing (or misspelt) would otherwise be told it lacks places.
  if (!top.has("format") && !top.has("places") && (top.has("models") || top.has("robots")))
    throw InputError({file, 1},
                     "no 'format:' line; a scenario starts with 'format: tasknet-scenario/1', a "
                     "net file with 'format: " +
                         std::string(kFormatTag) + "'");
  top.optional_string("description");
  const std::string name =
      top.optional_string("name").value_or(std::filesystem::path(file).stem().string());
  Net net = read_net_body(file, top, name, {});
  top.finish();
  check_decisions(net);
  return net;
}

namespace {

bool plain_yaml_key(std::string_view s) {
  if (s.empty()) return false;
  const char first = s.front();
  if (!(std::isalnum(static_cast<unsigned char>(first)) || first == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-'))
      return false;
  // Words YAML would read as something else.
  static const char* const kReserved[] = {"true", "false", "yes", "no", "on", "off", "null", "~"};
  for (const char* r : kReserved)
    if (s == r) return false;
  return !parse_double(s).has_value();
}

}  // namespace

std::string yaml_text(std::string_view s) {
  if (plain_yaml_key(s)) return std::string(s);
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

namespace {

void write_arc_list(std::ostringstream& out, const Net& net, const char* key,
                    const std::vector<Arc>& arcs) {
  if (arcs.empty()) return;
  const bool all_single =
      std::all_of(arcs.begin(), arcs.end(), [](const Arc& a) { return a.multiplicity == 1; });
  out << ", " << key << ": " << (all_single ? "[" : "{");
  for (std::size_t i = 0; i < arcs.size(); ++i) {
    if (i) out << ", ";
    out << yaml_text(net.place(arcs[i].place).id);
    if (!all_single) out << ": " << arcs[i].multiplicity;
  }
  out << (all_single ? "]" : "}");
}

}  // namespace

void write_net_body(std::ostringstream& out, const Net& net, const std::string& indent,
                    bool priorities, const std::function<std::string(TransitionIndex)>& extra) {
  out << indent << "places:";
  if (net.place_count() == 0) out << " {}";
  out << "\n";
  for (const Place& p : net.places()) {
    out << indent << "  " << yaml_text(p.id) << ": ";
    if (p.label != p.id) {
      out << "{initial: " << p.initial << ", label: " << yaml_text(p.label) << "}\n";
    } else {
      out << p.initial << "\n";
    }
  }
  if (net.transition_count() == 0) return;
  out << indent << "transitions:\n";
  for (TransitionIndex index = 0; index < net.transition_count(); ++index) {
    const Transition& t = net.transition(index);
    out << indent << "  " << yaml_text(t.id) << ": {";
    if (t.immediate()) {
      out << "weight: " << format_double(t.weight);
      if (priorities || t.priority != 0) out << ", priority: " << t.priority;
      if (!t.decision.empty()) out << ", decision: " << yaml_text(t.decision);
    } else {
      out << "rate: " << format_double(t.rate);
      if (t.server == Server::kInfinite) out << ", server: infinite";
    }
    if (t.label != t.id) out << ", label: " << yaml_text(t.label);
    if (extra) out << extra(index);
    write_arc_list(out, net, "in", t.inputs);
    write_arc_list(out, net, "out", t.outputs);
    write_arc_list(out, net, "inhibit", t.inhibitors);
    write_arc_list(out, net, "test", t.tests);
    out << "}\n";
  }
}

std::string write_yaml_net(const Net& net) {
  std::ostringstream out;
  out << "format: " << kFormatTag << "\n";
  out << "name: " << yaml_text(net.name()) << "\n";
  write_net_body(out, net, "", true);
  return out.str();
}

}  // namespace tasknet::analysis
