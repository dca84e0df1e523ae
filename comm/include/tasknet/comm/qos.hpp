#pragma once
// The QoS of every topic of a team (docs/comm.md):
//   kCommand   reliable, keep-all, volatile       CommMessage, ActionCommand, EpisodeControl,
//   RobotStatus kState     reliable, keep-last 1, transient-local (a late joiner gets the latest)
//   WorldPredicates kClock     reliable, keep-last 4, volatile     Clock kHeartbeat best-effort,
//   keep-last 1, volatile  Heartbeat (a lost one is replaced by the next) kLatest    reliable,
//   keep-last 1, volatile     control experiments (a burst overwrites) kPing      reliable,
//   keep-all, volatile        diagnostics

namespace tasknet::comm {

//   kFeed      best-effort, keep-last 256, volatile  TraceLines (watchers: a writer never waits)

enum class TopicKind { kCommand, kState, kClock, kHeartbeat, kLatest, kPing, kFeed };

}  // namespace tasknet::comm
