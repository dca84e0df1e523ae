#include "tasknet/comm/trace_feed.hpp"

#include <chrono>

#include "tasknet/msg/tasknet.h"
#include "tasknet/msg/tasknetPubSubTypes.h"

namespace tasknet::comm {

struct TraceFeed::Writers {
  Writers(Participant& p, const std::string& process)
      : lines(p, trace_topic(process), TopicKind::kFeed),
        start(p, start_topic(process), TopicKind::kState) {}
  Writer<msg::TraceLine, msg::TraceLinePubSubType> lines;
  Writer<msg::TraceLine, msg::TraceLinePubSubType> start;
};

TraceFeed::TraceFeed(Participant& participant, std::string process)
    : process_(std::move(process)), team_(participant.config().team) {
  try {
    writers_ = std::make_unique<Writers>(participant, process_);
  } catch (const DdsError& e) {
    problem_ = e.what();
  }
}

TraceFeed::~TraceFeed() = default;

void TraceFeed::publish(std::uint64_t line, const std::string& text, bool start_line) {
  if (!writers_) return;
  msg::TraceLine sample;
  sample.team(team_);
  sample.process(process_);
  sample.line(line);
  sample.wall_ns(static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                std::chrono::system_clock::now().time_since_epoch())
                                                .count()));
  sample.text(text);
  // A watcher is optional: a failed write is its loss, not the team's.
  (void)writers_->lines.write(sample);
  if (start_line) (void)writers_->start.write(sample);
}

}  // namespace tasknet::comm
