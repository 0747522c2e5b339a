// Debian's chromium, headless, driven over the DevTools protocol on a pipe
// (--remote-debugging-pipe: commands on fd 3, answers and events on fd 4, each message
// JSON ending in a NUL). The report's tests open a page with it, read its DOM through
// Runtime.evaluate, take a screenshot, and collect every error the page's console shows:
// uncaught exceptions, console.error/assert, and error entries of the browser's log
// (a resource that failed to load, a blocked request). WebGL runs on SwiftShader, the
// CPU implementation chromium ships. Every wait is bounded: the browser runs under
// `timeout`, and a read that takes longer than the session's deadline fails the test.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace remedi::test {

class HeadlessChromium {
 public:
  /// Starts chromium with a `width` x `height` viewport; the whole session (start to
  /// close) must end within `budget_s` seconds.
  HeadlessChromium(int width, int height, double budget_s)
      : deadline_(std::chrono::steady_clock::now() +
                  std::chrono::milliseconds(static_cast<long>(budget_s * 1000))) {
    ::signal(SIGPIPE, SIG_IGN);  // a browser that died fails the test, not the process
    profile_ = std::filesystem::temp_directory_path() /
               ("remedi_chromium_" + std::to_string(::getpid()) + "_" + std::to_string(serial()++));
    std::filesystem::create_directories(profile_);
    int to_browser[2], from_browser[2];
    REQUIRE(::pipe(to_browser) == 0);
    REQUIRE(::pipe(from_browser) == 0);
    const std::string budget = std::to_string(static_cast<int>(budget_s) + 1);
    const std::string size =
        "--window-size=" + std::to_string(width) + "," + std::to_string(height);
    const std::string profile = "--user-data-dir=" + profile_.string();
    pid_ = ::fork();
    REQUIRE(pid_ >= 0);
    if (pid_ == 0) {
      ::dup2(to_browser[0], 3);
      ::dup2(from_browser[1], 4);
      const int null = ::open("/dev/null", O_RDWR);
      ::dup2(null, 0);
      ::dup2(null, 1);
      ::dup2(null, 2);
      for (int fd = 5; fd < 256; ++fd) ::close(fd);
      ::execlp("timeout", "timeout", "--kill-after=3", budget.c_str(), "chromium", "--headless",
               "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
               "--remote-debugging-pipe", "--no-first-run", "--no-default-browser-check",
               "--disable-extensions", "--disable-background-networking", "--disable-sync",
               "--mute-audio", "--hide-scrollbars", size.c_str(), profile.c_str(), "about:blank",
               static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(to_browser[0]);
    ::close(from_browser[1]);
    to_ = to_browser[1];
    from_ = from_browser[0];
    const auto target = call("Target.createTarget", {{"url", "about:blank"}}, false);
    const auto attached =
        call("Target.attachToTarget", {{"targetId", target["targetId"]}, {"flatten", true}}, false);
    session_ = attached["sessionId"].get<std::string>();
    call("Runtime.enable", {});
    call("Log.enable", {});
    call("Page.enable", {});
    call("Emulation.setDeviceMetricsOverride",
         {{"width", width}, {"height", height}, {"deviceScaleFactor", 1}, {"mobile", false}});
  }

  ~HeadlessChromium() {
    if (to_ >= 0) {
      const std::string m = nlohmann::json{{"id", ++id_}, {"method", "Browser.close"}}.dump();
      (void)!::write(to_, m.c_str(), m.size() + 1);
      ::close(to_);
    }
    int status = 0;
    for (int i = 0; i < 50 && ::waitpid(pid_, &status, WNOHANG) == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (::waitpid(pid_, &status, WNOHANG) == 0) {
      ::kill(pid_, SIGTERM);  // `timeout` passes it on to chromium
      ::waitpid(pid_, &status, 0);
    }
    if (from_ >= 0) ::close(from_);
    std::error_code ec;
    std::filesystem::remove_all(profile_, ec);
  }
  HeadlessChromium(const HeadlessChromium&) = delete;
  HeadlessChromium& operator=(const HeadlessChromium&) = delete;

  /// Opens `url` and waits until it has loaded (its scripts have run). The load event
  /// alone could be about:blank's, the page the target was created with.
  void open(const std::string& url) {
    call("Page.navigate", {{"url", url}});
    const std::string href = nlohmann::json(url.substr(0, url.find('#'))).dump();
    if (!waitFor("document.readyState === 'complete' && location.href.indexOf(" + href + ") === 0",
                 20)) {
      FAIL("chromium: " << url << " did not load within 20 s");
    }
  }
  /// The value of a JavaScript expression (promises awaited), as JSON.
  nlohmann::json evaluate(const std::string& expression) {
    const auto r =
        call("Runtime.evaluate",
             {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}});
    if (r.contains("exceptionDetails")) {
      FAIL("evaluate(" << expression << "): " << r["exceptionDetails"].dump());
    }
    return r["result"].value("value", nlohmann::json());
  }
  /// Polls `expression` every 50 ms until it is true; false after `timeout_s`.
  bool waitFor(const std::string& expression, double timeout_s) {
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
    while (std::chrono::steady_clock::now() < until) {
      const auto v = evaluate("!!(" + expression + ")");
      if (v.is_boolean() && v.get<bool>()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  /// A PNG of the viewport, as the compositor shows it.
  std::string screenshotPng() {
    const auto r = call("Page.captureScreenshot", {{"format", "png"}});
    return base64Decode(r["data"].get<std::string>());
  }
  /// The console's errors so far, one line each.
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  static int& serial() {
    static int n = 0;
    return n;
  }

  nlohmann::json call(const std::string& method, const nlohmann::json& params,
                      bool in_session = true) {
    const int id = ++id_;
    nlohmann::json m = {{"id", id}, {"method", method}, {"params", params}};
    if (in_session) m["sessionId"] = session_;
    const std::string text = m.dump();
    REQUIRE(::write(to_, text.c_str(), text.size() + 1) == static_cast<ssize_t>(text.size() + 1));
    while (true) {
      nlohmann::json msg = receive();
      if (msg.contains("id") && msg["id"] == id) {
        if (msg.contains("error")) FAIL(method << ": " << msg["error"].dump());
        return msg["result"];
      }
      handle(msg);
    }
  }

  nlohmann::json receive() {
    while (true) {
      const auto nul = buffer_.find('\0');
      if (nul != std::string::npos) {
        const std::string text = buffer_.substr(0, nul);
        buffer_.erase(0, nul + 1);
        return nlohmann::json::parse(text);
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            deadline_ - std::chrono::steady_clock::now())
                            .count();
      if (left <= 0) FAIL("chromium: no answer within the session's time budget");
      pollfd p{from_, POLLIN, 0};
      const int r = ::poll(&p, 1, static_cast<int>(std::min<long>(left, 1000)));
      if (r < 0 && errno == EINTR) continue;
      REQUIRE(r >= 0);
      if (r == 0) continue;
      char chunk[1 << 16];
      const ssize_t n = ::read(from_, chunk, sizeof chunk);
      if (n <= 0) FAIL("chromium: the DevTools pipe closed (did chromium start? is it installed?)");
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  void handle(const nlohmann::json& msg) {
    const std::string method = msg.value("method", "");
    const auto& p = msg.contains("params") ? msg["params"] : nlohmann::json::object();
    if (method == "Runtime.exceptionThrown") {
      const auto& d = p["exceptionDetails"];
      std::string text = d.value("text", "");
      if (d.contains("exception")) text += " " + d["exception"].value("description", "");
      errors_.push_back("exception: " + text);
    }
    if (method == "Runtime.consoleAPICalled") {
      const std::string type = p.value("type", "");
      if (type == "error" || type == "assert") {
        std::string text;
        for (const auto& a : p["args"])
          text += a.value("description", a.value("value", nlohmann::json()).dump()) + " ";
        errors_.push_back("console." + type + ": " + text);
      }
    }
    if (method == "Log.entryAdded" && p["entry"].value("level", "") == "error") {
      errors_.push_back("log: " + p["entry"].value("text", "") + " " + p["entry"].value("url", ""));
    }
  }

  static std::string base64Decode(const std::string& in) {
    auto v = [](char c) -> int {
      if (c >= 'A' && c <= 'Z') return c - 'A';
      if (c >= 'a' && c <= 'z') return c - 'a' + 26;
      if (c >= '0' && c <= '9') return c - '0' + 52;
      if (c == '+') return 62;
      if (c == '/') return 63;
      return -1;
    };
    std::string out;
    int acc = 0, bits = 0;
    for (char c : in) {
      const int x = v(c);
      if (x < 0) continue;  // padding
      acc = ((acc << 6) | x) & 0xffffff;
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        out.push_back(static_cast<char>((acc >> bits) & 0xff));
      }
    }
    return out;
  }

  std::chrono::steady_clock::time_point deadline_;
  std::filesystem::path profile_;
  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  int id_ = 0;
  std::string session_, buffer_;
  std::vector<std::string> errors_;
};

}  // namespace remedi::test
