#pragma once
// Fault injection per directed link and message kind: a message is dropped with probability p —
// or, with bursts, with the loss of the link's Gilbert–Elliott state — otherwise delivered after
// a delay drawn from a law (none, fixed, exponential, uniform) in simulated time. Decisions are a
// pure function of (seed, sender, receiver, kind, message number), so the same seed gives the
// same decisions whatever the thread or process timing.

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

#include "tasknet/analysis/communication.hpp"

namespace tasknet::comm {

enum class DelayLaw { kNone, kFixed, kExponential, kUniform };
std::string_view to_string(DelayLaw law);

// Bursty loss: a two-state Gilbert–Elliott chain per link and message kind that steps once per
// message; a message is lost with the loss of the state it is sent in.
struct Burst {
  double to_bad = 0.0;   // P(good → bad) per message
  double to_good = 1.0;  // P(bad → good) per message: the mean stay in bad is 1 / to_good
  double loss_good = 0.0, loss_bad = 1.0;
  bool on() const { return to_bad > 0; }
  double bad_share() const { return to_bad / (to_bad + to_good); }  // stationary P(bad)
  double mean_loss() const { return (1 - bad_share()) * loss_good + bad_share() * loss_bad; }
  // The Gilbert model (nothing lost in good, everything in bad) with this mean loss and mean
  // burst length (messages): to_good = 1 / length, to_bad = loss · to_good / (1 − loss).
  static Burst gilbert(double mean_loss, double mean_burst_length);
};

// "MEAN_LOSS:MEAN_BURST_LENGTH", e.g. 0.3:3 (loss in [0, 1), length ≥ 1 message). Throws
// analysis::InputError naming --burst.
Burst parse_burst(const std::string& text);

struct LinkFaults {
  double loss = 0.0;  // p (unused while the burst chain is on)
  Burst burst;        // off unless burst.to_bad > 0
  DelayLaw law = DelayLaw::kNone;
  double delay = 0.0;      // fixed: the delay; uniform: the minimum
  double rate = 1.0;       // exponential: μ
  double delay_max = 0.0;  // uniform: the maximum

  // The analysis model's rates seen as an injector: p = λf/(λs+λf), delay ~ Exp(λs+λf)
  // (analysis::faults_from_rates, the one conversion).
  static LinkFaults from_model(const analysis::CommModel& model);
  double mean_delay() const;
};

struct FaultDecision {
  bool dropped = false;
  bool bad_state = false;  // sent while the link's burst chain was bad
  double delay = 0.0;
};

// A partition: the link between robots a and b cut both ways from `from` for `duration`
// simulated seconds of every episode; a message sent then is lost. With `latest` > `from` the
// start is drawn anew in every episode, uniformly in [from, latest), from (seed, a, b, episode):
// both robots of the link draw the same.
struct Partition {
  std::string a, b;
  double from = 0.0, duration = 0.0;
  double latest = 0.0;  // > from: a random start
  std::uint64_t seed = 1;
  double start(std::uint64_t episode) const;
  bool cuts(const std::string& sender, const std::string& receiver, double now,
            std::uint64_t episode) const {
    const double t0 = start(episode);
    return ((sender == a && receiver == b) || (sender == b && receiver == a)) && now >= t0 &&
           now < t0 + duration;
  }
  std::string text() const;  // "R1-R2@5:10", "R1-R2@0..10:2"
};

// "A-B@T:D" (robots A and B, from T for D simulated seconds) or "A-B@T1..T2:D" (from a time drawn
// in [T1, T2) in every episode). Throws analysis::InputError naming --partition.
Partition parse_partition(const std::string& text);
// parse_partition, and both robots among `robots`.
Partition checked_partition(const std::string& text, const std::vector<std::string>& robots);

class FaultInjector {
 public:
  explicit FaultInjector(std::uint64_t seed = 1) : seed_(seed) {}

  void set_default(const LinkFaults& faults) { default_ = faults; }
  // A link is "sender->receiver"; kind "*" covers every message kind on it.
  void set(const std::string& sender, const std::string& receiver, const std::string& kind,
           const LinkFaults& faults);
  const LinkFaults& faults(const std::string& sender, const std::string& receiver,
                           const std::string& kind) const;

  FaultDecision decide(const std::string& sender, const std::string& receiver,
                       const std::string& kind, std::uint64_t number) const;
  // Whether the link's burst chain is in its bad state at message `number` (false without one).
  bool bad_state(const std::string& sender, const std::string& receiver, const std::string& kind,
                 std::uint64_t number) const;
  void add_partition(const Partition& p) { partitions_.push_back(p); }
  // The partition that cuts the link at `now` (time in episode `episode`), or null.
  const Partition* cut(const std::string& sender, const std::string& receiver, double now,
                       std::uint64_t episode = 0) const;
  std::uint64_t seed() const { return seed_; }

 private:
  std::uint64_t seed_;
  LinkFaults default_;
  std::map<std::tuple<std::string, std::string, std::string>, LinkFaults> links_;
  std::vector<Partition> partitions_;
  // Per link and kind: the burst chain's state at the last message asked about, so that asking
  // for the next message costs one step (the chain is replayed from message 0 otherwise).
  // A memo only (the state is a function of the message number), so copies may share it.
  struct ChainAt {
    std::uint64_t number = 0;
    bool bad = false;
  };
  struct Chains {
    std::mutex mutex;
    std::map<std::tuple<std::string, std::string, std::string>, ChainAt> at;
  };
  std::shared_ptr<Chains> chains_ = std::make_shared<Chains>();
};

// Counters of one direction of a link and one message kind.
struct LinkCounters {
  std::uint64_t sent = 0;
  std::uint64_t dropped = 0;
  std::uint64_t delivered = 0;
  std::uint64_t discarded = 0;  // arrived while the receiver was not running its Recv action
  std::uint64_t rejected = 0;   // malformed
  // Delivered latencies in simulated seconds: bins of kBinWidth, the last one open-ended.
  static constexpr double kBinWidth = 0.05;
  std::array<std::uint64_t, 64> latency_histogram{};
  double latency_sum = 0.0;
  void record_latency(double seconds);
};

}  // namespace tasknet::comm
