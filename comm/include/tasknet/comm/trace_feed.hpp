#pragma once
// A process's trace lines on DDS, for watchers such as `tasknet monitor`: every line goes to
// "trace/<process>" (best effort, keep-last: the process never waits for a watcher, a slow one
// loses the oldest lines); the `start` line also goes to "start/<process>" (transient-local), so
// that a watcher that joins late learns the scenario and its overrides. Both are the process's own
// topics, as its heartbeat is: under DDS Security no participant can write another's lines.
//
//   TraceFeed feed(participant, "R1");
//   feed.publish(1, R"({"t":0,"ev":"start",...})");  // from the trace writer, line by line

#include <cstdint>
#include <memory>
#include <string>

#include "tasknet/comm/dds.hpp"

namespace tasknet::msg {
class TraceLine;
class TraceLinePubSubType;
}  // namespace tasknet::msg

namespace tasknet::comm {

class TraceFeed {
 public:
  // A feed that cannot be set up (DDS Security permissions without the feed's topics) is
  // inactive, and `problem()` says why: watchers are optional, the process goes on.
  TraceFeed(Participant& participant, std::string process);
  ~TraceFeed();
  TraceFeed(const TraceFeed&) = delete;
  TraceFeed& operator=(const TraceFeed&) = delete;

  // `line` is the line's number in the trace (1 is the start line); `text` has no newline.
  // Never blocks; a failed write is not the process's failure (watchers are optional).
  void publish(std::uint64_t line, const std::string& text, bool start_line);
  bool active() const { return writers_ != nullptr; }
  const std::string& problem() const { return problem_; }

 private:
  struct Writers;
  std::unique_ptr<Writers> writers_;
  std::string process_;
  std::string team_;
  std::string problem_;
};

// The topic names a watcher subscribes to.
inline std::string trace_topic(const std::string& process) {
  return "trace/" + process;
}
inline std::string start_topic(const std::string& process) {
  return "start/" + process;
}

}  // namespace tasknet::comm
