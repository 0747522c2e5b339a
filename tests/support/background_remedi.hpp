// A `remedi` subcommand in the background, as a user starts one in another terminal: the
// listening ones (`emulate --listen 127.0.0.1:0`, `shadow --listen udp://127.0.0.1:0`) bind
// a free port and print "listening on port N" on stderr, which is read from there. Ended with
// SIGTERM (its own process only) or awaited.
#pragma once

#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "support/run_command.hpp"

namespace remedi::test {

class BackgroundRemedi {
 public:
  /// Only starts `remedi ARGS` (stdout to `out`, stderr to `err`, stdin from /dev/null);
  /// `waitFor()` reads what it prints.
  struct NoPort {};
  BackgroundRemedi(const std::string& args, const std::filesystem::path& out,
                   const std::filesystem::path& err, NoPort)
      : out_(out), err_(err) {
    const std::string cmd = "exec " + std::string(REMEDI_BINARY) + " " + args + " >" +
                            out_.string() + " 2>" + err_.string() + " </dev/null";
    pid_ = ::fork();
    REQUIRE(pid_ >= 0);
    if (pid_ == 0) {
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  /// `remedi ARGS` that listens: waits for its "listening on port N" and keeps N.
  BackgroundRemedi(const std::string& args, const std::filesystem::path& out,
                   const std::filesystem::path& err)
      : BackgroundRemedi(args, out, err, NoPort{}) {
    port_ = waitFor("listening on port ");
    REQUIRE(port_ > 0);
  }
  ~BackgroundRemedi() { kill(); }
  BackgroundRemedi(const BackgroundRemedi&) = delete;
  BackgroundRemedi& operator=(const BackgroundRemedi&) = delete;

  /// The number printed after `marker` on stderr, once its line is complete; waits up to
  /// 30 s (a loaded machine) and fails the test if the process ends before.
  int waitFor(const std::string& marker) {
    for (int i = 0; i < 3000; ++i) {
      const std::string text = slurp(err_);
      const auto at = text.find(marker);
      if (at != std::string::npos && text.find('\n', at) != std::string::npos) {
        return std::atoi(text.c_str() + at + marker.size());
      }
      if (exited()) FAIL("remedi ended before '" << marker << "': " << text);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    FAIL("no '" << marker << "' within 30 s: " << slurp(err_));
    return 0;
  }

  /// "udp://127.0.0.1:PORT"
  std::string url() const { return "udp://127.0.0.1:" + std::to_string(port_); }
  std::string out() const { return slurp(out_); }
  std::string err() const { return slurp(err_); }
  bool running() { return !exited(); }

  /// Waits up to `seconds` for the process to end by itself: its exit status, 128 when a
  /// signal ended it, -1 when it still runs.
  int waitExit(double seconds) {
    for (int i = 0; i < static_cast<int>(seconds * 100) && !exited(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return exited() ? status_ : -1;
  }
  /// `sig` to its own process only, and wait: its exit status (also when it had ended by
  /// itself before), 128 when a signal ended it (SIGKILL: no bye, no summary).
  int kill(int sig = SIGTERM) {
    if (exited()) return status_;
    ::kill(pid_, sig);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
    return status_;
  }
  /// SIGTERM and wait (see kill()).
  int terminate() { return kill(SIGTERM); }

 private:
  /// Reaps the process if it has ended, keeping its status.
  bool exited() {
    if (pid_ <= 0) return true;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
      return true;
    }
    return false;
  }
  std::filesystem::path out_, err_;
  pid_t pid_ = -1;
  int status_ = -1;
  int port_ = 0;
};

/// `remedi emulate --listen 127.0.0.1:0 --duration 60 ARGS` in the background, its stdout
/// and stderr in DIR/NAME.emulate.out and .err.
class Emulator {
 public:
  Emulator(const std::filesystem::path& dir, const std::string& name, const std::string& args)
      : process_("emulate --listen 127.0.0.1:0 --duration 60 " + args,
                 dir / (name + ".emulate.out"), dir / (name + ".emulate.err")) {}
  /// The `--hal` URL of the board it serves.
  std::string hal() const { return process_.url(); }
  std::string err() const { return process_.err(); }
  /// Waits up to `seconds` for the emulator to end by itself; its exit status or -1.
  int waitExit(double seconds) { return process_.waitExit(seconds); }
  /// Ends the emulator (SIGTERM, its own process only); its JSON report (null when none,
  /// discarded when its stdout is not JSON).
  nlohmann::json stop() {
    process_.terminate();
    const std::string out = process_.out();
    return out.empty() ? nlohmann::json() : nlohmann::json::parse(out, nullptr, false);
  }

 private:
  BackgroundRemedi process_;
};

}  // namespace remedi::test
