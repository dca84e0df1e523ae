#include "tasknet/analysis/symmetry.hpp"

#include <algorithm>
#include <cassert>
#include <cctype>
#include <map>
#include <numeric>

namespace tasknet::analysis {

void SymmetryRequirements::add(const Measure& m) {
  if (m.kind == MeasureKind::kThroughput)
    transitions.push_back({m.name, m.transition});
  else if (m.expression)
    expressions.push_back({m.name, &*m.expression});
}

// ---------------------------------------------------------------------------------------------
// Names: an id read as a pattern and the agents it names, e.g. "p.R2R1CloseToBall" as
// ("p.<0><1>CloseToBall", [R2, R1]).

struct Symmetry::Names {
  struct Decomposed {
    std::uint32_t slot = 0;
    std::vector<std::uint32_t> agents;
  };
  std::vector<Decomposed> places, transitions;
  std::uint32_t place_slots = 0, transition_slots = 0;

  Names(const Net& net, const std::vector<std::string>& agent_names) {
    std::map<std::string, std::uint32_t> place_patterns, transition_patterns;
    for (const Place& p : net.places())
      places.push_back(decompose(p.id, agent_names, place_patterns));
    for (const Transition& t : net.transitions())
      transitions.push_back(decompose(t.id, agent_names, transition_patterns));
    place_slots = static_cast<std::uint32_t>(place_patterns.size());
    transition_slots = static_cast<std::uint32_t>(transition_patterns.size());
  }

  // An agent's name counts wherever it is not the head of a longer number ("R1" in "R10"); a
  // name that only looks like an agent's is caught when the permutation is checked.
  static Decomposed decompose(const std::string& id, const std::vector<std::string>& agent_names,
                              std::map<std::string, std::uint32_t>& patterns) {
    Decomposed d;
    std::string pattern;
    for (std::size_t i = 0; i < id.size();) {
      std::optional<std::uint32_t> match;
      std::size_t length = 0;
      for (std::uint32_t a = 0; a < agent_names.size(); ++a) {
        const std::string& name = agent_names[a];
        if (name.size() <= length || id.compare(i, name.size(), name) != 0) continue;
        const std::size_t end = i + name.size();
        if (end < id.size() && std::isdigit(static_cast<unsigned char>(id[end]))) continue;
        match = a;
        length = name.size();
      }
      if (!match) {
        pattern += id[i++];
        continue;
      }
      auto at = std::find(d.agents.begin(), d.agents.end(), *match);
      if (at == d.agents.end()) at = d.agents.insert(d.agents.end(), *match);
      pattern += '\x01';
      pattern += static_cast<char>('0' + (at - d.agents.begin()));
      i += length;
    }
    d.slot =
        patterns.try_emplace(pattern, static_cast<std::uint32_t>(patterns.size())).first->second;
    return d;
  }
};

namespace {

constexpr std::size_t kMaxNamed = 3;  // agents one id may name

std::size_t tuple_index(const std::vector<std::uint32_t>& agents, std::size_t n) {
  std::size_t index = 0;
  for (std::size_t k = agents.size(); k-- > 0;) index = index * n + agents[k];
  return index;
}

std::size_t power(std::size_t n, std::size_t k) {
  std::size_t r = 1;
  while (k--) r *= n;
  return r;
}

// slot → element per agent tuple, for ids naming at most kMaxNamed agents.
std::vector<std::vector<std::uint32_t>> lookup_table(
    const std::vector<Symmetry::Names::Decomposed>& elements, std::uint32_t slots, std::size_t n) {
  std::vector<std::vector<std::uint32_t>> table(slots);
  for (std::uint32_t e = 0; e < elements.size(); ++e) {
    const auto& d = elements[e];
    if (d.agents.size() > kMaxNamed) continue;
    auto& row = table[d.slot];
    if (row.empty()) row.assign(power(n, d.agents.size()), 0xFFFFFFFFu);
    row[tuple_index(d.agents, n)] = e;
  }
  return table;
}

// The arcs with their places mapped (an empty map keeps them), in a canonical order.
std::vector<Arc> mapped(const std::vector<Arc>& arcs, const std::vector<std::uint32_t>& places) {
  std::vector<Arc> out;
  for (const Arc& a : arcs)
    out.push_back({places.empty() ? a.place : places[a.place], a.multiplicity});
  std::sort(out.begin(), out.end(), [](const Arc& x, const Arc& y) {
    return x.place != y.place ? x.place < y.place : x.multiplicity < y.multiplicity;
  });
  return out;
}

bool same_arcs(const std::vector<Arc>& x, const std::vector<Arc>& y) {
  return x.size() == y.size() && std::equal(x.begin(), x.end(), y.begin(), [](auto& a, auto& b) {
           return a.place == b.place && a.multiplicity == b.multiplicity;
         });
}

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// The transposition of two agents, as maps of places and transitions; or why it is none.
struct Transposition {
  std::vector<std::uint32_t> places, transitions;
  std::string failure;
  bool structural = true;  // the failure is the net's, not a measure's
};

std::uint32_t swapped(const Symmetry::Names::Decomposed& d,
                      const std::vector<std::vector<std::uint32_t>>& table, std::size_t n,
                      std::uint32_t a, std::uint32_t b) {
  if (d.agents.size() > kMaxNamed) return 0xFFFFFFFFu;
  std::vector<std::uint32_t> agents = d.agents;
  for (std::uint32_t& x : agents) x = x == a ? b : x == b ? a : x;
  return table[d.slot][tuple_index(agents, n)];
}

Transposition transpose(const Net& net, const Symmetry::Names& names,
                        const std::vector<std::vector<std::uint32_t>>& place_table,
                        const std::vector<std::vector<std::uint32_t>>& transition_table,
                        std::size_t n, std::uint32_t a, std::uint32_t b,
                        const SymmetryRequirements& keep) {
  Transposition t;
  // Each element's counterpart under the swap, or the first that has none.
  auto map_all = [&](const auto& decomposed, const auto& table, std::vector<std::uint32_t>& out,
                     auto name_of) {
    for (std::uint32_t e = 0; e < decomposed.size(); ++e) {
      const std::uint32_t image = swapped(decomposed[e], table, n, a, b);
      if (image == 0xFFFFFFFFu) {
        t.failure = name_of(e) + " has no counterpart";
        return false;
      }
      out.push_back(image);
    }
    return true;
  };
  if (!map_all(names.places, place_table, t.places,
               [&](std::uint32_t p) { return "place " + net.place(p).id; }) ||
      !map_all(names.transitions, transition_table, t.transitions,
               [&](std::uint32_t x) { return "transition " + net.transition(x).id; }))
    return t;
  for (TransitionIndex x = 0; x < net.transition_count(); ++x) {
    const Transition& from = net.transition(x);
    const Transition& to = net.transition(t.transitions[x]);
    const bool timing = from.timing == to.timing && from.server == to.server &&
                        (from.immediate() ? from.weight == to.weight && from.priority == to.priority
                                          : from.rate == to.rate);
    const bool arcs = same_arcs(mapped(from.inputs, t.places), mapped(to.inputs, {})) &&
                      same_arcs(mapped(from.outputs, t.places), mapped(to.outputs, {})) &&
                      same_arcs(mapped(from.tests, t.places), mapped(to.tests, {})) &&
                      same_arcs(mapped(from.inhibitors, t.places), mapped(to.inhibitors, {}));
    if (!timing || !arcs) {
      const std::string what = timing ? "arcs" : "timing";
      // A transition that names several of the agents maps onto itself and may still change.
      t.failure = from.id == to.id
                      ? "transition " + from.id + " changes its " + what + " when they swap"
                      : "transition " + from.id + " and " + to.id + " differ in their " + what;
      return t;
    }
  }
  t.structural = false;
  for (const auto& e : keep.expressions) {
    if (e.expression->structure_key(t.places) != e.expression->structure_key()) {
      t.failure = "measure " + e.name + " tells them apart";
      return t;
    }
  }
  for (const auto& x : keep.transitions) {
    if (t.transitions[x.transition] != x.transition) {
      t.failure = "measure " + x.name + " is the throughput of one of them";
      return t;
    }
  }
  return t;
}

}  // namespace

Symmetry Symmetry::find(const Net& net, const std::vector<std::string>& agents,
                        const SymmetryRequirements& keep) {
  Symmetry s;
  s.agents_ = agents;
  s.place_count_ = net.place_count();
  s.place_orbit_.resize(net.place_count());
  std::iota(s.place_orbit_.begin(), s.place_orbit_.end(), PlaceIndex{0});
  s.transition_orbit_.resize(net.transition_count());
  std::iota(s.transition_orbit_.begin(), s.transition_orbit_.end(), TransitionIndex{0});
  const std::size_t n = agents.size();
  if (n < 2) return s;
  if (!keep.counts_markings.empty()) {
    s.refused_ = keep.counts_markings + " counts markings one by one";
    return s;
  }
  const Names names(net, agents);
  const auto place_table = lookup_table(names.places, names.place_slots, n);
  const auto transition_table = lookup_table(names.transitions, names.transition_slots, n);
  UnionFind same(n);
  UnionFind place_orbits(net.place_count()), transition_orbits(net.transition_count());
  for (std::uint32_t a = 0; a < n; ++a) {
    for (std::uint32_t b = a + 1; b < n; ++b) {
      if (same.find(a) == same.find(b)) continue;
      const Transposition t = transpose(net, names, place_table, transition_table, n, a, b, keep);
      if (!t.failure.empty()) {
        if (!t.structural || s.notes_.size() < 5)
          s.notes_.push_back(agents[a] + " and " + agents[b] +
                             " are not interchanged: " + t.failure);
        continue;
      }
      same.join(a, b);
      for (PlaceIndex p = 0; p < t.places.size(); ++p) place_orbits.join(p, t.places[p]);
      for (TransitionIndex x = 0; x < t.transitions.size(); ++x)
        transition_orbits.join(x, t.transitions[x]);
    }
  }
  std::map<std::uint32_t, std::vector<std::uint32_t>> by_root;
  for (std::uint32_t a = 0; a < n; ++a) by_root[same.find(a)].push_back(a);
  for (auto& [root, members] : by_root)
    if (members.size() >= 2) s.classes_.push_back(members);
  if (s.classes_.empty()) return s;
  for (PlaceIndex p = 0; p < net.place_count(); ++p) s.place_orbit_[p] = place_orbits.find(p);
  for (TransitionIndex x = 0; x < net.transition_count(); ++x)
    s.transition_orbit_[x] = transition_orbits.find(x);
  s.slot_places_ = place_table;
  s.build_tables(net, names);
  return s;
}

void Symmetry::build_tables(const Net& net, const Names& names) {
  const std::size_t n = agents_.size();
  std::vector<int> class_of(n, -1);
  for (std::size_t c = 0; c < classes_.size(); ++c)
    for (std::uint32_t a : classes_[c]) class_of[a] = static_cast<int>(c);
  slot_.resize(net.place_count());
  tuple_.resize(net.place_count());
  arity_.resize(net.place_count());
  own_.assign(classes_.size(), {});
  std::vector<std::map<std::uint32_t, std::size_t>> own_slot(classes_.size());
  std::map<std::uint32_t, std::uint32_t> own_rows;  // slot → its row of own_table_
  for (PlaceIndex p = 0; p < net.place_count(); ++p) {
    const Names::Decomposed& d = names.places[p];
    slot_[p] = d.slot;
    arity_[p] = static_cast<std::uint8_t>(d.agents.size());
    tuple_[p] = {kAbsent, kAbsent, kAbsent};
    // Every transposition used mapped each place, so no moved place names more than kMaxNamed.
    bool moved = false;
    for (std::size_t k = 0; k < d.agents.size() && k < kMaxNamed; ++k) {
      tuple_[p][k] = d.agents[k];
      moved = moved || class_of[d.agents[k]] >= 0;
    }
    if (!moved) continue;
    assert(d.agents.size() <= kMaxNamed);
    if (d.agents.size() > 1) {
      relational_.push_back(p);
      continue;
    }
    auto [row, added] = own_rows.try_emplace(d.slot, static_cast<std::uint32_t>(own_table_.size()));
    if (added)
      own_table_.insert(own_table_.end(), slot_places_[d.slot].begin(), slot_places_[d.slot].end());
    own_moves_.push_back({p, d.agents[0], row->second});
    const int c = class_of[d.agents[0]];
    auto [it, fresh] = own_slot[c].try_emplace(d.slot, own_[c].size());
    if (fresh) own_[c].emplace_back(classes_[c].size(), PlaceIndex{kAbsent});
    const std::size_t position =
        std::find(classes_[c].begin(), classes_[c].end(), d.agents[0]) - classes_[c].begin();
    own_[c][it->second][position] = p;
  }
}

std::vector<std::vector<std::string>> Symmetry::classes() const {
  std::vector<std::vector<std::string>> out;
  for (const auto& c : classes_) {
    out.emplace_back();
    for (std::uint32_t a : c) out.back().push_back(agents_[a]);
  }
  return out;
}

double Symmetry::group_order() const {
  double order = 1;
  for (const auto& c : classes_)
    for (std::size_t k = 2; k <= c.size(); ++k) order *= static_cast<double>(k);
  return order;
}

std::string Symmetry::description() const {
  if (classes_.empty()) return "none";
  std::string text;
  for (const auto& c : classes_) {
    if (!text.empty()) text += " × ";
    text += "S" + std::to_string(c.size()) + " on {";
    for (std::size_t k = 0; k < c.size(); ++k) text += (k ? ", " : "") + agents_[c[k]];
    text += "}";
  }
  return text;
}

std::uint32_t Symmetry::image(PlaceIndex p, const std::vector<std::uint32_t>& agent_map) const {
  const std::size_t n = agents_.size();
  std::size_t index = 0;
  for (std::size_t k = arity_[p]; k-- > 0;) index = index * n + agent_map[tuple_[p][k]];
  return slot_places_[slot_[p]][index];
}

void Symmetry::apply(const Tokens* from, Tokens* to,
                     const std::vector<std::uint32_t>& agent_map) const {
  std::copy(from, from + place_count_, to);
  // A place of one agent moves to its slot's place of the agent it becomes.
  for (const OwnMove& o : own_moves_) to[own_table_[o.row + agent_map[o.agent]]] = from[o.place];
  for (PlaceIndex p : relational_) to[image(p, agent_map)] = from[p];
}

std::uint64_t Symmetry::canonicalize(Tokens* marking, Scratch& scratch) const {
  if (classes_.empty()) return 1;
  const std::size_t n = agents_.size();
  // Sort each class's agents by the marking of their own places: the canonical marking gives
  // the i-th agent of a class the i-th smallest of those vectors.
  std::vector<std::uint32_t>& map = scratch.order;  // agent → agent it becomes
  map.resize(n);
  std::iota(map.begin(), map.end(), 0u);
  auto& ties = scratch.ties;  // (class, begin, end)
  ties.clear();
  auto& sorted = scratch.sorted;
  sorted.resize(classes_.size());
  std::uint64_t stabiliser = 1;
  for (std::size_t c = 0; c < classes_.size(); ++c) {
    const auto& members = classes_[c];
    const auto& own = own_[c];
    auto less = [&](std::uint32_t x, std::uint32_t y) {
      for (const auto& places : own)
        if (marking[places[x]] != marking[places[y]])
          return marking[places[x]] < marking[places[y]];
      return false;
    };
    auto equal = [&](std::uint32_t x, std::uint32_t y) { return !less(x, y) && !less(y, x); };
    std::vector<std::uint32_t>& order = sorted[c];  // positions within the class
    order.resize(members.size());
    std::iota(order.begin(), order.end(), 0u);
    // Insertion sort: stable, and without the buffer a library sort allocates for a few agents.
    for (std::size_t i = 1; i < order.size(); ++i)
      for (std::size_t j = i; j > 0 && less(order[j], order[j - 1]); --j)
        std::swap(order[j], order[j - 1]);
    for (std::size_t i = 0; i < order.size();) {
      std::size_t j = i + 1;
      while (j < order.size() && equal(order[i], order[j])) ++j;
      if (j - i > 1) {
        ties.push_back({c, i, j});
        for (std::size_t k = 2; k <= j - i; ++k) stabiliser *= k;
      }
      i = j;
    }
  }
  auto fill_map = [&] {
    for (std::size_t c = 0; c < classes_.size(); ++c)
      for (std::size_t i = 0; i < sorted[c].size(); ++i)
        map[classes_[c][sorted[c][i]]] = classes_[c][i];
  };
  fill_map();
  if (!relational_.empty() && !ties.empty()) {
    // Tied agents differ only in the places that name several agents: try every order of each
    // tie and keep the one whose relational places read smallest. The inverse map says where each
    // relational place of the result comes from.
    std::vector<std::uint32_t>& inverse = scratch.trial;
    inverse.resize(n);
    auto relational_values = [&](std::vector<Tokens>& out) {
      for (std::uint32_t a = 0; a < n; ++a) inverse[map[a]] = a;
      out.clear();
      for (PlaceIndex q : relational_) out.push_back(marking[image(q, inverse)]);
    };
    for (const auto& [cls, begin, end] : ties)
      std::sort(sorted[cls].begin() + static_cast<std::ptrdiff_t>(begin),
                sorted[cls].begin() + static_cast<std::ptrdiff_t>(end));
    fill_map();
    relational_values(scratch.best_values);
    scratch.best = map;
    stabiliser = 1;
    for (;;) {
      std::size_t r = ties.size();
      while (r-- > 0) {
        const auto& [cls, begin, end] = ties[r];
        auto& order = sorted[cls];
        if (std::next_permutation(order.begin() + static_cast<std::ptrdiff_t>(begin),
                                  order.begin() + static_cast<std::ptrdiff_t>(end)))
          break;
      }
      if (r == static_cast<std::size_t>(-1)) break;
      fill_map();
      relational_values(scratch.trial_values);
      if (scratch.trial_values < scratch.best_values) {
        std::swap(scratch.trial_values, scratch.best_values);
        scratch.best = map;
        stabiliser = 1;
      } else if (scratch.trial_values == scratch.best_values) {
        ++stabiliser;
      }
    }
    map = scratch.best;
  }
  bool identity = true;
  for (std::uint32_t a = 0; a < n && identity; ++a) identity = map[a] == a;
  if (!identity) {  // the marking is canonical already when no agent moves
    scratch.copy.assign(marking, marking + place_count_);
    apply(scratch.copy.data(), marking, map);
  }
  return stabiliser;
}

}  // namespace tasknet::analysis
