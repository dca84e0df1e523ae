#pragma once
// A process's trace lines on DDS, for watchers such as `tasknet monitor`: the lines go to
// "trace/<process>" in batches (best effort, keep-last: the process never waits for a watcher, a
// slow one loses the oldest batches), sent by a thread of the feed's own every 50 ms, so that the
// process only appends a line to a buffer; the `start` line also goes, at once, to
// "start/<process>" (transient-local), so that a watcher that joins late learns the scenario and
// its overrides. Both are the process's own topics, as its heartbeat is: under DDS Security no
// participant can write another's lines.
//
//   TraceFeed feed(participant, "R1");
//   feed.publish(1, R"({"t":0,"ev":"start",...})", true);  // from the trace writer, line by line

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tasknet/comm/dds.hpp"

namespace tasknet::comm {

class TraceFeed {
 public:
  // A feed that cannot be set up (DDS Security permissions without the feed's topics) is
  // inactive, and `problem()` says why: watchers are optional, the process goes on.
  TraceFeed(Participant& participant, std::string process,
            std::chrono::milliseconds period = std::chrono::milliseconds(50));
  ~TraceFeed();  // sends what is still buffered
  TraceFeed(const TraceFeed&) = delete;
  TraceFeed& operator=(const TraceFeed&) = delete;

  // `line` is the line's number in the trace (1 is the start line); `text` has no newline.
  // Never blocks on DDS; a failed write is not the process's failure (watchers are optional).
  void publish(std::uint64_t line, const std::string& text, bool start_line);
  bool active() const { return writers_ != nullptr; }
  const std::string& problem() const { return problem_; }

 private:
  struct Entry {
    std::uint64_t line, wall_ns;
    std::string text;
  };
  struct Writers;
  void run();
  void send(std::vector<Entry>& entries, bool start);

  std::unique_ptr<Writers> writers_;
  std::string process_;
  std::string team_;
  std::string problem_;
  std::chrono::milliseconds period_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<Entry> pending_;
  std::size_t pending_bytes_ = 0;
  bool stop_ = false;
  std::thread thread_;
};

// Where a process's trace lines go (docs/trace-format.md): its trace file, written and flushed
// line by line so that a killed process loses at most the line it was writing, and its feed.
// Lines are numbered from 1 (the start line), as the feed numbers them.
//
//   TraceOutput out("R1.jsonl");  // "" writes no file
//   out.set_feed(&feed);
//   out.write(R"({"t":0,"ev":"start",...})", true);
class TraceOutput {
 public:
  // Throws tasknet::InputError naming the file when it cannot be created.
  explicit TraceOutput(const std::string& path);
  ~TraceOutput();
  TraceOutput(const TraceOutput&) = delete;
  TraceOutput& operator=(const TraceOutput&) = delete;

  void set_feed(TraceFeed* feed) { feed_ = feed; }
  // `text` without its newline. Throws std::runtime_error when the file cannot be written: a full
  // disk must stop the run, not cut the trace short unnoticed.
  void write(std::string text, bool start_line);

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  TraceFeed* feed_ = nullptr;
  std::uint64_t lines_ = 0;
};

// The topic names a watcher subscribes to.
inline std::string trace_topic(const std::string& process) {
  return "trace/" + process;
}
inline std::string start_topic(const std::string& process) {
  return "start/" + process;
}

}  // namespace tasknet::comm
