#include "tasknet/analysis/qualitative.hpp"

#include <algorithm>
#include <map>

#include "tasknet/analysis/graph.hpp"
#include "tasknet/analysis/symmetry.hpp"

namespace tasknet::analysis {

bool QualitativeReport::all_live() const {
  return std::all_of(live.begin(), live.end(), [](bool b) { return b; });
}

QualitativeReport qualitative(const StateSpace& g) {
  QualitativeReport r;
  r.place_bounds = g.max_tokens_per_place();
  for (Tokens b : r.place_bounds) r.max_bound = std::max(r.max_bound, b);
  r.deadlocks = g.deadlock_count();
  for (StateIndex s = 0; s < g.size(); ++s) {
    if (g.kind(s) == StateKind::kDeadlock) {
      r.first_deadlock = s;  // states are numbered breadth-first: the first is the closest
      r.deadlock_sequence = g.path_to(s);
      break;
    }
  }
  const std::size_t n = g.size();
  const std::size_t nt = g.net().transition_count();
  r.fires = g.transitions_fired();
  // Fast path: when every marking can reach the initial one the graph is one component (the
  // usual case for cyclic systems), and scanning the edge lists in order until nothing changes
  // establishes it with sequential memory access instead of a depth-first search.
  // (Every state is reachable from the initial one by construction.)
  if (confirmed_strongly_connected(g.row_starts(), g.targets(), g.initial(), true)) {
    r.graph_components.component.assign(n, 0);
    r.graph_components.count = 1;
    r.components = r.terminal_components = 1;
    r.reversible = true;
    r.live = r.fires;
    return r;
  }
  r.graph_components = strongly_connected_components(g.row_starts(), g.targets());
  const StronglyConnectedComponents& scc = r.graph_components;
  r.components = scc.count;
  std::vector<bool> terminal(scc.count, true);
  for (StateIndex s = 0; s < n; ++s)
    for (StateIndex t : g.successors(s))
      if (scc.component[t] != scc.component[s]) terminal[scc.component[s]] = false;
  r.terminal_components =
      static_cast<std::size_t>(std::count(terminal.begin(), terminal.end(), true));
  r.reversible = scc.count == 1;
  r.reversible_decided = r.reversible || g.interleavings() == Interleavings::kAll ||
                         g.kind(g.initial()) != StateKind::kVanishing;
  // A transition is live when it fires inside every terminal component. The states of a
  // symmetry-reduced graph are orbits: there a transition's orbit is live when one of its members
  // fires inside every terminal component of orbits.
  const Symmetry* symmetry = g.symmetry();
  auto orbit = [&](TransitionIndex t) { return symmetry ? symmetry->transition_orbit(t) : t; };
  std::map<std::uint32_t, std::vector<bool>> fired_in;
  MarkingBuffer m(g.codec());
  std::vector<TransitionIndex> fired;
  std::uint32_t last_component = kNoComponent;
  std::vector<bool>* in_terminal = nullptr;
  for (StateIndex s = 0; s < n; ++s) {
    const std::uint32_t c = scc.component[s];
    if (c != last_component) {
      last_component = c;
      in_terminal = terminal[c]
                        ? &fired_in.try_emplace(c, std::vector<bool>(nt, false)).first->second
                        : nullptr;
    }
    if (!in_terminal) continue;
    g.firing_transitions(s, m, fired);
    for (TransitionIndex t : fired) (*in_terminal)[orbit(t)] = true;
  }
  r.live.assign(nt, true);
  for (const auto& [c, fired] : fired_in)
    for (TransitionIndex t = 0; t < nt; ++t)
      if (!fired[orbit(t)]) r.live[t] = false;
  return r;
}

CoverabilityTree coverability_tree(const Net& net, FiringRule rule, std::size_t max_nodes) {
  CoverabilityTree tree;
  const std::size_t np = net.place_count();
  FiringPolicy policy(net, rule);
  std::vector<std::uint32_t> parent;
  tree.nodes.push_back(net.initial_marking());
  tree.children.emplace_back();
  parent.push_back(0xFFFFFFFFu);
  std::map<Marking, std::uint32_t> done;
  std::vector<std::uint32_t> stack{0};
  std::vector<TransitionIndex> fired;
  while (!stack.empty()) {
    const std::uint32_t node = stack.back();
    stack.pop_back();
    const Marking m = tree.nodes[node];
    if (auto it = done.find(m); it != done.end() && it->second != node) continue;  // old node
    done.emplace(m, node);
    fired.clear();
    policy.enabled(m.data(), fired);  // ω ≥ any multiplicity, so ω places enable
    if (fired.empty()) {
      if (std::find(m.begin(), m.end(), kOmega) == m.end()) tree.deadlocks.push_back(node);
      continue;
    }
    for (TransitionIndex t : fired) {
      Marking next = m;
      const Transition& tr = net.transition(t);
      for (const Arc& a : tr.inputs)
        if (next[a.place] != kOmega) next[a.place] -= a.multiplicity;
      for (const Arc& a : tr.outputs)
        if (next[a.place] != kOmega) next[a.place] += a.multiplicity;
      // ω-acceleration: strictly covering an ancestor.
      for (std::uint32_t a = node; a != 0xFFFFFFFFu; a = parent[a]) {
        const Marking& anc = tree.nodes[a];
        bool covers = true, strict = false;
        for (std::size_t p = 0; p < np && covers; ++p) {
          if (next[p] < anc[p])
            covers = false;
          else if (next[p] > anc[p])
            strict = true;
        }
        if (covers && strict)
          for (std::size_t p = 0; p < np; ++p)
            if (next[p] > anc[p]) next[p] = kOmega;
      }
      if (auto it = done.find(next); it != done.end()) {
        tree.children[node].emplace_back(t, it->second);
        continue;
      }
      if (tree.nodes.size() >= max_nodes) {
        tree.truncated = true;
        continue;
      }
      const auto child = static_cast<std::uint32_t>(tree.nodes.size());
      tree.nodes.push_back(next);
      tree.children.emplace_back();
      parent.push_back(node);
      tree.children[node].emplace_back(t, child);
      stack.push_back(child);
    }
  }
  tree.place_bounds.assign(np, 0);
  for (const Marking& m : tree.nodes)
    for (std::size_t p = 0; p < np; ++p)
      tree.place_bounds[p] = std::max(tree.place_bounds[p], m[p]);
  return tree;
}

}  // namespace tasknet::analysis
