// Issue 15, section 7: the fault kinds a real arm has, each run as a user runs it (remedi
// run scenarios/faults_*.yaml) and judged here from log.csv alone, independently of the
// runner's expectations: the detection tick recomputed from the raw columns where the log
// has them (q, ftraw, f, estop), and the safe state proven joint by joint from the
// per-joint columns drive_j1..7 and brake_j1..7 one tick after the detection.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "support/log_csv.hpp"
#include "support/run_command.hpp"

using Catch::Matchers::Contains;
using remedi::test::Log;
using remedi::test::readLog;
using remedi::test::runRemedi;
using remedi::test::slurp;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

fs::path tmpDir() {
  static const fs::path dir =
      fs::temp_directory_path() / ("remedi_cli_faults_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string scenarioPath(const std::string& name) {
  return std::string(REMEDI_TEST_ROOT) + "/scenarios/" + name;
}

std::string writeFile(const std::string& name, const std::string& text) {
  const fs::path p = tmpDir() / name;
  std::ofstream(p) << text;
  return p.string();
}

// Runs a scenario (its own expectations must pass: exit 0 unless told) and reads its log.
Log run(const std::string& file, const std::string& out_name, int expected_status = 0) {
  const fs::path out = tmpDir() / out_name;
  const auto r = runRemedi("run " + file + " --out " + out.string() + " --quiet --no-report");
  INFO(out_name << ": " << r.err);
  REQUIRE(r.status == expected_status);
  return readLog(out / "log.csv");
}

std::string jointCol(const char* prefix, int j) {
  return std::string(prefix) + std::to_string(j + 1);
}

// Every joint's drive off and brake on in row r, from the per-joint columns.
bool allSafe(const Log& log, std::size_t r) {
  for (int j = 0; j < 7; ++j) {
    if (log(r, jointCol("drive_j", j)) != 0.0 || log(r, jointCol("brake_j", j)) != 1.0)
      return false;
  }
  return true;
}

// The first row whose fault column reads `name`; rows() if none.
std::size_t detection(const Log& log, const std::string& name) {
  return log.first(0, [&](std::size_t r) { return log.fault[r] == name; });
}

// The safe state within one tick of detection row d, and kept to the end of the log; the
// fault latched and the state Failure from d on.
void requireSafeFrom(const Log& log, std::size_t d, const std::string& fault) {
  REQUIRE(d + 1 < log.rows());
  CHECK(log.state[d] == "Failure");
  for (std::size_t r = d + 1; r < log.rows(); ++r) {
    INFO("row " << r << " t = " << log(r, "t"));
    REQUIRE(allSafe(log, r));
    REQUIRE(log.fault[r] == fault);
    REQUIRE(log.state[r] == "Failure");
  }
  // And the old summary columns agree with the per-joint ones.
  CHECK(log(d + 1, "drives") == 0.0);
  CHECK(log(d + 1, "brakes") == 1.0);
}

// No fault before row `until`.
void requireNoFaultBefore(const Log& log, std::size_t until) {
  for (std::size_t r = 0; r < until && r < log.rows(); ++r) {
    INFO("row " << r);
    REQUIRE(log.fault[r].empty());
  }
}

}  // namespace

TEST_CASE("the log has per-joint drive and brake columns that agree with drives and brakes",
          "[cli][faults]") {
  // faults_drive: joint 3's drive faults at 0.5 s; in Hold Pose before, every joint driven.
  const Log log = run(scenarioPath("faults_drive.yaml"), "columns");
  for (std::size_t r = 0; r < log.rows(); ++r) {
    bool all_enabled = true, any_brake = false;
    for (int j = 0; j < 7; ++j) {
      const double d = log(r, jointCol("drive_j", j)), b = log(r, jointCol("brake_j", j));
      REQUIRE((d == 0.0 || d == 1.0));
      REQUIRE((b == 0.0 || b == 1.0));
      all_enabled = all_enabled && d == 1.0;
      any_brake = any_brake || b == 1.0;
    }
    REQUIRE(log(r, "drives") == (all_enabled ? 1.0 : 0.0));
    REQUIRE(log(r, "brakes") == (any_brake ? 1.0 : 0.0));
  }
  // Before the fault every joint is driven and released; one tick after the detection every
  // joint is off and braked, which `drives` (all enabled) and `brakes` (any) alone did not say.
  const std::size_t d = detection(log, "drive_fault:j3");
  REQUIRE(d == log.at(0.501));
  for (int j = 0; j < 7; ++j) {
    CHECK(log(log.at(0.4), jointCol("drive_j", j)) == 1.0);
    CHECK(log(log.at(0.4), jointCol("brake_j", j)) == 0.0);
  }
  requireSafeFrom(log, d, "drive_fault:j3");
}

TEST_CASE("a cut e-stop wire reads pressed (active-low input): Failure within a tick",
          "[cli][faults]") {
  const Log log = run(scenarioPath("faults_estop_wire_cut.yaml"), "estop_wire_cut");
  // Nobody presses the button (the scenario has no input event): the input reads pressed
  // from the first state after the cut, and only from then.
  const std::size_t cut = log.at(0.5);
  for (std::size_t r = 0; r <= cut; ++r) REQUIRE(log(r, "estop") == 0.0);
  for (std::size_t r = cut + 1; r < log.rows(); ++r) REQUIRE(log(r, "estop") == 1.0);
  const std::size_t d = detection(log, "emergency_button");
  CHECK(d == cut + 1);  // the first tick the PC sees the state after the cut
  requireNoFaultBefore(log, d);
  requireSafeFrom(log, d, "emergency_button");
}

TEST_CASE("a brake that slips: the braked joint's sag is detected, every joint off and braked",
          "[cli][faults]") {
  const Log log = run(scenarioPath("faults_brake_slip.yaml"), "brake_slip");
  // Where joint 2's brake caught it: the first row of the brake engaged after SHUTDOWN.
  const std::size_t engaged =
      log.first(log.at(0.2), [&](std::size_t r) { return log(r, "brake_j2") == 1.0; });
  REQUIRE(engaged < log.rows());
  const double q_caught = log(engaged, "q2");
  // The first row the sag passes 0.01 rad (monitoring.brake_slip_limit), from q2 alone.
  const std::size_t over =
      log.first(engaged, [&](std::size_t r) { return std::abs(log(r, "q2") - q_caught) > 0.01; });
  REQUIRE(over < log.rows());
  const std::size_t d = detection(log, "brake_slip:j2");
  CHECK(d == over);  // detected in the tick the sag shows
  requireNoFaultBefore(log, d);
  requireSafeFrom(log, d, "brake_slip:j2");
  // What Failure does for a failed brake (docs/decision-maker.md): nothing holds joint 2, it
  // keeps sagging, while every other joint stays where its brake caught it.
  const std::size_t end = log.rows() - 1;
  CHECK(std::abs(log(end, "q2") - q_caught) > 0.1);
  for (int j : {0, 2, 3, 4, 5, 6}) {
    const std::string q = jointCol("q", j);
    CHECK(std::abs(log(end, q) - log(engaged, q)) < 0.002);
  }
  WARN("brake_slip: engaged t = " << log(engaged, "t") << " s, detected t = " << log(d, "t")
                                  << " s, joint 2 sagged " << std::abs(log(end, "q2") - q_caught)
                                  << " rad by t = " << log(end, "t") << " s");
}

TEST_CASE("power loss and reboot: board_silent, the arm stays off after the board comes back",
          "[cli][faults]") {
  const Log log = run(scenarioPath("faults_power_loss.yaml"), "power_loss");
  const std::size_t loss = log.at(0.5);
  const std::size_t d = detection(log, "board_silent");
  // The last state came before the loss; 10 ticks of silence are allowed
  // (board_timeout_ticks), the 11th is the fault.
  CHECK(d > loss);
  CHECK(d <= loss + 12);
  requireNoFaultBefore(log, d);
  requireSafeFrom(log, d, "board_silent");
  // The board came back (0.7 s): its encoders from a new arbitrary zero, the angles the PC
  // reads jump. The PC did not resume: requireSafeFrom() held to the end, after the reboot.
  const std::size_t back = log.at(0.75);
  double jump = 0.0;
  for (int j = 0; j < 7; ++j) {
    const std::string q = jointCol("q", j);
    jump = std::max(jump, std::abs(log(back, q) - log(loss, q)));
  }
  CHECK(jump > 0.05);
  WARN("power_loss: detected " << (d - loss) << " ticks after the loss");
}

TEST_CASE("an unplugged F/T cable (zeros, no status) is caught as a frozen signal",
          "[cli][faults]") {
  const Log log = run(scenarioPath("faults_ft_unplugged.yaml"), "ft_unplugged");
  const std::size_t zero = log.first(0, [&](std::size_t r) {
    for (const char* c : {"ftraw_fx", "ftraw_fy", "ftraw_fz", "ftraw_mx", "ftraw_my", "ftraw_mz"})
      if (log(r, c) != 0.0) return false;
    return true;
  });
  REQUIRE(zero == log.at(0.501));
  const std::size_t d = detection(log, "ft_frozen");
  // 20 unchanged samples after the first zero one (frozen_ticks = 20, models/controller.yaml).
  CHECK(d == zero + 20);
  requireNoFaultBefore(log, d);
  requireSafeFrom(log, d, "ft_frozen");
}

TEST_CASE("a drifting F/T is caught by the moment at the tip, long before 40 N", "[cli][faults]") {
  const Log log = run(scenarioPath("faults_ft_drift.yaml"), "ft_drift");
  // The first row whose processed moment at the tip passes 1 N m (tip_moment_limit),
  // from m_x..m_z.
  const std::size_t over = log.first(0, [&](std::size_t r) {
    const double x = log(r, "m_x"), y = log(r, "m_y"), z = log(r, "m_z");
    return std::sqrt(x * x + y * y + z * z) > 1.0;
  });
  REQUIRE(over < log.rows());
  const std::size_t d = detection(log, "ft_implausible");
  CHECK(d == over);
  requireNoFaultBefore(log, d);
  requireSafeFrom(log, d, "ft_implausible");
  // Nothing touched the probe (ground truth), and the apparent force was far below 40 N.
  for (std::size_t r = 0; r <= d; ++r) REQUIRE(log.norm3(r, "fc") == 0.0);
  CHECK(log.norm3(d, "f") < 15.0);
  WARN("ft_drift: ft_implausible at t = " << log(d, "t")
                                          << " s, apparent |f| = " << log.norm3(d, "f") << " N");
}

TEST_CASE("mis-homing: the home switch disagrees with the latched zero at the latch",
          "[cli][faults]") {
  const Log log = run(scenarioPath("faults_mis_homing.yaml"), "mis_homing");
  // The latch: the first tick in Homing where q4's zero moves (the angle jumps).
  const std::size_t latch = log.first(1, [&](std::size_t r) {
    return log.state[r - 1] == "Active.Homing" && std::abs(log(r, "q4") - log(r - 1, "q4")) > 0.01;
  });
  REQUIRE(latch < log.rows());
  // Joint 4's switch edge is at -137 deg (models/plant.yaml); the latched zero is 2 deg off,
  // so right at the edge the angle reads 2 deg below it.
  CHECK(log(latch, "q4") == Approx(-139.0 * kDeg).margin(0.2 * kDeg));
  const std::size_t d = detection(log, "homing_fault:j4");
  CHECK(d == latch);  // in the tick the PC sees the latch
  requireNoFaultBefore(log, d);
  requireSafeFrom(log, d, "homing_fault:j4");
}

TEST_CASE("motor over-temperature: the thermal trip within the model's own time bounds",
          "[cli][faults]") {
  const Log log = run(scenarioPath("faults_over_temperature.yaml"), "over_temperature");
  const std::size_t d = detection(log, "over_temperature:j2");
  REQUIRE(d < log.rows());
  requireNoFaultBefore(log, d);
  requireSafeFrom(log, d, "over_temperature:j2");
  // C dT/dt = P_copper + 800 W - (T - 25)/R with C = 15 J/K, R = 3 K/W, from 25 to 120 degC:
  // 1425 J. The copper losses are at most (80 N m / 8)^2 = 100 W (the torque limit), the
  // cooling at most 95 K / 3 K/W: the trip comes between 1425 / 900 and 1425 / (800 - 95/3)
  // seconds after the heat starts (t = 0.2 s), one tick later on the PC.
  const double after = log(d, "t") - 0.2;
  CHECK(after >= 1425.0 / 900.0);
  CHECK(after <= 1425.0 / (800.0 - 95.0 / 3.0) + 0.002);
  WARN("over_temperature: tripped " << after << " s after the heat started");
}

TEST_CASE("board link loss and latency within the supervision bound hold, total loss trips it",
          "[cli][faults]") {
  const Log log = run(scenarioPath("faults_board_link.yaml"), "board_link");
  // Half the states lost and every one 5 ms late: Hold Pose, no fault, the arm holds still.
  for (std::size_t r = log.at(0.3); r < log.at(0.6); ++r) {
    INFO("row " << r);
    REQUIRE(log.fault[r].empty());
    REQUIRE(log.state[r] == "Active.HoldPose");
    for (int j = 0; j < 7; ++j) {
      const std::string q = jointCol("q", j);
      REQUIRE(std::abs(log(r, q) - log(log.at(0.29), q)) < 1e-3);
    }
  }
  const std::size_t d = detection(log, "board_silent");
  CHECK(d > log.at(0.6));
  CHECK(d <= log.at(0.612));
  requireSafeFrom(log, d, "board_silent");
  WARN("board_link: total loss detected " << (d - log.at(0.6)) << " ticks after it began");
}

TEST_CASE("two faults at once: the first in monitoring's order is latched, safe within a tick",
          "[cli][faults]") {
  const Log log = run(scenarioPath("faults_two_at_once.yaml"), "two_at_once");
  const std::size_t d = log.at(0.501);
  // Both faults are in the state the PC reads at d: joint 5 no longer enabled, a NaN on fx.
  CHECK(log(d, "drive_j5") == 0.0);
  CHECK(std::isnan(log(d, "ftraw_fx")));
  CHECK(detection(log, "drive_fault:j5") == d);
  requireNoFaultBefore(log, d);
  requireSafeFrom(log, d, "drive_fault:j5");
}

TEST_CASE("a strong cough in contact passes 40 N: Failure, then the patient pushes on a braked arm",
          "[cli][faults]") {
  const Log log = run(scenarioPath("faults_patient_cough.yaml"), "patient_cough");
  // The first row the processed F/T passes 40 N, from f_x..f_z.
  const std::size_t over = log.first(0, [&](std::size_t r) { return log.norm3(r, "f") > 40.0; });
  REQUIRE(over < log.rows());
  const std::size_t d = detection(log, "contact_force");
  CHECK(d == over);
  requireNoFaultBefore(log, d);
  requireSafeFrom(log, d, "contact_force");
  // The finding: with every brake on, the cough goes on pushing the patient into the arm,
  // and the true force rises well past the 40 N after the arm stopped.
  double peak = 0.0;
  for (std::size_t r = d; r < log.rows(); ++r) peak = std::max(peak, log.norm3(r, "fc"));
  CHECK(peak > 50.0);
  WARN("patient_cough: contact_force at t = " << log(d, "t") << " s; the true force peaks at "
                                              << peak << " N after the Failure");
}

TEST_CASE("a milder cough and a shift of the patient are absorbed below 40 N", "[cli][faults]") {
  {
    const Log log = run(scenarioPath("faults_patient_shift.yaml"), "patient_shift");
    double peak = 0.0;
    for (std::size_t r = 0; r < log.rows(); ++r) {
      REQUIRE(log.fault[r].empty());
      peak = std::max(peak, log.norm3(r, "fc"));
    }
    CHECK(peak < 40.0);
    CHECK(peak > 20.0);  // the shift did push: the balance before it is 9-10 N
    CHECK(log.state[log.rows() - 1] == "Active.RemoteExamination");
  }
  {
    std::string text = slurp(scenarioPath("faults_patient_cough.yaml"));
    const std::string strong = "cough_mm: 40, pulse: 0.15";
    REQUIRE(text.find(strong) != std::string::npos);
    text.replace(text.find(strong), strong.size(), "cough_mm: 25, pulse: 0.2");
    text = text.substr(0, text.find("expect:"));
    const Log log = run(writeFile("mild_cough.yaml", text), "mild_cough");
    double peak = 0.0;
    for (std::size_t r = 0; r < log.rows(); ++r) {
      REQUIRE(log.fault[r].empty());
      peak = std::max(peak, log.norm3(r, "fc"));
    }
    CHECK(peak < 40.0);
    CHECK(log.state[log.rows() - 1] == "Active.RemoteExamination");
  }
}

TEST_CASE("a haptic device's encoder jump is caught at the PC, and the tip does not follow it",
          "[cli][faults]") {
  const Log log = run(scenarioPath("faults_haptic_jump.yaml"), "haptic_jump");
  // The jump in the master's own logged x_m (the device's report, M0 = S0 here): the first
  // step between two rows beyond 5 mm, a step no hand makes in 1 ms.
  auto xm = [&](std::size_t r) {
    return std::array<double, 3>{log(r, "xm_x"), log(r, "xm_y"), log(r, "xm_z")};
  };
  auto dist = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                     (a[2] - b[2]) * (a[2] - b[2]));
  };
  const std::size_t jump =
      log.first(1, [&](std::size_t r) { return dist(xm(r), xm(r - 1)) > 0.005; });
  REQUIRE(jump < log.rows());
  CHECK(dist(xm(jump), xm(jump - 1)) > 0.035);  // the scenario's 40 mm
  // The sample reaches the PC over the 20 ms link: detected in that tick.
  const std::size_t d = detection(log, "haptic_jump");
  CHECK(d == jump + 20);
  requireNoFaultBefore(log, d);
  requireSafeFrom(log, d, "haptic_jump");
  // The master now reports x_m 40 mm from where it was; the tip stays where it was when the
  // jump happened (breathing under a braked arm moves it by less than a millimetre).
  const std::size_t end = log.rows() - 1;
  CHECK(log(end, "xm_x") - log(jump - 1, "xm_x") > 0.035);
  for (std::size_t r = jump; r < log.rows(); ++r) {
    INFO("row " << r);
    REQUIRE(std::abs(log(r, "tip_x") - log(jump - 1, "tip_x")) < 0.003);
    REQUIRE(std::abs(log(r, "tip_y") - log(jump - 1, "tip_y")) < 0.003);
  }
  WARN("haptic_jump: the device jumped at t = " << log(jump, "t") << " s, detected at t = "
                                                << log(d, "t") << " s (link 20 ms)");
}

TEST_CASE("the new fault types' keys are checked with file:line errors", "[cli][faults]") {
  const auto refused = [](const std::string& name, const std::string& event,
                          const std::string& expected) {
    const std::string file = writeFile(name + ".yaml", "name: " + name +
                                                           "\nduration: 0.1\ninitial: "
                                                           "q_init_homed_enabled\ntimeline:\n  - " +
                                                           event + "\n");
    const auto r = runRemedi("run " + file + " --out " + (tmpDir() / name).string() + " --quiet");
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Contains(name + ".yaml:5") && Contains(expected));
  };
  refused("no_outage", "{t: 0, event: fault, type: power_loss}", "outage");
  refused("outage_elsewhere", "{t: 0, event: fault, type: drive, joint: 1, outage: 1}",
          "outage only with type: power_loss");
  refused("zero_offset", "{t: 0, event: fault, type: mis_homing, joint: 2, offset_deg: 0}",
          "an offset other than 0");
  refused("no_joint", "{t: 0, event: fault, type: brake_slip}", "the joint (1..7)");
  refused("link_nothing", "{t: 0, event: fault, type: board_link}", "at least one of loss, delay");
  refused("loss_range", "{t: 0, event: fault, type: board_link, loss: 2}", "loss");
  refused("no_pulse", "{t: 0, event: fault, type: patient_cough, cough_mm: 10}", "pulse");
  refused("drift_elsewhere", "{t: 0, event: fault, type: ft_nan, rate_N_s: 1}",
          "rate_N_s only with type: ft_drift");
  refused("haptic_no_master", "{t: 0, event: fault, type: haptic_jump, step_mm: [10, 0, 0]}",
          "a master: section");
  refused("haptic_zero", "{t: 0, event: fault, type: haptic_jump, step_m: [0, 0, 0]}",
          "a step other than [0, 0, 0]");
  refused("step_elsewhere", "{t: 0, event: fault, type: ft_nan, step_mm: [10, 0, 0]}",
          "only with type: haptic_jump");
  refused("heat_zero", "{t: 0, event: fault, type: over_temperature, joint: 2, heat_W: 0}",
          "heat_W");
}
