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

#include "support/background_remedi.hpp"
#include "support/run_command.hpp"
#include "support/scenario_cli.hpp"

namespace fs = std::filesystem;
using namespace remedi::test;

namespace {

fs::path tmpDir() {
  return tmpDirOf("remedi_cli_board_link");
}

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
  Emulator emulator(tmpDir(), "two_runs",
                    "--lockstep --scenario " + file + " --stats " + stats.string());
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

TEST_CASE("run --hal: an expectation on the plant's ground truth is not evaluable, and fails") {
  // Behind --hal there is no simulated plant in the run: fc (the tissue's force on the probe)
  // is nan in every row. The expectation on it cannot pass, and its result says why instead
  // of a bare nan; the one on the encoders is judged as usual.
  const fs::path dir = tmpDir() / "ground_truth";
  fs::create_directories(dir);
  const fs::path file = dir / "hold_fc.yaml";
  {
    std::ifstream in(scenarioPath("joint_hold.yaml"));
    std::ofstream out(file);
    out << in.rdbuf();
    out << "  - name: no contact force\n"
           "    signal: \"norm(fc)\"\n"
           "    stat: max\n"
           "    below_N: 1\n";
  }
  Emulator emulator(tmpDir(), "ground_truth", "--lockstep --scenario " + file.string());
  const fs::path out = dir / "out";
  const CommandResult r =
      runRemedi("run " + file.string() + " --hal " + emulator.hal() +
                " --quiet --no-report --set duration=1.1 --out " + out.string());
  emulator.stop();
  INFO(r.err);
  CHECK(r.status == 1);  // a failed expectation, not invalid input
  const nlohmann::json s = jsonFile(out / "summary.json");
  bool seen = false;
  for (const auto& e : s["expectations"]) {
    INFO(e.dump());
    if (e["name"] == "no contact force") {
      seen = true;
      CHECK(e["passed"] == false);
      CHECK_THAT(e["detail"].get<std::string>(),
                 Catch::Contains("not evaluable without the simulated plant") &&
                     Catch::Contains("norm(fc)"));
    } else if (e["name"] == "drives enabled from the first period on") {
      CHECK(e["passed"] == true);
      CHECK_FALSE(e.contains("detail"));
    }
  }
  CHECK(seen);
  // In process, the same expectation is judged on the plant's force (no contact: it passes).
  const CommandResult local = runRemedi("run " + file.string() + " --quiet --no-report " +
                                        "--set duration=1.1 --out " + (dir / "local").string());
  CHECK(local.status == 0);
}

TEST_CASE("emulate --once: the emulator ends after the PC disconnects") {
  const std::string file = scenarioPath("joint_hold.yaml");
  Emulator emulator(tmpDir(), "once", "--lockstep --once --scenario " + file);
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
  Emulator emulator(
      tmpDir(), "key",
      "--lockstep --scenario " + file + " --key " + key.string() + " --stats " + stats.string());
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
  Emulator emulator(tmpDir(), "bound", "--realtime --rt-priority 0 --no-mlock --scenario " + file);
  const fs::path out = tmpDir() / "bound";
  const CommandResult r =
      runRemedi("run " + file + " --hal " + emulator.hal() +
                " --realtime --rt-priority 0 --no-mlock --quiet --hal-max-missed 40 --set "
                "duration=1.1 --out " +
                out.string());
  INFO(r.err);
  // The subject is the bound, not the wall clock: on a loaded machine (CI runs two tests at
  // once) a process of SCHED_OTHER can wait 40 ms for a core, the link then fails as it
  // must and the expectations with it (exit 1). Anything else (2 bad input, a crash) fails.
  CHECK((r.status == 0 || r.status == 1));
  // The resolved scenario records the bound the run used.
  CHECK(slurp(out / "scenario.yaml").find("board_timeout_ticks: 40") != std::string::npos);
  const nlohmann::json s = jsonFile(out / "summary.json");
  CHECK(s["realtime"]["policy"]["scheduler"] == "SCHED_OTHER");
  CHECK(s["realtime"]["max_ticks_without_state"].is_number());
  CHECK(s["realtime"]["longest_fresh_state_gap_s"].get<double>() > 0.0);
}
