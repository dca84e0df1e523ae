#pragma once
// Traces (docs/trace-format.md): one JSON Lines file per process, one event per line, flushed per
// line so that a killed process loses at most the line it was writing. The writer is an observer
// of the executor and of the comm library; the checker reads a trace back and replays it against
// the scenario's expanded net.

#include <cstdio>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tasknet/comm/comm_actions.hpp"
#include "tasknet/comm/trace_feed.hpp"
#include "tasknet/executor/executor.hpp"

namespace tasknet::runtime {

inline constexpr const char* kTraceFormat = "tasknet-trace/1";

class TraceWriter : public ExecutorObserver, public comm::CommObserver {
 public:
  // Throws InputError when the file cannot be created. `process` is the robot tag or "world".
  // An empty `path` writes no file: the lines go to the feed only (set_feed).
  TraceWriter(const std::string& path, std::string process, const PlanProgram* program);
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  // The context stamped on every line.
  void set_episode(std::uint32_t episode) { episode_ = episode; }
  void set_tick(std::uint64_t tick) { tick_ = tick; }

  // A free-form event; `fields` is merged into the line.
  void write(double time, const std::string& event,
             nlohmann::json fields = nlohmann::json::object());

  void on_predicates(double time, const std::vector<PredicateChange>& changes) override;
  void on_fired(double time, TransitionIndex t) override;
  void on_settled(double time, const Effects& effects) override;
  void on_actions(double time, const std::vector<std::string>& active,
                  const std::vector<std::string>& commanded) override;
  void on_comm_event(const comm::CommEvent& event) override;

  // Set by the process before on_settled so that the marking line shows the plan state.
  void set_marking_source(const Executor* executor) { executor_ = executor; }

  // Every line also goes to the feed (watchers such as tasknet monitor); it must outlive this.
  void set_feed(comm::TraceFeed* feed) { out_.set_feed(feed); }

 private:
  comm::TraceOutput out_;
  std::string process_;
  const PlanProgram* program_ = nullptr;
  const Executor* executor_ = nullptr;
  std::uint32_t episode_ = 0;
  std::uint64_t tick_ = 0;
};

struct TraceCheckResult {
  std::size_t lines = 0;  // complete lines checked
  std::size_t events = 0;
  std::size_t fired = 0;
  std::size_t episodes = 0;
  bool truncated = false;  // the last line is incomplete (the process was killed)
  bool stopped = false;    // the last complete line is the process's 'stop'

  std::vector<std::string> errors;  // "file:line: error: ..." — empty when the trace is valid
};

// Checks every line against the schema and replays the robot's firings on the scenario's
// expanded net: each fired transition must be the robot's and enabled, and each marking line
// must equal the replayed plan state.
TraceCheckResult check_trace(const std::string& path, const analysis::Scenario& scenario,
                             const analysis::ExpandedNet& expanded);

// A robot trace's line as the check replays it: the line and the robot's plan places that hold
// tokens in the replayed marking after it (what a `marking` line must show).
struct ReplayedLine {
  int number = 0;  // line number in the file
  const nlohmann::json& line;
  std::vector<std::string> marked;
};
using ReplayObserver = std::function<void(const ReplayedLine&)>;

// check_trace, telling `observer` every line of a robot's trace after replaying it (lines of
// the world's trace, and lines before the plan could be built, are checked but not told).
TraceCheckResult replay_trace(const std::string& path, const analysis::Scenario& scenario,
                              const analysis::ExpandedNet& expanded,
                              const ReplayObserver& observer);

}  // namespace tasknet::runtime
