#pragma once
// Durations that are not exponential (docs/identification.md): the first two moments of observed
// sojourns, right-censored ones included (Kaplan–Meier), and a phase-type chain of exponential
// stages with the same mean and squared coefficient of variation c².
//
//   std::vector<Sojourn> seen = {{5.1, true}, {4.8, true}, {2.0, false}, {5.3, true}};
//   const SojournMoments m = sojourn_moments(seen);        // mean ≈ 5.07 s, c² ≈ 0.0008
//   const std::vector<double> rates = fit_phases(m.mean, m.scv, 20);  // Erlang-20: 20 × 3.94/s
//
// c² = 1 is an exponential (one stage). For c² < 1 the chain has k = ⌈1/c²⌉ stages (at most
// `max_stages`): Erlang-k when c² = 1/k, otherwise hypo-exponential — one stage of mean a and
// k − 1 of mean b, with a + (k−1)b = mean and a² + (k−1)b² = c²·mean² — which matches both
// moments exactly for 1/k ≤ c² ≤ 1/(k−1). Below 1/max_stages the mean is kept and c² is
// 1/max_stages, the most regular the bound allows. For c² > 1 one stage keeps the mean.

#include <cstddef>
#include <vector>

namespace tasknet::analysis {

// One observed stay: how long it lasted and whether it ended by the event of interest (true)
// or was cut short — by something else happening, the action stopping, the episode ending.
struct Sojourn {
  double duration = 0;
  bool completed = false;
};

struct SojournMoments {
  std::size_t completed = 0, censored = 0;
  double mean = 0;  // seconds
  double scv = 1;   // squared coefficient of variation: variance / mean²
  // Kaplan–Meier survival just after the longest completed stay: the share of stays the data
  // say nothing about (still going when last seen); 0 when the longest stay completed.
  double survival_at_end = 1;
};

// Kaplan–Meier estimate of the duration's distribution (ties: completions before censorings),
// its mean and c² over [0, longest completed stay]. Without a completed stay: completed = 0.
SojournMoments sojourn_moments(std::vector<Sojourn> sojourns);

// Stage rates of a chain with the given mean and c² (see above); one rate for c² ≥ 1.
std::vector<double> fit_phases(double mean, double scv, std::size_t max_stages);

// Mean and c² of a chain of exponential stages with these rates (the inverse of fit_phases).
double phases_mean(const std::vector<double>& rates);
double phases_scv(const std::vector<double>& rates);

}  // namespace tasknet::analysis
