// remedi run as a user runs it: exit codes, messages, the three output files, determinism,
// replay, and the joint-level numbers recomputed here from log.csv, independently of the
// runner's own expectations.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "support/log_csv.hpp"
#include "support/run_command.hpp"

using Catch::Matchers::Contains;
using remedi::test::runRemedi;
using remedi::test::slurp;
using remedi::test::splitComma;
namespace fs = std::filesystem;

namespace {

fs::path tmpDir() {
  static const fs::path dir =
      fs::temp_directory_path() / ("remedi_cli_run_" + std::to_string(::getpid()));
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

// log.csv as columns of text.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    FAIL("no column " << name);
    return -1;
  }
  double num(std::size_t row, const std::string& name) const {
    return std::stod(rows[row][col(name)]);
  }
};

Csv readCsv(const fs::path& p) {
  std::ifstream in(p);
  Csv csv;
  std::string line;
  std::getline(in, line);
  csv.header = splitComma(line);
  while (std::getline(in, line)) csv.rows.push_back(splitComma(line));
  return csv;
}

// Per-joint RMS and max of |qd - q| over rows with t >= from, computed from the log.
struct ErrorStats {
  std::array<double, 7> rms{}, max_abs{};
};
ErrorStats followingError(const Csv& csv, double from) {
  ErrorStats s;
  std::array<double, 7> sum_sq{};
  int n = 0;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    if (csv.num(r, "t") < from - 1e-9) continue;
    for (int j = 0; j < 7; ++j) {
      const std::string i = std::to_string(j + 1);
      const double e = csv.num(r, "qd" + i) - csv.num(r, "q" + i);
      sum_sq[j] += e * e;
      s.max_abs[j] = std::max(s.max_abs[j], std::abs(e));
    }
    ++n;
  }
  for (int j = 0; j < 7; ++j) s.rms[j] = std::sqrt(sum_sq[j] / n);
  return s;
}

const char* kShortHold = R"(name: short_hold
duration: 0.3
pc_side: joint_level
expect:
  - name: small error
    signal: following_error
    stat: max_abs
    from: 0.1
    below_mrad: 0.5
)";

}  // namespace

TEST_CASE("Invalid scenarios exit 2 naming file and line and key") {
  struct Case {
    std::string kind, text, message, detail;
  };
  const std::vector<Case> cases = {
      {"unknown_key", "name: x\nduration: 1\nfoo: 3\n", ":3: foo", "unknown key"},
      {"wrong_type", "duration: ten\n", ":1: duration", "got 'ten'"},
      {"out_of_range",
       "duration: 1\ntimeline:\n  - t: 0\n    event: joint_sine\n    amplitude_deg: -3\n"
       "    frequency_hz: 0.2\n",
       ":5: timeline[0].amplitude_deg", "got '-3'"},
      {"missing_key", "name: x\n", ":1: duration", "the key is missing"},
      {"time_order",
       "duration: 2\ntimeline:\n  - t: 1\n    event: joint_hold\n  - t: 0.5\n"
       "    event: joint_hold\n",
       ":5: timeline[1].t", "time order"},
      {"after_end", "duration: 2\ntimeline:\n  - t: 3\n    event: joint_hold\n",
       ":3: timeline[0].t", "after the end"},
      {"unknown_initial", "duration: 2\ninitial: standing\n", ":2: initial.condition",
       "got 'standing'"},
      {"unknown_event", "duration: 2\ntimeline:\n  - t: 1\n    event: dance\n",
       ":4: timeline[0].event", "got 'dance'"},
      {"bad_unit",
       "duration: 2\ntimeline:\n  - t: 0\n    event: joint_sine\n    amplitude_grad: 3\n"
       "    frequency_hz: 0.2\n",
       ":5: timeline[0].amplitude_grad", "got '_grad'"},
      {"no_unit",
       "duration: 2\ntimeline:\n  - t: 0\n    event: joint_sine\n    amplitude: 3\n"
       "    frequency_hz: 0.2\n",
       ":5: timeline[0].amplitude", "got no unit"},
      {"joint_count", "duration: 2\ninitial:\n  condition: q_init_homed_off\n  q_deg: [1, 2, 3]\n",
       ":4: initial.q_deg", "got a list of 3"},
      {"joint_limits",
       "duration: 2\ntimeline:\n  - t: 0\n    event: joint_move\n    q_deg: [0, 0, 0, 30, 0, 0, "
       "0]\n"
       "    duration: 1\n",
       ":5: timeline[0].q_deg[3]", "joint 4's limits"},
      {"unknown_parameter", "duration: 2\nfirmware:\n  kp_positon: 3\n", ":3: firmware.kp_positon",
       "unknown key"},
      {"parameter_range",
       "duration: 2\nplant:\n  gear_ratio: [160, 160, 120, 120, 100, 100, 0.5]\n",
       ":3: plant.gear_ratio", "joint 7"},
      {"syntax", "duration: [2\n", ":2:", "syntax error"},
      {"motion_without_track",
       "duration: 2\npc_side: joint_level\ninitial: q_init_homed_off\ntimeline:\n  - t: 0\n"
       "    event: joint_hold\n",
       ":6: timeline[0].event", "mode track"},
      {"off_grid", "duration: 2.0005\n", ":1: duration", "1 ms grid"},
      {"unknown_signal", "duration: 2\nexpect:\n  - signal: speed\n    stat: max\n    below: 1\n",
       ":3: expect[0].signal", "got 'speed'"},
      {"window_after_end",
       "duration: 2\nexpect:\n  - signal: q1\n    stat: max\n    to: 3\n    below_rad: 1\n",
       ":5: expect[0].to", "got '3'"},
      {"duplicate_key", "duration: 2\nduration: 3\n", ":2: duration", "a second one"},
      // yaml-cpp stops reading at the less-indented line and then reports an empty document
      // there for ever; YAML::LoadAll collected them until memory ran out (fuzzer find).
      {"stuck_parser", "    duration: 2\n , seed: 1\n", ":2:2: (document)", "got a second one"},
      {"second_document", "duration: 2\n---\nseed: 1\n", ":", "got a second one"},
      {"bool_type",
       "duration: 2\ntimeline:\n  - t: 0\n    event: features\n    friction_compensation: yes\n",
       ":5: timeline[0].friction_compensation", "true or false"},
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

TEST_CASE("A missing file and bad options exit 2") {
  auto r = runRemedi("run " + (tmpDir() / "nonexistent.yaml").string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("nonexistent.yaml") && Contains("no such file"));

  const std::string file = writeFile("opts.yaml", kShortHold);
  r = runRemedi("run " + file + " --set duration=-1");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--set duration=-1: duration") && Contains("got '-1'"));
  r = runRemedi("run " + file + " --set duration");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--set duration") && Contains("KEY=VALUE"));
  r = runRemedi("run " + file + " --set plant.nope=1");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--set plant.nope=1: plant.nope") && Contains("unknown key"));
  r = runRemedi("run " + file + " --set plant.gear_ratio.7=0.5");
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Contains("--set plant.gear_ratio.7=0.5: plant.gear_ratio"));
  CHECK(runRemedi("run " + file + " --decimate 0").status == 2);
  CHECK(runRemedi("run " + file + " --seed minus").status == 2);
  CHECK(runRemedi("run").status == 2);
}

TEST_CASE("A short run writes the three files and exits 0 or 1 by its expectations") {
  const std::string file = writeFile("short_hold.yaml", kShortHold);
  const auto out = tmpDir() / "short_hold";
  auto r = runRemedi("run " + file + " --out " + out.string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.err.find('\r') == std::string::npos);  // no progress bar when stderr is no TTY
  CHECK_THAT(r.out, Contains("short_hold: passed"));
  const Csv csv = readCsv(out / "log.csv");
  // The issue's columns, in this order, then the master's (teleoperation).
  std::string expected_header = "t,state";
  for (const char* group : {"q", "qd", "tau"}) {
    for (int j = 1; j <= 7; ++j) expected_header += "," + std::string(group) + std::to_string(j);
  }
  for (const char* p : {"tip", "ref", "sd"}) {
    for (const char* c : {"x", "y", "z", "qw", "qx", "qy", "qz"}) {
      expected_header += "," + std::string(p) + "_" + c;
    }
  }
  expected_header +=
      ",f_x,f_y,f_z,m_x,m_y,m_z,fc_x,fc_y,fc_z,indent,pedal,coupled,estop,arm_secured,drives,"
      "brakes,xm_x,xm_y,xm_z,fm_x,fm_y,fm_z,"
      // issue 12: the dummy's orientation, the raw F/T sample, FK(q_sd), refused commands
      "xm_qw,xm_qx,xm_qy,xm_qz,ftraw_fx,ftraw_fy,ftraw_fz,ftraw_mx,ftraw_my,ftraw_mz,fkqd_x,"
      "fkqd_y,fkqd_z,rccs_refused,"
      // issue 15: every joint's drive and brake
      "drive_j1,drive_j2,drive_j3,drive_j4,drive_j5,drive_j6,drive_j7,"
      "brake_j1,brake_j2,brake_j3,brake_j4,brake_j5,brake_j6,brake_j7,fault";
  std::string header = csv.header[0];
  for (std::size_t i = 1; i < csv.header.size(); ++i) header += "," + csv.header[i];
  CHECK(header == expected_header);
  REQUIRE(csv.rows.size() == 301);  // t = 0 .. 0.3 s at 1 kHz
  for (const auto& row : csv.rows) REQUIRE(row.size() == csv.header.size());
  CHECK(csv.rows[0][csv.col("t")] == "0");
  CHECK(csv.rows[300][csv.col("t")] == "0.3");
  CHECK(csv.rows[150][csv.col("state")] == "JointLevel");
  CHECK(csv.rows[150][csv.col("ref_x")] == "nan");
  CHECK(csv.rows[150][csv.col("fault")].empty());
  CHECK(csv.num(150, "indent") == 0.0);  // the probe hangs 5 cm above the patient
  CHECK(csv.num(150, "fc_z") == 0.0);
  CHECK(csv.num(150, "drives") == 1);
  CHECK(csv.num(150, "brakes") == 0);
  CHECK(csv.num(0, "drives") == 0);  // the first command enables the drives
  // The tip pose is the FK of the measured joints: a unit quaternion, w first and >= 0.
  const double qw = csv.num(150, "tip_qw"), qx = csv.num(150, "tip_qx");
  const double qy = csv.num(150, "tip_qy"), qz = csv.num(150, "tip_qz");
  CHECK(std::abs(qw * qw + qx * qx + qy * qy + qz * qz - 1.0) < 1e-7);
  CHECK(qw >= 0.0);

  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  CHECK(summary["scenario"] == "short_hold");
  CHECK(summary["passed"] == true);
  CHECK(summary["seed"] == 1);
  CHECK(summary["sim_time_s"].get<double>() == Approx(0.3));
  CHECK(summary["realtime_factor"].get<double>() > 0.0);
  CHECK(summary["wall_time_s"].get<double>() > 0.0);
  REQUIRE(summary["expectations"].size() == 1);
  CHECK(summary["expectations"][0]["name"] == "small error");
  CHECK(summary["expectations"][0]["limit"].get<double>() == Approx(0.5e-3));
  CHECK(summary["metrics"]["following_error_rms_rad"].size() == 7);
  CHECK(fs::exists(out / "scenario.yaml"));

  // The same run with a limit it cannot meet: exit 1, the files still written.
  const auto out_fail = tmpDir() / "short_hold_fail";
  r = runRemedi("run " + file + " --out " + out_fail.string() +
                " --set expect.0.below_mrad=0.000001");
  CHECK(r.status == 2);  // lists are not indexed by --set: a clear error instead
  const std::string failing = writeFile(
      "failing.yaml",
      std::string(kShortHold).replace(std::string(kShortHold).find("0.5"), 3, "0.000001"));
  r = runRemedi("run " + failing + " --out " + out_fail.string());
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("expectation failed: small error"));
  const auto failed = nlohmann::json::parse(slurp(out_fail / "summary.json"));
  CHECK(failed["passed"] == false);
  CHECK(failed["expectations"][0]["passed"] == false);
  CHECK(readCsv(out_fail / "log.csv").rows.size() == 301);
}

TEST_CASE("Same file and seed give a byte-identical log and the resolved scenario replays it") {
  const std::string file = scenarioPath("joint_tracking.yaml");
  const auto a = tmpDir() / "det_a", b = tmpDir() / "det_b", c = tmpDir() / "det_c";
  const std::string opts = " --set duration=1.5 --seed 7 --quiet";  // windows start at 1 s
  REQUIRE(runRemedi("run " + file + " --out " + a.string() + opts).status == 0);
  REQUIRE(runRemedi("run " + file + " --out " + b.string() + opts).status == 0);
  const std::string log_a = slurp(a / "log.csv");
  CHECK(log_a.size() > 100000);
  CHECK(log_a == slurp(b / "log.csv"));
  // Replay from DIR/scenario.yaml alone: same log, same resolved scenario but its header.
  REQUIRE(runRemedi("run " + (a / "scenario.yaml").string() + " --out " + c.string() + " --quiet")
              .status == 0);
  CHECK(slurp(c / "log.csv") == log_a);
  auto body = [](const std::string& s) { return s.substr(s.find('\n')); };
  CHECK(body(slurp(c / "scenario.yaml")) == body(slurp(a / "scenario.yaml")));
  CHECK_THAT(slurp(a / "scenario.yaml"), Contains("seed: 7") && Contains("duration: 1.5") &&
                                             Contains("kp_position:") && Contains("gear_ratio:"));
}

TEST_CASE("The log writer thread on or off writes the same bytes, and a bad value exits 2") {
  const std::string file = scenarioPath("joint_tracking.yaml");
  const auto on = tmpDir() / "lt_on", off = tmpDir() / "lt_off";
  const std::string opts = " --set duration=1.5 --seed 3 --quiet --no-report";
  REQUIRE(runRemedi("run " + file + " --out " + on.string() + opts + " --log-thread on").status ==
          0);
  REQUIRE(runRemedi("run " + file + " --out " + off.string() + opts + " --log-thread off").status ==
          0);
  const std::string log_on = slurp(on / "log.csv");
  CHECK(log_on.size() > 100000);
  CHECK(log_on == slurp(off / "log.csv"));
  const auto bad = runRemedi("run " + file + " --log-thread sometimes");
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Contains("--log-thread"));
}

TEST_CASE(
    "Overrides by --set and --decimate apply and the default output folder is renders/<name>") {
  // A project root of our own, sharing the real models/, so renders/ stays clean.
  const fs::path root = tmpDir() / "root";
  fs::create_directories(root);
  if (!fs::exists(root / "models")) {
    fs::create_directory_symlink(fs::path(REMEDI_TEST_ROOT) / "models", root / "models");
  }
  const std::string file = writeFile("set_me.yaml", kShortHold);
  const auto r = runRemedi("--root " + root.string() + " run " + file +
                           " --set duration=0.2 --set name=renamed --set firmware.kp_position.3=5"
                           " --set 'timeline=[{t: 0.1, event: joint_move, joints: 3, q_deg: 5,"
                           " relative: true, duration: 0.1}]' --decimate 10 --quiet");
  INFO(r.err);
  REQUIRE(r.status <= 1);
  const fs::path out = root / "renders" / "renamed";
  const Csv csv = readCsv(out / "log.csv");
  CHECK(csv.rows.size() == 21);  // t = 0, 0.01, ... 0.2
  CHECK(csv.num(1, "t") == Approx(0.01));
  const std::string resolved = slurp(out / "scenario.yaml");
  CHECK_THAT(resolved, Contains("name: renamed") && Contains("duration: 0.2") &&
                           Contains("decimate: 10") &&
                           Contains("kp_position: [40, 40, 5, 40, 45, 45, 45]") &&
                           Contains("event: joint_move"));
  // The relative move of joint 3 by 5 deg arrived in the reference, quintic, at rest at 0.2 s.
  const double q3_start = csv.num(10, "qd3");
  CHECK(csv.num(20, "qd3") - q3_start == Approx(5.0 * std::numbers::pi / 180.0).margin(1e-8));
}

TEST_CASE("joint_hold and joint_tracking meet the joint-level numbers recomputed from log.csv") {
  const auto hold = tmpDir() / "joint_hold", with = tmpDir() / "joint_tracking",
             without = tmpDir() / "joint_tracking_nfc";
  REQUIRE(runRemedi("run " + scenarioPath("joint_hold.yaml") + " --out " + hold.string()).status ==
          0);
  REQUIRE(
      runRemedi("run " + scenarioPath("joint_tracking.yaml") + " --out " + with.string()).status ==
      0);
  REQUIRE(runRemedi("run " + scenarioPath("joint_tracking_no_friction_comp.yaml") + " --out " +
                    without.string())
              .status == 0);

  const Csv hold_log = readCsv(hold / "log.csv");
  REQUIRE(hold_log.num(hold_log.rows.size() - 1, "t") >= 10.0);
  const ErrorStats h = followingError(hold_log, 1.0);
  for (int j = 0; j < 7; ++j) {
    INFO("joint " << j + 1 << " hold error " << h.max_abs[j] * 1e3 << " mrad");
    CHECK(h.max_abs[j] < 0.2e-3);
  }

  const Csv log_with = readCsv(with / "log.csv"), log_without = readCsv(without / "log.csv");
  REQUIRE(log_with.num(log_with.rows.size() - 1, "t") >= 10.0);
  // The reference really is a 0.05 rad, 0.2 Hz sinusoid around q_init on every joint.
  for (int j = 1; j <= 7; ++j) {
    const std::string qd = "qd" + std::to_string(j);
    CHECK(log_with.num(1250, qd) - log_with.num(0, qd) == Approx(0.05).margin(1e-7));
    CHECK(log_with.num(3750, qd) - log_with.num(0, qd) == Approx(-0.05).margin(1e-7));
  }
  const ErrorStats a = followingError(log_with, 1.0), b = followingError(log_without, 1.0);
  double sum_a = 0, sum_b = 0;
  for (int j = 0; j < 7; ++j) {
    INFO("joint " << j + 1 << " RMS with friction compensation " << a.rms[j] * 1e3
                  << " mrad, without " << b.rms[j] * 1e3 << " mrad");
    CHECK(a.rms[j] <= 0.5 * b.rms[j]);
    sum_a += a.rms[j] * a.rms[j];
    sum_b += b.rms[j] * b.rms[j];
  }
  CHECK(std::sqrt(sum_a) <= 0.5 * std::sqrt(sum_b));
  // The runner's own figures agree with ours.
  const auto s = nlohmann::json::parse(slurp(with / "summary.json"));
  CHECK(s["expectations"][0]["value"].get<double>() ==
        Approx(*std::max_element(a.rms.begin(), a.rms.end())).epsilon(1e-6));
  CHECK(s["realtime_factor"].get<double>() > 0.0);
}

TEST_CASE("An interrupted run flushes its log and reports it") {
  const std::string file = writeFile("long.yaml", "name: long\nduration: 30\n");
  const auto out = tmpDir() / "interrupted";
  const std::string cmd = "(" + std::string(REMEDI_BINARY) + " run " + file + " --out " +
                          out.string() + " --realtime --quiet >/dev/null 2>&1 & pid=$!; " +
                          "sleep 1; kill -INT $pid; wait $pid; exit $?)";
  const int raw = std::system(cmd.c_str());
  CHECK((WIFEXITED(raw) ? WEXITSTATUS(raw) : -1) == 1);
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  CHECK(summary["interrupted"] == true);
  CHECK(summary["passed"] == false);
  const std::string log = slurp(out / "log.csv");
  CHECK(log.back() == '\n');  // whole rows only
  const Csv csv = readCsv(out / "log.csv");
  CHECK(csv.rows.size() > 100);
  CHECK(csv.rows.size() < 30000);
}
