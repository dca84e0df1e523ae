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

// A phase-type duration made of weighted branches, each a chain of exponential stages: one
// branch is chosen (with probability weight / Σ weights) when the stay starts and its stages run
// in order. One branch of one stage is an exponential.
struct PhaseBranch {
  double weight = 1;
  std::vector<double> rates;
};
struct PhaseType {
  std::vector<PhaseBranch> branches;
  double mean() const;
  double scv() const;
  std::size_t stages() const;  // over all branches
};

struct StayFitOptions {
  std::size_t max_stages = 20;  // per branch
  double regular_scv = 0.5;     // a chain below this c²
  std::size_t min_stays = 10;   // completed stays needed for any chain
  std::size_t min_branch = 10;  // completed stays in each branch of a mixture
  double max_unseen = 0.1;      // Kaplan–Meier survival after the longest completed stay allowed
};

// The duration of the stays: a chain by moments when they are regular (c² below regular_scv),
// a mixture of two chains when the stays fall into two groups — chosen when the likelihood of
// the completed and cut stays (gamma densities of the same mean and c² standing for the chains)
// improves on one chain by more than the Bayesian information criterion asks for three more
// parameters — or nothing (empty: the stays are exponential, as in §7.2).
PhaseType fit_stays(const std::vector<Sojourn>& sojourns, const StayFitOptions& options);

}  // namespace tasknet::analysis
