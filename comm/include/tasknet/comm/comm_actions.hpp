#pragma once
// The communication actions of one robot (§4.3; docs/comm.md): Send_<msg> hands one message
// per activation to the network, through the fault injector; Recv_<msg> makes the robot listen,
// and a message arriving (at its delivery time, in simulated time) while nobody listens is
// discarded and counted. Malformed messages are rejected, counted and reported, never trusted.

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
  enum class Kind { kSent, kDropped, kDelivered, kDiscarded, kRejected };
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

class CommActions {
 public:
  // `robots` are the team's robots: this robot writes on its own topic ("comm/<robot>") and reads
  // the topics of the others, refusing a message that names another sender than the topic's.
  // `messages` are the message kinds the scenario uses.
  CommActions(Participant& participant, std::string robot, std::set<std::string> robots,
              std::set<std::string> messages, const FaultInjector& injector);
  ~CommActions();

  void add_observer(CommObserver* observer) { observers_.push_back(observer); }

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
  std::optional<double> next_delivery() const;  // of a message of this episode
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
  void receive_pending(double now);
  void emit(const CommEvent& e);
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
    bool operator<(const Pending& o) const {
      return deliver_time != o.deliver_time ? deliver_time < o.deliver_time : order < o.order;
    }
  };
  std::multiset<Pending> pending_;
  std::uint64_t order_ = 0;
  std::map<std::string, LinkCounters> counters_;
  std::uint64_t rejected_ = 0;
  std::vector<CommObserver*> observers_;
};

}  // namespace tasknet::comm
