#pragma once
// The communication actions of one robot (§4.3; docs/comm.md): Send_<msg> hands one message
// per activation to the network, through the fault injector; Recv_<msg> makes the robot listen,
// and a message arriving (at its delivery time, in simulated time) while nobody listens is
// discarded and counted. A rendezvous kind (set_rendezvous) keeps its message with the sender
// until it is delivered or lost instead. Malformed messages are rejected, counted and reported,
// never trusted.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "tasknet/comm/dds.hpp"
#include "tasknet/comm/faults.hpp"

namespace tasknet::msg {
class CommMessage;
class CommMessagePubSubType;
}  // namespace tasknet::msg

namespace tasknet::comm {

struct CommEvent {
  // kPassed: a rendezvous try that found the receiver not listening (the sender keeps it)
  enum class Kind { kSent, kDropped, kDelivered, kDiscarded, kRejected, kPassed };
  Kind kind = Kind::kSent;
  std::string message;  // message kind, e.g. Ready2ReceiveBall
  std::string sender;
  std::string receiver;
  std::uint64_t number = 0;
  std::uint64_t episode = 0;  // the episode the message was sent in
  double send_time = 0;
  double deliver_time = 0;
  double at = 0;       // simulated time of the event
  std::string reason;  // rejected: what was wrong
};
std::string_view to_string(CommEvent::Kind kind);

// Observers see every decision (traces, logs, statistics).
class CommObserver {
 public:
  virtual ~CommObserver() = default;
  virtual void on_comm_event(const CommEvent& event) = 0;
};

struct Delivery {
  std::string message;
  std::string sender;
};

// How a rendezvous Send of this robot ended: its message was delivered or lost.
struct SendOutcome {
  std::string message;
  std::string receiver;
  bool delivered = false;
};

class CommActions {
 public:
  // `robots` are the team's robots: this robot writes on its own topic ("comm/<robot>") and reads
  // the topics of the others, refusing a message that names another sender than the topic's.
  // `messages` are the message kinds the scenario uses.
  CommActions(Participant& participant, std::string robot, std::set<std::string> robots,
              std::set<std::string> messages, const FaultInjector& injector);
  ~CommActions();

  void add_observer(CommObserver* observer) { observers_.push_back(observer); }

  // Messages of this kind that this robot sends are rendezvous (the thesis's §4.3.1): the Send
  // runs until the message is delivered — while the receiver listens — or lost, and
  // take_outcomes() says which. The network's events are the fault injector's draws for the
  // message's tries 0, 1, … (try k + 1 follows try k by a fresh delay); a delivery try that
  // finds the receiver not listening passes (the receiver draws the next one), a loss try ends
  // the message when the model can lose it (`may_lose`). With the exponential law this is the
  // model's race exactly: deliveries at λs while the receiver listens, losses at λf.
  void set_rendezvous(const std::string& message, bool may_lose);

  // Send_<message> was activated at simulated time `now`, on world update `tick`: one message
  // to `receiver`.
  FaultDecision send(const std::string& message, const std::string& receiver, double now,
                     std::uint64_t tick = 0);
  // The episode now running: a partition with a random start draws it per episode, and the
  // burst chains start it afresh.
  void set_episode(std::uint64_t episode);
  // Whether this robot runs Recv_<message> for messages from `sender`.
  void set_listening(const std::string& message, const std::string& sender, bool listening);
  bool listening(const std::string& message, const std::string& sender) const;

  // Simulated time moved to `now` (world update `tick`): messages due by then are delivered
  // (while listening) or discarded; a message of an earlier episode is discarded (still on its
  // way when that episode ended), one of a later episode waits for this robot to start it. A
  // message sent on update k is never delivered before update k + 1, whichever process handled
  // update k first, so that lockstep runs repeat exactly. Returns the deliveries, in delivery
  // order.
  std::vector<Delivery> advance(double now, std::uint64_t tick = ~std::uint64_t{0});
  // The earliest simulated time this robot needs an update for: a message of this episode due
  // (not one held for a receiver that does not listen), a rendezvous loss due, or the update
  // after a rendezvous reply written now (the sender reads it then).
  std::optional<double> next_delivery() const;
  // The rendezvous Sends that ended in the advance() calls since the last take, in order.
  std::vector<SendOutcome> take_outcomes();
  // Whether something was written since the last flush (a message or a rendezvous reply).
  bool unflushed() const { return unflushed_; }
  // Waits until every matched receiver acknowledged the messages sent so far (lockstep).
  bool flush(std::chrono::milliseconds timeout);
  // Remote comm readers matched to this robot's writer (discovery progress).
  int matched_peers() const;
  // Whether discovery has matched this robot's topic with every other robot's reader and every
  // other robot's topic with this robot's reader: before that a message could go unheard.
  bool peers_ready() const;

  const std::map<std::string, LinkCounters>& counters() const {
    return counters_;
  }  // by "S->R/kind"
  std::uint64_t rejected() const { return rejected_; }

 private:
  struct Pending;
  void receive_pending(double now);
  void emit(const CommEvent& e);
  FaultDecision send_rendezvous(CommEvent& e, const FaultDecision& first, bool may_lose,
                                std::uint64_t tick);
  // A rendezvous message for this robot came due: delivered, lost, or on to its next try.
  void rendezvous_due(Pending p, double now, std::uint64_t tick, std::vector<Delivery>& out);
  void reply(const CommEvent& e, std::uint8_t phase, std::uint64_t attempt, double at,
             std::uint64_t tick);
  void rendezvous_reply(const Pending& p);
  LinkCounters& counter(const std::string& sender, const std::string& receiver,
                        const std::string& message);

  Participant& participant_;
  std::string robot_;
  std::set<std::string> robots_;
  std::set<std::string> messages_;
  const FaultInjector& injector_;
  std::unique_ptr<Writer<msg::CommMessage, msg::CommMessagePubSubType>> writer_;
  std::unique_ptr<SenderReaders<msg::CommMessage, msg::CommMessagePubSubType>> readers_;
  std::uint64_t episode_ = 0;
  std::map<std::pair<std::string, std::string>, std::uint64_t> next_number_;  // (receiver, kind)
  std::map<std::pair<std::string, std::string>, std::uint64_t> sent_in_episode_;  // the same
  std::set<std::pair<std::string, std::string>> listening_;                       // (kind, sender)
  struct Pending {
    double deliver_time;
    std::uint64_t order;
    std::uint64_t send_tick;
    CommEvent event;
    std::uint8_t phase = 0;  // as CommMessage::phase
    bool may_lose = false;
    std::uint64_t attempt = 0;
    bool lost = false;      // rendezvous: this try loses the message
    bool held = false;      // rendezvous without a delay: waits for the receiver to listen
    bool accepted = false;  // rendezvous: heard; delivered on the next update, with the reply
    bool operator<(const Pending& o) const {
      return deliver_time != o.deliver_time ? deliver_time < o.deliver_time : order < o.order;
    }
  };
  std::multiset<Pending> pending_;
  std::map<std::string, bool> rendezvous_;  // message kind → may be lost
  // This robot's rendezvous messages not ended: lost by the sender's own first draw (due at
  // `deliver_time`) or waiting for the receiver's word.
  std::vector<Pending> waiting_;
  std::vector<SendOutcome> outcomes_;
  bool unflushed_ = false;
  std::optional<std::uint64_t> replied_on_;  // the update a reply was written on
  double replied_at_ = 0;
  std::uint64_t order_ = 0;
  std::map<std::string, LinkCounters> counters_;
  std::uint64_t rejected_ = 0;
  std::vector<CommObserver*> observers_;
};

}  // namespace tasknet::comm
