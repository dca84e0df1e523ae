#include "tasknet/comm/faults.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"

namespace tasknet::comm {
namespace {

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t hash_text(std::uint64_t h, const std::string& s) {
  for (unsigned char c : s) h = mix(h ^ c);
  return mix(h ^ 0xff);
}

// A uniform in (0, 1) from 53 random bits.
double uniform(std::uint64_t bits) {
  return (static_cast<double>(bits >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

}  // namespace

std::string_view to_string(DelayLaw law) {
  switch (law) {
    case DelayLaw::kNone:
      return "none";
    case DelayLaw::kFixed:
      return "fixed";
    case DelayLaw::kExponential:
      return "exponential";
    case DelayLaw::kUniform:
      return "uniform";
  }
  return "none";
}

LinkFaults LinkFaults::from_model(const tasknet::CommModel& model) {
  LinkFaults f;
  if (model.kind == tasknet::CommKind::kInstantaneous) return f;
  const tasknet::FaultLaw law = tasknet::faults_from_rates(model.rates);
  f.loss = model.kind == tasknet::CommKind::kDelayLoss ? law.loss : 0.0;
  if (model.kind == tasknet::CommKind::kDelayLoss) f.burst = model.burst;
  f.law = DelayLaw::kExponential;
  f.rate = law.delay_rate;
  return f;
}

double LinkFaults::mean_delay() const {
  switch (law) {
    case DelayLaw::kNone:
      return 0.0;
    case DelayLaw::kFixed:
      return delay;
    case DelayLaw::kExponential:
      return 1.0 / rate;
    case DelayLaw::kUniform:
      return (delay + delay_max) / 2;
  }
  return 0.0;
}

void FaultInjector::set(const std::string& sender, const std::string& receiver,
                        const std::string& kind, const LinkFaults& faults) {
  links_[{sender, receiver, kind}] = faults;
}

const LinkFaults& FaultInjector::faults(const std::string& sender, const std::string& receiver,
                                        const std::string& kind) const {
  if (auto it = links_.find({sender, receiver, kind}); it != links_.end()) return it->second;
  if (auto it = links_.find({sender, receiver, "*"}); it != links_.end()) return it->second;
  if (auto it = links_.find({"*", "*", kind}); it != links_.end()) return it->second;
  return default_;
}

namespace {

std::uint64_t link_hash(std::uint64_t seed, const std::string& sender, const std::string& receiver,
                        const std::string& kind) {
  std::uint64_t h = mix(seed);
  h = hash_text(h, sender);
  h = hash_text(h, receiver);
  return hash_text(h, kind);
}

// The burst chain's draws have a stream of their own, apart from the loss and delay draws.
constexpr std::uint64_t kChainStream = 0x6a09e667f3bcc909ULL;

bool next_state(bool bad, const Burst& b, double u) {
  return bad ? u >= b.to_good : u < b.to_bad;
}

}  // namespace

bool FaultInjector::bad_state(const std::string& sender, const std::string& receiver,
                              const std::string& kind, const ChainPosition& position) const {
  const Burst& b = faults(sender, receiver, kind).burst;
  if (!b.on()) return false;
  const std::uint64_t h =
      mix(mix(link_hash(seed_, sender, receiver, kind) ^ kChainStream) ^ position.episode);
  std::lock_guard<std::mutex> lock(chains_->mutex);
  auto [it, inserted] = chains_->at.try_emplace({sender, receiver, kind});
  ChainAt& at = it->second;
  if (inserted || at.episode != position.episode || position.index < at.index) {
    // The episode's first message finds the chain in its stationary law.
    at = {position.episode, 0, uniform(mix(h)) < b.bad_share()};
  }
  for (; at.index < position.index; ++at.index)
    at.bad = next_state(at.bad, b, uniform(mix(h ^ (at.index + 1))));
  return at.bad;
}

FaultDecision FaultInjector::decide(const std::string& sender, const std::string& receiver,
                                    const std::string& kind, std::uint64_t number,
                                    const ChainPosition& position) const {
  const LinkFaults& f = faults(sender, receiver, kind);
  const std::uint64_t h = mix(link_hash(seed_, sender, receiver, kind) ^ number);
  const double u_drop = uniform(mix(h ^ 1));
  const double u_delay = uniform(mix(h ^ 2));
  FaultDecision d;
  if (f.burst.on()) {
    d.bad_state = bad_state(sender, receiver, kind, position);
    d.dropped = u_drop < (d.bad_state ? f.burst.loss_bad : f.burst.loss_good);
  } else {
    d.dropped = u_drop < f.loss;
  }
  switch (f.law) {
    case DelayLaw::kNone:
      d.delay = 0.0;
      break;
    case DelayLaw::kFixed:
      d.delay = f.delay;
      break;
    case DelayLaw::kExponential:
      d.delay = -std::log(u_delay) / f.rate;
      break;
    case DelayLaw::kUniform:
      d.delay = f.delay + (f.delay_max - f.delay) * u_delay;
      break;
  }
  return d;
}

Burst parse_burst(const std::string& text) {
  return tasknet::parse_burst(text, {"--burst", 0});
}

const Partition* FaultInjector::cut(const std::string& sender, const std::string& receiver,
                                    double now, std::uint64_t episode) const {
  for (const Partition& p : partitions_)
    if (p.cuts(sender, receiver, now, episode)) return &p;
  return nullptr;
}

double Partition::start(std::uint64_t episode) const {
  if (!(latest > from)) return from;
  // The robots' names in a fixed order: both ends of the link draw the same start.
  const std::string& first = std::min(a, b);
  const std::string& second = std::max(a, b);
  const std::uint64_t h = mix(hash_text(hash_text(mix(seed), first), second) ^ episode);
  return from + (latest - from) * uniform(h);
}

std::string Partition::text() const {
  std::ostringstream out;
  out << a << "-" << b << "@" << from;
  if (latest > from) out << ".." << latest;
  out << ":" << duration;
  return out.str();
}

Partition parse_partition(const std::string& text) {
  const tasknet::SourceLocation where{"--partition", 0};
  const auto at = text.find('@');
  const auto dash = text.find('-');
  const auto colon = text.find(':', at == std::string::npos ? 0 : at);
  Partition p;
  std::optional<double> from, latest, duration;
  if (at != std::string::npos && dash != std::string::npos && dash < at &&
      colon != std::string::npos) {
    p.a = text.substr(0, dash);
    p.b = text.substr(dash + 1, at - dash - 1);
    const std::string when = text.substr(at + 1, colon - at - 1);
    if (const auto dots = when.find(".."); dots != std::string::npos) {
      from = tasknet::parse_double(when.substr(0, dots));
      latest = tasknet::parse_double(when.substr(dots + 2));
      if (!latest) from.reset();
    } else {
      from = tasknet::parse_double(when);
    }
    duration = tasknet::parse_double(text.substr(colon + 1));
  }
  if (p.a.empty() || p.b.empty() || !from || !duration)
    throw tasknet::InputError(where, "'" + text +
                                         "'; expected ROBOT-ROBOT@START:DURATION (simulated "
                                         "seconds of each episode), e.g. R1-R2@5:10, or "
                                         "ROBOT-ROBOT@EARLIEST..LATEST:DURATION for a start "
                                         "drawn in every episode, e.g. R1-R2@0..10:2");
  if (p.a == p.b) throw tasknet::InputError(where, "'" + text + "' cuts a robot from itself");
  if (!(*from >= 0) || !std::isfinite(*from) || !(*duration > 0) || !std::isfinite(*duration))
    throw tasknet::InputError(where, "'" + text + "': the start must be ≥ 0 and the duration > 0");
  if (latest && !(*latest > *from && std::isfinite(*latest)))
    throw tasknet::InputError(where, "'" + text + "': the latest start must be after the earliest");
  p.from = *from;
  p.latest = latest.value_or(0.0);
  p.duration = *duration;
  return p;
}

Partition checked_partition(const std::string& text, const std::vector<std::string>& robots) {
  Partition p = parse_partition(text);
  for (const std::string& r : {p.a, p.b}) {
    if (std::find(robots.begin(), robots.end(), r) != robots.end()) continue;
    std::string names;
    for (const std::string& n : robots) names += (names.empty() ? "" : ", ") + n;
    throw tasknet::InputError({"--partition", 0},
                              "'" + text + "': no robot " + r + " in the team (" + names + ")");
  }
  return p;
}

void LinkCounters::record_latency(double seconds) {
  latency_sum += seconds;
  const auto bin = static_cast<std::size_t>(std::max(0.0, seconds) / kBinWidth);
  ++latency_histogram[std::min(bin, latency_histogram.size() - 1)];
}

}  // namespace tasknet::comm
