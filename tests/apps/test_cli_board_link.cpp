// The board link from the command line (issue 15): `remedi emulate --stats FILE` (what it
// received, accepted and rejected, by reason; sessions; watchdog trips), a lockstep
// emulator serving one PC run after another, `--once`, the pre-shared key on both ends
// (`--key`, `--hal-key`), and summary.json's `realtime` block of a run on the wall clock.
// Bounded: each run is a fraction of a second; the emulator has --duration.
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "support/run_command.hpp"
#include "support/scenario_cli.hpp"

namespace fs = std::filesystem;
using namespace remedi::test;

namespace {

fs::path tmpDir() {
  return tmpDirOf("remedi_cli_board_link");
}

// `remedi emulate ARGS --listen 127.0.0.1:0` in the background; the port from its stderr.
class Emulator {
 public:
  Emulator(const std::string& name, const std::string& args)
      : out_(tmpDir() / (name + ".emulate.out")), err_(tmpDir() / (name + ".emulate.err")) {
    const std::string cmd = "exec " + std::string(REMEDI_BINARY) +
                            " emulate --listen 127.0.0.1:0 --duration 60 " + args + " >" +
                            out_.string() + " 2>" + err_.string() + " </dev/null";
    pid_ = ::fork();
    REQUIRE(pid_ >= 0);
    if (pid_ == 0) {
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    const std::string marker = "listening on port ";
    for (int i = 0; i < 3000 && port_ == 0; ++i) {  // up to 30 s on a loaded machine
      const std::string err = slurp(err_);
      const auto at = err.find(marker);
      if (at != std::string::npos && err.find('\n', at) != std::string::npos) {
        port_ = std::atoi(err.c_str() + at + marker.size());
      } else {
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) == pid_) {
          pid_ = -1;
          FAIL("remedi emulate ended before listening: " << err);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    REQUIRE(port_ > 0);
  }
  ~Emulator() { stop(); }
  std::string hal() const { return "udp://127.0.0.1:" + std::to_string(port_); }
  std::string err() const { return slurp(err_); }
  /// Waits up to `seconds` for the emulator to end by itself; its exit status or -1.
  int waitExit(double seconds) {
    for (int i = 0; i < static_cast<int>(seconds * 100) && pid_ > 0; ++i) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }
  /// Ends the emulator (SIGTERM, its own process only).
  void stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int status = 0;
      ::waitpid(pid_, &status, 0);
      pid_ = -1;
    }
  }

 private:
  fs::path out_, err_;
  pid_t pid_ = -1;
  int port_ = 0;
};

nlohmann::json jsonFile(const fs::path& p) {
  const std::string text = slurp(p);
  INFO(p.string() << ": " << text);
  REQUIRE_FALSE(text.empty());
  return nlohmann::json::parse(text);
}

void writeKey(const fs::path& p, char fill) {
  {
    std::ofstream out(p);
    out << std::string(64, fill) << "\n";  // 32 bytes as hex
  }
  fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write);  // a secret
}

}  // namespace

TEST_CASE("emulate --stats: a lockstep emulator serves two runs, one after the other") {
  const std::string file = scenarioPath("joint_hold.yaml");
  const fs::path stats = tmpDir() / "two_runs.stats.json";
  fs::remove(stats);
  Emulator emulator("two_runs", "--lockstep --scenario " + file + " --stats " + stats.string());
  for (int run = 0; run < 2; ++run) {
    const fs::path out = tmpDir() / ("two_runs_" + std::to_string(run));
    const CommandResult r = runRemedi("run " + file + " --hal " + emulator.hal() +
                                      " --quiet --set duration=1.1 --out " + out.string());
    INFO("run " << run + 1 << ": " << r.err);
    CHECK(r.status == 0);
  }
  emulator.stop();
  const nlohmann::json s = jsonFile(stats);
  CHECK(s["sessions_started"] == 2);
  CHECK(s["sessions_ended"] == 2);
  for (const char* reason :
       {"malformed", "crc", "auth", "foreign", "stale", "replay", "window", "limits"}) {
    INFO(reason);
    CHECK(s["rejected"].contains(reason));
  }
  CHECK(s["received"].get<int>() >= 2 * 1100);
  CHECK(s["accepted"].get<int>() + s["rejected"]["total"].get<int>() == s["received"].get<int>());
  CHECK(s["watchdog"].contains("holds"));
  CHECK(s["watchdog"].contains("brakes"));
  // Without a key the emulator says so when it starts.
  CHECK(emulator.err().find("no key") != std::string::npos);
}

TEST_CASE("emulate --once: the emulator ends after the PC disconnects") {
  const std::string file = scenarioPath("joint_hold.yaml");
  Emulator emulator("once", "--lockstep --once --scenario " + file);
  const fs::path out = tmpDir() / "once";
  const CommandResult r = runRemedi("run " + file + " --hal " + emulator.hal() +
                                    " --quiet --set duration=1.1 --out " + out.string());
  INFO(r.err);
  CHECK(r.status == 0);
  CHECK(emulator.waitExit(10.0) == 0);
}

TEST_CASE("emulate --key and run --hal-key: the same key links, another one does not") {
  const std::string file = scenarioPath("joint_hold.yaml");
  const fs::path key = tmpDir() / "board.key", other = tmpDir() / "other.key";
  writeKey(key, 'a');
  writeKey(other, 'b');
  const fs::path stats = tmpDir() / "key.stats.json";
  fs::remove(stats);
  Emulator emulator("key", "--lockstep --scenario " + file + " --key " + key.string() +
                               " --stats " + stats.string());
  CHECK(emulator.err().find("no key") == std::string::npos);
  {
    const fs::path out = tmpDir() / "key_ok";
    const CommandResult r =
        runRemedi("run " + file + " --hal " + emulator.hal() + " --hal-key " + key.string() +
                  " --quiet --set duration=1.1 --out " + out.string());
    INFO(r.err);
    CHECK(r.status == 0);
  }
  {
    const fs::path out = tmpDir() / "key_wrong";
    const CommandResult r =
        runRemedi("run " + file + " --hal " + emulator.hal() + " --hal-key " + other.string() +
                  " --quiet --set duration=1.1 --out " + out.string());
    INFO(r.err);
    CHECK(r.status == 2);  // the board does not answer: nothing is run
  }
  {
    const fs::path out = tmpDir() / "key_none";
    const CommandResult r = runRemedi("run " + file + " --hal " + emulator.hal() +
                                      " --quiet --set duration=1.1 --out " + out.string());
    INFO(r.err);
    CHECK(r.status == 2);
  }
  emulator.stop();
  const nlohmann::json s = jsonFile(stats);
  CHECK(s["sessions_started"] == 1);
  CHECK(s["rejected"]["auth"].get<int>() >= 2);  // the link starts of both strangers
}

TEST_CASE("run --realtime: summary.json reports the loop's timing and the policy in force") {
  const std::string file = scenarioPath("joint_hold.yaml");
  const fs::path out = tmpDir() / "realtime";
  const CommandResult r =
      runRemedi("run " + file + " --realtime --quiet --set duration=1.1 --out " + out.string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  const nlohmann::json s = jsonFile(out / "summary.json");
  REQUIRE(s.contains("realtime"));
  const nlohmann::json& rt = s["realtime"];
  CHECK(rt["ticks"] == 1101);
  CHECK(rt["deadline_misses"].get<int>() >= 0);
  CHECK(rt["lateness_s"]["p50"].get<double>() >= 0.0);
  CHECK(rt["lateness_s"]["p99"].get<double>() >= rt["lateness_s"]["p50"].get<double>());
  CHECK(rt["lateness_s"]["max"].get<double>() >= rt["lateness_s"]["p99"].get<double>());
  CHECK(rt["policy"].contains("scheduler"));
  CHECK(rt["policy"].contains("memory_locked"));
  // Without a link the longest gap between fresh states is the tick itself.
  CHECK(rt["longest_fresh_state_gap_s"].is_null());
}

TEST_CASE("run: the link's options need a link") {
  const std::string file = scenarioPath("joint_hold.yaml");
  const fs::path key = tmpDir() / "unused.key";
  writeKey(key, 'c');
  for (const std::string& option :
       {"--hal-key " + key.string(), std::string("--hal-max-missed 20")}) {
    const CommandResult r = runRemedi("run " + file + " --quiet " + option + " --out " +
                                      (tmpDir() / "no_link").string());
    INFO(option << ": " << r.err);
    CHECK(r.status == 2);
    CHECK(r.err.find("expected --hal udp://HOST:PORT") != std::string::npos);
  }
}

TEST_CASE("run --hal --realtime: the link supervision bound is the monitoring's too") {
  const std::string file = scenarioPath("joint_hold.yaml");
  Emulator emulator("bound", "--realtime --rt-priority 0 --no-mlock --scenario " + file);
  const fs::path out = tmpDir() / "bound";
  const CommandResult r =
      runRemedi("run " + file + " --hal " + emulator.hal() +
                " --realtime --rt-priority 0 --no-mlock --quiet --hal-max-missed 40 --set "
                "duration=1.1 --out " +
                out.string());
  INFO(r.err);
  CHECK(r.status == 0);
  // The resolved scenario records the bound the run used.
  CHECK(slurp(out / "scenario.yaml").find("board_timeout_ticks: 40") != std::string::npos);
  const nlohmann::json s = jsonFile(out / "summary.json");
  CHECK(s["realtime"]["policy"]["scheduler"] == "SCHED_OTHER");
  CHECK(s["realtime"]["max_ticks_without_state"].is_number());
  CHECK(s["realtime"]["longest_fresh_state_gap_s"].get<double>() > 0.0);
}
