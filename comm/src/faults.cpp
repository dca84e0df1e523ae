#include "tasknet/comm/faults.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "tasknet/analysis/diagnostic.hpp"
#include "tasknet/analysis/text.hpp"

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

LinkFaults LinkFaults::from_model(const analysis::CommModel& model) {
  LinkFaults f;
  if (model.kind == analysis::CommKind::kInstantaneous) return f;
  const analysis::FaultLaw law = analysis::faults_from_rates(model.rates);
  f.loss = model.kind == analysis::CommKind::kDelayLoss ? law.loss : 0.0;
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

FaultDecision FaultInjector::decide(const std::string& sender, const std::string& receiver,
                                    const std::string& kind, std::uint64_t number) const {
  const LinkFaults& f = faults(sender, receiver, kind);
  std::uint64_t h = mix(seed_);
  h = hash_text(h, sender);
  h = hash_text(h, receiver);
  h = hash_text(h, kind);
  h = mix(h ^ number);
  const double u_drop = uniform(mix(h ^ 1));
  const double u_delay = uniform(mix(h ^ 2));
  FaultDecision d;
  d.dropped = u_drop < f.loss;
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

const Partition* FaultInjector::cut(const std::string& sender, const std::string& receiver,
                                    double now) const {
  for (const Partition& p : partitions_)
    if (p.cuts(sender, receiver, now)) return &p;
  return nullptr;
}

std::string Partition::text() const {
  std::ostringstream out;
  out << a << "-" << b << "@" << from << ":" << duration;
  return out.str();
}

Partition parse_partition(const std::string& text) {
  const analysis::SourceLocation where{"--partition", 0};
  const auto at = text.find('@');
  const auto dash = text.find('-');
  const auto colon = text.find(':', at == std::string::npos ? 0 : at);
  Partition p;
  std::optional<double> from, duration;
  if (at != std::string::npos && dash != std::string::npos && dash < at &&
      colon != std::string::npos) {
    p.a = text.substr(0, dash);
    p.b = text.substr(dash + 1, at - dash - 1);
    from = analysis::parse_double(text.substr(at + 1, colon - at - 1));
    duration = analysis::parse_double(text.substr(colon + 1));
  }
  if (p.a.empty() || p.b.empty() || !from || !duration)
    throw analysis::InputError(where, "'" + text +
                                          "'; expected ROBOT-ROBOT@START:DURATION (simulated "
                                          "seconds of each episode), e.g. R1-R2@5:10");
  if (p.a == p.b) throw analysis::InputError(where, "'" + text + "' cuts a robot from itself");
  if (!(*from >= 0) || !std::isfinite(*from) || !(*duration > 0) || !std::isfinite(*duration))
    throw analysis::InputError(where, "'" + text + "': the start must be ≥ 0 and the duration > 0");
  p.from = *from;
  p.duration = *duration;
  return p;
}

Partition checked_partition(const std::string& text, const std::vector<std::string>& robots) {
  Partition p = parse_partition(text);
  for (const std::string& r : {p.a, p.b}) {
    if (std::find(robots.begin(), robots.end(), r) != robots.end()) continue;
    std::string names;
    for (const std::string& n : robots) names += (names.empty() ? "" : ", ") + n;
    throw analysis::InputError({"--partition", 0},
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
