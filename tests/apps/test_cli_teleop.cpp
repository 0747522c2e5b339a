// remedi run with a doctor on the master (issue 7), as a user runs it: the Fig. 11
// scenarios, eq (10), the delayed channel in both modes, and the master: section's errors.
// Every acceptance is recomputed here from log.csv (the tip's pose from the controller's
// FK, the dummy's position, the true contact force), not taken from the runner's checks.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>

#include "support/scenario_cli.hpp"

using Catch::Matchers::Contains;
using remedi::test::column3;
using remedi::test::Log;
using remedi::test::readLog;
using remedi::test::runRemedi;
using remedi::test::scenarioPath;
using remedi::test::slurp;
using remedi::test::tipRotation;
using remedi::test::Turn;
using remedi::test::turnBetween;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

fs::path tmpDir() {
  return remedi::test::tmpDirOf("remedi_cli_teleop");
}

Log run(const std::string& file, const std::string& out_name, const std::string& extra = "") {
  return remedi::test::runScenarioOk(tmpDir(), file, out_name, extra);
}

nlohmann::json summary(const std::string& out_name) {
  return nlohmann::json::parse(slurp(tmpDir() / out_name / "summary.json"));
}

double peakToPeak(const Log& log, double from, double to,
                  const std::function<double(std::size_t)>& f) {
  double lo = 1e300, hi = -1e300;
  for (std::size_t r = log.at(from); r <= log.at(to) && r < log.rows(); ++r) {
    lo = std::min(lo, f(r));
    hi = std::max(hi, f(r));
  }
  return hi - lo;
}

}  // namespace

TEST_CASE("fig11_incremental: the probe turns 180 deg about an axis far from its own X",
          "[cli][teleop][fig11]") {
  const Log log = run(scenarioPath("fig11_incremental.yaml"), "fig11_incremental");
  // After the lift (3.0 s) and before the turn (3.5 s) to the end (the turn ends at 7.5 s).
  const Turn t = turnBetween(log, log.at(3.4), log.rows() - 1);
  INFO("turn " << t.angle / kDeg << " deg, axis " << t.axis_to_probe / kDeg << " deg from X");
  CHECK(std::abs(t.angle / kDeg - 180.0) <= 10.0);
  CHECK(t.axis_to_probe / kDeg >= 60.0);
  // At the press the dummy's X (x of M0 = S0) and the probe's X (down) are 90 deg apart.
  const Eigen::Vector3d probe_x = tipRotation(log, log.at(1.0)).col(0);
  CHECK(std::acos(probe_x.dot(Eigen::Vector3d::UnitX())) / kDeg == Approx(90.0).margin(2.0));
}

TEST_CASE("fig11_mixed and fig11_direct_aligned: 180 deg about the probe's own X",
          "[cli][teleop][fig11]") {
  for (const char* name : {"fig11_mixed", "fig11_direct_aligned"}) {
    const Log log = run(scenarioPath(std::string(name) + ".yaml"), name);
    const Turn t = turnBetween(log, log.at(1.0), log.rows() - 1);
    INFO(name << ": turn " << t.angle / kDeg << " deg, axis " << t.axis_to_probe / kDeg
              << " deg from X");
    CHECK(std::abs(t.angle / kDeg - 180.0) <= 10.0);
    CHECK(t.axis_to_probe / kDeg <= 10.0);
    // Coupling without a jump: within 1 deg of the pre-press pose 0.3 s after the press.
    CHECK(turnBetween(log, log.at(0.9), log.at(1.3)).angle / kDeg < 1.0);
  }
}

TEST_CASE("fig11_direct_misaligned: never coupled, the probe stays while the dummy moves",
          "[cli][teleop][fig11]") {
  const Log log = run(scenarioPath("fig11_direct_misaligned.yaml"), "fig11_direct_misaligned");
  const std::size_t press = log.first(0, [&](std::size_t r) { return log(r, "pedal") == 1.0; });
  REQUIRE(press < log.rows());
  const Eigen::Vector3d tip0 = column3(log, press, "tip"), xm0 = column3(log, press, "xm");
  double moved = 0.0, turned = 0.0;
  for (std::size_t r = press; r < log.rows(); ++r) {
    CHECK(log(r, "coupled") == 0.0);
    moved = std::max(moved, (column3(log, r, "tip") - tip0).norm());
    turned = std::max(turned, turnBetween(log, press, r).angle);
  }
  INFO("tip moved " << moved * 1e3 << " mm, turned " << turned / kDeg << " deg");
  CHECK(moved < 1e-3);
  CHECK(turned < 1.0 * kDeg);
  CHECK((column3(log, log.rows() - 1, "xm") - xm0).norm() > 0.05);  // the dummy did move
  const auto s = summary("fig11_direct_misaligned")["teleop"];
  CHECK(s["couplings"] == 0);
  CHECK(s["refusals"] == 1);
  CHECK(s["last_sync_error_deg"].get<double>() > 40.0);
}

TEST_CASE("eq (10): after coupling the tip moves as the dummy times the scale", "[cli][teleop]") {
  // fig11_incremental's lift: 300 mm up in free space between 1.5 s and 3.0 s, compared
  // once settled (3.4-3.5 s, before the turn): while moving, the tip lags by design (the
  // admittance is the low-pass filter of eqs 4-5, f_c = 1.8 Hz).
  for (const double scale : {1.0, 0.5}) {
    const std::string name = "eq10_scale_" + std::to_string(scale);
    const Log log =
        run(scenarioPath("fig11_incremental.yaml"), name,
            "--set master.motion_scale=" + std::to_string(scale) + " --set duration=3.5");
    const std::size_t a = log.at(1.2);
    double worst = 0.0;
    for (std::size_t r = a; r < log.rows(); r += 10) {
      const Eigen::Vector3d d_tip = column3(log, r, "tip") - column3(log, a, "tip");
      const Eigen::Vector3d d_m = column3(log, r, "xm") - column3(log, a, "xm");
      // Settled at the end: the admittance lags a moving reference (eqs 4-5) by ~D/K v.
      if (log(r, "t") >= 3.4) worst = std::max(worst, (d_tip - scale * d_m).norm());
    }
    const double lifted = log(log.rows() - 1, "tip_z") - log(a, "tip_z");
    INFO("scale " << scale << ": lifted " << lifted * 1e3 << " mm, worst error " << worst * 1e3
                  << " mm");
    CHECK(lifted == Approx(0.3 * scale).margin(1e-3));
    CHECK(worst < 1e-3);
  }
}

TEST_CASE("100 ms delay: the wave channel stays stable where the direct one limit-cycles",
          "[cli][teleop][delay]") {
  const auto force = [](const Log& log) {
    return [&log](std::size_t r) { return log.norm3(r, "fc"); };
  };
  const Log wave = run(scenarioPath("teleop_delay_wave.yaml"), "teleop_delay_wave");
  const Log direct = run(scenarioPath("teleop_delay_direct.yaml"), "teleop_delay_direct");
  const double wave_p2p = peakToPeak(wave, 8.5, 12.0, force(wave));
  const double direct_p2p = peakToPeak(direct, 8.5, 12.0, force(direct));
  INFO("|fc| peak to peak in the last 3.5 s: wave " << wave_p2p << " N, direct " << direct_p2p
                                                    << " N");
  CHECK(wave_p2p < 3.0);
  CHECK(direct_p2p > 6.0);
  CHECK(direct_p2p > 3.0 * wave_p2p);
  for (const Log* log : {&wave, &direct}) {
    double f_max = 0.0;
    for (std::size_t r = 0; r < log->rows(); ++r) f_max = std::max(f_max, log->norm3(r, "fc"));
    CHECK(f_max < 40.0);
  }
  // Growth: the wave run's slave oscillation does not grow from the first half of the window
  // [5, 12] s to the second.
  const auto tip_z = [&wave](std::size_t r) { return wave(r, "tip_z"); };
  CHECK(peakToPeak(wave, 8.5, 12.0, tip_z) <= 1.2 * peakToPeak(wave, 5.0, 8.5, tip_z));

  // summary.json's numbers are the log's.
  for (const char* name : {"teleop_delay_wave", "teleop_delay_direct"}) {
    const Log& log = std::string(name) == "teleop_delay_wave" ? wave : direct;
    const auto t = summary(name)["teleop"];
    INFO(name << ": " << t.dump());
    CHECK(t["window_s"][0].get<double>() == 5.0);
    CHECK(t["force_p2p_halves_N"][1].get<double>() ==
          Approx(peakToPeak(log, 8.5, 12.0, force(log))).margin(1e-6));
    CHECK(t["slave_oscillation_p2p_halves_mm"][1].get<double>() ==
          Approx(1e3 * peakToPeak(log, 8.5, 12.0, [&](std::size_t r) { return log(r, "tip_z"); }))
              .margin(1e-5));
    CHECK(t["master_oscillation_p2p_halves_mm"][1].get<double>() ==
          Approx(1e3 * peakToPeak(log, 8.5, 12.0, [&](std::size_t r) { return log(r, "xm_z"); }))
              .margin(1e-5));
    CHECK(t["channel_mode"] == (std::string(name) == "teleop_delay_wave" ? "wave" : "direct"));
  }
}

TEST_CASE("Link outages: a short one is held, a long one is master_silent and Failure",
          "[cli][teleop][watchdog]") {
  const Log log = run(scenarioPath("teleop_link_loss.yaml"), "teleop_link_loss");
  // The short outage (6.0-6.2 s): no fault, the probe stays (within the breathing) and in
  // contact.
  const std::size_t first_fault =
      log.first(0, [&](std::size_t r) { return !log.fault[r].empty(); });
  REQUIRE(first_fault < log.rows());
  double z_lo = 1e9, z_hi = -1e9, f_min = 1e9;
  for (std::size_t r = log.at(6.0); r <= log.at(6.3); ++r) {
    z_lo = std::min(z_lo, log(r, "tip_z"));
    z_hi = std::max(z_hi, log(r, "tip_z"));
    f_min = std::min(f_min, log.norm3(r, "fc"));
  }
  CHECK(z_hi - z_lo < 3e-3);
  CHECK(f_min > 3.0);
  // The long outage from 9 s: the last message was sent just before 9 s and arrives 20 ms
  // later; 300 silent ticks after that, master_silent.
  const double t_fault = log(first_fault, "t");
  INFO("first fault " << log.fault[first_fault] << " at " << t_fault << " s");
  CHECK(log.fault[first_fault] == "master_silent");
  CHECK(t_fault >= 9.3);
  CHECK(t_fault <= 9.322);
  // Failure, drives off and brakes on within one tick of the detection.
  const std::size_t safe = log.first(first_fault, [&](std::size_t r) {
    return log.state[r] == "Failure" && log(r, "drives") == 0.0 && log(r, "brakes") == 1.0;
  });
  CHECK(safe - first_fault <= 2);
  CHECK(log.state.back() == "Failure");
  // Issue 12: after the Failure the dummy renders nothing (20 ms latency). The link is down
  // until 10 s: the master end times the silent slave out instead of keeping its last force.
  double first_bad = -1.0;
  CHECK(remedi::test::forceWhileUncoupled(log, 0.022, first_bad) == 0);
  INFO("first force while uncoupled at " << first_bad << " s");
  for (std::size_t r = log.at(9.1); r < log.rows(); ++r) REQUIRE(log.norm3(r, "fm") == 0.0);
}

TEST_CASE("teleop_failure_feedback: nothing on the dummy uncoupled - a refused command counted",
          "[cli][teleop][watchdog]") {
  const Log log = run(scenarioPath("teleop_failure_feedback.yaml"), "teleop_failure_feedback");
  // Wave channel, 50 ms + up to 5 ms each way: the clutch (3.5-4 s) and the Failure (6 s).
  double first_bad = -1.0;
  const std::size_t bad = remedi::test::forceWhileUncoupled(log, 0.057, first_bad);
  INFO(bad << " rows with a force while uncoupled, the first at " << first_bad << " s");
  CHECK(bad == 0);
  CHECK(log.norm3(log.at(3.4), "fm") > 1.5);  // felt while coupled
  CHECK(log.norm3(log.at(5.9), "fm") > 1.5);
  CHECK(log(log.at(6.0), "coupled") == 1.0);  // the Failure's own row, then uncoupled
  CHECK(log(log.at(6.001), "coupled") == 0.0);
  CHECK(log.state[log.at(6.0)] == "Failure");
  // What the stop looks like on the sensor: the probe is at rest in contact when the drives
  // go off and the brakes grip, so by equilibrium the raw sample (F/T frame, as the board sent
  // it) keeps the contact force and the tool's weight; the noise is about 0.05 N a channel.
  // (A brake modelled as a stiff viscous term made it jump by 284 N for one tick.)
  const auto raw = [&log](std::size_t r) {
    return Eigen::Vector3d(log(r, "ftraw_fx"), log(r, "ftraw_fy"), log(r, "ftraw_fz"));
  };
  double raw_jump = 0.0;
  for (std::size_t r = log.at(6.0); r <= log.at(6.01); ++r)
    raw_jump = std::max(raw_jump, (raw(r) - raw(log.at(5.99))).norm());
  INFO("raw F/T jump after the Failure: " << raw_jump << " N");
  CHECK(raw_jump < 1.0);
  // FK(q_sd): in Remote Examination the IK's q_sd puts the tip on x_sd (closed-loop IK);
  // with the drives off q_sd follows q, so FK(q_sd) is the measured tip, exactly.
  for (std::size_t r = log.at(1.0); r < log.at(6.0); r += 50) {
    INFO("t = " << log(r, "t"));
    CHECK(log.dist3(r, "fkqd", "sd") < 1e-3);
  }
  for (std::size_t r = log.at(6.01); r < log.rows(); r += 50)
    CHECK(log.dist3(r, "fkqd", "tip") == 0.0);
  // The dummy's orientation: the hand keeps euler (0, 0, 0), the identity quaternion.
  CHECK(log(log.at(3.0), "xm_qw") == 1.0);
  CHECK(log(log.at(3.0), "xm_qx") == 0.0);
  // The refused HAND_LEAD: the log's count steps at 5 s, summary.json lists it.
  CHECK(log(log.at(4.999), "rccs_refused") == 0.0);
  CHECK(log(log.at(5.0), "rccs_refused") == 1.0);
  CHECK(log(log.rows() - 1, "rccs_refused") == 1.0);
  const auto s = summary("teleop_failure_feedback");
  CHECK(s["rccs"]["refused"] == 1);
  REQUIRE(s["rccs"]["refused_commands"].size() == 1);
  CHECK(s["rccs"]["refused_commands"][0]["t"].get<double>() == 5.0);
  CHECK(s["rccs"]["refused_commands"][0]["command"] == "HAND_LEAD");
  CHECK(s["rccs"]["refused_commands"][0]["state"] == "Active.RemoteExamination");
  bool judged = false;
  for (const auto& e : s["expectations"]) {
    if (e["name"] != "one refused command in summary.json") continue;
    judged = true;
    CHECK(e["passed"] == true);
    CHECK(e["value"].get<double>() == 1.0);
  }
  CHECK(judged);
  // The same expectation the other way fails the run (exit 1), with its value.
  const fs::path out = tmpDir() / "refused_max0";
  const auto r =
      runRemedi("run " + scenarioPath("teleop_failure_feedback.yaml") + " --out " + out.string() +
                " --quiet --set 'expect=[{summary: rccs.refused, "
                "max: 0}, {summary: teleop.couplings, min: 2}]'");
  CHECK(r.status == 1);
  const auto s2 = nlohmann::json::parse(slurp(out / "summary.json"));
  REQUIRE(s2["expectations"].size() == 2);
  CHECK(s2["expectations"][0]["passed"] == false);
  CHECK(s2["expectations"][0]["value"].get<double>() == 1.0);
  CHECK(s2["expectations"][1]["passed"] == true);  // pressed at 0.5 s and 4 s
  CHECK(s2["expectations"][1]["value"].get<double>() == 2.0);
  // An unknown summary path is an input error: exit 2, file, line and key.
  const fs::path bad_file = tmpDir() / "bad_summary.yaml";
  std::ofstream(bad_file) << "name: bad_summary\nduration: 1\nexpect:\n"
                             "  - {summary: teleop.watchdog_trips, max: 0}\n";
  const auto rb = runRemedi("run " + bad_file.string() + " --out " + (tmpDir() / "bs").string());
  CHECK(rb.status == 2);
  CHECK_THAT(rb.err, Contains("bad_summary.yaml:4: expect[0].summary") && Contains("rccs.refused"));
}

TEST_CASE("master: errors name the file, line and key and exit 2", "[cli][teleop][errors]") {
  const auto bad = [](const std::string& name, const std::string& master) {
    const fs::path p = tmpDir() / (name + ".yaml");
    std::ofstream(p) << "name: " << name
                     << "\nduration: 1\ninitial: q_init_homed_enabled\nmaster:\n"
                     << master;
    return runRemedi("run " + p.string() + " --out " + (tmpDir() / name).string() + " --quiet");
  };
  auto r = bad("bad_method", "  orientation_method: sideways\n  hand:\n    - {t: 0}\n");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("bad_method.yaml:5: master.orientation_method") &&
                        Contains("incremental, direct or mixed") && Contains("sideways"));
  r = bad("bad_key", "  hand:\n    - {t: 0, pedals: true}\n");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("master.hand[0].pedals") && Contains("unknown key"));
  r = bad("bad_order", "  hand:\n    - {t: 1}\n    - {t: 0.5}\n");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("master.hand[1].t") && Contains("increasing"));
  r = bad("no_hand", "  orientation_method: mixed\n");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("master.hand"));
  {
    const fs::path p = tmpDir() / "link_no_master.yaml";
    std::ofstream(p) << "name: link_no_master\nduration: 1\ntimeline:\n"
                        "  - {t: 0.5, event: link, outage: 0.1}\n";
    const auto lr = runRemedi("run " + p.string() + " --out " + (tmpDir() / "lnm").string());
    CHECK(lr.status == 2);
    CHECK_THAT(lr.err,
               Contains("link_no_master.yaml:4: timeline[0].event") && Contains("master: section"));
  }
  r = bad("bad_latency", "  channel: {latency_ms: -5}\n  hand:\n    - {t: 0}\n");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("master.channel.latency_ms") && Contains(">= 0"));
}
