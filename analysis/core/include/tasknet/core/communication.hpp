#pragma once
// Communication models (§4.3, with the behaviour docs/comm.md fixes) and the single
// mapping between the runtime's fault injector and the model's rates.

#include <map>
#include <string>

#include "tasknet/core/diagnostic.hpp"

namespace tasknet {

enum class CommKind {
  kInstantaneous,  // a message reaches a listening receiver in zero time, never lost
  kDelay,          // delivered after Exp(λs) while the receiver listens, never lost
  kDelayLoss,      // delivered at rate λs (receiver listening) or lost at rate λf, competing
};
std::string_view to_string(CommKind kind);

// Who must still be running when a message arrives.
enum class CommSemantics {
  kHandOver,    // Send hands the message to the network in zero time (Sent true at once); it is
                // delivered whether or not the sender still runs, while the receiver listens
  kRendezvous,  // the thesis's §4.3.1: the message stays in the sender's Send until it is
                // delivered (Sent true) or lost, so both actions run when it arrives
};
std::string_view to_string(CommSemantics semantics);

struct CommRates {
  double success = 1.0;  // λs
  double failure = 0.0;  // λf
};

// The fault injector drops a message with probability p, otherwise delivers it after a delay
// ~ Exp(μ). Seen as the model: λs = (1 − p)·μ, λf = p·μ. The two agree exactly when the receiver
// listens for the whole flight. This is the only place where the two views are converted.
CommRates rates_from_faults(double loss, double delay_rate);
struct FaultLaw {
  double loss = 0;        // p = λf / (λs + λf)
  double delay_rate = 1;  // μ = λs + λf
};
FaultLaw faults_from_rates(const CommRates& rates);

// Bursty loss: a two-state Gilbert–Elliott chain per link and message kind that steps once per
// message; a message is lost with the loss of the state it is sent in. The chain starts every
// episode in its stationary law, so that the episodes of a run are independent trials.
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

// "MEAN_LOSS:MEAN_BURST_LENGTH", e.g. 0.3:3 (loss in (0, 1), length ≥ 1 message); an error
// names `where`.
Burst parse_burst(const std::string& text, const SourceLocation& where);

struct CommModel {
  CommKind kind = CommKind::kDelayLoss;
  // Without a burst chain: λs and λf. With one, a message sent in state s is delivered at rate
  // (1 − loss_s)·μ while the receiver listens and lost at rate loss_s·μ, μ = λs + λf.
  CommRates rates;
  Burst burst;  // off unless burst.on()
  // The delay as an Erlang chain of this many stages with the same mean 1/μ (squared coefficient
  // of variation 1/k): a fixed or uniform delay is far more regular than an exponential one.
  int delay_stages = 1;
  CommSemantics semantics = CommSemantics::kHandOver;
};
constexpr int kMaxDelayStages = 100;

struct CommSettings {
  CommModel defaults;
  std::map<std::string, CommModel> per_message;  // by message kind, e.g. "Ready2ReceiveBall"
  const CommModel& for_message(const std::string& message) const {
    auto it = per_message.find(message);
    return it == per_message.end() ? defaults : it->second;
  }
  bool any_rendezvous() const {
    bool any = defaults.semantics == CommSemantics::kRendezvous;
    for (const auto& [message, model] : per_message)
      any = any || model.semantics == CommSemantics::kRendezvous;
    return any;
  }
};

}  // namespace tasknet
