#pragma once
// Confidence intervals and two-sample tests, shared by the statistical engine (simulate.hpp) and
// the reports that compare a prediction with a measurement.
//
//   const Interval ci = wilson_interval(37, 200, 0.99);           // a proportion
//   const std::uint64_t n = chernoff_hoeffding_paths(0.01, 0.99);  // paths for ±0.01 at 99 %
//   const TwoSampleTest t = two_proportions(37, 200, 410, 2000, 0.99);
//   if (!t.agree) std::printf("%s: p = %.3g\n", t.method.c_str(), t.p_value);

#include <cstdint>
#include <string>

namespace tasknet::analysis {

struct Interval {
  double low = 0, high = 0;
  double half_width() const { return 0.5 * (high - low); }
};

// Φ⁻¹(p) and the Student t quantile with `dof` degrees of freedom.
double normal_quantile(double p);
double student_t_quantile(double p, double dof);
// The two-sided critical value of a confidence level (0.99 → 2.5758…).
double normal_critical(double confidence);

// Wilson score interval of `successes` out of `n` (n > 0).
Interval wilson_interval(double successes, double n, double confidence);
// Paths after which p̂ ± width holds with the confidence whatever p is (Okamoto's
// Chernoff–Hoeffding bound): ⌈ln(2 / (1 − confidence)) / (2 width²)⌉.
std::uint64_t chernoff_hoeffding_paths(double width, double confidence);

// Two samples compared at a confidence level: `agree` unless the difference is significant.
struct TwoSampleTest {
  double statistic = 0;  // z
  double p_value = 1;    // two-sided
  bool agree = true;
  std::string method;
};
// Pooled two-proportion z-test of k1/n1 against k2/n2.
TwoSampleTest two_proportions(double k1, double n1, double k2, double n2, double confidence);
// z-test of two independent means with their standard errors (Welch's statistic, normal
// reference); a standard error of 0 is a known value.
TwoSampleTest two_means(double mean1, double se1, double mean2, double se2, double confidence);

}  // namespace tasknet::analysis
