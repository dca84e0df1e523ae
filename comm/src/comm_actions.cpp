#include "tasknet/comm/comm_actions.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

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
    case CommEvent::Kind::kPassed:
      return "passed";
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

// The wire form of `e` from `sender` to `receiver`, delivered (or answered) at `deliver_time`,
// written on world update `tick`.
msg::CommMessage wire(const std::string& team, const std::string& sender,
                      const std::string& receiver, const CommEvent& e, double deliver_time,
                      std::uint64_t tick) {
  msg::CommMessage m;
  m.team(team);
  m.sender(sender);
  m.receiver(receiver);
  m.kind(e.message);
  m.number(e.number);
  m.send_time(e.send_time);
  m.deliver_time(deliver_time);
  m.send_tick(tick);
  m.episode(e.episode);
  return m;
}

// The injector's key for try `attempt` of message `number`: the message's own for the first try,
// so that a rendezvous message's first try is the decision a hand_over message would get.
std::uint64_t try_key(std::uint64_t number, std::uint64_t attempt) {
  return attempt == 0 ? number : number ^ (attempt * 0x9E3779B97F4A7C15ull);
}

}  // namespace

void CommActions::set_episode(std::uint64_t episode) {
  if (episode != episode_) {
    sent_in_episode_.clear();
    waiting_.clear();
    outcomes_.clear();
  }
  episode_ = episode;
}

void CommActions::set_rendezvous(const std::string& message, bool may_lose) {
  rendezvous_[message] = may_lose;
}

std::vector<SendOutcome> CommActions::take_outcomes() {
  return std::exchange(outcomes_, {});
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
  if (const auto r = rendezvous_.find(message); r != rendezvous_.end())
    return send_rendezvous(e, d, r->second, tick);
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
  const msg::CommMessage m =
      wire(participant_.config().team, robot_, receiver, e, e.deliver_time, tick);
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

FaultDecision CommActions::send_rendezvous(CommEvent& e, const FaultDecision& first, bool may_lose,
                                           std::uint64_t tick) {
  Pending p{e.deliver_time, order_++, tick, e};
  p.phase = 1;
  p.may_lose = may_lose;
  e.kind = CommEvent::Kind::kSent;
  if (first.dropped && may_lose) {
    // Lost at its first try: the sender's own event, at the try's time.
    p.lost = true;
    waiting_.push_back(p);
    emit(e);
    return first;
  }
  msg::CommMessage m =
      wire(participant_.config().team, robot_, e.receiver, e, e.deliver_time, tick);
  m.phase(1);
  m.may_lose(may_lose);
  m.attempt(0);
  if (writer_->write(m) != WriteStatus::kOk) {
    p.lost = true;
    p.deliver_time = e.send_time;
    p.event.reason = "the DDS write failed";
    waiting_.push_back(p);
    emit(e);
    return dropped(first);
  }
  unflushed_ = true;
  waiting_.push_back(p);
  emit(e);
  FaultDecision written = first;
  written.dropped = false;  // a model that cannot lose it: the injector's loss does not apply
  return written;
}

void CommActions::reply(const CommEvent& e, std::uint8_t phase, std::uint64_t attempt, double at,
                        std::uint64_t tick) {
  msg::CommMessage m =
      wire(participant_.config().team, robot_, e.sender, e, std::max(at, e.send_time), tick);
  m.phase(phase);
  m.attempt(attempt);
  replied_on_ = tick;
  replied_at_ = at;
  if (writer_->write(m) != WriteStatus::kOk) {
    CommEvent failed = e;
    failed.kind = CommEvent::Kind::kRejected;
    failed.reason = "the DDS write of the reply to " + e.sender + " failed";
    emit(failed);
    return;
  }
  unflushed_ = true;
}

void CommActions::rendezvous_due(Pending p, double now, std::uint64_t tick,
                                 std::vector<Delivery>& out) {
  CommEvent e = p.event;
  e.at = now;
  e.deliver_time = p.deliver_time;  // this try's time
  LinkCounters& c = counter(e.sender, e.receiver, e.message);
  const Partition* cut = injector_.cut(e.sender, robot_, p.deliver_time, e.episode);
  if (p.lost || (cut && p.may_lose)) {
    ++c.dropped;
    e.kind = CommEvent::Kind::kDropped;
    e.reason = cut && !p.lost ? "partition " + cut->text()
                              : "lost on try " + std::to_string(p.attempt + 1);
    emit(e);
    reply(e, 3, p.attempt, now, tick);
    return;
  }
  if (p.accepted) {
    ++c.delivered;
    c.record_latency(now - e.send_time);
    e.kind = CommEvent::Kind::kDelivered;
    emit(e);
    out.push_back({e.message, e.sender});
    return;
  }
  if (!cut && listening(e.message, e.sender)) {
    // Heard: the sender learns it on the next update, and Got becomes true on that update too,
    // so that both ends of the rendezvous see the delivery at once.
    reply(e, 2, p.attempt, now, tick);
    Pending accepted = p;
    accepted.accepted = true;
    accepted.deliver_time = now;
    accepted.send_tick = tick;
    accepted.order = order_++;
    pending_.insert(accepted);
    return;
  }
  // Not heard: this try passes and the message stays with its sender, until the next try.
  e.kind = CommEvent::Kind::kPassed;
  e.reason = "try " + std::to_string(p.attempt + 1) +
             " passed: " + (cut ? "partition " + cut->text() : "not running Recv_" + e.message) +
             "; the sender keeps it";
  emit(e);
  if (!(injector_.faults(e.sender, robot_, e.message).mean_delay() > 0)) {
    p.held = true;  // no delay: the next try is when the receiver listens
    p.order = order_++;
    pending_.insert(p);
    return;
  }
  Pending next = p;
  ++next.attempt;
  const FaultDecision d = injector_.decide(
      e.sender, robot_, e.message, try_key(e.number, next.attempt), {e.episode, next.attempt});
  next.deliver_time = p.deliver_time + d.delay;
  next.lost = d.dropped && p.may_lose;
  next.order = order_++;
  pending_.insert(next);
}

void CommActions::rendezvous_reply(const Pending& p) {
  for (auto it = waiting_.begin(); it != waiting_.end(); ++it) {
    const CommEvent& w = it->event;
    if (w.receiver != p.event.sender || w.message != p.event.message ||
        w.number != p.event.number || w.episode != p.event.episode || it->lost)
      continue;
    outcomes_.push_back({w.message, w.receiver, p.phase == 2});
    waiting_.erase(it);
    return;
  }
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
    else if (m.phase() > 3)
      problem = "unknown phase " + std::to_string(m.phase());
    if (!problem.empty()) {
      ++rejected_;
      ++counter(from, robot_, messages_.count(m.kind()) ? m.kind() : "?").rejected;
      e.kind = CommEvent::Kind::kRejected;
      e.reason = problem;
      emit(e);
      continue;
    }
    Pending p{m.deliver_time(), order_++, m.send_tick(), e};
    p.phase = m.phase();
    p.may_lose = m.may_lose();
    p.attempt = m.attempt();
    pending_.insert(p);
  }
}

std::vector<Delivery> CommActions::advance(double now, std::uint64_t tick) {
  receive_pending(now);
  if (replied_on_ && *replied_on_ < tick) replied_on_.reset();
  for (auto it = waiting_.begin(); it != waiting_.end();) {
    if (!it->lost || it->deliver_time > now) {
      ++it;
      continue;
    }
    CommEvent e = it->event;
    e.at = now;
    e.kind = CommEvent::Kind::kDropped;
    if (e.reason.empty()) e.reason = "lost on try 1";
    ++counter(robot_, e.receiver, e.message).dropped;
    emit(e);
    outcomes_.push_back({e.message, e.receiver, false});
    it = waiting_.erase(it);
  }
  std::vector<Delivery> out;
  for (auto it = pending_.begin(); it != pending_.end();) {
    const bool stale = it->event.episode < episode_;
    const bool unheard =
        it->held && (!listening(it->event.message, it->event.sender) ||
                     injector_.cut(it->event.sender, robot_, now, it->event.episode));
    if (!stale && (it->deliver_time > now || it->send_tick >= tick ||
                   it->event.episode > episode_ || unheard)) {
      ++it;
      continue;
    }
    const Pending p = *it;
    CommEvent e = it->event;
    it = pending_.erase(it);
    if (p.phase >= 2) {
      if (!stale) rendezvous_reply(p);
      continue;
    }
    if (p.phase == 1 && !stale) {
      rendezvous_due(p, now, tick, out);
      continue;
    }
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
      ++c.unheard;
      e.kind = CommEvent::Kind::kDiscarded;
      e.reason = "not running Recv_" + e.message;
    }
    emit(e);
  }
  return out;
}

std::optional<double> CommActions::next_delivery() const {
  std::optional<double> next;
  // A reply written on this update: the sender reads it on the next one, which must come.
  if (replied_on_) next = replied_at_;
  for (const Pending& p : pending_) {
    if (p.event.episode != episode_ || p.held) continue;
    if (!next || p.deliver_time < *next) next = p.deliver_time;
    break;
  }
  for (const Pending& w : waiting_)
    if (w.lost && (!next || w.deliver_time < *next)) next = w.deliver_time;
  return next;
}

bool CommActions::flush(std::chrono::milliseconds timeout) {
  unflushed_ = false;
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
