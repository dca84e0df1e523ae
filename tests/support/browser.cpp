#include "support/browser.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <stdexcept>
#include <thread>
#include <vector>

namespace tasknet::testing {

using nlohmann::json;
using SteadyClock = std::chrono::steady_clock;

HeadlessBrowser::HeadlessBrowser(const std::filesystem::path& profile) {
  int in[2], out[2];  // in: test → browser (its fd 3); out: browser → test (its fd 4)
  if (::pipe(in) != 0 || ::pipe(out) != 0) throw std::runtime_error("pipe failed");
  const std::vector<std::string> args = {"/usr/bin/chromium",
                                         "--headless",
                                         "--no-sandbox",
                                         "--disable-gpu",
                                         "--disable-quic",
                                         "--no-first-run",
                                         "--disable-background-networking",
                                         "--disable-component-update",
                                         "--disable-sync",
                                         "--remote-debugging-pipe",
                                         "--user-data-dir=" + profile.string(),
                                         "about:blank"};
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    ::setpgid(0, 0);
    ::dup2(in[0], 3);
    ::dup2(out[1], 4);
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, 1);
    ::dup2(null, 2);
    for (int fd = 5; fd < 1024; ++fd) ::close(fd);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(in[0]);
  ::close(out[1]);
  to_browser_ = in[1];
  from_browser_ = out[0];
  ::signal(SIGPIPE, SIG_IGN);
  // The page target, and a session on it.
  const auto deadline = SteadyClock::now() + std::chrono::seconds(30);
  std::string target;
  while (target.empty() && SteadyClock::now() < deadline) {
    const json targets = call("Target.getTargets", json::object(), false, std::chrono::seconds(30));
    for (const json& t : targets["targetInfos"])
      if (t.value("type", "") == "page") target = t.value("targetId", "");
    if (target.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (target.empty()) throw std::runtime_error("Chromium shows no page");
  session_ = call("Target.attachToTarget", {{"targetId", target}, {"flatten", true}}, false,
                  std::chrono::seconds(10))
                 .value("sessionId", "");
}

HeadlessBrowser::~HeadlessBrowser() {
  if (to_browser_ >= 0) ::close(to_browser_);
  if (from_browser_ >= 0) ::close(from_browser_);
  if (pid_ <= 0) return;
  ::kill(-pid_, SIGTERM);
  for (int i = 0; i < 100; ++i) {
    if (::waitpid(pid_, nullptr, WNOHANG) == pid_) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(-pid_, SIGKILL);
  ::waitpid(pid_, nullptr, 0);
}

void HeadlessBrowser::open(const std::string& url, std::chrono::milliseconds timeout) {
  call("Page.navigate", {{"url", url}}, true, timeout);
  const auto deadline = SteadyClock::now() + timeout;
  while (SteadyClock::now() < deadline) {
    if (evaluate("document.readyState") == "complete" &&
        evaluate("location.href").get<std::string>().rfind(url.substr(0, url.find('?')), 0) == 0)
      return;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  throw std::runtime_error("the page did not load: " + url);
}

json HeadlessBrowser::evaluate(const std::string& expression, std::chrono::milliseconds timeout) {
  const json r = call("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}},
                      true, timeout);
  if (r.contains("exceptionDetails"))
    throw std::runtime_error("script error in '" + expression +
                             "': " + r["exceptionDetails"].dump());
  return r["result"].value("value", json());
}

json HeadlessBrowser::call(const std::string& method, const json& params, bool in_session,
                           std::chrono::milliseconds timeout) {
  const int id = next_id_++;
  json message = {{"id", id}, {"method", method}, {"params", params}};
  if (in_session) message["sessionId"] = session_;
  const std::string text = message.dump() + std::string(1, '\0');
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(to_browser_, text.data() + done, text.size() - done);
    if (n <= 0) throw std::runtime_error("Chromium closed its pipe");
    done += static_cast<std::size_t>(n);
  }
  const auto deadline = SteadyClock::now() + timeout;
  for (;;) {
    const json reply = read_message(deadline);
    if (reply.value("id", -1) != id) continue;  // an event, or another call's reply
    if (reply.contains("error"))
      throw std::runtime_error(method + " failed: " + reply["error"].dump());
    return reply.value("result", json::object());
  }
}

json HeadlessBrowser::read_message(SteadyClock::time_point deadline) {
  for (;;) {
    const std::size_t end = buffer_.find('\0');
    if (end != std::string::npos) {
      const std::string text = buffer_.substr(0, end);
      buffer_.erase(0, end + 1);
      return json::parse(text);
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - SteadyClock::now());
    if (left.count() <= 0) throw std::runtime_error("Chromium did not answer in time");
    pollfd p{from_browser_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
    char chunk[65536];
    const ssize_t n = ::read(from_browser_, chunk, sizeof chunk);
    if (n <= 0) throw std::runtime_error("Chromium closed its pipe");
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

}  // namespace tasknet::testing
