#include "tasknet/framework/phase_fit.hpp"

#include <algorithm>
#include <boost/math/distributions/gamma.hpp>
#include <cmath>
#include <numeric>

namespace tasknet::analysis {

SojournMoments sojourn_moments(std::vector<Sojourn> sojourns) {
  SojournMoments out;
  // Completions before censorings at equal times: a stay cut at t was still at risk at t.
  std::sort(sojourns.begin(), sojourns.end(), [](const Sojourn& a, const Sojourn& b) {
    return a.duration < b.duration || (a.duration == b.duration && a.completed && !b.completed);
  });
  for (const Sojourn& s : sojourns) (s.completed ? out.completed : out.censored) += 1;
  if (out.completed == 0) return out;
  double survival = 1, mass = 0, first = 0, second = 0;
  std::size_t at_risk = sojourns.size();
  for (std::size_t i = 0; i < sojourns.size();) {
    const double t = sojourns[i].duration;
    std::size_t done = 0, cut = 0;
    for (; i < sojourns.size() && sojourns[i].duration == t; ++i)
      (sojourns[i].completed ? done : cut) += 1;
    if (done > 0) {
      const double jump = survival * static_cast<double>(done) / static_cast<double>(at_risk);
      survival -= jump;
      mass += jump;
      first += jump * t;
      second += jump * t * t;
    }
    at_risk -= done + cut;
  }
  out.survival_at_end = std::max(0.0, survival);
  // The distribution given that the stay ends within what was seen.
  out.mean = first / mass;
  const double variance = std::max(0.0, second / mass - out.mean * out.mean);
  out.scv = out.mean > 0 ? variance / (out.mean * out.mean) : 0;
  return out;
}

std::vector<double> fit_phases(double mean, double scv, std::size_t max_stages) {
  if (!(mean > 0)) return {};
  max_stages = std::max<std::size_t>(1, max_stages);
  if (!(scv < 1) || max_stages == 1) return {1 / mean};
  const double cap = 1.0 / static_cast<double>(max_stages);
  std::size_t k = static_cast<std::size_t>(std::ceil(1 / std::max(scv, cap) - 1e-9));
  k = std::clamp<std::size_t>(k, 2, max_stages);
  const double kk = static_cast<double>(k);
  if (scv <= 1 / kk + 1e-12) return std::vector<double>(k, kk / mean);  // Erlang-k
  // Hypo-exponential: one stage of mean a, k − 1 of mean b (the smaller root keeps a > 0).
  const double v = scv * mean * mean;
  const double b = (mean * (kk - 1) - std::sqrt((kk - 1) * std::max(0.0, kk * v - mean * mean))) /
                   ((kk - 1) * kk);
  const double a = mean - (kk - 1) * b;
  std::vector<double> rates(k, 1 / b);
  rates[0] = 1 / a;
  return rates;
}

double phases_mean(const std::vector<double>& rates) {
  double m = 0;
  for (double r : rates) m += 1 / r;
  return m;
}

double phases_scv(const std::vector<double>& rates) {
  double v = 0;
  for (double r : rates) v += 1 / (r * r);
  const double m = phases_mean(rates);
  return m > 0 ? v / (m * m) : 0;
}

double PhaseType::mean() const {
  double total = 0, m = 0;
  for (const PhaseBranch& b : branches) {
    total += b.weight;
    m += b.weight * phases_mean(b.rates);
  }
  return total > 0 ? m / total : 0;
}

double PhaseType::scv() const {
  double total = 0, second = 0;
  for (const PhaseBranch& b : branches) {
    total += b.weight;
    const double m = phases_mean(b.rates);
    second += b.weight * (phases_scv(b.rates) * m * m + m * m);
  }
  const double m = mean();
  return total > 0 && m > 0 ? (second / total - m * m) / (m * m) : 0;
}

std::size_t PhaseType::stages() const {
  std::size_t n = 0;
  for (const PhaseBranch& b : branches) n += b.rates.size();
  return n;
}

namespace {

// A gamma density of the given mean and c² stands for the chain of the same two moments.
struct Component {
  double weight = 1, mean = 1, scv = 1;
};

double log_likelihood(const std::vector<Sojourn>& stays, const std::vector<Component>& mix) {
  std::vector<boost::math::gamma_distribution<double>> g;
  for (const Component& c : mix) {
    const double shape = 1 / std::clamp(c.scv, 1e-4, 1e4);
    g.emplace_back(shape, c.mean / shape);
  }
  double ll = 0;
  for (const Sojourn& s : stays) {
    const double t = std::max(s.duration, 1e-9);
    double p = 0;
    for (std::size_t i = 0; i < mix.size(); ++i)
      p += mix[i].weight * (s.completed ? boost::math::pdf(g[i], t)
                                        : boost::math::cdf(boost::math::complement(g[i], t)));
    ll += std::log(std::max(p, 1e-300));
  }
  return ll;
}

// Mean and c² of sorted completed durations [begin, end) (prefix sums of t and t²).
Component moments(const std::vector<double>& sum, const std::vector<double>& squares,
                  std::size_t begin, std::size_t end) {
  const double n = static_cast<double>(end - begin);
  const double mean = (sum[end] - sum[begin]) / n;
  const double variance = std::max(0.0, (squares[end] - squares[begin]) / n - mean * mean);
  return {n, mean, mean > 0 ? variance / (mean * mean) : 1e-4};
}

PhaseBranch branch_of(const Component& c, const StayFitOptions& o) {
  return {c.weight, fit_phases(c.mean, c.scv < o.regular_scv ? c.scv : 1.0, o.max_stages)};
}

}  // namespace

PhaseType fit_stays(const std::vector<Sojourn>& sojourns, const StayFitOptions& o) {
  const SojournMoments m = sojourn_moments(sojourns);
  if (m.completed < o.min_stays || m.survival_at_end > o.max_unseen || !(m.mean > 0)) return {};
  const double floor = 1.0 / static_cast<double>(std::max<std::size_t>(1, o.max_stages));
  const bool regular = m.scv < o.regular_scv;
  const double single =
      log_likelihood(sojourns, {{1, m.mean, regular ? std::max(m.scv, floor) : 1.0}});
  // Two groups: the completed stays split where the two-component likelihood is best.
  std::vector<double> done;
  for (const Sojourn& s : sojourns)
    if (s.completed) done.push_back(s.duration);
  std::sort(done.begin(), done.end());
  std::vector<double> sum(done.size() + 1, 0), squares(done.size() + 1, 0);
  for (std::size_t i = 0; i < done.size(); ++i) {
    sum[i + 1] = sum[i] + done[i];
    squares[i + 1] = squares[i] + done[i] * done[i];
  }
  double best = -INFINITY;
  std::vector<Component> mixture;
  if (done.size() >= 2 * o.min_branch) {
    const std::size_t lo = o.min_branch, hi = done.size() - o.min_branch;
    const std::size_t step = std::max<std::size_t>(1, (hi - lo) / 64);
    for (std::size_t split = lo; split <= hi; split += step) {
      Component a = moments(sum, squares, 0, split), b = moments(sum, squares, split, done.size());
      if (!(a.mean > 0) || !(b.mean > 0)) continue;
      const double n = static_cast<double>(done.size());
      a.weight /= n;
      b.weight /= n;
      a.scv = std::min(std::max(a.scv, floor), 1.0);
      b.scv = std::min(std::max(b.scv, floor), 1.0);
      const double ll = log_likelihood(sojourns, {a, b});
      if (ll > best) {
        best = ll;
        mixture = {a, b};
      }
    }
  }
  // BIC: a second component costs a weight, a mean and a c².
  if (!mixture.empty() && best - single > 1.5 * std::log(static_cast<double>(sojourns.size())))
    return {{branch_of(mixture[0], o), branch_of(mixture[1], o)}};
  if (regular) return {{{1, fit_phases(m.mean, m.scv, o.max_stages)}}};
  return {};
}

}  // namespace tasknet::analysis
