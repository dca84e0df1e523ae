#include "tasknet/core/communication.hpp"

#include <cmath>
#include <optional>

#include "tasknet/core/text.hpp"

namespace tasknet {

std::string_view to_string(CommKind kind) {
  switch (kind) {
    case CommKind::kInstantaneous:
      return "instantaneous";
    case CommKind::kDelay:
      return "delay";
    case CommKind::kDelayLoss:
      return "delay_loss";
  }
  return "delay_loss";
}

std::string_view to_string(CommSemantics semantics) {
  return semantics == CommSemantics::kRendezvous ? "rendezvous" : "hand_over";
}

CommRates rates_from_faults(double loss, double delay_rate) {
  return {(1.0 - loss) * delay_rate, loss * delay_rate};
}

FaultLaw faults_from_rates(const CommRates& rates) {
  const double mu = rates.success + rates.failure;
  return {mu > 0 ? rates.failure / mu : 0.0, mu};
}

Burst Burst::gilbert(double mean_loss, double mean_burst_length) {
  Burst b;
  b.to_good = 1 / mean_burst_length;
  b.to_bad = mean_loss * b.to_good / (1 - mean_loss);
  return b;
}

Burst parse_burst(const std::string& text, const SourceLocation& where) {
  const auto colon = text.find(':');
  std::optional<double> loss, length;
  if (colon != std::string::npos) {
    loss = parse_double(text.substr(0, colon));
    length = parse_double(text.substr(colon + 1));
  }
  if (!loss || !length)
    throw InputError(where, "'" + text +
                                "'; expected MEAN_LOSS:MEAN_BURST_LENGTH, e.g. 0.3:3 (30 % of the "
                                "messages lost, in bursts of 3 on average)");
  if (!(*loss > 0 && *loss < 1))
    throw InputError(where, "'" + text + "': the mean loss must be in (0, 1)");
  if (!(*length >= 1) || !std::isfinite(*length))
    throw InputError(where, "'" + text + "': the mean burst length must be ≥ 1 message");
  const Burst b = Burst::gilbert(*loss, *length);
  if (b.to_bad > 1)
    throw InputError(where, "'" + text +
                                "': bursts this short cannot make this much loss (the good state "
                                "would have to last less than a message)");
  return b;
}

}  // namespace tasknet
