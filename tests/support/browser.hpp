#pragma once
// A real browser for page tests: Debian's headless Chromium driven over the DevTools protocol on
// a pipe (--remote-debugging-pipe), so that a test can load a page once and read its live DOM at
// chosen moments. The browser is stopped (and killed if need be) by the destructor.
//
//   HeadlessBrowser browser(fresh_directory("profile"));
//   browser.open("http://127.0.0.1:8080/");
//   const nlohmann::json rows = browser.evaluate("document.querySelectorAll('tr').length");

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace tasknet::testing {

class HeadlessBrowser {
 public:
  // Throws std::runtime_error when Chromium cannot be started or does not answer.
  explicit HeadlessBrowser(const std::filesystem::path& profile);
  ~HeadlessBrowser();
  HeadlessBrowser(const HeadlessBrowser&) = delete;
  HeadlessBrowser& operator=(const HeadlessBrowser&) = delete;

  // Navigates the page and waits until it has loaded.
  void open(const std::string& url, std::chrono::milliseconds timeout = std::chrono::seconds(30));
  // The value of a JavaScript expression in the page (returnByValue); throws on a script error.
  nlohmann::json evaluate(const std::string& expression,
                          std::chrono::milliseconds timeout = std::chrono::seconds(10));

 private:
  nlohmann::json call(const std::string& method, const nlohmann::json& params, bool in_session,
                      std::chrono::milliseconds timeout);
  nlohmann::json read_message(std::chrono::steady_clock::time_point deadline);

  int pid_ = -1;
  int to_browser_ = -1, from_browser_ = -1;
  std::string buffer_, session_;
  int next_id_ = 1;
};

}  // namespace tasknet::testing
