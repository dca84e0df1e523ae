#pragma once
// The monitor's HTTP side (cpp-httplib): GET only — the page, its state as JSON, the net's SVG and,
// live, a stream of states (Server-Sent Events). Nothing it serves can change the team.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace httplib {
class Server;
}

namespace tasknet::runtime::monitor {

// Why `bind`:`port` cannot be listened on ("address already in use", ...), or empty.
std::string port_problem(const std::string& bind, int port);

class PageServer {
 public:
  // `page(step)` and `state(step)`: step −1 is "now" (live) or the first step (replay).
  PageServer(std::function<std::string(long)> page, std::function<std::string(long)> state,
             std::string svg);
  ~PageServer();
  PageServer(const PageServer&) = delete;
  PageServer& operator=(const PageServer&) = delete;

  // Binds and serves from a thread of its own; throws tasknet::InputError (naming --port) when
  // it cannot listen. Returns the port (the one chosen for port 0).
  int start(const std::string& bind, int port);
  void stop();

  // Live: a new state for every /events stream (streams send at most what was published).
  void publish(std::string state_json);
  // Pages that are open now (their /events streams).
  int streams() const { return streams_.load(); }
  // Streams served at once; the others get 503 (of the kWorkers workers, the rest stay free).
  static constexpr int kMaxStreams = 8;
  // A connection that sends half a request holds a worker until its read times out: many workers
  // and a short timeout keep the page answering while clients stall.
  static constexpr int kWorkers = 64;
  static constexpr int kReadTimeoutSeconds = 1;
  static constexpr int kBacklog = 128;

 private:
  std::unique_ptr<httplib::Server> server_;
  std::function<std::string(long)> page_, state_;
  std::string svg_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::string latest_;
  std::uint64_t version_ = 0;
  bool stopping_ = false;
  std::atomic<int> streams_{0};
  int listening_ = -1;  // the listening socket, once bound
};

}  // namespace tasknet::runtime::monitor
