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

#include "tasknet/core/communication.hpp"

namespace tasknet::comm {

enum class DelayLaw { kNone, kFixed, kExponential, kUniform };
std::string_view to_string(DelayLaw law);

using tasknet::Burst;

// tasknet::parse_burst naming --burst.
Burst parse_burst(const std::string& text);

struct LinkFaults {
  double loss = 0.0;  // p (unused while the burst chain is on)
  Burst burst;        // off unless burst.to_bad > 0
  DelayLaw law = DelayLaw::kNone;
  double delay = 0.0;      // fixed: the delay; uniform: the minimum
  double rate = 1.0;       // exponential: μ
  double delay_max = 0.0;  // uniform: the maximum

  // The analysis model's rates seen as an injector: p = λf/(λs+λf), delay ~ Exp(λs+λf)
  // (tasknet::faults_from_rates, the one conversion).
  static LinkFaults from_model(const tasknet::CommModel& model);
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
// in [T1, T2) in every episode). Throws tasknet::InputError naming --partition.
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

  // Message `number` of the link's kind; with bursts, `position` says where it is in its
  // episode's chain (by default: message `number` of one long episode 0).
  struct ChainPosition {
    std::uint64_t episode = 0;
    std::uint64_t index = 0;  // the messages of this link and kind sent before it in the episode
  };
  FaultDecision decide(const std::string& sender, const std::string& receiver,
                       const std::string& kind, std::uint64_t number) const {
    return decide(sender, receiver, kind, number, {0, number});
  }
  FaultDecision decide(const std::string& sender, const std::string& receiver,
                       const std::string& kind, std::uint64_t number,
                       const ChainPosition& position) const;
  // Whether the link's burst chain is in its bad state at `position` (false without one). The
  // chain starts every episode afresh in its stationary law.
  bool bad_state(const std::string& sender, const std::string& receiver, const std::string& kind,
                 const ChainPosition& position) const;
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
  // for the next message of the episode costs one step (the chain is replayed from the episode's
  // first message otherwise). A memo only (the state is a function of the position), so copies
  // may share it.
  struct ChainAt {
    std::uint64_t episode = 0;
    std::uint64_t index = 0;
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
  std::uint64_t discarded = 0;  // not delivered on arrival: unheard, or its episode had ended
  std::uint64_t unheard = 0;    // of those: arrived while the receiver was not running its Recv
  std::uint64_t rejected = 0;   // malformed
  // Delivered latencies in simulated seconds: bins of kBinWidth, the last one open-ended.
  static constexpr double kBinWidth = 0.05;
  std::array<std::uint64_t, 64> latency_histogram{};
  double latency_sum = 0.0;
  void record_latency(double seconds);
};

}  // namespace tasknet::comm
