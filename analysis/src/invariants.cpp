#include "tasknet/analysis/invariants.hpp"

#include <algorithm>
#include <numeric>

namespace tasknet::analysis {
namespace {

// Incidence as rows = the objects whose semiflows we want, columns = the others.
using Matrix = std::vector<std::vector<std::int64_t>>;

Matrix incidence(const Net& net) {
  Matrix c(net.place_count(), std::vector<std::int64_t>(net.transition_count(), 0));
  for (TransitionIndex t = 0; t < net.transition_count(); ++t) {
    const Transition& tr = net.transition(t);
    for (const Arc& a : tr.inputs) c[a.place][t] -= a.multiplicity;
    for (const Arc& a : tr.outputs) c[a.place][t] += a.multiplicity;
  }
  return c;
}

struct Row {
  std::vector<std::int64_t> residual;  // remaining columns of C
  std::vector<std::int64_t> weights;   // combination of the original rows
  std::vector<std::uint64_t> support;  // bitset over weights
};

void compute_support(Row& r) {
  r.support.assign((r.weights.size() + 63) / 64, 0);
  for (std::size_t i = 0; i < r.weights.size(); ++i)
    if (r.weights[i]) r.support[i / 64] |= std::uint64_t{1} << (i % 64);
}

bool support_subset(const Row& a, const Row& b) {  // supp(a) ⊆ supp(b)
  for (std::size_t i = 0; i < a.support.size(); ++i)
    if (a.support[i] & ~b.support[i]) return false;
  return true;
}

bool normalise(Row& r) {
  std::int64_t g = 0;
  for (auto v : r.residual) g = std::gcd(g, v < 0 ? -v : v);
  for (auto v : r.weights) g = std::gcd(g, v);
  if (g > 1) {
    for (auto& v : r.residual) v /= g;
    for (auto& v : r.weights) v /= g;
  }
  return true;
}

bool checked_combine(std::int64_t a, std::int64_t x, std::int64_t b, std::int64_t y, std::int64_t& out) {
  std::int64_t p, q;
  if (__builtin_mul_overflow(a, x, &p) || __builtin_mul_overflow(b, y, &q) ||
      __builtin_add_overflow(p, q, &out))
    return false;
  return true;
}

SemiflowResult farkas(const Matrix& c, std::size_t columns, std::size_t max_rows) {
  SemiflowResult result;
  const std::size_t n = c.size();
  std::vector<Row> rows(n);
  for (std::size_t i = 0; i < n; ++i) {
    rows[i].residual = c[i];
    rows[i].weights.assign(n, 0);
    rows[i].weights[i] = 1;
    compute_support(rows[i]);
  }
  for (std::size_t col = 0; col < columns; ++col) {
    std::vector<Row> next, positive, negative;
    for (Row& r : rows) {
      if (r.residual[col] == 0) next.push_back(std::move(r));
      else if (r.residual[col] > 0) positive.push_back(std::move(r));
      else negative.push_back(std::move(r));
    }
    for (const Row& a : positive) {
      for (const Row& b : negative) {
        const std::int64_t ka = -b.residual[col], kb = a.residual[col];
        Row r;
        r.residual.resize(columns);
        r.weights.resize(n);
        bool ok = true;
        for (std::size_t j = 0; j < columns && ok; ++j)
          ok = checked_combine(ka, a.residual[j], kb, b.residual[j], r.residual[j]);
        for (std::size_t j = 0; j < n && ok; ++j)
          ok = checked_combine(ka, a.weights[j], kb, b.weights[j], r.weights[j]);
        if (!ok) {
          result.complete = false;
          result.limit_reason = "coefficients overflow 64 bits";
          return result;
        }
        normalise(r);
        compute_support(r);
        // Keep only minimal supports: drop r if some existing row's support is inside r's.
        bool minimal = true;
        for (std::size_t k = 0; k < next.size() && minimal; ++k)
          if (support_subset(next[k], r)) minimal = false;
        if (!minimal) continue;
        // No existing support lies inside r's, so any support containing r's does so strictly.
        std::vector<Row> filtered;
        filtered.reserve(next.size() + 1);
        for (std::size_t k = 0; k < next.size(); ++k) {
          if (support_subset(r, next[k])) continue;
          filtered.push_back(std::move(next[k]));
        }
        next = std::move(filtered);
        next.push_back(std::move(r));
        if (next.size() > max_rows) {
          result.complete = false;
          result.limit_reason = "more than " + std::to_string(max_rows) + " candidate rows";
          return result;
        }
      }
    }
    rows = std::move(next);
  }
  for (const Row& r : rows) {
    Semiflow flow;
    for (std::size_t i = 0; i < n; ++i)
      if (r.weights[i]) flow.emplace_back(static_cast<std::uint32_t>(i), r.weights[i]);
    if (!flow.empty()) result.flows.push_back(std::move(flow));
  }
  std::sort(result.flows.begin(), result.flows.end());
  return result;
}

}  // namespace

SemiflowResult p_semiflows(const Net& net, std::size_t max_rows) {
  return farkas(incidence(net), net.transition_count(), max_rows);
}

SemiflowResult t_semiflows(const Net& net, std::size_t max_rows) {
  const Matrix c = incidence(net);
  Matrix ct(net.transition_count(), std::vector<std::int64_t>(net.place_count(), 0));
  for (std::size_t p = 0; p < c.size(); ++p)
    for (std::size_t t = 0; t < c[p].size(); ++t) ct[t][p] = c[p][t];
  return farkas(ct, net.place_count(), max_rows);
}

std::int64_t weighted_sum(const Semiflow& flow, const Marking& m) {
  std::int64_t sum = 0;
  for (const auto& [p, w] : flow) sum += w * static_cast<std::int64_t>(m[p]);
  return sum;
}

std::vector<std::optional<std::uint64_t>> structural_bounds(const Net& net,
                                                            const SemiflowResult& p_flows) {
  std::vector<std::optional<std::uint64_t>> bounds(net.place_count());
  const Marking m0 = net.initial_marking();
  for (const Semiflow& flow : p_flows.flows) {
    const std::int64_t total = weighted_sum(flow, m0);
    for (const auto& [p, w] : flow) {
      const auto b = static_cast<std::uint64_t>(total / w);
      if (!bounds[p] || b < *bounds[p]) bounds[p] = b;
    }
  }
  return bounds;
}

bool is_p_invariant(const Net& net, const std::vector<std::int64_t>& weights) {
  for (const Transition& t : net.transitions()) {
    std::int64_t change = 0;
    for (const Arc& a : t.inputs) change -= weights[a.place] * a.multiplicity;
    for (const Arc& a : t.outputs) change += weights[a.place] * a.multiplicity;
    if (change != 0) return false;
  }
  return true;
}

}  // namespace tasknet::analysis
