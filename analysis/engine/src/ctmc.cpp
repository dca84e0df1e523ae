#include "tasknet/analysis/ctmc.hpp"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <chrono>
#include <numeric>
#include <thread>

#include "tasknet/analysis/graph.hpp"

namespace tasknet::analysis {
namespace {

using SparseVector = std::vector<std::pair<std::uint32_t, double>>;

// Distributions (or expected counts) over tangible states, one per vanishing state, stored in
// one pool: a vanishing part of a hundred million states holds them in a few bytes per entry.
class SparseRowsByState {
 public:
  explicit SparseRowsByState(std::size_t states) {
    start_.resize(states, 0);
    length_.resize(states, 0);
  }
  template <typename Visit>
  void for_each(std::uint32_t v, Visit&& visit) const {
    for (std::uint64_t k = start_[v]; k < start_[v] + length_[v]; ++k) visit(cols_[k], vals_[k]);
  }
  void set(std::uint32_t v, const SparseVector& row) {
    start_[v] = cols_.size();
    length_[v] = static_cast<std::uint32_t>(row.size());
    for (const auto& [c, x] : row) {
      cols_.push_back(c);
      vals_.push_back(x);
    }
  }
  void scale(std::uint32_t v, double factor) {
    for (std::uint64_t k = start_[v]; k < start_[v] + length_[v]; ++k) vals_[k] *= factor;
  }

 private:
  detail::MappedArray<std::uint64_t> start_;
  detail::MappedArray<std::uint32_t> length_;
  detail::MappedArray<std::uint32_t> cols_;
  detail::MappedArray<double> vals_;
};

// Accumulates scaled sparse vectors into a dense scratch row, remembering the touched columns.
class Accumulator {
 public:
  void add(std::uint32_t col, double value) {
    if (col >= dense_.size()) {
      const std::size_t size = std::max<std::size_t>(col + 1, dense_.size() * 2);
      dense_.resize(size, 0.0);
      touched_mark_.resize(size, 0);
    }
    if (!touched_mark_[col]) {
      touched_mark_[col] = 1;
      touched_.push_back(col);
    }
    dense_[col] += value;
  }
  void add(const SparseRowsByState& rows, std::uint32_t v, double scale) {
    rows.for_each(v, [&](std::uint32_t c, double x) { add(c, x * scale); });
  }
  SparseVector take() {
    std::sort(touched_.begin(), touched_.end());
    SparseVector out;
    out.reserve(touched_.size());
    for (std::uint32_t c : touched_) {
      if (dense_[c] != 0.0) out.emplace_back(c, dense_[c]);
      dense_[c] = 0.0;
      touched_mark_[c] = 0;
    }
    touched_.clear();
    return out;
  }

 private:
  std::vector<double> dense_;
  std::vector<std::uint8_t> touched_mark_;
  std::vector<std::uint32_t> touched_;
};

std::string describe_marking(const StateSpace& g, StateIndex s) {
  std::string out;
  const Marking m = g.marking(s);
  for (PlaceIndex p = 0; p < m.size(); ++p) {
    if (!m[p]) continue;
    if (!out.empty()) out += ' ';
    out += g.net().place(p).id;
    if (m[p] != 1) out += "=" + std::to_string(m[p]);
  }
  return "[" + out + "]";
}

// The zero-time part of the chain: the vanishing states, their branching probabilities and the
// strongly connected components among them, solved sink-first. Probabilities are computed from
// the markings as they are needed, not stored: the part may hold most of a large graph.
class VanishingPart {
 public:
  explicit VanishingPart(const StateSpace& g) : g_(g), m_(g.codec()) {
    local_.resize(g.size(), kNotVanishing);
    for (StateIndex s = 0; s < g.size(); ++s) {
      if (g.kind(s) == StateKind::kVanishing) {
        local_[s] = static_cast<std::uint32_t>(states_.size());
        states_.push_back(s);
      }
    }
    if (states_.empty()) return;
    // Components of the vanishing subgraph, found on the graph's own successor lists.
    const StronglyConnectedComponents scc = strongly_connected_components(
        g.row_starts(), g.targets(),
        [&](std::size_t s) { return g.kind(static_cast<StateIndex>(s)) != StateKind::kVanishing; });
    count_ = scc.count;
    component_.resize(states_.size());
    member_start_.resize(std::size_t{count_} + 1, 0);
    for (std::uint32_t v = 0; v < states_.size(); ++v) {
      component_[v] = scc.component[states_[v]];
      ++member_start_[component_[v] + 1];
    }
    for (std::uint32_t c = 0; c < count_; ++c) member_start_[c + 1] += member_start_[c];
    members_.resize(states_.size());
    std::vector<std::uint32_t> cursor(member_start_.begin(), member_start_.end() - 1);
    for (std::uint32_t v = 0; v < states_.size(); ++v) members_[cursor[component_[v]]++] = v;
  }

  bool empty() const { return states_.empty(); }
  std::size_t size() const { return states_.size(); }
  std::uint32_t local(StateIndex s) const { return local_[s]; }

  // visit(target state, transition, probability) for each firing of vanishing state v.
  template <typename Visit>
  void for_each_edge(std::uint32_t v, Visit&& visit) {
    const StateIndex s = states_[v];
    g_.marking(s, m_);
    fired_.clear();
    g_.policy().enabled(m_, fired_);
    const auto targets = g_.successors(s);
    double total = 0;
    for (TransitionIndex t : fired_) total += g_.policy().intensity(t, m_.data());
    for (std::size_t k = 0; k < fired_.size(); ++k)
      visit(targets[k], fired_[k], g_.policy().intensity(fired_[k], m_.data()) / total);
  }

  // Solves X_v = c_v + Σ_{u vanishing} P(v,u) X_u for every vanishing v; constant(target,
  // transition, probability, acc) adds the contribution of one firing of v to c_v. Returns an
  // error message on a timeless trap.
  template <class Constant>
  std::string solve(Constant constant, SparseRowsByState& x) {
    Accumulator acc;
    for (std::uint32_t c = 0; c < count_; ++c) {
      const std::span<const std::uint32_t> comp(members_.data() + member_start_[c],
                                                member_start_[c + 1] - member_start_[c]);
      if (!exits(comp, c))
        return "timeless trap: the vanishing marking " + describe_marking(g_, states_[comp[0]]) +
               " (reached by firing " + path_text(states_[comp[0]]) +
               ") can never reach a tangible marking; the CTMC is undefined";
      if (comp.size() == 1) {
        const std::uint32_t v = comp[0];
        double self = 0;
        for_each_edge(v, [&](StateIndex target, TransitionIndex t, double p) {
          constant(target, t, p, acc);
          const std::uint32_t u = local_[target];
          if (u == v)
            self += p;
          else if (u != kNotVanishing)
            acc.add(x, u, p);
        });
        x.set(v, acc.take());
        if (self > 0) x.scale(v, 1.0 / (1.0 - self));
        continue;
      }
      solve_loop(comp, c, constant, acc, x);
    }
    return {};
  }

 private:
  // Whether some firing leaves the component.
  bool exits(std::span<const std::uint32_t> comp, std::uint32_t c) const {
    for (std::uint32_t v : comp)
      for (StateIndex target : g_.successors(states_[v])) {
        const std::uint32_t u = local_[target];
        if (u == kNotVanishing || component_[u] != c) return true;
      }
    return false;
  }

  // A vanishing loop: (I − P_CC) X_C = c_C + P_C,out X_out, solved directly.
  template <class Constant>
  void solve_loop(std::span<const std::uint32_t> comp, std::uint32_t c, Constant& constant,
                  Accumulator& acc, SparseRowsByState& x) {
    const std::size_t k = comp.size();
    std::unordered_map<std::uint32_t, std::uint32_t> pos;
    for (std::uint32_t i = 0; i < k; ++i) pos.emplace(comp[i], i);
    std::vector<SparseVector> rhs(k);
    std::vector<std::uint32_t> columns;
    std::vector<Eigen::Triplet<double>> inside;  // −P_CC
    for (std::uint32_t i = 0; i < k; ++i) {
      for_each_edge(comp[i], [&](StateIndex target, TransitionIndex t, double p) {
        constant(target, t, p, acc);
        const std::uint32_t u = local_[target];
        if (u == kNotVanishing) return;
        if (component_[u] != c)
          acc.add(x, u, p);
        else
          inside.emplace_back(i, pos.at(u), -p);
      });
      rhs[i] = acc.take();
      for (const auto& [col, value] : rhs[i]) columns.push_back(col);
    }
    std::sort(columns.begin(), columns.end());
    columns.erase(std::unique(columns.begin(), columns.end()), columns.end());
    std::unordered_map<std::uint32_t, std::uint32_t> colpos;
    for (std::uint32_t j = 0; j < columns.size(); ++j) colpos.emplace(columns[j], j);
    const auto rows = static_cast<Eigen::Index>(k);
    Eigen::MatrixXd b = Eigen::MatrixXd::Zero(rows, static_cast<Eigen::Index>(columns.size()));
    for (std::uint32_t i = 0; i < k; ++i)
      for (const auto& [col, value] : rhs[i]) b(i, colpos.at(col)) = value;
    Eigen::MatrixXd solution;
    if (k <= 2000) {
      Eigen::MatrixXd a = Eigen::MatrixXd::Identity(rows, rows);
      for (const auto& e : inside) a(e.row(), e.col()) += e.value();
      solution = a.partialPivLu().solve(b);
    } else {
      for (std::uint32_t i = 0; i < k; ++i) inside.emplace_back(i, i, 1.0);
      Eigen::SparseMatrix<double> a(rows, rows);
      a.setFromTriplets(inside.begin(), inside.end());  // duplicates are summed
      Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
      lu.compute(a);
      solution = lu.solve(b);
    }
    for (std::uint32_t i = 0; i < k; ++i) {
      SparseVector row;
      for (std::uint32_t j = 0; j < columns.size(); ++j)
        if (solution(i, j) != 0.0) row.emplace_back(columns[j], solution(i, j));
      x.set(comp[i], row);
    }
  }

  std::string path_text(StateIndex s) const {
    std::string out;
    for (TransitionIndex t : g_.path_to(s))
      out += (out.empty() ? "" : " ") + g_.net().transition(t).id;
    return out.empty() ? "nothing" : out;
  }

  static constexpr std::uint32_t kNotVanishing = 0xFFFFFFFFu;
  const StateSpace& g_;
  MarkingBuffer m_;
  std::vector<TransitionIndex> fired_;
  detail::MappedArray<std::uint32_t> local_;  // per graph state
  detail::MappedArray<StateIndex> states_;    // per vanishing state
  detail::MappedArray<std::uint32_t> component_;
  std::uint32_t count_ = 0;
  std::vector<std::uint32_t> member_start_;  // per component, into members_
  detail::MappedArray<std::uint32_t> members_;
};

}  // namespace

std::size_t Ctmc::memory_bytes() const {
  return rates.memory_bytes() + exit_rate.size() * sizeof(double) + initial.size() * 16 +
         state.size() * sizeof(StateIndex) + tangible_of.size() * sizeof(std::uint32_t);
}

std::vector<double> Ctmc::initial_distribution() const {
  std::vector<double> v(size(), 0.0);
  for (const auto& [i, p] : initial) v[i] += p;
  return v;
}

namespace {

// The intensity of every enabled firing of state s, in the graph's order of its successors:
// visit(k, rate) for the k-th. The one place where a marking is decoded for its rates.
class RateReader {
 public:
  explicit RateReader(const StateSpace& g) : g_(g), m_(g.codec()) {}

  template <typename Visit>
  void for_each(StateIndex s, Visit&& visit) {
    g_.marking(s, m_);
    fired_.clear();
    g_.policy().enabled(m_, fired_);
    for (std::size_t k = 0; k < fired_.size(); ++k)
      visit(k, g_.policy().intensity(fired_[k], m_.data()));
  }

 private:
  const StateSpace& g_;
  MarkingBuffer m_;
  std::vector<TransitionIndex> fired_;
};

// Tangible states are numbered in graph order; with no vanishing state the numbers are the
// graph's own and no map is kept.
void number_tangible_states(const StateSpace& g, Ctmc& chain) {
  if (g.tangible_count() == g.size()) return;
  chain.tangible_of.assign(g.size(), Ctmc::kNone);
  for (StateIndex s = 0; s < g.size(); ++s) {
    if (g.kind(s) != StateKind::kVanishing) {
      chain.tangible_of[s] = static_cast<std::uint32_t>(chain.state.size());
      chain.state.push_back(s);
    }
  }
}

// One rate for every transition, whatever the marking: no marking needs decoding.
bool has_one_rate(const StateSpace& g) {
  const Net& net = g.net();
  return g.tangible_count() == g.size() && net.transition_count() > 0 &&
         std::all_of(net.transitions().begin(), net.transitions().end(), [&](const Transition& t) {
           return !t.immediate() && (t.server == Server::kSingle || t.inputs.empty()) &&
                  t.rate == net.transition(0).rate;
         });
}

void build_with_one_rate(const StateSpace& g, Ctmc& chain) {
  const std::size_t n = g.size();
  const double rate = g.net().transition(0).rate;
  SparseRows::ValueBuilder values;
  values.count(rate);
  values.start_fill(g.edge_count());
  for (StateIndex s = 0; s < n; ++s) {
    std::size_t leaving = 0;
    for (StateIndex t : g.successors(s)) leaving += t != s;
    chain.exit_rate[s] = rate * static_cast<double>(leaving);
  }
  chain.rates = SparseRows::over(g.shared_row_starts(), g.shared_targets(), n, values);
  chain.initial = {{g.initial(), 1.0}};
}

// No vanishing markings: the generator's structure is the graph's; only rates are new.
void build_without_vanishing(const StateSpace& g, Ctmc& chain) {
  const std::size_t n = g.size();
  RateReader rates(g);
  SparseRows::ValueBuilder values;
  for (StateIndex s = 0; s < n; ++s) {
    const auto targets = g.successors(s);
    if (targets.empty()) continue;
    rates.for_each(s, [&](std::size_t k, double rate) {
      values.count(rate);
      if (targets[k] != s) chain.exit_rate[s] += rate;
    });
  }
  values.start_fill(g.edge_count());
  if (values.per_entry()) {  // constant rates need no second pass
    for (StateIndex s = 0; s < n; ++s) {
      if (g.successors(s).empty()) continue;
      const std::uint64_t first = g.row_starts()[s];
      rates.for_each(s, [&](std::size_t k, double rate) { values.fill(first + k, rate); });
    }
  }
  chain.rates = SparseRows::over(g.shared_row_starts(), g.shared_targets(), n, values);
  chain.initial = {{g.initial(), 1.0}};
}

// Vanishing markings are eliminated: a firing into one goes on to the tangible states it
// reaches, with their probabilities. Returns why it could not (empty: it could).
std::string build_through_vanishing(const StateSpace& g, Ctmc& chain) {
  VanishingPart vanishing(g);
  SparseRowsByState reach(vanishing.size());  // vanishing state → distribution over tangible ones
  std::string error = vanishing.solve(
      [&](StateIndex u, TransitionIndex, double p, Accumulator& acc) {
        if (chain.tangible_index(u) != Ctmc::kNone) acc.add(chain.tangible_index(u), p);
      },
      reach);
  if (!error.empty()) return error;

  const std::uint32_t n = static_cast<std::uint32_t>(g.tangible_count());
  RateReader rates(g);
  SparseRows::Builder builder(n);
  Accumulator row;
  auto for_each_row = [&](auto&& visit) {
    for (std::uint32_t i = 0; i < n; ++i) {
      const StateIndex s = chain.graph_state(i);
      const auto targets = g.successors(s);
      if (targets.empty()) continue;
      rates.for_each(s, [&](std::size_t k, double rate) {
        const std::uint32_t j = chain.tangible_index(targets[k]);
        if (j != Ctmc::kNone) {
          if (j != i) row.add(j, rate);
        } else {
          reach.for_each(vanishing.local(targets[k]), [&](std::uint32_t u, double p) {
            if (u != i) row.add(u, rate * p);
          });
        }
      });
      for (const auto& [j, q] : row.take()) visit(i, j, q);
    }
  };
  for_each_row([&](std::uint32_t i, std::uint32_t, double q) {
    builder.count(i, q);
    chain.exit_rate[i] += q;
  });
  builder.start_fill();
  for_each_row([&](std::uint32_t i, std::uint32_t j, double q) { builder.fill(i, j, q); });
  chain.rates = builder.finish();

  if (g.kind(g.initial()) != StateKind::kVanishing) {
    chain.initial = {{chain.tangible_index(g.initial()), 1.0}};
  } else {
    reach.for_each(vanishing.local(g.initial()),
                   [&](std::uint32_t u, double p) { chain.initial.emplace_back(u, p); });
  }
  return {};
}

}  // namespace

CtmcBuild build_ctmc(const StateSpace& g) {
  const auto started = std::chrono::steady_clock::now();
  CtmcBuild result;
  Ctmc chain;
  number_tangible_states(g, chain);
  chain.exit_rate.assign(g.tangible_count(), 0.0);
  // The states of a symmetry-reduced graph are orbits: several firings may lead from one orbit
  // to another, and only the accumulating build sums their rates.
  if (g.symmetry())
    result.error = build_through_vanishing(g, chain);
  else if (has_one_rate(g))
    build_with_one_rate(g, chain);
  else if (g.tangible_count() == g.size())
    build_without_vanishing(g, chain);
  else
    result.error = build_through_vanishing(g, chain);
  if (!result.error.empty()) return result;
  result.chain = std::move(chain);
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

std::vector<std::vector<double>> immediate_firing_rewards(
    const StateSpace& g, const Ctmc& chain, const std::vector<TransitionIndex>& transitions) {
  std::vector<std::vector<double>> rewards(transitions.size(),
                                           std::vector<double>(chain.size(), 0.0));
  // A programmer's error, checked in every build: the vanishing paths are the graph's edges.
  if (!g.has_edges())
    throw std::logic_error(
        "immediate_firing_rewards: the graph's edges were released "
        "(AnalysisRequest::keep_graph)");
  VanishingPart vanishing(g);
  if (vanishing.empty()) return rewards;
  std::unordered_map<TransitionIndex, std::uint32_t> column;
  for (std::uint32_t k = 0; k < transitions.size(); ++k) column.emplace(transitions[k], k);
  SparseRowsByState firings(vanishing.size());
  const std::string error = vanishing.solve(
      [&](StateIndex, TransitionIndex t, double p, Accumulator& acc) {
        if (auto it = column.find(t); it != column.end()) acc.add(it->second, p);
      },
      firings);
  if (!error.empty()) return rewards;
  MarkingBuffer m(g.codec());
  std::vector<TransitionIndex> fired;
  for (std::uint32_t i = 0; i < chain.size(); ++i) {
    const StateIndex s = chain.graph_state(i);
    const auto targets = g.successors(s);
    if (targets.empty()) continue;
    g.marking(s, m);
    fired.clear();
    g.policy().enabled(m, fired);
    for (std::size_t k = 0; k < fired.size(); ++k) {
      if (chain.tangible_index(targets[k]) != Ctmc::kNone) continue;
      const double rate = g.policy().intensity(fired[k], m.data());
      firings.for_each(vanishing.local(targets[k]),
                       [&](std::uint32_t col, double count) { rewards[col][i] += rate * count; });
    }
  }
  return rewards;
}

std::size_t ClassStructure::closed_count() const {
  return static_cast<std::size_t>(
      std::count_if(classes.begin(), classes.end(), [](const ChainClass& c) { return c.closed; }));
}

ClassStructure classify(const Ctmc& chain) {
  const SparseRows& q = chain.rates;
  const std::span<const std::uint64_t> rows(q.row_starts(), chain.size() + 1);
  const std::span<const std::uint32_t> cols(q.cols(), q.entries());
  if (!chain.initial.empty() &&
      confirmed_strongly_connected(rows, cols, chain.initial.front().first)) {
    StronglyConnectedComponents one;
    one.component.assign(chain.size(), 0);
    one.count = 1;
    return classify(chain, std::move(one));
  }
  return classify(chain, strongly_connected_components(rows, cols));
}

namespace {

// The period of a chain that is one class: the gcd of level(u) + 1 − level(v) over its entries
// u → v, on two threads (each stops at 1, which is final).
std::uint64_t period_from_levels(const SparseRows& q, std::size_t n,
                                 std::span<const std::uint32_t> level) {
  auto part = [&](std::uint32_t begin, std::uint32_t end) {
    std::uint64_t g = 0;
    for (std::uint32_t v = begin; v < end && g != 1; ++v)
      for (std::uint64_t e = q.row_begin(v); e < q.row_end(v); ++e) {
        const std::uint32_t u = q.col(e);
        if (u == v) continue;
        const std::int64_t d = std::int64_t{level[v]} + 1 - std::int64_t{level[u]};
        g = std::gcd(g, static_cast<std::uint64_t>(d < 0 ? -d : d));
      }
    return g;
  };
  const auto half = static_cast<std::uint32_t>(n / 2);
  std::uint64_t second = 0;
  std::thread other([&] { second = part(half, static_cast<std::uint32_t>(n)); });
  const std::uint64_t first = part(0, half);
  other.join();
  return std::gcd(first, second);
}

}  // namespace

ClassStructure classify(const Ctmc& chain, StronglyConnectedComponents scc,
                        std::span<const std::uint32_t> levels) {
  const std::size_t n = chain.size();
  const SparseRows& q = chain.rates;
  ClassStructure out;
  out.class_of = std::move(scc.component);
  out.classes.resize(scc.count);
  if (scc.count == 1 && n > 1 && levels.size() == n) {
    out.classes[0].states.resize(n);
    std::iota(out.classes[0].states.begin(), out.classes[0].states.end(), 0u);
    out.classes[0].closed = true;
    out.classes[0].period = period_from_levels(q, n, levels);
    return out;
  }
  for (std::uint32_t i = 0; i < n; ++i) out.classes[out.class_of[i]].states.push_back(i);
  std::vector<bool> open(scc.count, false);
  if (scc.count > 1)  // a single class has no edge out of it
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint64_t e = q.row_begin(i); e < q.row_end(i); ++e)
        if (out.class_of[q.col(e)] != out.class_of[i]) open[out.class_of[i]] = true;
  // Periods in the embedded chain from breadth-first levels: the gcd of level(u) + 1 − level(v)
  // over the class's edges u → v. An absorbing state has a self-loop in the embedded chain.
  // A level is below the number of states, itself below 2^32 − 1: the all-ones value means unseen.
  constexpr std::uint32_t kUnseen = 0xFFFFFFFFu;
  std::vector<std::uint32_t> level(n, kUnseen);
  std::vector<std::uint32_t> queue;
  for (std::uint32_t c = 0; c < scc.count; ++c) {
    ChainClass& k = out.classes[c];
    k.closed = !open[c];
    if (k.states.size() == 1) {
      k.period = chain.exit_rate[k.states[0]] == 0.0 ? 1 : 0;  // 0: a transient singleton, no cycle
      continue;
    }
    std::uint64_t g = 0;
    queue.clear();
    queue.push_back(k.states[0]);
    level[k.states[0]] = 0;
    // A gcd of 1 is final: the class is aperiodic, and the rest of the search could not change it.
    for (std::size_t h = 0; h < queue.size() && g != 1; ++h) {
      const std::uint32_t v = queue[h];
      for (std::uint64_t e = q.row_begin(v); e < q.row_end(v); ++e) {
        const std::uint32_t u = q.col(e);
        if (u == v || out.class_of[u] != c) continue;
        if (level[u] == kUnseen) {
          level[u] = level[v] + 1;
          queue.push_back(u);
        } else {
          const std::int64_t d = std::int64_t{level[v]} + 1 - std::int64_t{level[u]};
          g = std::gcd(g, static_cast<std::uint64_t>(d < 0 ? -d : d));
        }
      }
    }
    k.period = g;
  }
  return out;
}

}  // namespace tasknet::analysis
