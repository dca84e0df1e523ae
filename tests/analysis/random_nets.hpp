#pragma once
// The differential corpus: small random GSPNs (exponential transitions with single and infinite
// servers, immediate transitions with weights and priorities, inhibitor and test arcs,
// multiplicities), their YAML text, and a dense solver written from the definitions of App. B
// alone (differential_test.cpp explains it). The exact analysis is checked against the dense
// solver on them, and the statistical engine's intervals against the exact analysis.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace tasknet::analysis::random_nets {

constexpr int kNets = 200;
constexpr std::size_t kMaxTangible = 60;
constexpr long kMaxTokens = 12;
const std::vector<double> kTimes = {0.5, 2.0};

// ------------------------------------------------------------------ the random net

struct Arc {
  int place;
  long weight;
};

struct RandomTransition {
  bool immediate = false;
  double rate = 1;  // exponential: rate; immediate: weight
  int priority = 1;
  bool infinite = false;
  std::vector<Arc> in, out, inhibit, test;
};

struct RandomNet {
  std::vector<long> initial;
  std::vector<RandomTransition> transitions;
};

inline RandomNet generate(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  auto chance = [&](double p) { return std::bernoulli_distribution(p)(rng); };
  auto real = [&](double lo, double hi) {
    // Values on a grid of 1/4 so that the YAML text holds them exactly.
    return lo + 0.25 * std::uniform_int_distribution<int>(0, static_cast<int>((hi - lo) * 4))(rng);
  };
  RandomNet net;
  const int places = uniform(2, 5);
  for (int p = 0; p < places; ++p) net.initial.push_back(uniform(0, 2));
  const int transitions = uniform(2, 6);
  for (int t = 0; t < transitions; ++t) {
    RandomTransition tr;
    tr.immediate = chance(0.35);
    tr.rate = real(0.5, 3);
    if (tr.immediate) tr.priority = uniform(1, 2);
    std::set<int> used;
    const int inputs = uniform(tr.immediate ? 1 : 0, 2);  // an immediate source would loop
    for (int i = 0; i < inputs; ++i) {
      const int p = uniform(0, places - 1);
      if (used.insert(p).second) tr.in.push_back({p, uniform(1, 2)});
    }
    tr.infinite = !tr.immediate && !tr.in.empty() && chance(0.3);
    const int outputs = uniform(0, 2);
    for (int i = 0; i < outputs; ++i) tr.out.push_back({uniform(0, places - 1), uniform(1, 2)});
    if (chance(0.35)) {
      const int p = uniform(0, places - 1);
      if (used.insert(p).second) tr.inhibit.push_back({p, uniform(1, 3)});
    }
    if (chance(0.2)) {
      const int p = uniform(0, places - 1);
      if (used.insert(p).second) tr.test.push_back({p, 1});
    }
    net.transitions.push_back(tr);
  }
  return net;
}

// Two random nets side by side (the second's places renumbered after the first's), and often one
// transition that couples them: nets whose immediate transitions are partly independent.
inline RandomNet generate_pair(std::uint64_t seed) {
  RandomNet net = generate(seed * 2 + 100001);
  const RandomNet other = generate(seed * 2 + 100002);
  const int offset = static_cast<int>(net.initial.size());
  net.initial.insert(net.initial.end(), other.initial.begin(), other.initial.end());
  for (RandomTransition t : other.transitions) {
    for (auto* arcs : {&t.in, &t.out, &t.inhibit, &t.test})
      for (Arc& a : *arcs) a.place += offset;
    net.transitions.push_back(t);
  }
  std::mt19937_64 rng(seed);
  if (std::bernoulli_distribution(0.6)(rng)) {
    RandomTransition link;
    link.immediate = std::bernoulli_distribution(0.5)(rng);
    link.rate = 1.5;
    link.priority = link.immediate ? std::uniform_int_distribution<int>(1, 2)(rng) : 1;
    link.in.push_back({std::uniform_int_distribution<int>(0, offset - 1)(rng), 1});
    const int last = static_cast<int>(net.initial.size()) - 1;
    link.out.push_back({std::uniform_int_distribution<int>(offset, last)(rng), 1});
    if (std::bernoulli_distribution(0.5)(rng))
      link.test.push_back({std::uniform_int_distribution<int>(offset, last)(rng), 1});
    net.transitions.push_back(link);
  }
  return net;
}

inline std::string to_yaml(const RandomNet& net) {
  std::ostringstream y;
  auto arcs = [&](const char* key, const std::vector<Arc>& list) {
    if (list.empty()) return;
    std::map<int, long> merged;  // two output arcs to one place are one of the summed weight
    for (const Arc& a : list) merged[a.place] += a.weight;
    y << ", " << key << ": {";
    bool first = true;
    for (const auto& [p, w] : merged) {
      y << (first ? "" : ", ") << "p" << p << ": " << w;
      first = false;
    }
    y << "}";
  };
  y << "places:\n";
  for (std::size_t p = 0; p < net.initial.size(); ++p)
    y << "  p" << p << ": " << net.initial[p] << "\n";
  y << "transitions:\n";
  for (std::size_t t = 0; t < net.transitions.size(); ++t) {
    const RandomTransition& tr = net.transitions[t];
    y << "  t" << t << ": {";
    if (tr.immediate)
      y << "weight: " << tr.rate << ", priority: " << tr.priority;
    else
      y << "rate: " << tr.rate << (tr.infinite ? ", server: infinite" : "");
    arcs("in", tr.in);
    arcs("out", tr.out);
    arcs("inhibit", tr.inhibit);
    arcs("test", tr.test);
    y << "}\n";
  }
  return y.str();
}

// ------------------------------------------------------------------ the dense solver

using State = std::vector<long>;

inline long degree(const RandomTransition& t, const State& m) {
  for (const Arc& a : t.inhibit)
    if (m[a.place] >= a.weight) return 0;
  for (const Arc& a : t.test)
    if (m[a.place] < a.weight) return 0;
  if (t.in.empty()) return 1;
  long d = std::numeric_limits<long>::max();
  for (const Arc& a : t.in) d = std::min(d, m[a.place] / a.weight);
  return d;
}

inline State fire(const RandomTransition& t, State m) {
  for (const Arc& a : t.in) m[a.place] -= a.weight;
  for (const Arc& a : t.out) m[a.place] += a.weight;
  return m;
}

struct Resolution {
  std::map<State, double> tangible;  // where the zero-time passage ends, with probability
  std::vector<double> firings;       // expected firings of each transition on the way
};

// Thrown when the net leaves what the dense solver handles (a vanishing cycle, too many tokens
// or markings): the net is then not compared.
struct Unsuitable {};

class Dense {
 public:
  explicit Dense(const RandomNet& net) : net_(net) {}

  bool vanishing(const State& m) const {
    for (const auto& t : net_.transitions)
      if (t.immediate && degree(t, m) > 0) return true;
    return false;
  }

  const Resolution& resolve(const State& m) {
    if (auto it = memo_.find(m); it != memo_.end()) return it->second;
    for (long k : m)
      if (k > kMaxTokens) throw Unsuitable{};
    if (!on_path_.insert(m).second) throw Unsuitable{};  // a vanishing cycle
    Resolution r;
    r.firings.assign(net_.transitions.size(), 0);
    if (!vanishing(m)) {
      r.tangible[m] = 1;
    } else {
      int top = 0;
      double total = 0;
      for (const auto& t : net_.transitions)
        if (t.immediate && degree(t, m) > 0) top = std::max(top, t.priority);
      for (const auto& t : net_.transitions)
        if (t.immediate && t.priority == top && degree(t, m) > 0) total += t.rate;
      for (std::size_t i = 0; i < net_.transitions.size(); ++i) {
        const auto& t = net_.transitions[i];
        if (!t.immediate || t.priority != top || degree(t, m) == 0) continue;
        const double p = t.rate / total;
        const Resolution next = resolve(fire(t, m));  // a copy: memo_ may rehash
        for (const auto& [s, q] : next.tangible) r.tangible[s] += p * q;
        for (std::size_t k = 0; k < r.firings.size(); ++k) r.firings[k] += p * next.firings[k];
        r.firings[i] += p;
      }
    }
    on_path_.erase(m);
    return memo_.emplace(m, std::move(r)).first->second;
  }

  // Builds the CTMC over the tangible markings reachable from the initial marking.
  void explore() {
    const Resolution start = resolve(net_.initial);
    std::vector<State> queue;
    for (const auto& [s, p] : start.tangible) queue.push_back(s);
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const State s = queue[head];
      if (index_.count(s)) continue;
      index_[s] = states_.size();
      states_.push_back(s);
      if (states_.size() > kMaxTangible) throw Unsuitable{};
      for (const auto& t : net_.transitions) {
        if (t.immediate || degree(t, s) == 0) continue;
        for (const auto& [next, q] : resolve(fire(t, s)).tangible)
          if (!index_.count(next)) queue.push_back(next);
      }
    }
    const std::size_t n = states_.size();
    q_.assign(n, std::vector<double>(n, 0));
    firing_rate_.assign(n, std::vector<double>(net_.transitions.size(), 0));
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < net_.transitions.size(); ++k) {
        const auto& t = net_.transitions[k];
        const long d = degree(t, states_[i]);
        if (t.immediate || d == 0) continue;
        const double rate = t.infinite ? t.rate * static_cast<double>(d) : t.rate;
        firing_rate_[i][k] += rate;
        const Resolution& r = resolve(fire(t, states_[i]));
        for (std::size_t u = 0; u < r.firings.size(); ++u)
          firing_rate_[i][u] += rate * r.firings[u];
        for (const auto& [next, p] : r.tangible)
          if (index_.at(next) != i) q_[i][index_.at(next)] += rate * p;
      }
      for (std::size_t j = 0; j < n; ++j)
        if (j != i) q_[i][i] -= q_[i][j];
    }
    initial_.assign(n, 0);
    for (const auto& [s, p] : start.tangible) initial_[index_.at(s)] += p;
  }

  std::size_t size() const { return states_.size(); }
  const State& state(std::size_t i) const { return states_[i]; }
  double firing_rate(std::size_t i, std::size_t t) const { return firing_rate_[i][t]; }

  // The distribution at time t (uniformization, truncated far below 1e-9).
  std::vector<double> transient(double t) const {
    const std::size_t n = size();
    const double lambda = uniformization_rate();
    const auto p = uniformized(lambda);
    std::vector<double> term = initial_, sum(n, 0);
    double weight = std::exp(-lambda * t), mass = 0;
    for (int k = 0; mass < 1 - 1e-15 && k < 100000; ++k) {
      if (k > 0) {
        weight *= lambda * t / k;
        term = multiply(term, p);
      }
      for (std::size_t i = 0; i < n; ++i) sum[i] += weight * term[i];
      mass += weight;
    }
    return sum;
  }

  // lim π(t): the uniformized chain is aperiodic (every state keeps a self-loop), so its powers
  // converge; squaring reaches P^(2^k). Each row is renormalised after a squaring: a rounding
  // loss of 1e-16 per step, raised to the power 2^k, would otherwise drain the mass.
  std::vector<double> long_run() const {
    auto p = uniformized(uniformization_rate());
    for (int k = 0; k < 64; ++k) {
      auto next = square(p);
      double change = 0;
      for (std::size_t i = 0; i < p.size(); ++i) {
        double row = 0;
        for (double v : next[i]) row += v;
        for (std::size_t j = 0; j < p.size(); ++j) {
          next[i][j] /= row;
          change = std::max(change, std::abs(next[i][j] - p[i][j]));
        }
      }
      p = std::move(next);
      if (change < 1e-14) break;
    }
    return multiply(initial_, p);
  }

 private:
  using Matrix = std::vector<std::vector<double>>;

  double uniformization_rate() const {
    double most = 0;
    for (std::size_t i = 0; i < size(); ++i) most = std::max(most, -q_[i][i]);
    return most > 0 ? 1.25 * most : 1.0;
  }
  Matrix uniformized(double lambda) const {
    Matrix p = q_;
    for (std::size_t i = 0; i < size(); ++i) {
      for (double& v : p[i]) v /= lambda;
      p[i][i] += 1;
    }
    return p;
  }
  static std::vector<double> multiply(const std::vector<double>& v, const Matrix& m) {
    std::vector<double> out(v.size(), 0);
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i] != 0)
        for (std::size_t j = 0; j < v.size(); ++j) out[j] += v[i] * m[i][j];
    return out;
  }
  static Matrix square(const Matrix& m) {
    const std::size_t n = m.size();
    Matrix out(n, std::vector<double>(n, 0));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < n; ++k)
        if (m[i][k] != 0)
          for (std::size_t j = 0; j < n; ++j) out[i][j] += m[i][k] * m[k][j];
    return out;
  }

  const RandomNet& net_;
  std::map<State, Resolution> memo_;
  std::set<State> on_path_;
  std::map<State, std::size_t> index_;
  std::vector<State> states_;
  Matrix q_;
  std::vector<std::vector<double>> firing_rate_;
  std::vector<double> initial_;
};

}  // namespace tasknet::analysis::random_nets
