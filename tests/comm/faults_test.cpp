#include "tasknet/comm/faults.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>

#include "support/expect_error.hpp"
#include "tasknet/comm/participant_options.hpp"
#include "tasknet/core/diagnostic.hpp"

namespace tasknet::comm {
namespace {

TEST(FaultInjector, SameSeedSameDecisionsWhateverTheOrder) {
  FaultInjector a(42), b(42), c(43);
  LinkFaults f;
  f.loss = 0.3;
  f.law = DelayLaw::kExponential;
  f.rate = 2.0;
  a.set_default(f);
  b.set_default(f);
  c.set_default(f);
  std::vector<FaultDecision> forward, backward(500);
  for (std::uint64_t n = 0; n < 500; ++n) forward.push_back(a.decide("R1", "R2", "Ready", n));
  for (std::uint64_t n = 500; n-- > 0;) backward[n] = b.decide("R1", "R2", "Ready", n);
  int differ = 0;
  for (std::uint64_t n = 0; n < 500; ++n) {
    EXPECT_EQ(forward[n].dropped, backward[n].dropped);
    EXPECT_EQ(forward[n].delay, backward[n].delay);
    differ += c.decide("R1", "R2", "Ready", n).dropped != forward[n].dropped;
  }
  EXPECT_GT(differ, 50);  // another seed, other decisions
  // Links and kinds are independent streams.
  int link_differ = 0;
  for (std::uint64_t n = 0; n < 500; ++n)
    link_differ += a.decide("R2", "R1", "Ready", n).dropped != forward[n].dropped;
  EXPECT_GT(link_differ, 50);
}

TEST(FaultInjector, LawsHaveTheirDistributions) {
  FaultInjector injector(7);
  LinkFaults fixed;
  fixed.law = DelayLaw::kFixed;
  fixed.delay = 0.25;
  LinkFaults uniform;
  uniform.law = DelayLaw::kUniform;
  uniform.delay = 0.1;
  uniform.delay_max = 0.3;
  injector.set("R1", "R2", "fixed", fixed);
  injector.set("R1", "R2", "uniform", uniform);
  double lo = 1, hi = 0, sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(injector.decide("R1", "R2", "fixed", i).delay, 0.25);
    EXPECT_FALSE(injector.decide("R1", "R2", "fixed", i).dropped);
    const double d = injector.decide("R1", "R2", "uniform", i).delay;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    sum += d;
  }
  EXPECT_GE(lo, 0.1);
  EXPECT_LE(hi, 0.3);
  // Mean 0.2, sd of the mean 0.2/sqrt(12 n): 4.5 sd is far beyond chance.
  EXPECT_NEAR(sum / n, 0.2, 4.5 * 0.2 / std::sqrt(12.0 * n));
  EXPECT_EQ(injector.decide("R1", "R2", "other", 0).delay, 0.0);  // the default: no faults
}

// A Gilbert chain of mean loss 0.3 and mean burst length 3 on 200,000 messages: the lost share,
// the lengths of the bursts of losses (geometric, mean 3) and of the runs of deliveries
// (geometric, mean 1/P(good → bad) = 7) are those of the chain; decisions asked for in any order
// are the same.
TEST(FaultInjector, BurstsAreThoseOfTheGilbertChain) {
  const Burst b = Burst::gilbert(0.3, 3);
  EXPECT_DOUBLE_EQ(b.to_good, 1.0 / 3);
  EXPECT_NEAR(b.to_bad, 1.0 / 7, 1e-15);
  EXPECT_NEAR(b.mean_loss(), 0.3, 1e-15);
  FaultInjector injector(11);
  LinkFaults f;
  f.burst = b;
  injector.set("R1", "R2", "Ready", f);
  const int n = 200000;
  std::vector<bool> lost(n);
  for (int i = 0; i < n; ++i) {
    const FaultDecision d = injector.decide("R1", "R2", "Ready", i);
    lost[i] = d.dropped;
    EXPECT_EQ(d.bad_state, d.dropped);  // the Gilbert model: lost exactly in the bad state
  }
  // The share lost: the chain's states are correlated (lag-1 correlation r = 1 − 1/7 − 1/3), so
  // the variance of the mean is p(1 − p)/n · (1 + r)/(1 − r); 3.29 sd: the 99.9 % interval.
  const double r = 1 - b.to_bad - b.to_good;
  const double share = std::count(lost.begin(), lost.end(), true) / static_cast<double>(n);
  EXPECT_NEAR(share, 0.3, 3.29 * std::sqrt(0.3 * 0.7 / n * (1 + r) / (1 - r)));
  // Runs: the stays in a state of a Markov chain are independent geometric lengths.
  std::map<bool, std::vector<int>> runs;
  for (int i = 0, start = 0; i <= n; ++i)
    if (i == n || lost[i] != lost[start]) {
      if (start > 0 && i < n) runs[lost[start]].push_back(i - start);  // whole runs only
      start = i;
    }
  for (const auto& [bad, lengths] : runs) {
    const double leave = bad ? b.to_good : b.to_bad;  // P(length = k) = (1 − leave)^(k−1) leave
    const double m = static_cast<double>(lengths.size());
    ASSERT_GT(m, 10000) << bad;
    double mean = 0;
    for (int k : lengths) mean += k / m;
    // The geometric's sd is sqrt(1 − leave)/leave; 4 sd of the sample mean.
    EXPECT_NEAR(mean, 1 / leave, 4 * std::sqrt(1 - leave) / leave / std::sqrt(m)) << bad;
    for (int k = 1; k <= 4; ++k) {
      const double expected = std::pow(1 - leave, k - 1) * leave;
      const double seen = std::count(lengths.begin(), lengths.end(), k) / m;
      EXPECT_NEAR(seen, expected, 4 * std::sqrt(expected * (1 - expected) / m)) << bad << " " << k;
    }
  }
  // The chain is a function of the message number: backwards, another injector says the same.
  FaultInjector again(11);
  again.set("R1", "R2", "Ready", f);
  for (int i = 999; i >= 0; --i) EXPECT_EQ(again.decide("R1", "R2", "Ready", i).dropped, lost[i]);
  // Without a burst no state is bad.
  EXPECT_FALSE(injector.decide("R2", "R1", "Ready", 5).bad_state);
}

// Every episode starts its chain afresh in the stationary law: over 40,000 episodes of two
// messages, the first is lost with 0.3 and the second after a lost first with P(bad → bad) = 2/3,
// while the first of the next episode does not remember the last episode (0.3 again); a position
// asked for out of order gives the same state.
TEST(FaultInjector, EveryEpisodeStartsTheChainInItsStationaryLaw) {
  FaultInjector injector(7);
  LinkFaults f;
  f.burst = Burst::gilbert(0.3, 3);
  injector.set("R2", "R1", "Ready", f);
  const int episodes = 40000;
  std::vector<std::array<bool, 2>> bad(episodes);
  std::uint64_t number = 0;
  for (int e = 0; e < episodes; ++e)
    for (std::uint64_t k = 0; k < 2; ++k)
      bad[e][k] = injector.decide("R2", "R1", "Ready", number++, {std::uint64_t(e), k}).dropped;
  int first = 0, second_after = 0, next_after = 0;
  for (int e = 0; e < episodes; ++e) {
    first += bad[e][0];
    if (bad[e][0]) second_after += bad[e][1];
    if (bad[e][1] && e + 1 < episodes) next_after += bad[e + 1][0];
  }
  const int second_lost = std::count_if(bad.begin(), bad.end() - 1, [](auto b) { return b[1]; });
  // Binomial shares, 4 sd.
  auto near = [](double seen, double p, double n) {
    EXPECT_NEAR(seen, p, 4 * std::sqrt(p * (1 - p) / n)) << seen << " vs " << p;
  };
  near(first / double(episodes), 0.3, episodes);
  near(second_after / double(first), 2.0 / 3, first);
  near(next_after / double(second_lost), 0.3, second_lost);
  FaultInjector again(7);
  again.set("R2", "R1", "Ready", f);
  for (int e = 99; e >= 0; --e)
    for (std::uint64_t k = 2; k-- > 0;)
      EXPECT_EQ(again.bad_state("R2", "R1", "Ready", {std::uint64_t(e), k}), bad[e][k]) << e;
}

TEST(FaultInjector, BurstSpellingIsChecked) {
  EXPECT_NEAR(parse_burst("0.3:3").to_bad, 1.0 / 7, 1e-15);
  auto refused = [](const std::string& text, const std::string& message) {
    testing::expect_input_error([&] { parse_burst(text); }, "--burst: error: " + message);
  };
  refused("0.3",
          "'0.3'; expected MEAN_LOSS:MEAN_BURST_LENGTH, e.g. 0.3:3 (30 % of the messages "
          "lost, in bursts of 3 on average)");
  refused("1:3", "'1:3': the mean loss must be in (0, 1)");
  refused("0.3:0.5", "'0.3:0.5': the mean burst length must be ≥ 1 message");
  refused("0.9:1",
          "'0.9:1': bursts this short cannot make this much loss (the good state would "
          "have to last less than a message)");
}

// A partition with a random start: drawn anew in every episode, uniformly in [earliest, latest),
// the same for both ends of the link (whichever robot asks) and for one seed; another seed draws
// other starts.
TEST(Partition, ARandomStartIsDrawnPerEpisodeTheSameAtBothEnds) {
  Partition p = parse_partition("R2-R1@2..12:1.5");
  EXPECT_EQ(p.text(), "R2-R1@2..12:1.5");
  p.seed = 7;
  Partition other = p;
  other.seed = 8;
  FaultInjector r1(101), r2(202);  // the robots' own seeds do not matter
  r1.add_partition(p);
  r2.add_partition(p);
  const int n = 10000;
  double sum = 0;
  int same_as_other = 0;
  std::set<double> starts;
  for (int e = 1; e <= n; ++e) {
    const double t0 = p.start(e);
    ASSERT_GE(t0, 2.0);
    ASSERT_LT(t0, 12.0);
    sum += t0;
    starts.insert(t0);
    same_as_other += other.start(e) == t0;
    EXPECT_EQ(r1.cut("R1", "R2", t0 - 1e-9, e), nullptr);
    ASSERT_NE(r1.cut("R1", "R2", t0, e), nullptr);
    ASSERT_NE(r2.cut("R2", "R1", t0 + 1.49, e), nullptr);
    EXPECT_EQ(r2.cut("R2", "R1", t0 + 1.5, e), nullptr);
  }
  EXPECT_EQ(starts.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(same_as_other, 0);
  // Uniform on [2, 12): mean 7, sd of the mean 10/sqrt(12 n); 4 sd.
  EXPECT_NEAR(sum / n, 7.0, 4 * 10 / std::sqrt(12.0 * n));
  testing::expect_input_error([] { parse_partition("R1-R2@5..3:1"); },
                              "--partition: error: 'R1-R2@5..3:1': the latest start must be after "
                              "the earliest");
}

// A partition cuts one link both ways for [start, start + duration) of the episode, nothing else.
TEST(Partition, CutsOneLinkBothWaysForItsTimeOnly) {
  FaultInjector injector(1);
  injector.add_partition(parse_partition("R1-R2@5:10"));
  EXPECT_EQ(injector.cut("R1", "R2", 4.999), nullptr);
  ASSERT_NE(injector.cut("R1", "R2", 5.0), nullptr);
  EXPECT_EQ(injector.cut("R2", "R1", 14.9)->text(), "R1-R2@5:10");
  EXPECT_EQ(injector.cut("R2", "R1", 15.0), nullptr);
  EXPECT_EQ(injector.cut("R1", "R3", 7.0), nullptr);
  const std::string expected =
      "; expected ROBOT-ROBOT@START:DURATION (simulated seconds of each episode), e.g. R1-R2@5:10, "
      "or ROBOT-ROBOT@EARLIEST..LATEST:DURATION for a start drawn in every episode, e.g. "
      "R1-R2@0..10:2";
  for (const char* bad : {"R1R2@0:1", "R1-R2", "R1-R2@x:1", "-R2@0:1", "R1-@0:1", "R1-R2@1",
                          "R1-R2@0..x:1", "R1-R2@..3:1"})
    testing::expect_input_error([&] { parse_partition(bad); },
                                "--partition: error: '" + std::string(bad) + "'" + expected, bad);
  testing::expect_input_error([] { parse_partition("R1-R2@0:0"); },
                              "--partition: error: 'R1-R2@0:0': the start must be ≥ 0 and the "
                              "duration > 0");
  testing::expect_input_error([] { parse_partition("R1-R1@0:1"); },
                              "--partition: error: 'R1-R1@0:1' cuts a robot from itself");
  testing::expect_input_error(
      [] {
        checked_partition("R1-R3@0:1", {"R1", "R2"});
      },
      "--partition: error: 'R1-R3@0:1': no robot R3 in the team (R1, R2)");
}

TEST(LinkFaults, TheModelRatesAreTheInjectorsLaw) {
  tasknet::CommModel m;
  m.kind = tasknet::CommKind::kDelayLoss;
  m.rates = tasknet::rates_from_faults(0.3, 2.0);
  const LinkFaults f = LinkFaults::from_model(m);
  EXPECT_DOUBLE_EQ(f.loss, 0.3);
  EXPECT_EQ(f.law, DelayLaw::kExponential);
  EXPECT_DOUBLE_EQ(f.rate, 2.0);
  EXPECT_DOUBLE_EQ(f.mean_delay(), 0.5);
  m.kind = tasknet::CommKind::kDelay;
  EXPECT_EQ(LinkFaults::from_model(m).loss, 0.0);
  m.kind = tasknet::CommKind::kInstantaneous;
  EXPECT_EQ(LinkFaults::from_model(m).law, DelayLaw::kNone);
}

TEST(LinkCounters, LatencyHistogramHasAnOpenLastBin) {
  LinkCounters c;
  c.record_latency(0.01);
  c.record_latency(0.07);
  c.record_latency(100.0);
  EXPECT_EQ(c.latency_histogram[0], 1u);
  EXPECT_EQ(c.latency_histogram[1], 1u);
  EXPECT_EQ(c.latency_histogram.back(), 1u);
  EXPECT_DOUBLE_EQ(c.latency_sum, 100.08);
}

}  // namespace
}  // namespace tasknet::comm

namespace tasknet::comm {
namespace {

// --delay as every program spells it (tasknet launch, tasknet-robot, tasknet comm send), and the
// older number-with---delay-law form.
TEST(LinkFaultsOption, ReadsTheOneDelaySpellingAndTheOlderOne) {
  const LinkFaults fixed = make_link_faults(0.2, "fixed:0.5", "none", 1, 0);
  EXPECT_EQ(fixed.law, DelayLaw::kFixed);
  EXPECT_EQ(fixed.delay, 0.5);
  EXPECT_EQ(fixed.loss, 0.2);
  const LinkFaults exp = make_link_faults(0, "exponential:0.25", "none", 1, 0);
  EXPECT_EQ(exp.law, DelayLaw::kExponential);
  EXPECT_EQ(exp.rate, 4.0);
  const LinkFaults uni = make_link_faults(0, "uniform:0.1:0.3", "none", 1, 0);
  EXPECT_EQ(uni.law, DelayLaw::kUniform);
  EXPECT_EQ(uni.delay, 0.1);
  EXPECT_EQ(uni.delay_max, 0.3);
  EXPECT_EQ(make_link_faults(0, "none", "none", 1, 0).law, DelayLaw::kNone);
  const LinkFaults old = make_link_faults(0, "0.5", "fixed", 1, 0);
  EXPECT_EQ(old.law, DelayLaw::kFixed);
  EXPECT_EQ(old.delay, 0.5);
  auto expect_refused = [](const std::string& delay, const std::string& law,
                           const std::string& message) {
    tasknet::testing::expect_input_error([&] { make_link_faults(0, delay, law, 1, 0); }, message,
                                         delay);
  };
  expect_refused("uniform:0.3:0.1", "none",
                 "--delay: error: 'uniform:0.3:0.1': the maximum is below the minimum");
  expect_refused("fixed:abc", "none",
                 "--delay: error: 'fixed:abc': 'abc' is not a duration >= 0 in simulated seconds");
  expect_refused("gamma:2", "none",
                 "--delay: error: 'gamma:2'; expected none, fixed:D, exponential:MEAN or "
                 "uniform:MIN:MAX");
  expect_refused("fixed:0.5", "uniform",
                 "--delay: error: 'fixed:0.5' names its law; drop --delay-law uniform");
  expect_refused("exponential:0", "none", "--delay: error: 'exponential:0': the mean must be > 0");
}

}  // namespace
}  // namespace tasknet::comm
