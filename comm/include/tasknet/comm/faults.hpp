#pragma once
// Fault injection per directed link and message kind: a message is dropped with probability p,
// otherwise delivered after a delay drawn from a law (none, fixed, exponential, uniform) in
// simulated time. Decisions are a pure function of (seed, sender, receiver, kind, message number),
// so the same seed gives the same decisions whatever the thread or process timing.

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

#include "tasknet/analysis/communication.hpp"

namespace tasknet::comm {

enum class DelayLaw { kNone, kFixed, kExponential, kUniform };
std::string_view to_string(DelayLaw law);

struct LinkFaults {
  double loss = 0.0;  // p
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
  double delay = 0.0;
};

// A partition: the link between robots a and b cut both ways from `from` for `duration`
// simulated seconds of every episode; a message sent then is lost.
struct Partition {
  std::string a, b;
  double from = 0.0, duration = 0.0;
  bool cuts(const std::string& sender, const std::string& receiver, double now) const {
    return ((sender == a && receiver == b) || (sender == b && receiver == a)) && now >= from &&
           now < from + duration;
  }
  std::string text() const;  // "R1-R2@5:10"
};

// "A-B@T:D" (robots A and B, from T for D simulated seconds). Throws analysis::InputError naming
// --partition.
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
  void add_partition(const Partition& p) { partitions_.push_back(p); }
  // The partition that cuts the link at `now` (episode time), or null.
  const Partition* cut(const std::string& sender, const std::string& receiver, double now) const;
  std::uint64_t seed() const { return seed_; }

 private:
  std::uint64_t seed_;
  LinkFaults default_;
  std::map<std::tuple<std::string, std::string, std::string>, LinkFaults> links_;
  std::vector<Partition> partitions_;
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
