#include "tasknet/analysis/invariants.hpp"

#include <algorithm>
#include <map>
#include <numeric>

namespace tasknet::analysis {
namespace {

using SparseRow = std::vector<std::pair<std::uint32_t, std::int64_t>>;  // sorted by index

// Incidence rows (one per place or per transition) as sparse vectors over the other kind.
std::vector<SparseRow> incidence_rows(const Net& net, bool places) {
  std::vector<std::map<std::uint32_t, std::int64_t>> dense(places ? net.place_count()
                                                                  : net.transition_count());
  for (TransitionIndex t = 0; t < net.transition_count(); ++t) {
    const Transition& tr = net.transition(t);
    for (const Arc& a : tr.inputs)
      (places ? dense[a.place][t] : dense[t][a.place]) -= a.multiplicity;
    for (const Arc& a : tr.outputs)
      (places ? dense[a.place][t] : dense[t][a.place]) += a.multiplicity;
  }
  std::vector<SparseRow> rows(dense.size());
  for (std::size_t i = 0; i < dense.size(); ++i)
    for (const auto& [j, v] : dense[i])
      if (v) rows[i].emplace_back(j, v);
  return rows;
}

struct Row {
  SparseRow residual;  // remaining columns of C
  SparseRow weights;   // combination of the original rows, sorted by row: its support
};

// supp(a) ⊆ supp(b), merging the sorted rows of the weights. (A bitset per row was n/64 words
// each: 11 GB for a net of 300,000 places.)
bool support_subset(const Row& a, const Row& b) {
  std::size_t j = 0;
  for (const auto& [i, w] : a.weights) {
    while (j < b.weights.size() && b.weights[j].first < i) ++j;
    if (j == b.weights.size() || b.weights[j].first != i) return false;
  }
  return true;
}

std::int64_t coefficient(const SparseRow& row, std::uint32_t col) {
  auto it = std::lower_bound(row.begin(), row.end(), col,
                             [](const auto& e, std::uint32_t c) { return e.first < c; });
  return it != row.end() && it->first == col ? it->second : 0;
}

// out = ka·a + kb·b; false on 64-bit overflow.
bool combine(std::int64_t ka, const SparseRow& a, std::int64_t kb, const SparseRow& b,
             SparseRow& out) {
  out.clear();
  std::size_t i = 0, j = 0;
  while (i < a.size() || j < b.size()) {
    std::uint32_t idx;
    std::int64_t x = 0, y = 0;
    if (j == b.size() || (i < a.size() && a[i].first < b[j].first)) {
      idx = a[i].first;
      x = a[i++].second;
    } else if (i == a.size() || b[j].first < a[i].first) {
      idx = b[j].first;
      y = b[j++].second;
    } else {
      idx = a[i].first;
      x = a[i++].second;
      y = b[j++].second;
    }
    std::int64_t p, q, v;
    if (__builtin_mul_overflow(ka, x, &p) || __builtin_mul_overflow(kb, y, &q) ||
        __builtin_add_overflow(p, q, &v))
      return false;
    if (v) out.emplace_back(idx, v);
  }
  return true;
}

void normalise(Row& r) {
  std::int64_t g = 0;
  for (const auto& [i, v] : r.residual) g = std::gcd(g, v < 0 ? -v : v);
  for (const auto& [i, v] : r.weights) g = std::gcd(g, v);
  if (g > 1) {
    for (auto& [i, v] : r.residual) v /= g;
    for (auto& [i, v] : r.weights) v /= g;
  }
}

SemiflowResult farkas(std::vector<SparseRow> c, std::size_t columns, std::size_t max_rows) {
  SemiflowResult result;
  const std::size_t n = c.size();
  std::vector<Row> rows(n);
  for (std::size_t i = 0; i < n; ++i) {
    rows[i].residual = std::move(c[i]);
    rows[i].weights = {{static_cast<std::uint32_t>(i), 1}};
  }
  // Work is bounded: the number of semiflows can grow exponentially with the net.
  const std::uint64_t budget = 200'000'000;
  std::uint64_t work = 0;
  std::vector<std::uint64_t> pos(columns), neg(columns);
  std::vector<std::uint32_t> touched;  // the columns some row still has, this step
  for (std::size_t step = 0; step < columns && !rows.empty(); ++step) {
    // Eliminate next the column that creates the fewest combinations, among the columns a row
    // still has (an eliminated column is zero in every row; once none is left the rows are the
    // semiflows). Scanning only those keeps a step at the size of the rows, not of the net.
    touched.clear();
    for (const Row& r : rows) {
      for (const auto& [j, v] : r.residual) {
        if (pos[j] == 0 && neg[j] == 0) touched.push_back(j);
        (v > 0 ? pos : neg)[j]++;
      }
      work += r.residual.size();
    }
    if (touched.empty()) break;
    work += rows.size();  // every row is moved on below
    if (work > budget) {
      result.complete = false;
      result.limit_reason = "too many combinations to enumerate exactly";
      return result;
    }
    std::size_t col = columns;
    std::uint64_t best = UINT64_MAX;
    for (const std::uint32_t j : touched) {
      if (pos[j] * neg[j] < best || (pos[j] * neg[j] == best && j < col)) {
        best = pos[j] * neg[j];
        col = j;
      }
    }
    for (const std::uint32_t j : touched) pos[j] = neg[j] = 0;
    std::vector<Row> next, positive, negative;
    for (Row& r : rows) {
      const std::int64_t v = coefficient(r.residual, static_cast<std::uint32_t>(col));
      if (v == 0)
        next.push_back(std::move(r));
      else if (v > 0)
        positive.push_back(std::move(r));
      else
        negative.push_back(std::move(r));
    }
    for (const Row& a : positive) {
      const std::int64_t va = coefficient(a.residual, static_cast<std::uint32_t>(col));
      for (const Row& b : negative) {
        // The minimality checks: counted as the bitset they replace cost (they stop at the
        // first row not in the other's support), so that the budget stops where it did.
        const std::uint64_t support = a.weights.size() + b.weights.size();
        work += a.residual.size() + b.residual.size() + support + next.size() * ((n + 63) / 64);
        if (work > budget) {
          result.complete = false;
          result.limit_reason = "too many combinations to enumerate exactly";
          return result;
        }
        const std::int64_t vb = coefficient(b.residual, static_cast<std::uint32_t>(col));
        Row r;
        if (!combine(-vb, a.residual, va, b.residual, r.residual) ||
            !combine(-vb, a.weights, va, b.weights, r.weights)) {
          result.complete = false;
          result.limit_reason = "coefficients overflow 64 bits";
          return result;
        }
        normalise(r);
        // Keep only minimal supports: drop r if some existing row's support is inside r's.
        bool minimal = true;
        for (std::size_t k = 0; k < next.size() && minimal; ++k)
          if (support_subset(next[k], r)) minimal = false;
        if (!minimal) continue;
        // No existing support lies inside r's, so any support containing r's does so strictly.
        std::erase_if(next, [&](const Row& k) { return support_subset(r, k); });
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
  for (Row& r : rows)
    if (!r.weights.empty()) result.flows.push_back(std::move(r.weights));
  std::sort(result.flows.begin(), result.flows.end());
  return result;
}

}  // namespace

SemiflowResult p_semiflows(const Net& net, std::size_t max_rows) {
  return farkas(incidence_rows(net, true), net.transition_count(), max_rows);
}

SemiflowResult t_semiflows(const Net& net, std::size_t max_rows) {
  return farkas(incidence_rows(net, false), net.place_count(), max_rows);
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
