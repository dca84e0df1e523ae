#include "tasknet/comm/trace_feed.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include "tasknet/core/diagnostic.hpp"
#include "tasknet/msg/tasknet.h"
#include "tasknet/msg/tasknetPubSubTypes.h"

namespace tasknet::comm {

namespace {
// A batch stays well inside one UDP datagram's worth of fragments.
constexpr std::size_t kBatchBytes = 32 * 1024;
}  // namespace

struct TraceFeed::Writers {
  Writers(Participant& p, const std::string& process)
      : lines(p, trace_topic(process), TopicKind::kFeed),
        start(p, start_topic(process), TopicKind::kState) {}
  Writer<msg::TraceLines, msg::TraceLinesPubSubType> lines;
  Writer<msg::TraceLines, msg::TraceLinesPubSubType> start;
};

TraceFeed::TraceFeed(Participant& participant, std::string process,
                     std::chrono::milliseconds period)
    : process_(std::move(process)), team_(participant.config().team), period_(period) {
  try {
    writers_ = std::make_unique<Writers>(participant, process_);
  } catch (const DdsError& e) {
    problem_ = e.what();
    return;
  }
  thread_ = std::thread([this] { run(); });
}

TraceFeed::~TraceFeed() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void TraceFeed::publish(std::uint64_t line, const std::string& text, bool start_line) {
  if (!writers_) return;
  const auto wall_ns =
      static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count());
  if (start_line) {
    std::vector<Entry> start = {{line, wall_ns, text}};
    send(start, true);
  }
  bool full = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.push_back({line, wall_ns, text});
    pending_bytes_ += text.size();
    full = pending_bytes_ >= kBatchBytes;
  }
  if (full) wake_.notify_all();
}

void TraceFeed::run() {
  std::vector<Entry> batch;
  for (;;) {
    bool stopping = false;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_for(lock, period_, [this] { return stop_ || pending_bytes_ >= kBatchBytes; });
      batch.swap(pending_);
      pending_bytes_ = 0;
      stopping = stop_;
    }
    if (!batch.empty()) send(batch, false);
    batch.clear();
    if (stopping) return;
  }
}

void TraceFeed::send(std::vector<Entry>& entries, bool start) {
  msg::TraceLines sample;
  sample.team(team_);
  sample.process(process_);
  sample.entries().reserve(entries.size());
  for (Entry& e : entries) {
    msg::TraceEntry entry;
    entry.line(e.line);
    entry.wall_ns(e.wall_ns);
    entry.text(std::move(e.text));
    sample.entries().push_back(std::move(entry));
  }
  // A watcher is optional: a failed write is its loss, not the team's.
  (void)(start ? writers_->start.write(sample) : writers_->lines.write(sample));
}

TraceOutput::TraceOutput(const std::string& path) : path_(path) {
  if (path.empty()) return;
  file_ = std::fopen(path.c_str(), "w");
  if (!file_)
    throw tasknet::InputError({path, 0},
                              std::string("cannot create the trace: ") + std::strerror(errno));
}

TraceOutput::~TraceOutput() {
  if (file_) std::fclose(file_);
}

void TraceOutput::write(std::string text, bool start_line) {
  ++lines_;
  if (file_) {
    text += '\n';
    if (std::fwrite(text.data(), 1, text.size(), file_) != text.size() || std::fflush(file_) != 0)
      throw std::runtime_error("cannot write the trace " + path_ + ": " + std::strerror(errno));
    text.pop_back();
  }
  if (feed_) feed_->publish(lines_, text, start_line);
}

}  // namespace tasknet::comm
