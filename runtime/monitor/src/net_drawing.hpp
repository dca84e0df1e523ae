#pragma once
// The expanded net as SVG, laid out once by Graphviz (dot): one cluster per robot and one for the
// world, inside each a cluster per layer of the thesis's place labels (p. predicates, a. actions,
// t. tasks, m. communication actions, c. counters, memory). Complement places (NOT_x) are left
// out: a place of the drawing holds what the pair says. Every place's SVG group has the id
// "place:<id>", every transition's "transition:<id>", so that the page can put tokens on them.

#include <string>

#include "tasknet/framework/expansion.hpp"

namespace tasknet::runtime::monitor {

struct NetDrawing {
  std::string svg;
  std::size_t places = 0, transitions = 0;  // drawn
};

// Throws std::runtime_error when Graphviz cannot lay the net out.
NetDrawing draw_net(const analysis::ExpandedNet& expanded);

}  // namespace tasknet::runtime::monitor
