// Communication actions over real Fast DDS, two participants in this process (each test a domain of
// its own from the test support).
#include "tasknet/comm/comm_actions.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <thread>
#include <tuple>

#include "support/dds_domain.hpp"
#include "tasknet/msg/tasknet.h"
#include "tasknet/msg/tasknetPubSubTypes.h"

namespace tasknet::comm {
namespace {

using namespace std::chrono_literals;

ParticipantConfig config(const std::string& name, int domain) {
  ParticipantConfig c;
  c.domain = domain;
  c.team = "t";
  c.name = name;
  return c;
}

struct Recorder : CommObserver {
  std::vector<CommEvent> events;
  void on_comm_event(const CommEvent& e) override { events.push_back(e); }
  std::size_t count(CommEvent::Kind k) const {
    return static_cast<std::size_t>(std::count_if(events.begin(), events.end(),
                                                  [k](const CommEvent& e) { return e.kind == k; }));
  }
};

template <class Predicate>
bool eventually(Predicate p, std::chrono::milliseconds timeout = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (p()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return p();
}

// R1 and R2 on a domain of their own, every message delayed by 0.5 s; `seen` records R2's events.
struct Pair {
  explicit Pair(FaultInjector faults = fixed_delay(0))
      : p1(dds.create_participant(config("R1", domain.id()))),
        p2(dds.create_participant(config("R2", domain.id()))),
        injector(std::move(faults)),
        r1(*p1, "R1", {"R1", "R2"}, {"Hello"}, injector),
        r2(*p2, "R2", {"R1", "R2"}, {"Hello"}, injector) {
    r2.add_observer(&seen);
  }
  static FaultInjector fixed_delay(double loss = 0) {
    FaultInjector injector(3);
    LinkFaults fixed;
    fixed.law = DelayLaw::kFixed;
    fixed.delay = 0.5;
    fixed.loss = loss;
    injector.set_default(fixed);
    return injector;
  }
  std::tuple<CommActions&, CommActions&, Recorder&> parts() { return {r1, r2, seen}; }
  testing::DdsDomains domain;
  DdsRuntime dds;
  std::unique_ptr<Participant> p1, p2;
  FaultInjector injector;
  CommActions r1, r2;
  Recorder seen;
};

TEST(CommActions, DeliversAtTheDeliveryTimeOnlyWhileListening) {
  Pair pair;
  auto [r1, r2, seen] = pair.parts();
  ASSERT_TRUE(eventually([&] { return r1.matched_peers() >= 1; }));  // R2's reader of R1's topic
  r2.set_listening("Hello", "R1", true);
  r1.send("Hello", "R2", 1.0);
  ASSERT_TRUE(r1.flush(5s));
  ASSERT_TRUE(eventually([&] {
    r2.advance(1.4);
    return r2.next_delivery().has_value();
  }));
  EXPECT_EQ(*r2.next_delivery(), 1.5);
  EXPECT_TRUE(r2.advance(1.49).empty());
  const auto delivered = r2.advance(1.5);
  ASSERT_EQ(delivered.size(), 1u);
  EXPECT_EQ(delivered[0].message, "Hello");
  EXPECT_EQ(delivered[0].sender, "R1");
  // Not listening: the message is discarded and counted.
  r2.set_listening("Hello", "R1", false);
  r1.send("Hello", "R2", 2.0);
  ASSERT_TRUE(r1.flush(5s));
  ASSERT_TRUE(eventually([&] {
    r2.advance(3.0);
    return seen.count(CommEvent::Kind::kDiscarded) == 1;
  }));
  const LinkCounters& c = r2.counters().at("R1->R2/Hello");
  EXPECT_EQ(c.delivered, 1u);
  EXPECT_EQ(c.discarded, 1u);
  EXPECT_EQ(r1.counters().at("R1->R2/Hello").sent, 2u);
  // R1 does not read its own topic.
  EXPECT_TRUE(r1.advance(10.0).empty());
  EXPECT_EQ(r1.rejected(), 0u);
}

// A message still on its way when its episode ends is never delivered in the next one: the
// receiver discards it, saying why, even while listening; one of the episode it runs is
// delivered. The sender's episode travels with the message.
TEST(CommActions, AMessageOfAnEndedEpisodeIsDiscarded) {
  Pair pair;
  auto [r1, r2, seen] = pair.parts();
  ASSERT_TRUE(eventually([&] { return r1.matched_peers() >= 1; }));
  r2.set_listening("Hello", "R1", true);
  r1.set_episode(4);
  r2.set_episode(4);
  r1.send("Hello", "R2", 1.0);
  ASSERT_TRUE(r1.flush(5s));
  ASSERT_TRUE(eventually([&] {
    r2.advance(1.2);
    return r2.next_delivery().has_value();
  }));
  // Episode 5 starts at time 0 for both; at 1.5 the message of episode 4 would be due.
  r1.set_episode(5);
  r2.set_episode(5);
  EXPECT_FALSE(r2.next_delivery().has_value());
  EXPECT_TRUE(r2.advance(1.5).empty());
  ASSERT_EQ(seen.count(CommEvent::Kind::kDiscarded), 1u);
  EXPECT_EQ(seen.events.back().reason, "sent in episode 4, which has ended");
  EXPECT_EQ(seen.events.back().episode, 4u);
  r1.send("Hello", "R2", 2.0);
  ASSERT_TRUE(r1.flush(5s));
  ASSERT_TRUE(eventually([&] {
    r2.advance(2.2);
    return r2.next_delivery().has_value();
  }));
  EXPECT_EQ(r2.advance(2.5).size(), 1u);
  EXPECT_EQ(r2.counters().at("R1->R2/Hello").discarded, 1u);
  EXPECT_EQ(r2.counters().at("R1->R2/Hello").delivered, 1u);
}

// A rendezvous (the thesis's §4.3.1): a try that finds the receiver not listening passes and the
// next comes a delay later; a heard one is delivered on the next update, when the sender learns
// it too.
TEST(CommActions, ARendezvousEndsTheSendWhenTheReceiverHasTheMessage) {
  Pair pair;
  auto [r1, r2, seen] = pair.parts();
  ASSERT_TRUE(eventually([&] { return r1.matched_peers() >= 1 && r2.matched_peers() >= 1; }));
  r1.set_rendezvous("Hello", true);
  r1.send("Hello", "R2", 1.0, 1);
  ASSERT_TRUE(r1.flush(5s));
  ASSERT_TRUE(eventually([&] {
    r2.advance(1.4, 2);
    return r2.next_delivery().has_value();
  }));
  EXPECT_TRUE(r2.advance(1.5, 3).empty());  // not listening: try 1 passes, try 2 at 2.0
  ASSERT_EQ(seen.count(CommEvent::Kind::kPassed), 1u);
  EXPECT_EQ(seen.events.back().reason, "try 1 passed: not running Recv_Hello; the sender keeps it");
  EXPECT_EQ(r2.next_delivery(), 2.0);
  EXPECT_EQ(r2.counters().at("R1->R2/Hello").discarded, 0u);  // not lost: still the sender's
  r2.set_listening("Hello", "R1", true);
  EXPECT_TRUE(r2.advance(2.0, 4).empty());  // heard: delivered on the next update
  EXPECT_TRUE(r2.unflushed());
  ASSERT_TRUE(r2.flush(5s));
  EXPECT_TRUE(r1.take_outcomes().empty());
  const auto delivered = r2.advance(2.0, 5);
  ASSERT_EQ(delivered.size(), 1u);
  EXPECT_EQ(delivered[0].sender, "R1");
  std::vector<SendOutcome> ended;
  ASSERT_TRUE(eventually([&] {
    r1.advance(2.0, 5);
    ended = r1.take_outcomes();
    return !ended.empty();
  }));
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_EQ(ended[0].message, "Hello");
  EXPECT_EQ(ended[0].receiver, "R2");
  EXPECT_TRUE(ended[0].delivered);
  EXPECT_EQ(r2.counters().at("R1->R2/Hello").delivered, 1u);
}

// Lost at its first try: the sender's Send ends at the try's time, without a word on the wire.
// A model that cannot lose the message (`may_lose` false) ignores the injector's loss.
TEST(CommActions, ARendezvousIsLostOnlyWhenItsModelCanLoseIt) {
  Pair pair(Pair::fixed_delay(1.0));
  auto [r1, r2, seen] = pair.parts();
  ASSERT_TRUE(eventually([&] { return r1.matched_peers() >= 1 && r2.matched_peers() >= 1; }));
  r1.set_rendezvous("Hello", true);
  r2.set_listening("Hello", "R1", true);
  EXPECT_TRUE(r1.send("Hello", "R2", 1.0, 1).dropped);
  EXPECT_EQ(r1.next_delivery(), 1.5);
  r1.advance(1.4, 2);
  EXPECT_TRUE(r1.take_outcomes().empty());
  r1.advance(1.5, 3);
  const auto lost = r1.take_outcomes();
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_FALSE(lost[0].delivered);
  EXPECT_EQ(r1.counters().at("R1->R2/Hello").dropped, 1u);
  r1.set_rendezvous("Hello", false);
  r1.send("Hello", "R2", 2.0, 4);
  ASSERT_TRUE(r1.flush(5s));
  ASSERT_TRUE(eventually([&] {
    r2.advance(2.5, 5);
    return r2.unflushed();  // heard
  }));
  ASSERT_TRUE(r2.flush(5s));
  EXPECT_EQ(r2.advance(2.5, 6).size(), 1u);
  ASSERT_TRUE(eventually([&] {
    r1.advance(2.5, 6);
    const auto ended = r1.take_outcomes();
    return ended.size() == 1 && ended[0].delivered;
  }));
}

TEST(CommActions, MalformedMessagesAreRejectedAndCounted) {
  DdsRuntime dds;
  const testing::DdsDomains domain;
  auto p1 = dds.create_participant(config("R1", domain.id()));
  auto p2 = dds.create_participant(config("R2", domain.id()));
  FaultInjector injector(1);
  CommActions r2(*p2, "R2", {"R1", "R2"}, {"Hello"}, injector);
  r2.set_listening("Hello", "R1", true);
  Recorder seen;
  r2.add_observer(&seen);
  // A broken or hostile R1 writing on its own topic ("comm/R1").
  Writer<msg::CommMessage, msg::CommMessagePubSubType> raw(*p1, sender_topic("comm", "R1"),
                                                           TopicKind::kCommand);
  ASSERT_TRUE(eventually([&] { return raw.matched() >= 1; }));
  auto message = [](const std::string& team, const std::string& sender, const std::string& receiver,
                    const std::string& kind, double send, double deliver) {
    msg::CommMessage m;
    m.team(team);
    m.sender(sender);
    m.receiver(receiver);
    m.kind(kind);
    m.send_time(send);
    m.deliver_time(deliver);
    return m;
  };
  raw.write(message("other", "R1", "R2", "Hello", 0, 0));
  raw.write(message("t", "R9", "R2", "Hello", 0, 0));
  raw.write(message("t", "R1", "R2", "Bogus", 0, 0));
  raw.write(message("t", "R1", "R2", "Hello", 2, 1));
  raw.write(message("t", "R1", "R2", "Hello", std::nan(""), 1));
  raw.write(message("t", "R2", "R2", "Hello", 0, 0));
  raw.write(message("t", "R1", "R3", "Hello", 0, 0));     // not for R2: ignored, not rejected
  raw.write(message("t", "R1", "R2", "Hello", 0, 0.25));  // well-formed
  ASSERT_TRUE(raw.wait_for_acknowledgments(5s));
  ASSERT_TRUE(eventually([&] {
    r2.advance(1.0);
    return seen.events.size() >= 7;
  }));
  EXPECT_EQ(r2.rejected(), 6u);
  std::vector<std::string> reasons;
  for (const CommEvent& e : seen.events)
    if (e.kind == CommEvent::Kind::kRejected) reasons.push_back(e.reason);
  EXPECT_EQ(reasons, (std::vector<std::string>{
                         "team 'other' is not this team", "it names 'R9' as its sender",
                         "unknown message kind 'Bogus'", "delivery before sending",
                         "times out of range", "it names 'R2' as its sender"}));
  EXPECT_EQ(seen.count(CommEvent::Kind::kDelivered), 1u);
}

}  // namespace
}  // namespace tasknet::comm
