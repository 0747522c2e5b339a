// The shadow twin (issue 18) end to end: `remedi run S --mirror udp://...` beside
// `remedi shadow --listen udp://127.0.0.1:0 --out DIR --scenario S`, and shadow.json checked
// against independent oracles: the scenario file's world event (its t, joint, link, mass,
// counts), and the plant's own log (the first tick at which the run with an obstacle departs
// from the same seed's run without it is when the arm touches it; the log's encoder angles
// say when a joint moves). Wall-clock and multi-process: the names start with "shadow:"
// so that the sanitizer run can leave them out.
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <variant>

#include "remedi/hal/mirror.hpp"
#include "remedi/hal/udp_socket.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/scenario_events.hpp"
#include "remedi/sim/plant.hpp"
#include "support/background_remedi.hpp"
#include "support/log_csv.hpp"
#include "support/run_command.hpp"
#include "support/scenario_cli.hpp"

namespace fs = std::filesystem;
using namespace remedi;
using namespace remedi::test;

namespace {

fs::path tmpDir() {
  return tmpDirOf("remedi_cli_shadow");
}

std::string shadowScenario(const std::string& name) {
  return std::string(REMEDI_TEST_ROOT) + "/scenarios/" + name + ".yaml";
}

// `remedi shadow --listen udp://127.0.0.1:0 ...` in the background
// (support/background_remedi.hpp), writing to a fresh DIR.
fs::path freshDir(const fs::path& dir) {
  fs::remove_all(dir);
  return dir;
}

class ShadowProcess {
 public:
  ShadowProcess(const std::string& name, const std::string& scenario, const std::string& extra)
      : dir_(freshDir(tmpDir() / name)),
        process_("shadow --listen udp://127.0.0.1:0 --duration 120 --out " + dir_.string() +
                     " --scenario " + scenario + " " + extra,
                 "/dev/null", tmpDir() / (name + ".shadow.err")) {}
  std::string mirror() const { return process_.url(); }
  /// Waits for the shadow to end by itself (the run's end marker) and returns shadow.json.
  nlohmann::json wait() {
    const int status = process_.waitExit(60.0);
    INFO(process_.err());
    REQUIRE(status == 0);
    return nlohmann::json::parse(slurp(dir_ / "shadow.json"));
  }
  const fs::path& dir() const { return dir_; }
  /// SIGTERM (its own process only); returns its exit status.
  int terminate() {
    REQUIRE(process_.running());
    return process_.terminate();
  }

 private:
  fs::path dir_;
  BackgroundRemedi process_;
};

struct Pair {
  nlohmann::json shadow;
  fs::path run_dir;
};

// The run (in process) with its mirror to a fresh shadow; both must end well.
Pair runWithShadow(const std::string& name, const std::string& scenario,
                   const std::string& run_args = "", const std::string& shadow_args = "") {
  ShadowProcess shadow(name, shadowScenario(scenario), shadow_args);
  Pair p;
  p.run_dir = tmpDir() / (name + ".run");
  const CommandResult r =
      runRemedi("run " + shadowScenario(scenario) + " --out " + p.run_dir.string() +
                " --quiet --no-report --mirror " + shadow.mirror() + " " + run_args);
  INFO(r.err);
  REQUIRE(r.status <= 1);  // the run's own expectations are not this test's business
  p.shadow = shadow.wait();
  INFO(p.shadow.dump(2));
  CHECK(p.shadow["ended"] == true);
  return p;
}

// The scenario file's one world event.
scenarios::WorldEvent worldEvent(const std::string& scenario, double& t) {
  scenarios::LoadOptions load;
  load.root = REMEDI_TEST_ROOT;
  const scenarios::Scenario sc = scenarios::loadScenario(shadowScenario(scenario), load);
  for (const scenarios::TimedEvent& e : sc.timeline) {
    if (const auto* w = std::get_if<scenarios::WorldEvent>(&e.action)) {
      t = e.t;
      return *w;
    }
  }
  FAIL("no world event in " << scenario);
  return {};
}

std::string kinds(const nlohmann::json& alarms) {
  std::string s;
  for (const auto& a : alarms) s += a["kind"].get<std::string>() + "@" + a["t"].dump() + " ";
  return s;
}

}  // namespace

TEST_CASE("shadow: a nominal abdominal examination raises no alarm over its 61 s (seeds 1, 2)") {
  // scripts/shadow-calibrate.py ran it over seeds 1..10 (docs/shadow.md): no alarm.
  for (int seed : {1, 2}) {
    const Pair p = runWithShadow("nominal_abdominal_" + std::to_string(seed), "abdominal_exam",
                                 "--seed " + std::to_string(seed));
    INFO("seed " << seed << ": " << p.shadow.dump(2));
    CHECK(p.shadow["alarms"].empty());
    CHECK(p.shadow["ticks_received"] == 61001);
    CHECK(p.shadow["lost"] == 0);
    CHECK(p.shadow["ft_tared"] == true);
    // It observes everything but homing and the drives-off/brakes-on periods (power-on in
    // the parking support, rest mode, shutdown): more than 50 of the 61 s.
    CHECK(p.shadow["ticks_observed"].get<int>() > 50000);
  }
}

TEST_CASE("shadow: each hidden difference is detected, named and in time") {
  SECTION("a 0.5 kg payload on the probe: payload within 0.5 s, its mass") {
    double t_ev = 0.0;
    const scenarios::WorldEvent w = worldEvent("shadow_payload", t_ev);
    REQUIRE(w.type == scenarios::WorldType::kPayload);
    const Pair p = runWithShadow("payload", "shadow_payload");
    const auto& alarms = p.shadow["alarms"];
    INFO(kinds(alarms));
    REQUIRE(alarms.size() == 1);
    CHECK(alarms[0]["kind"] == "payload");
    const double t = alarms[0]["t"].get<double>();
    CHECK(t >= t_ev);
    CHECK(t - t_ev <= 0.5);
    CHECK(alarms[0]["mass_kg"].get<double>() == Approx(w.mass).epsilon(0.15));
  }
  SECTION("an encoder slip: encoder on its joint within 10 ms, its counts") {
    double t_ev = 0.0;
    const scenarios::WorldEvent w = worldEvent("shadow_encoder_slip", t_ev);
    REQUIRE(w.type == scenarios::WorldType::kEncoderSlip);
    const Pair p = runWithShadow("encoder_slip", "shadow_encoder_slip");
    const auto& alarms = p.shadow["alarms"];
    INFO(kinds(alarms));
    REQUIRE(alarms.size() == 1);
    CHECK(alarms[0]["kind"] == "encoder");
    CHECK(alarms[0]["joint"] == w.joint + 1);
    const double t = alarms[0]["t"].get<double>();
    CHECK(t >= t_ev - 1e-9);
    CHECK(t - t_ev <= 0.010);
    CHECK(alarms[0]["slip_counts"].get<double>() == Approx(w.counts).margin(1.0));
  }
  SECTION("friction x2 on a joint: friction on that joint within 2 s of its motion") {
    double t_ev = 0.0;
    const scenarios::WorldEvent w = worldEvent("shadow_friction", t_ev);
    REQUIRE(w.type == scenarios::WorldType::kFriction);
    const Pair p = runWithShadow("friction", "shadow_friction");
    const auto& alarms = p.shadow["alarms"];
    INFO(kinds(alarms));
    REQUIRE(alarms.size() == 1);
    CHECK(alarms[0]["kind"] == "friction");
    CHECK(alarms[0]["joint"] == w.joint + 1);
    // The joint's motion after the change, from the log's encoder angle: the first 50 ms
    // window in which it turns faster than 0.02 rad/s on average.
    const Log log = readLog(p.run_dir / "log.csv");
    const std::string q = "q" + std::to_string(w.joint + 1);
    const std::size_t moving = log.first(log.at(t_ev), [&](std::size_t r) {
      return r + 50 < log.rows() && std::abs(log(r + 50, q) - log(r, q)) / 0.05 > 0.02;
    });
    REQUIRE(moving < log.rows());
    const double t_motion = log(moving, "t");
    const double t = alarms[0]["t"].get<double>();
    INFO("motion from " << t_motion << " s, alarm at " << t << " s");
    CHECK(t >= t_ev);
    CHECK(t - t_motion <= 2.0);
  }
  SECTION("an obstacle in a link's way: collision within 50 ms of the touch, the link") {
    double t_ev = 0.0;
    const scenarios::WorldEvent w = worldEvent("shadow_collision", t_ev);
    REQUIRE(w.type == scenarios::WorldType::kObstacle);
    const Pair p = runWithShadow("collision", "shadow_collision");
    const Pair nominal = runWithShadow("collision_nominal", "shadow_nominal");
    CHECK(nominal.shadow["alarms"].empty());
    // The touch: the first row at which the plant departs from the same seed's run without
    // the obstacle (the logs are equal byte for byte until something acts on the arm).
    const std::vector<std::string> a = [&] {
      std::vector<std::string> lines;
      std::ifstream in(p.run_dir / "log.csv");
      for (std::string l; std::getline(in, l);) lines.push_back(l);
      return lines;
    }();
    std::ifstream in(nominal.run_dir / "log.csv");
    std::size_t row = 0;
    double t_touch = -1.0;
    for (std::string l; std::getline(in, l) && row < a.size(); ++row) {
      if (l != a[row]) {
        t_touch = std::stod(a[row].substr(0, a[row].find(',')));
        break;
      }
    }
    REQUIRE(t_touch > t_ev);
    const auto& alarms = p.shadow["alarms"];
    INFO(kinds(alarms) << " touch at " << t_touch << " s");
    REQUIRE(!alarms.empty());
    CHECK(alarms[0]["kind"] == "collision");
    const double t = alarms[0]["t"].get<double>();
    // The touch row's state is sampled after the tick's step, so the first evidence is at
    // most one tick before the row's t.
    CHECK(t >= t_touch - 0.001);
    CHECK(t - t_touch <= 0.050);
    // The link: the scenario's is one of the alarm's candidates (docs/shadow.md).
    bool named = false;
    for (const auto& l : alarms[0]["links"]) named = named || l.get<int>() == int(w.link);
    CHECK(named);
    for (const auto& x : alarms) CHECK(x["kind"] == "collision");
  }
}

TEST_CASE("shadow: a late start and lost datagrams resynchronise, without false alarms") {
  SECTION("started 5 s into the run") {
    const Pair p = runWithShadow("late", "shadow_nominal", "", "--start-late 5");
    const auto& resyncs = p.shadow["resyncs"];
    REQUIRE(resyncs.size() == 1);
    CHECK(resyncs[0]["reason"] == "late_start");
    CHECK(resyncs[0]["lost"] == 5000);
    CHECK(p.shadow["alarms"].empty());
    CHECK(p.shadow["ticks_observed"].get<int>() > 11000);  // 12 s left of 17
  }
  SECTION("started 20 s into the abdominal examination, the probe on the patient") {
    // It cannot tare its F/T in contact: it waits for free space (the lift-off at about
    // 47 s), raises nothing meanwhile, and tares there.
    const Pair p = runWithShadow("late_contact", "abdominal_exam", "", "--start-late 20");
    CHECK(p.shadow["resyncs"][0]["reason"] == "late_start");
    CHECK(p.shadow["alarms"].empty());
    CHECK(p.shadow["ft_tared"] == true);
    for (int k = 0; k < 3; ++k) {
      CHECK(std::abs(p.shadow["ft_bias"][k].get<double>()) < 3.0);
    }
  }
  SECTION("20 datagrams of every 1000 lost") {
    const Pair p = runWithShadow("drop", "shadow_nominal", "", "--drop 0.02");
    const auto& resyncs = p.shadow["resyncs"];
    // A burst at ticks 0-19 of every second: the first is the start's, 16 more in 17 s.
    CHECK(resyncs.size() == 17);
    std::uint64_t lost = 0;
    for (const auto& r : resyncs) {
      if (r["reason"] == "lost") {
        lost += r["lost"].get<std::uint64_t>();
        CHECK(r["lost"] == 20);
      }
    }
    CHECK(lost == 16 * 20);
    CHECK(p.shadow["lost"] == lost);
    CHECK(p.shadow["alarms"].empty());
  }
}

TEST_CASE("shadow: a mirror to a port nobody listens on leaves the run's log byte-identical") {
  // A port nobody listens on: bind one, note it, close it.
  hal::UdpSocket probe;
  std::string error;
  hal::UdpAddress local;
  local.ipv4 = 0x7F000001;
  REQUIRE(probe.open(local, error));
  const std::uint16_t port = probe.localAddress().port;
  probe.close();
  const fs::path with = tmpDir() / "dead_mirror", without = tmpDir() / "no_mirror";
  const std::string s = shadowScenario("shadow_nominal");
  const CommandResult a =
      runRemedi("run " + s + " --out " + with.string() +
                " --quiet --no-report --mirror udp://127.0.0.1:" + std::to_string(port));
  const CommandResult b =
      runRemedi("run " + s + " --out " + without.string() + " --quiet --no-report");
  INFO(a.err << b.err);
  REQUIRE(a.status == b.status);
  CHECK(slurp(with / "log.csv") == slurp(without / "log.csv"));
  const auto summary = nlohmann::json::parse(slurp(with / "summary.json"));
  CHECK(summary["mirror"]["ticks"] == 17001);
  // Every datagram handed to the kernel or counted as an error: start, ticks, 3 end markers.
  CHECK(summary["mirror"]["sent"].get<int>() + summary["mirror"]["send_errors"].get<int>() ==
        17001 + 4);
  CHECK(nlohmann::json::parse(slurp(without / "summary.json")).count("mirror") == 0);
}

TEST_CASE("shadow: SIGTERM mid-run writes what it has and exits 0") {
  ShadowProcess shadow("sigterm", shadowScenario("shadow_nominal"), "--idle 0");
  // 100 tick datagrams of a run that never ends (no end marker), sent from here.
  hal::UdpSocket tx;
  std::string error;
  REQUIRE(tx.open(hal::UdpAddress{}, error));
  hal::UdpAddress to;
  REQUIRE(hal::resolveIpv4(
      "127.0.0.1", static_cast<std::uint16_t>(std::stoi(shadow.mirror().substr(16))), to, error));
  std::array<std::uint8_t, hal::mirror::kMaxSize> buf{};
  hal::mirror::TickInfo t;
  t.run_id = 42;
  for (std::uint64_t k = 0; k < 100; ++k) {
    t.tick = k;
    t.t = 0.001 * static_cast<double>(k);
    const std::size_t n = hal::mirror::encode(t, buf);
    REQUIRE(tx.sendTo(std::span<const std::uint8_t>(buf.data(), n), to));
  }
  // The shadow has them when its residuals.csv would hold them; give it time to read.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  CHECK(shadow.terminate() == 0);
  const auto j = nlohmann::json::parse(slurp(shadow.dir() / "shadow.json"));
  INFO(j.dump(2));
  CHECK(j["stopped"] == true);
  CHECK(j["ended"] == false);
  CHECK(j["ticks_received"] == 100);
  const std::string csv = slurp(shadow.dir() / "residuals.csv");
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 100 + 1);  // the header and 100 rows
}

TEST_CASE("shadow: behind --hal (remedi emulate), nominal raises nothing, a payload is found") {
  SECTION("the abdominal examination, 61 s") {
    Emulator board(tmpDir(), "hal_abdominal",
                   "--lockstep --once --scenario " + shadowScenario("abdominal_exam"));
    const Pair p = runWithShadow("hal_abdominal", "abdominal_exam",
                                 "--hal " + board.hal() + " --hal-plant-events board");
    CHECK(p.shadow["alarms"].empty());
    CHECK(p.shadow["ticks_received"] == 61001);
    CHECK(p.shadow["lost"] == 0);
  }
  SECTION("shadow_payload: the board's world event, found as in process") {
    double t_ev = 0.0;
    const scenarios::WorldEvent w = worldEvent("shadow_payload", t_ev);
    Emulator board(tmpDir(), "hal_payload",
                   "--lockstep --once --scenario " + shadowScenario("shadow_payload"));
    const Pair p = runWithShadow("hal_payload", "shadow_payload",
                                 "--hal " + board.hal() + " --hal-plant-events board");
    const auto& alarms = p.shadow["alarms"];
    REQUIRE(alarms.size() == 1);
    CHECK(alarms[0]["kind"] == "payload");
    CHECK(alarms[0]["t"].get<double>() - t_ev <= 0.5);
    CHECK(alarms[0]["mass_kg"].get<double>() == Approx(w.mass).epsilon(0.15));
  }
}

TEST_CASE("shadow: a declared tool change is followed, an undeclared one is a payload") {
  // scenarios/tool_change.yaml mounts a 0.65 kg probe (declared) in its TOOL_CHANGE window;
  // the same file with `declare: false` mounts it without telling anyone. The oracle: the
  // MJCF probe's mass (MuJoCo's model of the scene) and the tool event's mass.
  scenarios::LoadOptions load;
  load.root = REMEDI_TEST_ROOT;
  const scenarios::Scenario sc = scenarios::loadScenario(shadowScenario("tool_change"), load);
  double tool_mass = 0.0, done_t = -1.0;
  for (const scenarios::TimedEvent& e : sc.timeline) {
    if (const auto* tool = std::get_if<scenarios::ToolEvent>(&e.action)) tool_mass = tool->mass;
    const auto* rccs = std::get_if<scenarios::RccsEvent>(&e.action);
    if (rccs && rccs->command == RccsCommand::kToolChangeDone) done_t = e.t;
  }
  REQUIRE(tool_mass > 0.0);
  REQUIRE(done_t > 0.0);
  const sim::Plant plant(sc.scene_path);
  const double probe_mass = plant.model()->body_mass[plant.id(mjOBJ_BODY, "probe")];

  SECTION("declared: no alarm") {
    const Pair p = runWithShadow("tool_declared", "tool_change");
    CHECK(p.shadow["alarms"].empty());
  }
  SECTION("undeclared: a payload of the mass difference") {
    const std::string text = slurp(shadowScenario("tool_change"));
    const std::string from = "com_mm: [0, 0, 90]}";
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    const fs::path file = tmpDir() / "tool_undeclared.yaml";
    std::string changed = text;
    changed.replace(at, from.size(), "com_mm: [0, 0, 90], declare: false}");
    std::ofstream(file) << changed;
    ShadowProcess shadow("tool_undeclared", file.string(), "");
    const CommandResult r =
        runRemedi("run " + file.string() + " --out " + (tmpDir() / "tool_undeclared.run").string() +
                  " --quiet --no-report --mirror " + shadow.mirror());
    REQUIRE(r.status <= 1);
    const nlohmann::json js = shadow.wait();
    INFO(js.dump(2));
    REQUIRE(js["alarms"].size() == 1);
    const auto& a = js["alarms"][0];
    CHECK(a["kind"] == "payload");
    CHECK(a["t"].get<double>() > done_t);
    CHECK(a["mass_kg"].get<double>() == Approx(tool_mass - probe_mass).margin(0.03));
  }
}

TEST_CASE("shadow: a firmware gain the board has and the shadow does not raises drive") {
  // The run's board gets joint 3's velocity-loop gain 10 % up (a `--set` given to the run
  // only); the shadow reads its own copy of the scenario, with models/firmware.yaml's. Its
  // firmware twin, fed the measured angles, predicts the demand of the firmware it believes:
  // the measured demand differs by (55 - 50) x the velocity error on joint 3 and nowhere
  // else (every joint's loop is its own). The observer's alarms, driven by the measured
  // demand, see an arm that behaves like its model: nothing else is raised.
  const Pair p = runWithShadow("drive_gain", "shadow_nominal", "--set firmware.kp_velocity.3=55");
  const auto& alarms = p.shadow["alarms"];
  INFO(kinds(alarms));
  REQUIRE(alarms.size() == 1);
  CHECK(alarms[0]["kind"] == "drive");
  CHECK(alarms[0]["joint"] == 3);
  // The gain acts from the first period: found within the first second.
  CHECK(alarms[0]["t"].get<double>() < 1.0);
  const auto& max_fw = p.shadow["max_residuals"]["tau_fw_Nm"];
  CHECK(max_fw[2].get<double>() > 0.01);
  for (int j : {0, 1, 3, 4, 5, 6}) CHECK(max_fw[j].get<double>() < 1e-9);
  // The same run without the difference: the twin predicts every demand (double rounding),
  // and the four hidden differences of "each hidden difference is detected" raise no drive.
  const Pair nominal = runWithShadow("drive_nominal", "shadow_nominal");
  CHECK(nominal.shadow["alarms"].empty());
  CHECK(nominal.shadow["firmware_twin"]["compared_ticks"].get<int>() > 16900);
  for (const auto& x : nominal.shadow["max_residuals"]["tau_fw_Nm"]) CHECK(x.get<double>() < 1e-9);
  for (const char* s :
       {"shadow_payload", "shadow_friction", "shadow_encoder_slip", "shadow_collision"}) {
    const Pair d = runWithShadow(std::string("drive_") + s, s);
    INFO(s << ": " << kinds(d.shadow["alarms"]));
    for (const auto& x : d.shadow["alarms"]) CHECK(x["kind"] != "drive");
    for (const auto& x : d.shadow["max_residuals"]["tau_fw_Nm"]) CHECK(x.get<double>() < 1e-9);
  }
}
