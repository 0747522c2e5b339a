// Issue 18 through the command line: the shadow scenarios' world events in process, and the
// plant-side timeline on the emulated board (`remedi emulate --scenario S.yaml` + `remedi run
// S.yaml --hal udp://... --hal-plant-events board`).
// - In process: each shadow scenario passes its expectations; shadow_collision's logged arm
//   (its encoder angles, replayed through MuJoCo's kinematics and collision on the scene
//   with the obstacle in place) touches the obstacle with the link the file names, only
//   after the event, and never sinks into it (the contact is not pruned away).
// - Lockstep HIL: the abdominal examination (input and push events) logs the in-process log
//   byte for byte but for the ground-truth columns the docs say are nan behind --hal (fc,
//   indent) and the ultrasound image's (us_*, ground truth of the plant too); a world event
//   in the emulator's scenario acts on the board, and the PC's run of a file with one does
//   nothing with it. Tests named "HIL" talk UDP on loopback (1-5 s each); the whole
//   examination's name has "abdominal_exam", which the sanitizer run excludes (.ci/run).
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "remedi/scenarios/runner_world.hpp"
#include "support/background_remedi.hpp"
#include "support/log_csv.hpp"
#include "support/run_command.hpp"
#include "support/scenario_cli.hpp"

namespace fs = std::filesystem;
using namespace remedi;
using namespace remedi::test;

namespace {

fs::path tmpDir() {
  return tmpDirOf("remedi_cli_world");
}

// The columns that are the plant's ground truth: nan behind --hal (docs/scenarios.md).
bool groundTruthColumn(const std::string& name) {
  return name == "fc_x" || name == "fc_y" || name == "fc_z" || name == "indent" ||
         name.rfind("us_", 0) == 0;
}

// The first difference between two log.csv files outside the ground-truth columns ("" when
// they are the same text, cell by cell).
std::string firstDifference(const fs::path& a, const fs::path& b) {
  std::ifstream fa(a), fb(b);
  std::string la, lb;
  std::vector<std::string> header;
  for (long row = 0;; ++row) {
    const bool ga = static_cast<bool>(std::getline(fa, la));
    const bool gb = static_cast<bool>(std::getline(fb, lb));
    if (!ga || !gb) {
      return ga == gb ? "" : "row " + std::to_string(row) + ": one log ends before the other";
    }
    const auto ca = splitComma(la), cb = splitComma(lb);
    if (row == 0) {
      if (la != lb) return "the headers differ";
      header = ca;
      continue;
    }
    if (ca.size() != cb.size()) return "row " + std::to_string(row) + ": cell counts differ";
    for (std::size_t i = 0; i < ca.size(); ++i) {
      if (ca[i] != cb[i] && !groundTruthColumn(header[i])) {
        return "row " + std::to_string(row) + " (t = " + ca[0] + "), " + header[i] + ": " + ca[i] +
               " vs " + cb[i];
      }
    }
  }
}

// `remedi run FILE --quiet --no-report --out DIR ARGS`.
CommandResult run(const std::string& file, const fs::path& out, const std::string& args = "") {
  return runRemedi("run " + file + " --quiet --no-report --out " + out.string() + " " + args);
}

// A lockstep run behind --hal that held: the only expectation it fails is the one on the
// plant's ground truth (the indentation, nan behind --hal).
void checkHilRun(const CommandResult& r, const fs::path& out) {
  CHECK(r.status == 1);
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  CHECK(summary["hal_lockstep_broken"] == false);
  CHECK(summary["metrics"]["hal_errors"] == 0);
  int failed = 0;
  for (const auto& e : summary["expectations"]) {
    if (e["passed"] == true) continue;
    ++failed;
    CHECK(e["name"].get<std::string>().find("no indentation") != std::string::npos);
  }
  CHECK(failed == 1);
}

}  // namespace

TEST_CASE("world: the shadow scenarios pass in process") {
  for (const char* name : {"shadow_nominal", "shadow_payload", "shadow_collision",
                           "shadow_friction", "shadow_encoder_slip"}) {
    const CommandResult r = run(scenarioPath(std::string(name) + ".yaml"), tmpDir() / name);
    INFO(name << ": " << r.err);
    CHECK(r.status == 0);
  }
}

TEST_CASE(
    "world obstacle: shadow_collision's elbow (link 4) hits the sphere after it appears, "
    "and does not pass through it") {
  const fs::path out = tmpDir() / "collision_replay";
  const Log log = runScenarioOk(tmpDir(), scenarioPath("shadow_collision.yaml"), "collision_replay",
                                "--no-report");
  scenarios::LoadOptions opt;
  opt.root = REMEDI_TEST_ROOT;
  const scenarios::Scenario sc =
      scenarios::loadScenario(scenarioPath("shadow_collision.yaml"), opt);
  const scenarios::WorldEvent* obstacle = nullptr;
  double t_event = 0.0;
  for (const scenarios::TimedEvent& te : sc.timeline) {
    if (const auto* w = std::get_if<scenarios::WorldEvent>(&te.action)) {
      obstacle = w;
      t_event = te.t;
    }
  }
  REQUIRE(obstacle);
  REQUIRE(obstacle->type == scenarios::WorldType::kObstacle);
  // MuJoCo's own kinematics and collision detection on the scene, the obstacle at its place
  // from the start: which geoms would touch it at the logged angles.
  sim::Plant plant = scenarios::makeScenePlant(sc);
  const int g = plant.id(mjOBJ_GEOM, "world_obstacle0");
  mjModel* m = const_cast<mjModel*>(plant.model());
  for (int i = 0; i < 3; ++i) m->geom_pos[3 * g + i] = obstacle->position[i];
  const int link = plant.id(mjOBJ_BODY, "link" + std::to_string(static_cast<int>(obstacle->link)));
  mjData* d = plant.data();
  double first_link = -1.0, first_other = -1.0, deepest = 0.0;
  for (std::size_t r = 0; r < log.rows(); r += 5) {
    for (int j = 0; j < 7; ++j) {
      const int joint = plant.id(mjOBJ_JOINT, "joint" + std::to_string(j + 1));
      d->qpos[m->jnt_qposadr[joint]] = log(r, "q" + std::to_string(j + 1));
    }
    mj_forward(m, d);
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& c = d->contact[i];
      const int other = c.geom1 == g ? c.geom2 : c.geom2 == g ? c.geom1 : -1;
      if (other < 0) continue;
      const double t = log(r, "t");
      if (m->geom_bodyid[other] == link) {
        if (first_link < 0.0) first_link = t;
        deepest = std::min(deepest, c.dist);
      } else if (first_other < 0.0) {
        first_other = t;
      }
    }
  }
  INFO("first contact with link " << obstacle->link << " at " << first_link
                                  << " s, with another body at " << first_other << " s, deepest "
                                  << deepest << " m");
  CHECK(first_link > t_event);  // never before it appears (nor at rest before the sweep)
  CHECK(first_link > 5.5);      // during the -y sweep
  CHECK(first_link < 9.5);
  CHECK((first_other < 0.0 || first_other > first_link));  // the named link first
  // The arm stopped at it: an obstacle the collision stage skipped would let the elbow move
  // on through the sphere (its 5 cm further to go at the sweep's end).
  CHECK(deepest > -0.01);
}

TEST_CASE("run --hal-plant-events: board needs --hal, the default refuses plant events") {
  const std::string file = scenarioPath("shadow_payload.yaml");
  const CommandResult r = run(file, tmpDir() / "no_hal", "--hal-plant-events board");
  CHECK(r.status == 2);
  CHECK(r.err.find("--hal-plant-events: expected --hal udp://HOST:PORT") != std::string::npos);
  // The default, against a port nobody serves: refused before the link is tried.
  const CommandResult d = run(file, tmpDir() / "refuse", "--hal udp://127.0.0.1:9");
  CHECK(d.status == 2);
  CHECK(d.err.find("'world' at t = 2.2 s") != std::string::npos);
}

TEST_CASE("emulate --scenario: a fault the emulated board cannot run is refused, exit 2") {
  const CommandResult r = runRemedi("emulate --listen 127.0.0.1:0 --duration 0.1 --scenario " +
                                    scenarioPath("faults_power_loss.yaml"));
  CHECK(r.status == 2);
  CHECK(r.err.find("expected a fault the emulated board runs") != std::string::npos);
  CHECK(r.err.find("got 'power_loss'") != std::string::npos);
}

TEST_CASE(
    "HIL in lockstep: abdominal_exam through emulate --scenario and run --hal-plant-events "
    "board logs the in-process log") {
  const std::string file = scenarioPath("abdominal_exam.yaml");
  const fs::path in = tmpDir() / "exam_in", hil = tmpDir() / "exam_hil";
  REQUIRE(run(file, in).status == 0);
  Emulator emulator(tmpDir(), "exam", "--lockstep --once --scenario " + file);
  const CommandResult r = run(file, hil, "--hal " + emulator.hal() + " --hal-plant-events board");
  INFO(r.err);
  // Exit 1: the expectations on the tissue's force and the ultrasound image read ground
  // truth, which is nan behind --hal; the link itself must have held.
  CHECK(r.status == 1);
  const auto summary = nlohmann::json::parse(slurp(hil / "summary.json"));
  CHECK(summary["hal_lockstep_broken"] == false);
  CHECK(summary["metrics"]["hal_errors"] == 0);
  CHECK(firstDifference(in / "log.csv", hil / "log.csv") == "");
}

TEST_CASE(
    "HIL in lockstep: a world event acts on the board side, and the PC's run of it "
    "does nothing with it") {
  const std::string slip = scenarioPath("shadow_encoder_slip.yaml");
  const std::string nominal = scenarioPath("shadow_nominal.yaml");
  const fs::path slip_in = tmpDir() / "slip_in", nominal_in = tmpDir() / "nominal_in";
  REQUIRE(run(slip, slip_in).status == 0);
  REQUIRE(run(nominal, nominal_in).status == 0);
  // The in-process runs differ from the event on (q5 by the slip), not before.
  const std::string differs = firstDifference(nominal_in / "log.csv", slip_in / "log.csv");
  INFO(differs);
  CHECK(differs.find("(t = 3.001), q5:") != std::string::npos);
  SECTION("the board runs the slip, the PC a nominal file: the in-process slip's log") {
    Emulator emulator(tmpDir(), "slip_board", "--lockstep --once --scenario " + slip);
    const fs::path out = tmpDir() / "slip_board";
    const CommandResult r = run(nominal, out, "--hal " + emulator.hal());
    INFO(r.err);
    checkHilRun(r, out);
    CHECK(firstDifference(slip_in / "log.csv", out / "log.csv") == "");
  }
  SECTION("the board runs the nominal file, the PC the slip's: the nominal log") {
    Emulator emulator(tmpDir(), "slip_pc", "--lockstep --once --scenario " + nominal);
    const fs::path out = tmpDir() / "slip_pc";
    const CommandResult r = run(slip, out, "--hal " + emulator.hal() + " --hal-plant-events board");
    INFO(r.err);
    checkHilRun(r, out);
    CHECK(firstDifference(nominal_in / "log.csv", out / "log.csv") == "");
  }
}
