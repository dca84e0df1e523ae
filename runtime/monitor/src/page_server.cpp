#include "page_server.hpp"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "tasknet/core/diagnostic.hpp"

namespace tasknet::runtime::monitor {

std::string port_problem(const std::string& bind, int port) {
  if (port < 0 || port > 65535) return "a port is 0..65535";
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, bind.c_str(), &address.sin_addr) != 1)
    return "'" + bind + "' is not an IPv4 address of this machine";
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return std::strerror(errno);
  const int yes = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);  // as the server will
  const int bound = ::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address);
  const int error = errno;
  ::close(fd);
  return bound == 0 ? std::string() : std::strerror(error);
}

namespace {

long step_of(const httplib::Request& request) {
  if (!request.has_param("step")) return -1;
  try {
    return std::stol(request.get_param_value("step"));
  } catch (const std::exception&) {
    return -1;
  }
}

}  // namespace

PageServer::PageServer(std::function<std::string(long)> page,
                       std::function<std::string(long)> state, std::string svg)
    : server_(std::make_unique<httplib::Server>()),
      page_(std::move(page)),
      state_(std::move(state)),
      svg_(std::move(svg)) {
  // Not httplib's SO_REUSEPORT, which would let a second monitor share the port unnoticed;
  // SO_REUSEADDR lets a monitor take a port whose last connections are still in TIME_WAIT.
  server_->set_socket_options([this](int sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    listening_ = sock;
  });
  // Workers for the page, its state and the live streams: /events may hold at most kMaxStreams
  // of them, so that the others always answer.
  server_->new_task_queue = [] { return new httplib::ThreadPool(kWorkers); };
  server_->set_read_timeout(kReadTimeoutSeconds, 0);
  server_->set_keep_alive_timeout(kReadTimeoutSeconds);
  server_->Get("/", [this](const httplib::Request& req, httplib::Response& res) {
    res.set_content(page_(step_of(req)), "text/html; charset=utf-8");
  });
  server_->Get("/state", [this](const httplib::Request& req, httplib::Response& res) {
    res.set_content(state_(step_of(req)), "application/json");
  });
  server_->Get("/net.svg", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(svg_, "image/svg+xml");
  });
  server_->Get("/events", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-cache");
    // Each stream holds a worker while it is open: beyond kMaxStreams a page polls /state
    // instead (the page does so on its own), and everything else keeps answering.
    if (streams_.fetch_add(1) >= kMaxStreams) {
      --streams_;
      res.status = 503;
      res.set_header("Retry-After", "5");
      res.set_content("too many live pages: at most " + std::to_string(kMaxStreams) +
                          " /events streams at once; /state answers every request\n",
                      "text/plain");
      return;
    }
    auto sent = std::make_shared<std::uint64_t>(0);
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, sent](std::size_t, httplib::DataSink& sink) {
          std::unique_lock<std::mutex> lock(mutex_);
          changed_.wait_for(lock, std::chrono::seconds(2),
                            [&] { return stopping_ || version_ != *sent; });
          if (stopping_) return false;
          std::string text = ": still here\n\n";  // keeps proxies and browsers from timing out
          if (version_ != *sent) {
            *sent = version_;
            text = "data: " + latest_ + "\n\n";
          }
          lock.unlock();
          return sink.write(text.data(), text.size());
        },
        [this](bool) { --streams_; });
  });
}

PageServer::~PageServer() {
  stop();
}

int PageServer::start(const std::string& bind, int port) {
  if (const std::string why = port_problem(bind, port); !why.empty())
    throw tasknet::InputError({"--port", 0},
                              "cannot listen on " + bind + ":" + std::to_string(port) + ": " + why);
  int chosen = port;
  if (port == 0) {
    chosen = server_->bind_to_any_port(bind);
    if (chosen < 0) throw tasknet::InputError({"--port", 0}, "no free port on " + bind);
  } else if (!server_->bind_to_port(bind, port)) {
    throw tasknet::InputError({"--port", 0},
                              "cannot listen on " + bind + ":" + std::to_string(port));
  }
  // A burst of connections waits in the kernel's queue instead of being refused: the library
  // (Debian's, compiled) listens with a backlog of 5, and listen() again enlarges it.
  if (listening_ >= 0) ::listen(listening_, kBacklog);
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  return chosen;
}

void PageServer::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) {
    server_->stop();
    thread_.join();
  }
}

void PageServer::publish(std::string state_json) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    latest_ = std::move(state_json);
    ++version_;
  }
  changed_.notify_all();
}

}  // namespace tasknet::runtime::monitor
