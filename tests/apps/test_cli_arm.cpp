// remedi run with the arm manager on the PC side, as a user runs it: the new vocabulary's
// errors (exit 2, file:line: key), --hal's, and every scenario of issues 5 and 6 with its
// acceptance recomputed here from log.csv, independently of the runner's expectations.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "support/log_csv.hpp"
#include "support/run_command.hpp"

using Catch::Matchers::Contains;
using remedi::test::Log;
using remedi::test::readLog;
using remedi::test::runRemedi;
using remedi::test::slurp;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;

fs::path tmpDir() {
  static const fs::path dir =
      fs::temp_directory_path() / ("remedi_cli_arm_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string writeFile(const std::string& name, const std::string& text) {
  const fs::path p = tmpDir() / name;
  std::ofstream(p) << text;
  return p.string();
}

std::string scenarioPath(const std::string& name) {
  return std::string(REMEDI_TEST_ROOT) + "/scenarios/" + name;
}

// Runs a scenario file into its own folder; returns the log (REQUIREs the exit status;
// -1: 0 or 1, for variants whose own expectations may or may not hold).
Log run(const std::string& file, const std::string& out_name, int expected_status = 0,
        const std::string& extra = "") {
  const fs::path out = tmpDir() / out_name;
  const auto r = runRemedi("run " + file + " --out " + out.string() + " --quiet " + extra);
  INFO(out_name << ": " << r.err);
  if (expected_status < 0) {
    REQUIRE(r.status <= 1);
  } else {
    REQUIRE(r.status == expected_status);
  }
  return readLog(out / "log.csv");
}

// A scenario of scenarios/ with its timeline extended by `extra_events` (YAML list items),
// written to the temporary folder: the same run with one more condition.
std::string variant(const std::string& scenario, const std::string& name, const std::string& after,
                    const std::string& insert) {
  std::string text = slurp(scenarioPath(scenario));
  const auto at = text.find(after);
  REQUIRE(at != std::string::npos);
  text.insert(at + after.size(), insert);
  text.replace(text.find("name: "), text.find('\n', text.find("name: ")) - text.find("name: "),
               "name: " + name);
  return writeFile(name + ".yaml", text);
}

// The unit step response of eq (8)/(9): m y'' + d y' + k y = k u.
double stepResponse(double m, double d, double k, double t) {
  const double wn = std::sqrt(k / m), z = d / (2.0 * std::sqrt(k * m));
  if (z < 1.0) {
    const double wd = wn * std::sqrt(1.0 - z * z);
    return 1.0 - std::exp(-z * wn * t) *
                     (std::cos(wd * t) + z / std::sqrt(1.0 - z * z) * std::sin(wd * t));
  }
  const double wp = wn * std::sqrt(z * z - 1.0);
  return 1.0 - std::exp(-z * wn * t) *
                   (std::cosh(wp * t) + z / std::sqrt(z * z - 1.0) * std::sinh(wp * t));
}

// Rotation angle between two unit quaternions [rad].
double angleBetween(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  const double dot = std::abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
  return 2.0 * std::acos(std::min(1.0, dot));
}
std::array<double, 4> quat(const Log& log, std::size_t r, const std::string& g) {
  return {log(r, g + "_qw"), log(r, g + "_qx"), log(r, g + "_qy"), log(r, g + "_qz")};
}

}  // namespace

TEST_CASE("Invalid arm-manager scenarios exit 2 naming file, line and key") {
  struct Case {
    std::string kind, text, message, detail;
  };
  const std::string tl = "duration: 2\ntimeline:\n  - t: 0\n";  // the event's keys from line 4
  const std::vector<Case> cases = {
      {"pc_side", "duration: 2\npc_side: robot\n", ":2: pc_side", "got 'robot'"},
      {"initial_state", "duration: 2\ninitial_state: Active.Sleeping\n", ":2: initial_state",
       "got 'Active.Sleeping'"},
      {"initial_state_unhomed", "duration: 2\ninitial: power_off\ninitial_state: Active.HoldPose\n",
       ":3: initial_state", "an unhomed arm"},
      {"initial_state_joint_level",
       "duration: 2\npc_side: joint_level\ninitial_state: Active.HoldPose\n", ":3: initial_state",
       "no initial_state"},
      {"rccs_unknown", tl + "    event: rccs\n    command: JUMP\n", ":5: timeline[0].command",
       "got 'JUMP'"},
      {"rccs_missing", tl + "    event: rccs\n", ":3: timeline[0].command", "the key is missing"},
      {"rccs_unknown_key", tl + "    event: rccs\n    command: HOLD\n    urgent: true\n",
       ":6: timeline[0].urgent", "unknown key"},
      {"reference_no_unit", tl + "    event: reference\n    offset: [0, 0, 1]\n    duration: 1\n",
       ":5: timeline[0].offset", "no unit"},
      {"reference_bad_unit",
       tl + "    event: reference\n    offset_cm: [0, 0, 1]\n    duration: 1\n",
       ":5: timeline[0].offset_cm", "got '_cm'"},
      {"reference_length", tl + "    event: reference\n    offset_mm: [0, 1]\n    duration: 1\n",
       ":5: timeline[0].offset_mm", "a list of 3"},
      {"reference_type", tl + "    event: reference\n    position_m: [0, a, 1]\n    duration: 1\n",
       ":5: timeline[0].position_m[1]", "got 'a'"},
      {"reference_both",
       tl + "    event: reference\n    offset_mm: [0, 0, 1]\n    position_mm: [0, 0, 1]\n"
            "    duration: 1\n",
       ":5: timeline[0].offset_mm", "both"},
      {"reference_nothing", tl + "    event: reference\n    duration: 1\n",
       ":3: timeline[0].position_<unit>", "at least one of"},
      {"reference_duration", tl + "    event: reference\n    offset_mm: [0, 0, 1]\n",
       ":3: timeline[0].duration", "the key is missing"},
      {"reference_off_grid",
       tl + "    event: reference\n    offset_mm: [0, 0, 1]\n    duration: 0.0005\n",
       ":6: timeline[0].duration", "1 ms grid"},
      {"reference_rotation_range",
       tl + "    event: reference\n    rotation_deg: [0, 200, 0]\n    duration: 0\n",
       ":5: timeline[0].rotation_deg[1]", "got '200'"},
      {"reference_quaternion",
       tl + "    event: reference\n    orientation: [1, 0.5, 0, 0]\n    duration: 0\n",
       ":5: timeline[0].orientation", "a norm of"},
      {"admittance_empty", tl + "    event: admittance\n", ":3: timeline[0].enabled",
       "at least one of"},
      {"admittance_negative", tl + "    event: admittance\n    mass_kg: -4\n",
       ":5: timeline[0].mass_kg", "got '-4'"},
      {"admittance_bool", tl + "    event: admittance\n    enabled: maybe\n",
       ":5: timeline[0].enabled", "true or false"},
      {"admittance_unit", tl + "    event: admittance\n    stiffness: 500\n",
       ":5: timeline[0].stiffness", "unknown key"},
      {"push_no_force", tl + "    event: push\n    duration: 1\n", ":3: timeline[0].force_N",
       "the key is missing"},
      {"push_unit", tl + "    event: push\n    force_kN: [0, 0, 1]\n", ":5: timeline[0].force_kN",
       "got '_kN'"},
      {"push_range", tl + "    event: push\n    force_N: [0, 0, 500]\n",
       ":5: timeline[0].force_N[2]", "got '500'"},
      {"push_duration", tl + "    event: push\n    force_N: [0, 0, 5]\n    duration: 0\n",
       ":6: timeline[0].duration", "got '0'"},
      {"tool_mass", tl + "    event: tool\n    mass_kg: 0\n    com_mm: [0, 0, 70]\n",
       ":5: timeline[0].mass_kg", "(0, 5]"},
      {"tool_com", tl + "    event: tool\n    mass_kg: 0.5\n", ":3: timeline[0].com_<unit>",
       "the key is missing"},
      {"tool_declare",
       tl + "    event: tool\n    mass_kg: 0.5\n    com_mm: [0, 0, 70]\n    declare: 1\n",
       ":7: timeline[0].declare", "true or false"},
      {"fault_type", tl + "    event: fault\n    type: gremlins\n", ":5: timeline[0].type",
       "got 'gremlins'"},
      {"fault_joint_missing", tl + "    event: fault\n    type: drive\n", ":3: timeline[0].joint",
       "the key is missing"},
      {"fault_joint_range", tl + "    event: fault\n    type: drive\n    joint: 8\n",
       ":6: timeline[0].joint", "got '8'"},
      {"fault_joint_extra", tl + "    event: fault\n    type: ft_nan\n    joint: 2\n",
       ":6: timeline[0].joint", "no joint"},
      {"fault_jump_missing", tl + "    event: fault\n    type: encoder_jump\n    joint: 2\n",
       ":3: timeline[0].jump_<unit>", "the key is missing"},
      {"fault_jump_unit",
       tl + "    event: fault\n    type: encoder_jump\n    joint: 2\n    jump: 2\n",
       ":7: timeline[0].jump", "no unit"},
      {"fault_jump_extra",
       tl + "    event: fault\n    type: drive\n    joint: 2\n    jump_deg: 2\n",
       ":7: timeline[0].jump_deg", "only with type: encoder_jump"},
      {"joint_event_on_arm_manager", tl + "    event: joint_hold\n", ":4: timeline[0].event",
       "joint events need pc_side: joint_level"},
      {"rccs_on_joint_level",
       "duration: 2\npc_side: joint_level\ntimeline:\n  - t: 0\n    event: rccs\n"
       "    command: HOLD\n",
       ":5: timeline[0].event", "needs pc_side: arm_manager"},
      {"controller_unknown", "duration: 2\ncontroller:\n  admitance: {mass: 3}\n",
       ":3: controller.admitance", "unknown key"},
      {"controller_range", "duration: 2\ncontroller:\n  admittance: {mass: -3}\n",
       ":3: controller.admittance.mass", "got '-3'"},
      {"controller_fraction", "duration: 2\ncontroller:\n  ik: {velocity_fraction: 1.5}\n",
       ":3: controller.ik.velocity_fraction", "got '1.5'"},
      {"controller_following",
       "duration: 2\ncontroller:\n  monitoring:\n"
       "    following_error_limit_deg: [1, 2]\n",
       ":4: controller.monitoring.following_error_limit_deg", "'firmware'"},
      {"controller_ticks", "duration: 2\ncontroller:\n  ft: {frozen_ticks: 2.5}\n",
       ":3: controller.ft.frozen_ticks", "a whole number"},
      {"state_name_arm",
       "duration: 2\nexpect:\n  - {signal: state, stat: visits, equals: JointLevel}\n",
       ":3: expect[0].equals", "pc_side arm_manager"},
      {"fault_name", "duration: 2\nexpect:\n  - {signal: fault, stat: never, equals: gremlins}\n",
       ":3: expect[0].equals", "got 'gremlins'"},
      {"fault_name_joint",
       "duration: 2\nexpect:\n  - {signal: fault, stat: never, equals: \"drive_fault:j9\"}\n",
       ":3: expect[0].equals", "':jN'"},
      {"latency_since",
       "duration: 2\nexpect:\n  - {signal: state, equals: Failure, stat: latency, within: 0.002}\n",
       ":3: expect[0].since", "the key is missing"},
      {"latency_within",
       "duration: 2\nexpect:\n  - {signal: state, equals: Failure, stat: latency, since: 1}\n",
       ":3: expect[0].within", "the key is missing"},
      {"since_signal",
       "duration: 2\nexpect:\n  - {signal: state, equals: Failure, stat: latency, within: 0.002,"
       " since: {signal: speed, above: 1}}\n",
       ":3: expect[0].since.signal", "got 'speed'"},
      {"since_per_joint",
       "duration: 2\nexpect:\n  - {signal: state, equals: Failure, stat: latency, within: 0.002,"
       " since: {signal: q, above_rad: 1}}\n",
       ":3: expect[0].since.signal", "not a per-joint signal"},
      {"since_unit",
       "duration: 2\nexpect:\n  - {signal: state, equals: Failure, stat: latency, within: 0.002,"
       " since: {signal: \"norm(f)\", above_Nm: 40}}\n",
       ":3: expect[0].since.above_Nm", "got '_Nm'"},
      {"when_missing",
       "duration: 2\nexpect:\n  - {signal: state, equals: Failure, stat: enters_only_when}\n",
       ":3: expect[0].when", "the key is missing"},
      {"when_elsewhere",
       "duration: 2\nexpect:\n  - {signal: state, equals: Failure, stat: stays,"
       " when: {signal: estop, above: 0.5}}\n",
       ":3: expect[0].when", "unless stat: enters_only_when"},
      {"in_order_scalar",
       "duration: 2\nexpect:\n  - {signal: state, stat: in_order, equals: Failure}\n",
       ":3: expect[0].equals", "a list of state names"},
      {"in_order_name",
       "duration: 2\nexpect:\n  - {signal: state, stat: in_order, equals: [Startup, Nap]}\n",
       ":3: expect[0].equals[1]", "got 'Nap'"},
      {"per_joint_latency",
       "duration: 2\nexpect:\n  - {signal: q, joints: 2, stat: stays, above_rad: 0}\n",
       ":3: expect[0].stat", "per-joint"},
      {"norm_group", "duration: 2\nexpect:\n  - {signal: \"norm(foo)\", stat: max, below_N: 1}\n",
       ":3: expect[0].signal", "got 'norm(foo)'"},
      {"distance_dims",
       "duration: 2\nexpect:\n  - {signal: \"distance(tip, f)\", stat: max, below_m: 1}\n",
       ":3: expect[0].signal", "got 'distance(tip, f)'"},
      {"norm_unit", "duration: 2\nexpect:\n  - {signal: \"norm(fc)\", stat: max, below_mm: 1}\n",
       ":3: expect[0].below_mm", "a unit of force"},
  };
  for (const auto& c : cases) {
    const std::string file = writeFile(c.kind + ".yaml", c.text);
    const auto out = tmpDir() / ("out_" + c.kind);
    const auto r = runRemedi("run " + file + " --out " + out.string());
    INFO(c.kind << ": " << r.err);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Contains(c.kind + ".yaml" + c.message) && Contains(c.detail));
    CHECK_FALSE(fs::exists(out / "log.csv"));  // nothing runs on invalid input
  }
}

TEST_CASE(
    "run with a bad --hal URL, plant-side events over a link, or a board that does not answer "
    "exits 2") {
  const std::string ok = writeFile("hal_ok.yaml", "name: hal_ok\nduration: 0.1\n");
  for (const std::string& url :
       {std::string("tcp://127.0.0.1:5005"), std::string("127.0.0.1:5005"),
        std::string("udp://127.0.0.1"), std::string("udp://:5005"),
        std::string("udp://127.0.0.1:0"), std::string("udp://127.0.0.1:99999"),
        std::string("udp://127.0.0.1:50x")}) {
    const auto r = runRemedi("run " + ok + " --hal " + url);
    INFO(url << ": " << r.err);
    CHECK(r.status == 2);
    CHECK_THAT(
        r.err,
        Contains("--hal") && (Contains("udp://HOST:PORT") || Contains("HOST:PORT")) &&
            Contains(url.substr(url.find("://") == std::string::npos ? 0 : url.find("://") + 3)));
  }
  // Plant-side events cannot act on a board behind a link: named by line and event.
  const std::string push =
      writeFile("hal_push.yaml",
                "name: hal_push\nduration: 1\ntimeline:\n  - {t: 0.5, event: rccs, command: HOLD}\n"
                "  - {t: 0.6, event: push, force_N: [0, 0, 5]}\n");
  const auto out = tmpDir() / "hal_push_out";
  auto r = runRemedi("run " + push + " --hal udp://127.0.0.1:9 --out " + out.string());
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("hal_push.yaml:5: timeline[1].event") && Contains("got 'push'"));
  CHECK_FALSE(fs::exists(out / "log.csv"));
  // Nobody listens on the discard port: the link start is never answered (1 s).
  const auto out2 = tmpDir() / "hal_silent_out";
  r = runRemedi("run " + ok + " --hal udp://127.0.0.1:9 --out " + out2.string());
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--hal udp://127.0.0.1:9") && Contains("127.0.0.1:9"));
  CHECK_FALSE(fs::exists(out2 / "log.csv"));
}

TEST_CASE("The joint-level scenarios keep their PC side and their numbers") {
  // The bench mode is explicit in the three joint_*.yaml (their logs are byte-identical to
  // the runner v1's: checked when the arm manager became the default).
  for (const char* s :
       {"joint_hold.yaml", "joint_tracking.yaml", "joint_tracking_no_friction_comp.yaml"}) {
    CHECK_THAT(slurp(scenarioPath(s)), Contains("pc_side: joint_level"));
  }
  const Log log = run(writeFile("bench.yaml", "pc_side: joint_level\nduration: 0.2\n"), "bench");
  CHECK(log.state[100] == "JointLevel");
  CHECK(std::isnan(log(100, "f_x")));
  CHECK(log.fault[100].empty());
}

TEST_CASE("admittance_step: x_sd follows eq (8), the tip follows x_sd") {
  const Log log = run(scenarioPath("admittance_step.yaml"), "admittance_step");
  const double t_step = 4.0, step = 0.05;
  const std::size_t k0 = log.at(t_step);
  const double x0 = log(k0 - 1, "sd_x"), y0 = log(k0 - 1, "sd_y"), z0 = log(k0 - 1, "sd_z");
  CHECK(log(k0 - 1, "ref_x") + step == Approx(log(k0, "ref_x")).margin(1e-9));  // one step
  double worst = 0.0, tip_during = 0.0, tip_after = 0.0, other = 0.0;
  for (std::size_t r = k0; r < log.rows(); ++r) {
    // The step acts from tick k0's update on: x_sd at row r is the response at r - k0 + 1.
    const double t = static_cast<double>(r - k0 + 1) * 1e-3;
    worst = std::max(worst, std::abs(log(r, "sd_x") - x0 - step * stepResponse(4, 63, 500, t)));
    other = std::max({other, std::abs(log(r, "sd_y") - y0), std::abs(log(r, "sd_z") - z0)});
    const double d = log.dist3(r, "tip", "sd");
    if (t <= 1.0) {
      tip_during = std::max(tip_during, d);
    } else {
      tip_after = std::max(tip_after, d);
    }
  }
  INFO("x_sd vs eq (8): " << 100 * worst / step << " % of the step; other axes " << other * 1e3
                          << " mm; tip - x_sd during " << tip_during * 1e3 << " mm, after "
                          << tip_after * 1e3 << " mm");
  CHECK(worst < 0.03 * step);
  CHECK(other < 0.002);
  CHECK(tip_during < 0.003);
  // Issue 5's 0.2 mm after the step (seeds 1-20: tests/apps/test_cli_seeds.cpp).
  CHECK(tip_after < 0.0002);
}

TEST_CASE("admittance_step without the board's friction relay: the tip within 0.2 mm after") {
  const std::string file = variant("admittance_step.yaml", "admittance_step_nofc", "timeline:\n",
                                   "  - {t: 0, event: features, friction_compensation: false}\n");
  const Log log = run(file, "admittance_step_nofc", -1);
  double tip_after = 0.0;
  for (std::size_t r = log.at(5.5); r < log.rows(); ++r) {
    tip_after = std::max(tip_after, log.dist3(r, "tip", "sd"));
  }
  INFO("tip - x_sd from 1.5 s after the step: " << tip_after * 1e3 << " mm");
  CHECK(tip_after < 0.0002);
}

TEST_CASE("admittance_step_rotation: R_sd follows eq (9) for a 10 deg step") {
  const Log log = run(scenarioPath("admittance_step_rotation.yaml"), "admittance_step_rotation");
  const std::size_t k0 = log.at(4.0);
  const auto q0 = quat(log, k0 - 1, "sd");
  const double step = 10.0 * kPi / 180.0;
  CHECK(angleBetween(quat(log, k0 - 1, "ref"), quat(log, k0, "ref")) == Approx(step).margin(1e-7));
  double worst = 0.0;
  for (std::size_t r = k0; r < log.rows(); ++r) {
    const double t = static_cast<double>(r - k0 + 1) * 1e-3;
    const double angle = angleBetween(q0, quat(log, r, "sd"));
    worst = std::max(worst, std::abs(angle - step * stepResponse(0.04, 1.3, 10, t)));
  }
  INFO("R_sd vs eq (9): " << 100 * worst / step << " % of the step");
  CHECK(worst < 0.03 * step);
}

TEST_CASE("press_abdomen: steady contact, the F/T agrees with the ground truth") {
  const Log log = run(scenarioPath("press_abdomen.yaml"), "press_abdomen");
  const double K = 500.0;
  const double ratio = remedi::test::equilibriumRatio(log, K, log.rows() - 500, log.rows());
  double ft_error = 0.0, f_min = 1e9, f_max = 0.0;
  for (std::size_t r = log.rows() - 500; r < log.rows(); ++r) {
    ft_error = std::max(ft_error, log.dist3(r, "f", "fc"));
    f_min = std::min(f_min, log.norm3(r, "fc"));
    f_max = std::max(f_max, log.norm3(r, "fc"));
  }
  INFO("|f_s + K (x_d - x_sd)| / (5 % |f| + 0.2 N) up to "
       << ratio << "; |f - fc| up to " << ft_error << " N; |fc| in [" << f_min << ", " << f_max
       << "] N");
  CHECK(ft_error < 0.5);
  CHECK(f_min > 5.0);
  CHECK(f_max < 20.0);
  // Issue 5 asks ratio < 1 (seeds 1-20: tests/apps/test_cli_seeds.cpp).
  CHECK(ratio < 1.0);
}

TEST_CASE("press_abdomen without the board's friction relay meets the equilibrium exactly") {
  const std::string file = variant("press_abdomen.yaml", "press_abdomen_nofc", "timeline:\n",
                                   "  - {t: 0, event: features, friction_compensation: false}\n");
  const Log log = run(file, "press_abdomen_nofc", -1);
  double ratio = 0.0;
  for (std::size_t r = log.rows() - 500; r < log.rows(); ++r) {
    double res2 = 0.0, f2 = 0.0;
    for (const char* c : {"x", "y", "z"}) {
      const std::string s(c);
      const double f = log(r, "f_" + s);
      const double res = f + 500.0 * (log(r, "ref_" + s) - log(r, "sd_" + s));
      res2 += res * res;
      f2 += f * f;
    }
    ratio = std::max(ratio, std::sqrt(res2) / (0.05 * std::sqrt(f2) + 0.2));
  }
  INFO("equilibrium residual ratio " << ratio);
  CHECK(ratio < 1.0);
}

TEST_CASE("overpush: the ground-truth contact force never exceeds 40 N") {
  const Log log = run(scenarioPath("overpush.yaml"), "overpush");
  double f_max = 0.0;
  for (std::size_t r = 0; r < log.rows(); ++r) f_max = std::max(f_max, log.norm3(r, "fc"));
  const std::size_t end = log.rows() - 1;
  INFO("max |fc| " << f_max << " N; x_d " << log(end, "ref_z") << " m, tip " << log(end, "tip_z"));
  CHECK(f_max < 40.0);
  CHECK(f_max > 0.8 * 22.0);  // it does press (at F_cap = 22 N, issue 12)
  // x_d 10 cm past the skin: below the skin's (indented) surface by more than 9 cm
  CHECK(log(end, "ref_z") < log(end, "tip_z") + log(end, "indent") - 0.09);
}

TEST_CASE("startup_to_hold passes the five states in order") {
  const Log log = run(scenarioPath("startup_to_hold.yaml"), "startup_to_hold");
  std::vector<std::string> runs;
  for (const auto& s : log.state) {
    if (runs.empty() || runs.back() != s) runs.push_back(s);
  }
  const std::vector<std::string> expected = {"Startup", "Active.WaitForArmUnsecure",
                                             "Active.Homing", "Active.GoToInitPose",
                                             "Active.HoldPose"};
  CHECK(runs == expected);
  // Homing starts only once the arm reads unlocked, and never fast (0.05 rad/s).
  const std::size_t homing =
      log.first(0, [&](std::size_t r) { return log.state[r] == "Active.Homing"; });
  REQUIRE(homing < log.rows());
  CHECK(log(homing, "arm_secured") == 0.0);
  const std::size_t go =
      log.first(homing, [&](std::size_t r) { return log.state[r] == "Active.GoToInitPose"; });
  // The reference moves at the homing speed, 0.05 rad/s = 50 urad per tick, except once per
  // joint when its offset latches (its zero moves by the unknown power-up offset).
  int latches = 0;
  for (std::size_t r = homing + 1; r < go; ++r) {
    for (int j = 1; j <= 7; ++j) {
      const std::string c = "qd" + std::to_string(j);
      const double step = std::abs(log(r, c) - log(r - 1, c));
      if (step > 0.05 * 1e-3 + 1e-9) ++latches;
    }
  }
  CHECK(latches <= 7);
}

TEST_CASE("estop_in_contact: Failure, drives 0, brakes 1 within 2 ms of the button, for good") {
  const Log log = run(scenarioPath("estop_in_contact.yaml"), "estop_in_contact");
  const std::size_t button = log.first(0, [&](std::size_t r) { return log(r, "estop") == 1.0; });
  REQUIRE(button < log.rows());
  CHECK(log.norm3(button - 1, "fc") > 5.0);  // pressing on the abdomen
  const std::size_t failure =
      log.first(0, [&](std::size_t r) { return log.state[r] == "Failure"; });
  const std::size_t safe = log.first(
      button, [&](std::size_t r) { return log(r, "drives") == 0.0 && log(r, "brakes") == 1.0; });
  INFO("button at row " << button << ", Failure at " << failure << ", drives off and brakes on at "
                        << safe);
  CHECK(failure >= button);
  CHECK(failure - button <= 2);
  CHECK(safe - button <= 2);
  for (std::size_t r = failure; r < log.rows(); ++r) {
    REQUIRE(log.state[r] == "Failure");
    REQUIRE(log.fault[r] == "emergency_button");
  }
  for (std::size_t r = safe; r < log.rows(); ++r) REQUIRE(log(r, "drives") == 0.0);
}

TEST_CASE("parking: Hold Pose, Parking, Rest Mode, entered only once the arm is secured") {
  const Log log = run(scenarioPath("parking.yaml"), "parking");
  std::vector<std::string> runs;
  for (const auto& s : log.state) {
    if (runs.empty() || runs.back() != s) runs.push_back(s);
  }
  REQUIRE(runs.size() >= 3);
  CHECK(runs[0] == "Active.HoldPose");
  CHECK(runs[1] == "Active.Parking");
  CHECK(runs[2] == "Active.RestMode");
  const std::size_t rest =
      log.first(0, [&](std::size_t r) { return log.state[r] == "Active.RestMode"; });
  const std::size_t secured =
      log.first(0, [&](std::size_t r) { return log(r, "arm_secured") == 1.0; });
  CHECK(rest >= secured);
  CHECK(log(rest, "arm_secured") == 1.0);
  // Known, reported: the brakes engaging on the limit-cycling wrist make the simulated F/T
  // read thousands of N, so Failure (ft_saturated) follows one tick later.
  if (runs.size() > 3)
    WARN("parking: after Rest Mode " << runs[3] << " (" << log.fault.back() << ")");
}

TEST_CASE("handlead: the probe moves along the push, stops when let go") {
  const Log log = run(scenarioPath("handlead.yaml"), "handlead");
  const std::size_t a = log.at(0.5), b = log.at(1.6), c = log.at(2.5);
  const double dx = log(b, "tip_x") - log(a, "tip_x"), dy = log(b, "tip_y") - log(a, "tip_y"),
               dz = log(b, "tip_z") - log(a, "tip_z");
  INFO("moved " << dx * 1e3 << ", " << dy * 1e3 << ", " << dz * 1e3 << " mm");
  CHECK(dy > 0.05);
  CHECK(std::abs(dx) < 0.1 * dy);
  CHECK(std::abs(dz) < 0.1 * dy);
  CHECK(std::abs(log(c, "tip_y") - log(log.at(1.7), "tip_y")) < 0.002);  // let go: it stops
  CHECK(log.state[c + 1] == "Active.HoldPose");
}

TEST_CASE("tool_change: with the new tool declared the F/T stays near zero when the probe tilts") {
  const Log log = run(scenarioPath("tool_change.yaml"), "tool_change");
  const std::string undeclared_file = variant("tool_change.yaml", "tool_change_undeclared",
                                              "com_mm: [0, 0, 90]", ", declare: false");
  const Log undeclared = run(undeclared_file, "tool_change_undeclared", -1);
  const double tilt = angleBetween(quat(log, log.at(1.4), "tip"), quat(log, log.at(3.5), "tip"));
  double f_declared = 0.0, f_undeclared = 1e9;
  for (std::size_t r = log.at(3.5); r < log.rows(); ++r) {
    f_declared = std::max(f_declared, log.norm3(r, "f"));
    f_undeclared = std::min(f_undeclared, undeclared.norm3(r, "f"));
  }
  INFO("tilt " << tilt * 180 / kPi << " deg; |f| after it up to " << f_declared
               << " N with the tool declared, at least " << f_undeclared << " N without");
  CHECK(tilt > 35.0 * kPi / 180.0);
  CHECK(f_declared < 0.5);
  CHECK(f_undeclared > 2.0);
}

TEST_CASE("Every monitored fault: Failure, drives off, brakes on within 2 ms, named, for good") {
  struct Case {
    const char* scenario;
    const char* fault;
    double inject;  // [s]
    double detect;  // the fault's detection after the injection, at most [s]
  };
  const std::vector<Case> cases = {
      {"faults_drive.yaml", "drive_fault:j3", 0.5, 0.002},
      {"faults_over_current.yaml", "over_current:j2", 0.5, 0.002},
      {"faults_encoder.yaml", "encoder_fault:j5", 0.5, 0.002},
      {"faults_encoder_jump.yaml", "encoder_jump:j4", 0.5, 0.002},
      {"faults_following_error.yaml", "following_error:j1", 0.5, 0.6},
      {"faults_joint_limit.yaml", "joint_limit:j2", 0.5, 0.3},
      {"faults_ft_saturated.yaml", "ft_saturated", 0.5, 0.002},
      {"faults_ft_nan.yaml", "ft_not_finite", 0.5, 0.002},
      {"faults_ft_frozen.yaml", "ft_frozen", 0.5, 0.021},
      {"faults_ft_error.yaml", "ft_sensor_error", 0.5, 0.002},
      {"faults_contact_force.yaml", "contact_force", 0.5, 0.01},
      {"faults_board_silent.yaml", "board_silent", 0.5, 0.012},
  };
  for (const Case& c : cases) {
    const std::string name = fs::path(c.scenario).stem().string();
    const Log log = run(scenarioPath(c.scenario), name);
    const std::size_t inject = log.at(c.inject);
    const std::size_t seen = log.first(0, [&](std::size_t r) { return !log.fault[r].empty(); });
    REQUIRE(seen < log.rows());
    const std::size_t failure =
        log.first(0, [&](std::size_t r) { return log.state[r] == "Failure"; });
    const std::size_t safe = log.first(
        seen, [&](std::size_t r) { return log(r, "drives") == 0.0 && log(r, "brakes") == 1.0; });
    INFO(name << ": injected at row " << inject << ", reported at " << seen << " ('"
              << log.fault[seen] << "'), Failure at " << failure << ", safe at " << safe);
    CHECK(log.fault[seen] == c.fault);
    CHECK(seen > inject);
    CHECK(static_cast<double>(seen - inject) * 1e-3 <= c.detect + 1e-9);
    CHECK(failure == seen);  // the decision maker acts in the tick monitoring sees it
    CHECK(safe - seen <= 2);
    if (c.detect <= 0.002) CHECK(safe - inject <= 2);  // within 2 ms of the fault itself
    bool stays = true;
    for (std::size_t r = failure; r < log.rows(); ++r) {
      stays = stays && log.state[r] == "Failure" && log.fault[r] == c.fault;
    }
    CHECK(stays);
    bool safe_stays = true;
    for (std::size_t r = safe; r < log.rows(); ++r) {
      safe_stays = safe_stays && log(r, "drives") == 0.0 && log(r, "brakes") == 1.0;
    }
    CHECK(safe_stays);
  }
}

TEST_CASE("A silent board: hal errors counted from the injection, and remedi run warns") {
  const fs::path out = tmpDir() / "board_silent_warn";
  const auto r =
      runRemedi("run " + scenarioPath("faults_board_silent.yaml") + " --out " + out.string());
  REQUIRE(r.status == 0);
  CHECK_THAT(r.err, Contains("ticks with JointsController errors, the first at t = 0.5"));
  const auto s = nlohmann::json::parse(slurp(out / "summary.json"));
  // The board is silent from t = 0.5 s to the end (1 s): every read from then on fails.
  CHECK(s["metrics"]["first_hal_error_s"].get<double>() == Approx(0.5).margin(0.0015));
  CHECK(s["metrics"]["hal_errors"].get<std::int64_t>() >= 499);
  const auto quiet = runRemedi("run " + scenarioPath("joint_hold.yaml") + " --out " +
                               (tmpDir() / "hold_no_warn").string() + " --set duration=0.2");
  CHECK(quiet.err.find("JointsController errors") == std::string::npos);
}

TEST_CASE("summary.json names the PC side - the resolved arm-manager scenario replays the log") {
  const fs::path a = tmpDir() / "replay_a", b = tmpDir() / "replay_b";
  REQUIRE(runRemedi("run " + scenarioPath("tool_change.yaml") + " --out " + a.string() + " --quiet")
              .status == 0);
  REQUIRE(runRemedi("run " + (a / "scenario.yaml").string() + " --out " + b.string() + " --quiet")
              .status == 0);
  CHECK(slurp(a / "log.csv") == slurp(b / "log.csv"));
  const std::string resolved = slurp(a / "scenario.yaml");
  CHECK_THAT(resolved, Contains("pc_side: arm_manager") &&
                           Contains("initial_state: Active.HoldPose") && Contains("event: tool") &&
                           Contains("com_m: [0, 0, 0.09]") && Contains("controller:") &&
                           Contains("stiffness: 500"));
  const auto summary = nlohmann::json::parse(slurp(a / "summary.json"));
  CHECK(summary["pc_side"] == "arm_manager");
  CHECK_FALSE(summary.contains("link"));
}
