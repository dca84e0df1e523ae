// tasknet monitor in a real browser (headless Chromium over the DevTools protocol) against real
// teams over real DDS (domains from the test support): the live page of a launch, the replay of a
// finished run, and the refusals.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "support/browser.hpp"
#include "support/dds_domain.hpp"
#include "support/process.hpp"
#include "tasknet/executor/trace.hpp"
#include "tasknet/framework/scenario.hpp"

namespace tasknet {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::Child;
using testing::fresh_directory;
using testing::HeadlessBrowser;
using testing::run_process;
using namespace std::chrono_literals;

const std::string kPass = std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/pass.yaml";

// 127.0.0.1:port (0: any port).
sockaddr_in loopback(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

// A TCP port nothing listens on now.
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a = loopback(0);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t length = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &length);
  ::close(fd);
  return ntohs(a.sin_port);
}

// The first line of `file` once it exists (a ready file), or "" after the timeout.
std::string wait_for_file(const fs::path& file, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    std::ifstream in(file);
    std::string line;
    if (in && std::getline(in, line) && !line.empty()) return line;
    std::this_thread::sleep_for(20ms);
  }
  return "";
}

std::string joined(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += s + " ";
  return out;
}

// The body of a GET on loopback (the connection closed after it).
std::string http_body(int port, const std::string& path) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const sockaddr_in a = loopback(port);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) return "";
  const std::string request =
      "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  ::send(fd, request.data(), request.size(), 0);
  std::string got;
  char buffer[4096];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;)
    got.append(buffer, static_cast<std::size_t>(n));
  ::close(fd);
  const std::size_t body = got.find("\r\n\r\n");
  return body == std::string::npos ? "" : got.substr(body + 4);
}

// What the page's robot rows show: line of the shown plan state and its marked places.
struct Shown {
  std::string robot;
  int episode = 0;
  std::uint64_t tick = 0, line = 0;
  std::vector<std::string> marked;
};

std::vector<Shown> shown_robots(HeadlessBrowser& browser) {
  const json rows =
      json::parse(browser
                      .evaluate("JSON.stringify(Array.from(document.querySelectorAll('#robots "
                                "tr.robot')).map(tr => ({"
                                "robot: tr.dataset.robot, episode: Number(tr.dataset.episode), "
                                "tick: Number(tr.dataset.tick),"
                                "line: Number(tr.dataset.line), marked: "
                                "tr.querySelector('td.marked').textContent})))")
                      .get<std::string>());
  std::vector<Shown> out;
  for (const json& r : rows) {
    Shown s{r["robot"], r["episode"], r["tick"], r["line"], {}};
    std::istringstream words(r["marked"].get<std::string>());
    for (std::string w; words >> w;) s.marked.push_back(w);
    std::sort(s.marked.begin(), s.marked.end());
    out.push_back(std::move(s));
  }
  return out;
}

// Every line of a robot's trace with the plan state `tasknet trace check` replays after it.
struct Replayed {
  std::map<int, std::vector<std::string>> marked;             // line → sorted place ids
  std::map<int, std::pair<std::uint32_t, std::uint64_t>> at;  // line → (episode, tick)
};

Replayed replay(const fs::path& trace, const std::string& scenario,
                const std::vector<std::string>& sets = {}) {
  const analysis::Scenario s = analysis::load_scenario(scenario, sets);
  const analysis::ScenarioNet net = analysis::build_scenario(s);
  Replayed r;
  const runtime::TraceCheckResult check =
      runtime::replay_trace(trace.string(), s, net.expanded, [&](const runtime::ReplayedLine& l) {
        std::vector<std::string> m = l.marked;
        std::sort(m.begin(), m.end());
        r.marked[l.number] = m;
        r.at[l.number] = {l.line.value("episode", 0u), l.line.value("tick", std::uint64_t{0})};
      });
  EXPECT_TRUE(check.errors.empty()) << trace << ": " << check.errors.front();
  return r;
}

// A launch with --monitor, watched in the browser at two moments: every robot, the net as SVG,
// markings that change, and at each moment each robot's marking as its trace replays it.
TEST(Monitor, TheLivePageOfALaunchShowsTheMarkingsOfTheTraces) {
  const testing::DdsDomains dds;
  const fs::path dir = fresh_directory("monitor-live");
  const int port = free_port();
  Child launch({TASKNET_BINARY, "launch", kPass, "--world", "gspn", "--episodes", "12", "--mode",
                "factor:2", "--seed", "4", "--domain", dds.text(), "--monitor",
                std::to_string(port), "-o", (dir / "run").string()},
               {.own_process_group = true});
  const std::string address = wait_for_file(dir / "run" / "logs" / "monitor.address", 60s);
  ASSERT_EQ(address, "http://127.0.0.1:" + std::to_string(port) + "/") << launch.err();
  HeadlessBrowser browser(dir / "profile");
  browser.open(address);
  EXPECT_GT(browser.evaluate("document.querySelectorAll('#net svg g.node[id^=\"place:\"]').length")
                .get<int>(),
            10);
  // Two moments: once the team is in its second episode, and later, when every robot's shown
  // plan state has moved on and at least one robot's marking is another.
  std::vector<std::vector<Shown>> moments;
  const auto other_marking = [&](const std::vector<Shown>& now) {
    for (std::size_t r = 0; r < now.size(); ++r)
      if (now[r].marked != moments[0][r].marked) return true;
    return false;
  };
  const auto moved_on = [&](const std::vector<Shown>& now) {
    // Every robot in its second episode, each shown from a line of its trace (under load one
    // robot's lines can reach the monitor after the other's second episode began).
    if (moments.empty())
      return std::all_of(now.begin(), now.end(),
                         [](const Shown& s) { return s.episode >= 2 && s.line > 0; });
    for (std::size_t r = 0; r < now.size(); ++r)
      if (now[r].line == moments[0][r].line) return false;
    return other_marking(now);
  };
  for (int moment = 0; moment < 2; ++moment) {
    std::vector<Shown> now = shown_robots(browser);
    for (int i = 0; i < 400 && !moved_on(now); ++i) {
      std::this_thread::sleep_for(50ms);
      now = shown_robots(browser);
    }
    for (const Shown& r : now)
      std::printf("moment %d: %s episode %d line %llu: %s\n", moment, r.robot.c_str(), r.episode,
                  static_cast<unsigned long long>(r.line), joined(r.marked).c_str());
    moments.push_back(now);
    EXPECT_GT(browser.evaluate("document.querySelectorAll('#net g.node.marked').length").get<int>(),
              0);
  }
  // The predicted-vs-measured table says what /state says, row for row (its verdict column used
  // to read a field /state never sent: "no prediction" always), and no two rows share a label (a
  // measure at the episodes' ends and its share of time are told apart).
  const auto verdicts = [&] {
    return json::parse(browser
                           .evaluate("JSON.stringify(Array.from(document.querySelectorAll('#table "
                                     "tbody tr')).map(tr => [tr.cells[0].textContent, "
                                     "tr.cells[5].textContent]))")
                           .get<std::string>());
  };
  json state, cells;
  for (int i = 0; i < 100; ++i) {
    state = json::parse(http_body(port, "/state"));
    cells = verdicts();
    bool same = state.contains("table") && cells.size() == state["table"].size();
    for (std::size_t k = 0; same && k < cells.size(); ++k)
      same = cells[k][1] == state["table"][k]["verdict"];
    if (same && !cells.empty()) break;
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(state.contains("table")) << state.dump();
  ASSERT_EQ(cells.size(), state["table"].size()) << cells.dump();
  ASSERT_GT(cells.size(), 0u);
  std::set<std::string> labels;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    EXPECT_EQ(cells[i][1], state["table"][i]["verdict"]) << cells.dump();
    EXPECT_TRUE(cells[i][1] == "inside" || cells[i][1] == "outside" ||
                cells[i][1].get<std::string>().rfind("no verdict", 0) == 0)
        << cells.dump();
    EXPECT_TRUE(labels.insert(cells[i][0].get<std::string>()).second) << cells.dump();
  }
  const int updates =
      std::stoi(browser.evaluate("document.body.dataset.updates").get<std::string>());
  const json latency = browser.evaluate(
      "JSON.stringify({count: Number(document.getElementById('latency').dataset.count),"
      "median: Number(document.getElementById('latency').dataset.median),"
      "max: Number(document.getElementById('latency').dataset.max)})");
  ASSERT_EQ(launch.wait(120s), 0) << launch.err();
  // The page was loaded once: the moments differ because states were pushed to it.
  EXPECT_GE(updates, 2);
  std::printf("firing → display: %s\n", latency.get<std::string>().c_str());

  for (const std::vector<Shown>& rows : moments) {
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(rows[0].robot, "R1");
    EXPECT_EQ(rows[1].robot, "R2");
  }
  EXPECT_NE(moments[0][0].line, moments[1][0].line);
  EXPECT_NE(moments[0][1].line, moments[1][1].line);
  EXPECT_TRUE(other_marking(moments[1]));
  for (const std::string robot : {"R1", "R2"}) {
    const Replayed r = replay(dir / "run" / "traces" / (robot + ".jsonl"), kPass);
    for (const std::vector<Shown>& rows : moments)
      for (const Shown& s : rows) {
        if (s.robot != robot) continue;
        ASSERT_TRUE(r.marked.count(static_cast<int>(s.line))) << robot << " line " << s.line;
        EXPECT_EQ(joined(s.marked), joined(r.marked.at(static_cast<int>(s.line))))
            << robot << " at line " << s.line;
      }
  }
}

// A finished run replayed: at a chosen step, and one step further with the page's own button,
// each robot shows the marking the trace replay gives after its last line of that step.
TEST(Monitor, TheReplayShowsTheMarkingsTheTraceReplayGives) {
  const testing::DdsDomains dds;
  const fs::path dir = fresh_directory("monitor-replay");
  const testing::ProcessResult run = run_process(
      {TASKNET_BINARY, "launch", kPass, "--world", "gspn", "--episodes", "6", "--seed", "2",
       "--domain", dds.text(), "--until", "pass_success", "-o", (dir / "run").string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const int port = free_port();
  Child monitor({TASKNET_BINARY, "monitor", (dir / "run").string(), "--port", std::to_string(port),
                 "--ready-file", (dir / "ready").string()});
  const std::string address = wait_for_file(dir / "ready", 60s);
  ASSERT_FALSE(address.empty()) << monitor.err();
  std::map<std::string, Replayed> replayed;
  for (const std::string robot : {"R1", "R2"})
    replayed[robot] = replay(dir / "run" / "traces" / (robot + ".jsonl"), kPass);

  HeadlessBrowser browser(dir / "profile");
  const int steps = [&] {
    browser.open(address);
    return browser.evaluate("config.steps").get<int>();
  }();
  ASSERT_GT(steps, 20);
  const int chosen = steps / 2;
  browser.open(address + "?step=" + std::to_string(chosen));
  for (int step : {chosen, chosen + 1}) {
    if (step != chosen) {
      browser.evaluate("document.querySelectorAll('#controls button')[2].click()");
      for (int i = 0;
           i < 100 && browser.evaluate("document.body.dataset.step").get<std::string>() !=
                          std::to_string(step);
           ++i)
        std::this_thread::sleep_for(20ms);
    }
    ASSERT_EQ(browser.evaluate("document.body.dataset.step").get<std::string>(),
              std::to_string(step));
    const std::pair<std::uint32_t, std::uint64_t> at = {
        std::stoul(browser.evaluate("document.body.dataset.stepEpisode").get<std::string>()),
        std::stoull(browser.evaluate("document.body.dataset.stepTick").get<std::string>())};
    for (const Shown& s : shown_robots(browser)) {
      const Replayed& r = replayed.at(s.robot);
      int last = 0;  // the robot's last line at or before the step
      for (const auto& [line, when] : r.at)
        if (when <= at) last = line;
      ASSERT_GT(last, 0) << s.robot;
      EXPECT_EQ(s.line, static_cast<std::uint64_t>(last)) << s.robot << " step " << step;
      EXPECT_EQ(joined(s.marked), joined(r.marked.at(last))) << s.robot << " step " << step;
    }
    // Predicted vs measured as it stood at the step: over the episodes finished before it.
    const std::string n = browser
                              .evaluate(
                                  "Array.from(document.querySelectorAll('#table tbody tr'))"
                                  ".map(r => r.children[3].textContent).join(' ')")
                              .get<std::string>();
    const std::string before = std::to_string(at.first - 1);
    EXPECT_NE(n.find("/" + before), std::string::npos) << n << " at episode " << at.first;
    EXPECT_EQ(
        browser.evaluate("document.getElementById('table-note').textContent").get<std::string>(),
        "over the episodes finished before episode " + std::to_string(at.first) + " (this step's)");
    // The time to the end is judged beside the end probability, as the results judge it.
    const std::string timing =
        browser
            .evaluate(
                "(() => { const r = document.querySelector('#table tr[data-kind=timing]');"
                " return r ? r.children[0].textContent + ' | ' + r.children[5].textContent"
                " : 'none'; })()")
            .get<std::string>();
    EXPECT_EQ(timing.rfind("P(pass_success by t) | ", 0), 0u) << timing;
    if (at.first > 1)
      EXPECT_NE(timing.find("largest gap"), std::string::npos) << timing;
    else
      EXPECT_NE(timing.find("no episodes yet"), std::string::npos) << timing;
  }
  // A net larger than its panel zooms and pans: "+" twice widens the drawing 2.25 times, a drag
  // scrolls the panel by as far as the mouse moved, "fit" puts it back.
  const double fit =
      browser.evaluate("document.querySelector('#net svg').getBoundingClientRect().width")
          .get<double>();
  browser.evaluate(
      "document.getElementById('zoom-in').click(), document.getElementById('zoom-in').click()");
  const double zoomed =
      browser.evaluate("document.querySelector('#net svg').getBoundingClientRect().width")
          .get<double>();
  EXPECT_NEAR(zoomed / fit, 2.25, 0.01);
  EXPECT_TRUE(browser
                  .evaluate("(() => { const s = document.getElementById('net'); return "
                            "s.scrollWidth > s.clientWidth; })()")
                  .get<bool>());
  const double scrolled = browser
                              .evaluate(R"JS((() => {
    const s = document.getElementById('net'), svg = s.querySelector('svg');
    const at = (type, x, target) => target.dispatchEvent(new MouseEvent(type, {clientX: x, clientY: 300, bubbles: true}));
    at('mousedown', 400, svg); at('mousemove', 320, window); at('mouseup', 320, window);
    return s.scrollLeft; })())JS")
                              .get<double>();
  EXPECT_NEAR(scrolled, 80, 1);
  browser.evaluate("document.getElementById('zoom-fit').click()");
  EXPECT_NEAR(browser.evaluate("document.querySelector('#net svg').getBoundingClientRect().width")
                  .get<double>(),
              fit, 0.5);
  EXPECT_EQ(browser.evaluate("document.getElementById('net').scrollLeft").get<double>(), 0);
  monitor.stop(5s);
}

// A team under DDS Security is watched with the monitor's own certificate (a watcher: it may read,
// not write); a monitor without it hears nothing, and a launch whose certificates have none for
// the monitor is refused before anything starts.
TEST(Monitor, ASecureTeamIsWatchedOnlyWithTheMonitorsCertificate) {
  const testing::DdsDomains dds;
  const fs::path dir = fresh_directory("monitor-secure");
  const std::string make_certs = std::string(TASKNET_SOURCE_DIR) + "/scripts/make-certs";
  const testing::ProcessResult made =
      run_process({make_certs, (dir / "certs").string(), "--team", "secure-watch", "--participants",
                   "R1,R2,world", "--watcher", "monitor"},
                  60s);
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const int port = free_port();
  Child launch({TASKNET_BINARY,
                "launch",
                kPass,
                "--world",
                "gspn",
                "--episodes",
                "8",
                "--mode",
                "factor:2",
                "--domain",
                dds.text(),
                "--team",
                "secure-watch",
                "--security",
                (dir / "certs").string(),
                "--transport",
                "udp",
                "--monitor",
                std::to_string(port),
                "-o",
                (dir / "run").string()});
  const std::string address = wait_for_file(dir / "run" / "logs" / "monitor.address", 60s);
  ASSERT_FALSE(address.empty()) << launch.err();
  const testing::ProcessResult outsider =
      run_process({TASKNET_BINARY, "monitor", "--domain", dds.text(), "--team", "secure-watch",
                   "--wait", "3", "--port", "0"},
                  30s);
  EXPECT_EQ(outsider.exit_code, 4);
  EXPECT_EQ(outsider.err,
            "tasknet monitor: error: no process of team 'secure-watch' on DDS domain " +
                dds.text() +
                " was "
                "heard within 3 s (a team with DDS Security is heard only with a watcher's "
                "certificate: --security DIR)\n");
  HeadlessBrowser browser(dir / "profile");
  browser.open(address);
  int episode = 0;
  for (int i = 0; i < 400 && episode < 2; ++i) {
    std::this_thread::sleep_for(50ms);
    episode = shown_robots(browser).front().episode;
  }
  EXPECT_GE(episode, 2);  // the encrypted lines reach the monitor
  ASSERT_EQ(launch.wait(120s), 0) << launch.err();

  const testing::ProcessResult plain =
      run_process({make_certs, (dir / "plain").string(), "--team", "secure-watch", "--participants",
                   "R1,R2,world"},
                  60s);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const testing::ProcessResult refused = run_process(
      {TASKNET_BINARY, "launch", kPass, "--team", "secure-watch", "--security",
       (dir / "plain").string(), "--monitor", std::to_string(port), "-o", (dir / "x").string()});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_EQ(refused.err,
            "--monitor: error: the team uses DDS Security: the monitor needs a certificate of its "
            "own; make it with scripts/make-certs " +
                (dir / "plain").string() + " --team TEAM --participants ... --watcher monitor\n");
  EXPECT_FALSE(fs::exists(dir / "x"));
}

// Refusals: one line each, the documented status, nothing left running or written.
TEST(Monitor, BadInputIsRefusedInOneLine) {
  const testing::DdsDomains dds;
  const fs::path dir = fresh_directory("monitor-refusals");
  const testing::ProcessResult unknown =
      run_process({TASKNET_BINARY, "monitor", (dir / "no-such-run").string()});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_EQ(unknown.err,
            "RUN_DIR: error: '" + (dir / "no-such-run").string() + "' is not a directory\n");

  const int port = free_port();
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const sockaddr_in a = loopback(port);
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
  ::listen(fd, 1);
  const testing::ProcessResult busy = run_process(
      {TASKNET_BINARY, "monitor", "--domain", dds.text(), "--port", std::to_string(port)});
  EXPECT_EQ(busy.exit_code, 1);
  EXPECT_EQ(busy.err, "--port: error: cannot listen on 127.0.0.1:" + std::to_string(port) +
                          ": Address already in use\n");
  const testing::ProcessResult launch =
      run_process({TASKNET_BINARY, "launch", kPass, "--episodes", "1", "--monitor",
                   std::to_string(port), "-o", (dir / "launch").string()});
  EXPECT_EQ(launch.exit_code, 1);
  EXPECT_EQ(launch.err, "--monitor: error: cannot listen on 127.0.0.1:" + std::to_string(port) +
                            ": Address already in use\n");
  EXPECT_FALSE(fs::exists(dir / "launch"));  // nothing started, nothing written
  ::close(fd);

  const testing::ProcessResult nobody = run_process(
      {TASKNET_BINARY, "monitor", "--domain", dds.text(), "--wait", "1", "--port", "0"}, 30s);
  EXPECT_EQ(nobody.exit_code, 4);
  EXPECT_EQ(nobody.err,
            "tasknet monitor: error: no team on DDS domain " + dds.text() +
                ": no TaskNet process was heard "
                "within 1 s (a team with DDS Security is heard only with a watcher's certificate: "
                "--security DIR)\n");
}

}  // namespace
}  // namespace tasknet

namespace tasknet {
namespace {

// A raw HTTP GET on loopback: the status line, or "" when nothing came within the timeout. The
// connection is left open in `fd` (a stream holds its worker while it lasts).
std::string http_status(int port, const std::string& path, int& fd,
                        std::chrono::milliseconds timeout) {
  fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const sockaddr_in a = loopback(port);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) return "";
  const std::string request = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  if (::send(fd, request.data(), request.size(), 0) < 0) return "";
  timeval tv{static_cast<long>(timeout.count() / 1000),
             static_cast<long>((timeout.count() % 1000) * 1000)};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::string got;
  char buffer[512];
  while (got.find("\r\n") == std::string::npos) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    got.append(buffer, static_cast<std::size_t>(n));
  }
  return got.substr(0, got.find("\r\n"));
}

// Pages left open do not starve the monitor: at most 8 live streams at once, the others told to
// come back (503), and the page and its state answer whatever is open.
TEST(Monitor, OpenStreamsNeverStarveThePage) {
  const testing::DdsDomains dds;
  const fs::path dir = fresh_directory("monitor-streams");
  const testing::ProcessResult run =
      run_process({TASKNET_BINARY, "launch", kPass, "--world", "gspn", "--episodes", "2", "--seed",
                   "2", "--domain", dds.text(), "-o", (dir / "run").string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const int port = free_port();
  Child monitor({TASKNET_BINARY, "monitor", (dir / "run").string(), "--port", std::to_string(port),
                 "--ready-file", (dir / "ready").string()});
  ASSERT_FALSE(wait_for_file(dir / "ready", 60s).empty()) << monitor.err();
  std::vector<int> open;
  int ok = 0, refused = 0;
  for (int i = 0; i < 12; ++i) {
    int fd = -1;
    const std::string status = http_status(port, "/events", fd, 3s);
    open.push_back(fd);
    ok += status == "HTTP/1.1 200 OK";
    refused += status == "HTTP/1.1 503 Service Unavailable";
  }
  EXPECT_EQ(ok, 8);
  EXPECT_EQ(refused, 4);
  for (const char* path : {"/", "/state", "/net.svg"}) {
    int fd = -1;
    const auto started = std::chrono::steady_clock::now();
    EXPECT_EQ(http_status(port, path, fd, 3s), "HTTP/1.1 200 OK") << path;
    EXPECT_LT(std::chrono::steady_clock::now() - started, 2s) << path;
    ::close(fd);
  }
  // Clients that send half a request and stall hold a worker each until their read times out
  // (1 s): with 100 of them the page still answers (before: 16 workers and 5 s, over 10 s).
  std::vector<int> stalled;
  for (int i = 0; i < 100; ++i) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    const sockaddr_in a = loopback(port);
    ASSERT_EQ(::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
    const std::string half = "GET / HTTP/1.1\r\nHost: x\r\n";
    ::send(fd, half.data(), half.size(), 0);
    stalled.push_back(fd);
  }
  int fd = -1;
  const auto started = std::chrono::steady_clock::now();
  EXPECT_EQ(http_status(port, "/", fd, 10s), "HTTP/1.1 200 OK");
  EXPECT_LT(std::chrono::steady_clock::now() - started, 4s);
  ::close(fd);
  for (int s : stalled) ::close(s);
  for (int o : open) ::close(o);
  monitor.stop(5s);
}

}  // namespace
}  // namespace tasknet
