// The doctor's side of a run (TeleopDriver, scenarios/src/teleop.cpp) against the PC's
// TeleopSlave with a scripted arm (its state, tip pose and F/T force): the force rendered on
// the dummy once the slave is not coupled (issue 12, item 5).
// The oracle is the channel's own timing, not the code's output: the slave's flag leaves
// with the next slave message and takes at most latency + jitter to arrive; from then on
// f_s* must be exactly zero, whatever f_s the slave measures (here a steady 8 N contact, and
// the -50 N jolt of the brakes after a Failure).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "remedi/controller/kinematics.hpp"
#include "remedi/controller/teleop_slave.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/teleop.hpp"

using namespace remedi;
using namespace remedi::scenarios;
namespace fs = std::filesystem;

namespace {

Scenario loadText(const std::string& name, const std::string& text) {
  const fs::path dir =
      fs::temp_directory_path() / ("remedi_teleop_ff_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  LoadOptions opt;
  opt.root = REMEDI_TEST_ROOT;
  return loadScenario(p.string(), opt);
}

struct Script {
  std::string channel;   // the master: channel mapping
  double latency = 0.0;  // [s], both ways
  double jitter = 0.0;   // [s]
};

// Steps the driver as the runner does, with Remote Examination until t_exit [s] (then a
// Failure: the state the PC knew at the end of the last tick) and the pedal released at
// t_pedal_up [s]. From the first tick at which the slave is not coupled, plus latency +
// jitter + 1 (the flag leaves with the next slave message; with no latency the master end,
// which runs first, sees it a tick later), f_s* must be exactly zero.
void run(const Script& s, double t_exit, double t_pedal_up) {
  const std::string pedal_up =
      t_pedal_up < 10 ? "    - {t: " + std::to_string(t_pedal_up) + ", pedal: false}\n" : "";
  const Scenario sc = loadText("ff.yaml", "duration: 2\nmaster:\n  channel: " + s.channel +
                                              "\n  hand:\n"
                                              "    - {t: 0, pedal: false}\n"
                                              "    - {t: 0.1, pedal: true}\n" +
                                              pedal_up);
  KinematicsData zero;
  forwardKinematics(*sc.model, Vector7d::Zero(), zero);
  TeleopDriver teleop(sc.master);
  TeleopSlave pc(zero.X_S0_P.linear(), teleopSlaveParams(sc.master), 0.001);
  Isometry3d X = Isometry3d::Identity();
  X.translation() = Vector3d(0.6, 0.0, 0.3);
  X.linear() = zero.X_S0_P.linear();
  const auto ticks = [](double t) { return static_cast<int>(std::lround(t * 1000.0)); };
  const int k_exit = t_exit < 10.0 ? ticks(t_exit) : 1000000;
  const int lag = std::max(1, ticks(s.latency)) + ticks(s.jitter) + 1;
  int k_uncoupled = -1;
  bool felt = false;
  for (int k = 0; k <= 1500; ++k) {
    const double t = k * 0.001;
    const bool remote = k <= k_exit;  // the Failure's tick: the driver sees it from the next
    // The slave's F/T: the contact, then the brakes' jolt, pointing away from the patient.
    const Vector3d f_s = k <= k_exit + 1 ? Vector3d(0, 0, 8) : Vector3d(30, -30, -28);
    pc.step(t, teleop.toArm(t), X, f_s, remote);  // as ArmController::step runs it
    const TeleopTick& tk = teleop.fromArm(t, pc);
    if (tk.coupled && tk.f_feedback_M0.norm() > 5.0) felt = true;
    if (k_uncoupled < 0 && felt && !tk.coupled) k_uncoupled = k;
    if (k_uncoupled >= 0) {
      INFO("tick " << k << ", uncoupled from " << k_uncoupled);
      REQUIRE_FALSE(tk.coupled);
      if (k >= k_uncoupled + lag) REQUIRE(tk.f_feedback_M0 == Vector3d::Zero());
    }
  }
  REQUIRE(felt);  // the contact was on the dummy while coupled
  REQUIRE(k_uncoupled >= 0);
  if (t_exit < t_pedal_up) CHECK(k_uncoupled == k_exit + 1);
}

}  // namespace

TEST_CASE("After a Failure with the pedal down, the dummy renders nothing within the latency") {
  for (const Script& s : {Script{"{mode: direct}", 0.0, 0.0},
                          Script{"{mode: direct, latency_ms: 20, jitter_ms: 5}", 0.02, 0.005},
                          Script{"{mode: wave, latency_ms: 50, jitter_ms: 5}", 0.05, 0.005},
                          Script{"{mode: wave}", 0.0, 0.0}}) {
    INFO(s.channel);
    run(s, 0.8, 1e9);
  }
}

TEST_CASE("After the pedal is released, the dummy renders nothing within the latency") {
  for (const Script& s : {Script{"{mode: direct, latency_ms: 20, jitter_ms: 5}", 0.02, 0.005},
                          Script{"{mode: wave, latency_ms: 50, jitter_ms: 5}", 0.05, 0.005}}) {
    INFO(s.channel);
    run(s, 1e9, 0.8);
  }
}
