#include "net_drawing.hpp"

#include <graphviz/gvc.h>

#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

namespace tasknet::runtime::monitor {

namespace {

using analysis::PlaceKind;

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string layer_name(PlaceKind kind) {
  switch (kind) {
    case PlaceKind::kPredicate:
      return "p. predicates";
    case PlaceKind::kAction:
      return "a. actions";
    case PlaceKind::kTask:
      return "t. tasks";
    case PlaceKind::kMessage:
      return "m. communication actions";
    case PlaceKind::kCounter:
      return "c. counters";
    case PlaceKind::kMemory:
      return "memory";
  }
  return "memory";
}

// Complements: p.NOT_X of a predicate, NOT_a.X (and the like) of any other place.
bool drawn(const analysis::Place& p) {
  return !p.parsed.negated && p.label.rfind("NOT_", 0) != 0;
}

// The dot text: owner → layer → places; transitions in their owner's cluster.
std::string dot_text(const analysis::ExpandedNet& expanded, NetDrawing& counts) {
  const analysis::Net& net = expanded.net;
  std::map<std::string, std::map<std::string, std::vector<std::size_t>>> places;
  std::map<std::string, std::vector<std::size_t>> transitions;
  for (std::size_t p = 0; p < net.place_count(); ++p)
    if (drawn(net.place(p)))
      places[expanded.place_origin[p].robot][layer_name(net.place(p).parsed.kind)].push_back(p);
  for (std::size_t t = 0; t < net.transition_count(); ++t)
    transitions[expanded.transition_origin[t].robot].push_back(t);

  std::ostringstream dot;
  dot << "digraph net {\n  rankdir=LR; nodesep=0.15; ranksep=0.35; fontname=\"Helvetica\";\n"
      << "  node [fontname=\"Helvetica\", fontsize=10]; edge [arrowsize=0.5, color=\"#888888\"];\n";
  std::set<std::string> owners;
  for (const auto& [owner, layers] : places) owners.insert(owner);
  for (const auto& [owner, list] : transitions) owners.insert(owner);
  int cluster = 0;
  for (const std::string& owner : owners) {
    dot << "  subgraph cluster_" << cluster++
        << " {\n    label=" << quoted(owner.empty() ? "world" : owner)
        << "; style=rounded; color=\"#4a6fa5\"; fontsize=14;\n";
    for (const auto& [layer, list] : places[owner]) {
      dot << "    subgraph cluster_" << cluster++ << " {\n      label=" << quoted(layer)
          << "; style=dashed; color=\"#bbbbbb\"; fontsize=10;\n";
      for (std::size_t p : list) {
        const analysis::Place& place = net.place(p);
        dot << "      p" << p << " [shape=circle, width=0.3, fixedsize=false, label=\"\", xlabel="
            << quoted(place.label) << ", id=" << quoted("place:" + place.id)
            << ", tooltip=" << quoted(place.id) << "];\n";
        ++counts.places;
      }
      dot << "    }\n";
    }
    for (std::size_t t : transitions[owner]) {
      const analysis::Transition& tr = net.transition(t);
      dot << "    t" << t << " [shape=box, style=filled, fillcolor="
          << (tr.immediate() ? "\"#333333\", width=0.05" : "\"#ffffff\", width=0.15")
          << ", height=0.3, label=\"\", xlabel=" << quoted(tr.id)
          << ", id=" << quoted("transition:" + tr.id) << ", tooltip=" << quoted(tr.id) << "];\n";
      ++counts.transitions;
    }
    dot << "  }\n";
  }
  for (std::size_t t = 0; t < net.transition_count(); ++t) {
    const analysis::Transition& tr = net.transition(t);
    for (const analysis::Arc& a : tr.inputs)
      if (drawn(net.place(a.place))) dot << "  p" << a.place << " -> t" << t << ";\n";
    for (const analysis::Arc& a : tr.outputs)
      if (drawn(net.place(a.place))) dot << "  t" << t << " -> p" << a.place << ";\n";
    for (const analysis::Arc& a : tr.inhibitors)
      if (drawn(net.place(a.place)))
        dot << "  p" << a.place << " -> t" << t << " [arrowhead=odot];\n";
    for (const analysis::Arc& a : tr.tests)
      if (drawn(net.place(a.place)))
        dot << "  p" << a.place << " -> t" << t << " [arrowhead=none, style=dotted];\n";
  }
  dot << "}\n";
  return dot.str();
}

}  // namespace

NetDrawing draw_net(const analysis::ExpandedNet& expanded) {
  NetDrawing drawing;
  const std::string dot = dot_text(expanded, drawing);
  std::unique_ptr<GVC_t, int (*)(GVC_t*)> gvc(gvContext(), gvFreeContext);
  std::unique_ptr<Agraph_t, int (*)(Agraph_t*)> graph(agmemread(dot.c_str()), agclose);
  if (!gvc || !graph) throw std::runtime_error("Graphviz could not read the net's drawing");
  if (gvLayout(gvc.get(), graph.get(), "dot") != 0)
    throw std::runtime_error("Graphviz could not lay the net out");
  char* data = nullptr;
  unsigned int length = 0;
  const int rendered = gvRenderData(gvc.get(), graph.get(), "svg", &data, &length);
  if (rendered == 0 && data) drawing.svg.assign(data, length);
  if (data) gvFreeRenderData(data);
  gvFreeLayout(gvc.get(), graph.get());
  if (rendered != 0) throw std::runtime_error("Graphviz could not draw the net as SVG");
  // The page embeds the drawing: the XML prologue and doctype stay out of the HTML.
  const std::size_t svg = drawing.svg.find("<svg");
  if (svg != std::string::npos) drawing.svg.erase(0, svg);
  return drawing;
}

}  // namespace tasknet::runtime::monitor
