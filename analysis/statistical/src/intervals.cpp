#include "tasknet/statistical/intervals.hpp"

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cassert>
#include <cmath>

namespace tasknet::analysis {

double normal_quantile(double p) {
  return boost::math::quantile(boost::math::normal_distribution<double>(), p);
}

double student_t_quantile(double p, double dof) {
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), p);
}

double normal_critical(double confidence) {
  assert(confidence > 0 && confidence < 1);
  return normal_quantile(1 - (1 - confidence) / 2);
}

Interval wilson_interval(double successes, double n, double confidence) {
  assert(n > 0);
  const double z = normal_critical(confidence);
  const double p = successes / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
  // The ends are exactly 0 and 1 when every draw failed or succeeded.
  return {successes <= 0 ? 0.0 : std::max(0.0, centre - half),
          successes >= n ? 1.0 : std::min(1.0, centre + half)};
}

std::uint64_t chernoff_hoeffding_paths(double width, double confidence) {
  assert(width > 0 && confidence > 0 && confidence < 1);
  return static_cast<std::uint64_t>(
      std::ceil(std::log(2 / (1 - confidence)) / (2 * width * width)));
}

namespace {
TwoSampleTest z_test(double difference, double se, double confidence, std::string method) {
  TwoSampleTest t;
  t.method = std::move(method);
  if (!(se > 0)) {
    t.statistic = difference == 0 ? 0 : std::copysign(INFINITY, difference);
    t.p_value = difference == 0 ? 1 : 0;
  } else {
    t.statistic = difference / se;
    t.p_value = 2 * boost::math::cdf(boost::math::complement(
                        boost::math::normal_distribution<double>(), std::fabs(t.statistic)));
  }
  t.agree = t.p_value >= 1 - confidence;
  return t;
}
}  // namespace

TwoSampleTest two_proportions(double k1, double n1, double k2, double n2, double confidence) {
  assert(n1 > 0 && n2 > 0);
  const double pooled = (k1 + k2) / (n1 + n2);
  const double se = std::sqrt(pooled * (1 - pooled) * (1 / n1 + 1 / n2));
  return z_test(k1 / n1 - k2 / n2, se, confidence, "two-proportion z-test (pooled)");
}

TwoSampleTest two_means(double mean1, double se1, double mean2, double se2, double confidence) {
  return z_test(mean1 - mean2, std::sqrt(se1 * se1 + se2 * se2), confidence,
                "two-sample z-test of means (Welch)");
}

}  // namespace tasknet::analysis
