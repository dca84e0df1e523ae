#include "tasknet/analysis/phase_fit.hpp"

#include <algorithm>
#include <cmath>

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
    for (; i < sojourns.size() && sojourns[i].duration == t; ++i) (sojourns[i].completed ? done : cut) += 1;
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
  const double b = (mean * (kk - 1) - std::sqrt((kk - 1) * std::max(0.0, kk * v - mean * mean))) / ((kk - 1) * kk);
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

}  // namespace tasknet::analysis
