// Hardware in the loop through the command line, as a user runs it: `remedi emulate` in the
// background on loopback and `remedi run --hal udp://127.0.0.1:PORT` against it.
// - Real time with stalls: the emulator withholds states (--withhold-states) while joint 7
//   turns at 2 rad/s; the first fresh state after a stall shows several ticks of motion,
//   which is not an encoder jump. Acceptances recomputed from log.csv.
// - Lockstep broken: a state that never comes makes the run fail (exit 1, summary.json
//   hal_lockstep_broken), never a "passed" run whose log differs from the in-process one.
// Bounded: the scenarios run for about a second of wall time; the emulator has --duration.
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "support/background_remedi.hpp"
#include "support/log_csv.hpp"
#include "support/run_command.hpp"
#include "support/scenario_cli.hpp"

namespace fs = std::filesystem;
using namespace remedi::test;

namespace {

fs::path tmpDir() {
  return tmpDirOf("remedi_cli_hil");
}

nlohmann::json summaryOf(const fs::path& dir) {
  return nlohmann::json::parse(slurp(dir / "summary.json"));
}

constexpr double kTick = 0.001;

}  // namespace

TEST_CASE("HIL in real time over a link that stalls: fast joints, no false encoder_jump") {
  const std::string file = scenarioPath("hil_realtime_stalls.yaml");
  // The three stalls are the test's. The loaded machine's own (the PC's or the emulator's
  // process not scheduled for several ms, up to 20 ms seen with ctest -j2 and a build) must
  // not end the run: the board's watchdog and the link's timeout (the monitoring's board
  // timeout) get room; they are not what this test is about.
  Emulator emulator(tmpDir(), "stalls",
                    "--realtime --scenario " + file +
                        " --hold-after-ms 200 --brake-after-ms 1000"
                        " --withhold-states 550:5 --withhold-states 700:5"
                        " --withhold-states 850:5");
  const fs::path out = tmpDir() / "stalls";
  const CommandResult r = runRemedi("run " + file + " --hal " + emulator.hal() +
                                    " --realtime --quiet --set "
                                    "controller.monitoring.board_timeout_ticks=200 --out " +
                                    out.string());
  const nlohmann::json report = emulator.stop();
  INFO("remedi run: " << r.err << "\nemulator: " << report.dump());
  CHECK(r.status == 0);
  // The board kept running through all three stalls and sent none of their states.
  CHECK(report["mode"] == "realtime");
  CHECK(report["withheld_states"] == 15);

  const Log log = readLog(out / "log.csv");
  REQUIRE(log.rows() == 1801);
  // Joint 7 really turned fast (the trajectory cruises at 2 rad/s), over 0.2 s windows.
  double v_peak = 0.0, step_max = 0.0;
  const std::size_t w = 200;
  for (std::size_t i = 0; i + w < log.rows(); ++i) {
    v_peak = std::max(v_peak, std::abs(log(i + w, "q7") - log(i, "q7")) / (w * kTick));
  }
  for (std::size_t i = 1; i < log.rows(); ++i) {
    step_max = std::max(step_max, std::abs(log(i, "q7") - log(i - 1, "q7")));
  }
  CHECK(v_peak > 1.8);  // [rad/s], of the trajectory's 2.0
  // The stalls show in the log as steps of several ticks' motion, above one tick's jump
  // limit, 3 x 2.5 rad/s (URDF) x 1 ms: what used to be flagged as an encoder jump.
  CHECK(step_max > 3 * 2.5 * kTick);
  for (std::size_t i = 0; i < log.rows(); ++i) {
    INFO("t = " << log(i, "t") << ": " << log.state[i] << " " << log.fault[i]);
    REQUIRE(log.fault[i].empty());
    REQUIRE(log.state[i] != "Failure");
  }
  CHECK(log.state[log.rows() - 1] == "Active.HoldPose");
  CHECK(std::abs(log(log.rows() - 1, "q7") - (-98.0 * M_PI / 180.0)) < 0.3 * M_PI / 180.0);

  const nlohmann::json s = summaryOf(out);
  CHECK(s["passed"] == true);
  CHECK(s["hal_lockstep_broken"] == false);         // not lockstep: stalls are the link's business
  CHECK(s["link"]["no_new_data"].get<int>() >= 3);  // at least one empty tick per stall
  CHECK(s["link"]["timeouts"] == 0);
}

TEST_CASE("HIL in lockstep: a state that never comes fails the run, it is not passed") {
  const std::string file = scenarioPath("joint_hold.yaml");
  SECTION("an intact lockstep passes") {
    Emulator emulator(tmpDir(), "lockstep_ok", "--lockstep --scenario " + file);
    const fs::path out = tmpDir() / "lockstep_ok";
    const CommandResult r = runRemedi("run " + file + " --hal " + emulator.hal() +
                                      " --quiet --set duration=1.5 --out " + out.string());
    INFO(r.err);
    CHECK(r.status == 0);
    const nlohmann::json s = summaryOf(out);
    CHECK(s["passed"] == true);
    CHECK(s["hal_lockstep_broken"] == false);
    CHECK(s["metrics"]["hal_errors"] == 0);
  }
  SECTION("the board withholds one state: lockstep broken, exit 1, the reason recorded") {
    Emulator emulator(tmpDir(), "lockstep_broken",
                      "--lockstep --withhold-states 200:1 --scenario " + file);
    const fs::path out = tmpDir() / "lockstep_broken";
    const CommandResult r = runRemedi("run " + file + " --hal " + emulator.hal() +
                                      " --quiet --set duration=1.5 --out " + out.string());
    INFO(r.err);
    CHECK(r.status == 1);
    CHECK(r.err.find("lockstep broken") != std::string::npos);
    const nlohmann::json s = summaryOf(out);
    CHECK(s["passed"] == false);
    CHECK(s["hal_lockstep_broken"] == true);
    CHECK(s["hal_lockstep_error"].get<std::string>().find(
              "lockstep broken: expected the state echoing command") != std::string::npos);
    CHECK(s["metrics"]["hal_errors"].get<int>() >= 1);
    // The expectations themselves may all hold (joint_hold's): the verdict is the link's.
    CHECK(s["link"]["timeouts"] == 1);
  }
}
