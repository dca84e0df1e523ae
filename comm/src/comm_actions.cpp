#include "tasknet/comm/comm_actions.hpp"

#include <cmath>

#include "tasknet/msg/tasknet.h"
#include "tasknet/msg/tasknetPubSubTypes.h"

namespace tasknet::comm {

std::string_view to_string(CommEvent::Kind kind) {
  switch (kind) {
    case CommEvent::Kind::kSent:
      return "sent";
    case CommEvent::Kind::kDropped:
      return "dropped";
    case CommEvent::Kind::kDelivered:
      return "delivered";
    case CommEvent::Kind::kDiscarded:
      return "discarded";
    case CommEvent::Kind::kRejected:
      return "rejected";
  }
  return "sent";
}

CommActions::CommActions(Participant& participant, std::string robot, std::set<std::string> robots,
                         std::set<std::string> messages, const FaultInjector& injector)
    : participant_(participant),
      robot_(std::move(robot)),
      robots_(std::move(robots)),
      messages_(std::move(messages)),
      injector_(injector) {
  writer_ = std::make_unique<Writer<msg::CommMessage, msg::CommMessagePubSubType>>(
      participant, sender_topic("comm", robot_), TopicKind::kCommand);
  std::vector<std::string> peers;
  for (const std::string& r : robots_)
    if (r != robot_) peers.push_back(r);
  readers_ = std::make_unique<SenderReaders<msg::CommMessage, msg::CommMessagePubSubType>>(
      participant, "comm", TopicKind::kCommand, peers);
}

CommActions::~CommActions() = default;

void CommActions::emit(const CommEvent& e) {
  for (CommObserver* o : observers_) o->on_comm_event(e);
}

LinkCounters& CommActions::counter(const std::string& sender, const std::string& receiver,
                                   const std::string& message) {
  return counters_[sender + "->" + receiver + "/" + message];
}

namespace {

// The decision as it turned out: lost for another reason than the injector's draw.
FaultDecision dropped(FaultDecision d) {
  d.dropped = true;
  d.bad_state = false;
  return d;
}

}  // namespace

void CommActions::set_episode(std::uint64_t episode) {
  if (episode != episode_) sent_in_episode_.clear();
  episode_ = episode;
}

FaultDecision CommActions::send(const std::string& message, const std::string& receiver, double now,
                                std::uint64_t tick) {
  const std::uint64_t number = next_number_[{receiver, message}]++;
  const std::uint64_t index = sent_in_episode_[{receiver, message}]++;
  const FaultDecision d = injector_.decide(robot_, receiver, message, number, {episode_, index});
  LinkCounters& c = counter(robot_, receiver, message);
  ++c.sent;
  CommEvent e;
  e.message = message;
  e.sender = robot_;
  e.receiver = receiver;
  e.number = number;
  e.episode = episode_;
  e.send_time = now;
  e.deliver_time = now + d.delay;
  e.at = now;
  if (const Partition* cut = injector_.cut(robot_, receiver, now, episode_)) {
    ++c.dropped;
    e.kind = CommEvent::Kind::kDropped;
    e.reason = "partition " + cut->text();
    emit(e);
    return dropped(d);
  }
  if (d.dropped) {
    ++c.dropped;
    e.kind = CommEvent::Kind::kDropped;
    if (d.bad_state) e.reason = "burst";
    emit(e);
    return d;
  }
  msg::CommMessage m;
  m.team(participant_.config().team);
  m.sender(robot_);
  m.receiver(receiver);
  m.kind(message);
  m.number(number);
  m.send_time(now);
  m.deliver_time(now + d.delay);
  m.send_tick(tick);
  m.episode(episode_);
  if (writer_->write(m) != WriteStatus::kOk) {
    e.kind = CommEvent::Kind::kDropped;
    e.reason = "the DDS write failed";
    ++c.dropped;
    emit(e);
    return dropped(d);
  }
  e.kind = CommEvent::Kind::kSent;
  emit(e);
  return d;
}

void CommActions::set_listening(const std::string& message, const std::string& sender, bool on) {
  if (on)
    listening_.insert({message, sender});
  else
    listening_.erase({message, sender});
}

bool CommActions::listening(const std::string& message, const std::string& sender) const {
  return listening_.count({message, sender}) > 0;
}

void CommActions::receive_pending(double now) {
  for (const auto& [from, m] : readers_->poll()) {
    if (m.receiver() != robot_) continue;  // another robot's mail
    CommEvent e;
    e.message = m.kind();
    e.sender = from;
    e.receiver = m.receiver();
    e.number = m.number();
    e.episode = m.episode();
    e.send_time = m.send_time();
    e.deliver_time = m.deliver_time();
    e.at = now;
    std::string problem;
    if (m.team() != participant_.config().team)
      problem = "team '" + m.team() + "' is not this team";
    else if (m.sender() != from)
      problem = "it names '" + m.sender() + "' as its sender";
    else if (!messages_.count(m.kind()))
      problem = "unknown message kind '" + m.kind() + "'";
    else if (!std::isfinite(m.send_time()) || !std::isfinite(m.deliver_time()) || m.send_time() < 0)
      problem = "times out of range";
    else if (m.deliver_time() < m.send_time())
      problem = "delivery before sending";
    if (!problem.empty()) {
      ++rejected_;
      ++counter(from, robot_, messages_.count(m.kind()) ? m.kind() : "?").rejected;
      e.kind = CommEvent::Kind::kRejected;
      e.reason = problem;
      emit(e);
      continue;
    }
    pending_.insert({m.deliver_time(), order_++, m.send_tick(), e});
  }
}

std::vector<Delivery> CommActions::advance(double now, std::uint64_t tick) {
  receive_pending(now);
  std::vector<Delivery> out;
  for (auto it = pending_.begin(); it != pending_.end();) {
    const bool stale = it->event.episode < episode_;
    if (!stale &&
        (it->deliver_time > now || it->send_tick >= tick || it->event.episode > episode_)) {
      ++it;
      continue;
    }
    CommEvent e = it->event;
    it = pending_.erase(it);
    e.at = now;
    LinkCounters& c = counter(e.sender, e.receiver, e.message);
    if (stale) {
      ++c.discarded;
      e.kind = CommEvent::Kind::kDiscarded;
      e.reason = "sent in episode " + std::to_string(e.episode) + ", which has ended";
    } else if (listening(e.message, e.sender)) {
      ++c.delivered;
      c.record_latency(e.deliver_time - e.send_time);
      e.kind = CommEvent::Kind::kDelivered;
      out.push_back({e.message, e.sender});
    } else {
      ++c.discarded;
      e.kind = CommEvent::Kind::kDiscarded;
      e.reason = "not running Recv_" + e.message;
    }
    emit(e);
  }
  return out;
}

std::optional<double> CommActions::next_delivery() const {
  for (const Pending& p : pending_)
    if (p.event.episode == episode_) return p.deliver_time;
  return std::nullopt;
}

bool CommActions::flush(std::chrono::milliseconds timeout) {
  return writer_->wait_for_acknowledgments(timeout);
}

int CommActions::matched_peers() const {
  return writer_->matched();
}

bool CommActions::peers_ready() const {
  // The writer counts readers, not robots: a listener's reader counts too, so this is exact only
  // together with the readers' side (each peer's own topic matched here).
  return readers_->unmatched().empty() &&
         writer_->matched() >= static_cast<int>(robots_.size()) - 1;
}

}  // namespace tasknet::comm
