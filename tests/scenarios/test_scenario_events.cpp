// The event registry (scenario_events.hpp): every type is read from its declared keys,
// written back to the resolved scenario.yaml and read again to the same scenario; the keys
// MapReader accepts are the declared ones; the PC side and plant checks come from the
// registry rows.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/yaml_util.hpp"

using namespace remedi;
using namespace remedi::scenarios;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("remedi_events_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

Scenario load(const std::string& name, const std::string& text) {
  LoadOptions opt;
  opt.root = REMEDI_TEST_ROOT;
  return loadScenario(writeTemp(name, text), opt);
}

std::string loadError(const std::string& name, const std::string& text) {
  try {
    load(name, text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Every event type with (nearly) every key it has, on the PC side that runs it.
const char* const kJointLevel = R"yaml(duration: 2
pc_side: joint_level
timeline:
  - {t: 0, event: joint_hold, joints: [1, 2]}
  - {t: 0.1, event: joint_move, joints: 3, q_deg: 1, relative: true, duration: 0.5, profile: quintic}
  - {t: 0.2, event: joint_move, joints: [6, 7], q_rad: [-1, -1.5], duration: 0.25}
  - {t: 0.3, event: joint_sine, joints: [4, 5], amplitude_deg: [1, 2], frequency_hz: [0.5, 1], phase_mrad: 100, around: init}
  - {t: 0.4, event: joint_sine, joints: 2, amplitude_mrad: 3, frequency_hz: 2, around: current}
  - {t: 0.5, event: features, friction_compensation: false, gravity_compensation: true}
  - {t: 0.6, event: input, arm_secured: true, emergency_button: false}
  - {t: 0.7, event: push, force_N: [1, -2, 3], duration: 0.1}
  - {t: 0.8, event: push, force_N: [0, 0, 0]}
  - {t: 0.9, event: tool, mass_kg: 0.5, com_mm: [1, 2, 70], declare: false}
  - {t: 1.0, event: fault, type: encoder_jump, joint: 2, jump_deg: 3}
  - {t: 1.1, event: fault, type: ft_nan}
  - {t: 1.2, event: joint_command, mode: hold}
  - {t: 1.3, event: world, type: payload, mass_kg: 0.5, com_mm: [0, 0, 60]}
  - {t: 1.4, event: world, type: obstacle, link: 4, shape: box, position_mm: [400, 0, 300], half_size_mm: [10, 20, 30]}
  - {t: 1.5, event: world, type: obstacle, link: 5, shape: sphere, position_m: [0.4, 0.1, 0.3], radius_mm: 30}
  - {t: 1.6, event: world, type: friction, joint: 3, scale: 2}
  - {t: 1.7, event: world, type: encoder_slip, joint: 5, counts: -8}
)yaml";

const char* const kArmManager = R"yaml(duration: 2
master:
  hand:
    - {t: 0}
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.1, event: reference, position_mm: [400, 0, 300], rotation_deg: [0, 0, 10], duration: 0.5}
  - {t: 0.2, event: reference, offset_m: [0, 0, -0.01], orientation: [0, 1, 0, 0], duration: 0}
  - {t: 0.3, event: admittance, enabled: false, mass_kg: 2, damping_Ns_m: 3, stiffness_N_m: 4, inertia_kgm2: 0.1, damping_Nms_rad: 0.2, stiffness_Nm_rad: 0.3}
  - {t: 0.4, event: admittance, stiffness_N_m: 500}
  - {t: 0.5, event: link, outage: 0.25}
  - {t: 0.6, event: fault, type: drive, joint: 7}
)yaml";

std::string body(const std::string& s) {
  return s.substr(s.find('\n'));  // past the comment naming the source
}

}  // namespace

TEST_CASE("Every registry row reads, writes back and reads again to the same events") {
  std::set<std::string> covered;
  for (const char* text : {kJointLevel, kArmManager}) {
    const Scenario a = load("events.yaml", text);
    const std::string resolved = resolvedScenarioYaml(a);
    const Scenario b = load("events_again.yaml", resolved);
    CHECK(body(resolvedScenarioYaml(b)) == body(resolved));
    REQUIRE(b.timeline.size() == a.timeline.size());
    for (std::size_t i = 0; i < a.timeline.size(); ++i) {
      INFO(i);
      CHECK(a.timeline[i].action.index() == b.timeline[i].action.index());
      CHECK(b.timeline[i].tick == a.timeline[i].tick);
      covered.insert(eventName(a.timeline[i].action));
    }
  }
  // A new row needs its line above: this test covers every type.
  for (const EventInfo& e : kEventInfos) {
    INFO(e.name);
    CHECK(covered.count(e.name) == 1);
  }
}

TEST_CASE("The keys of an event are its struct's declared ones") {
  const Scenario a = load("values.yaml", kJointLevel);
  const auto& move = std::get<JointMoveEvent>(a.timeline[2].action);
  CHECK(move.joints == 0b1100000);
  CHECK(move.q[5] == -1.0);
  CHECK(move.q[6] == -1.5);
  CHECK_FALSE(move.relative);
  CHECK(move.duration_s == 0.25);
  const auto& sine = std::get<JointSineEvent>(a.timeline[4].action);
  CHECK(sine.around_current);
  CHECK(sine.amplitude[1] == Approx(0.003));
  const auto& jump = std::get<FaultEvent>(a.timeline[10].action);
  CHECK(jump.type == FaultType::kEncoderJump);
  CHECK(jump.joint == 1);
  CHECK(jump.jump_rad == Approx(3 * std::numbers::pi / 180));
  CHECK(std::get<PushEvent>(a.timeline[8].action).duration_s == 0.0);  // until the next push

  // The unknown-key message lists the declared keys, t and event first.
  const std::string err =
      loadError("unknown.yaml",
                "duration: 1\npc_side: joint_level\ntimeline:\n"
                "  - {t: 0, event: joint_move, q_deg: 1, duration: 1, speed: 3}\n");
  std::string keys = "t, event";
  for (const Key& k : keysOf<JointMoveEvent>()) {
    keys += ", " + std::string(k.name) + (k.dim == Dimension::kAngle ? "_<unit>" : "");
  }
  CHECK_THAT(err, Contains("timeline[0].speed: expected one of: " + keys + ", got unknown key"));
}

TEST_CASE("The PC-side error lists the registry's events of the PC side, link included") {
  // Before the registry the arm manager's list was written out by hand and left out link.
  const std::string err =
      loadError("misfit.yaml", "duration: 1\ntimeline:\n  - {t: 0, event: joint_hold}\n");
  CHECK_THAT(err, Contains("timeline[0].event: expected an event the arm manager runs"));
  CHECK_THAT(err, Contains("joint events need pc_side: joint_level, got 'joint_hold'"));
  for (const EventInfo& e : kEventInfos) {
    INFO(e.name);
    const bool listed = err.find(std::string(" ") + e.name + ",") != std::string::npos ||
                        err.find(std::string(" ") + e.name + ";") != std::string::npos;
    CHECK(listed == (e.side != EventSide::kJointLevel));
  }
  const std::string err2 = loadError("misfit2.yaml",
                                     "duration: 1\npc_side: joint_level\ntimeline:\n"
                                     "  - {t: 0, event: rccs, command: HOLD}\n");
  CHECK_THAT(err2, Contains("an event of pc_side: joint_level: joint_hold, joint_move"));
  CHECK_THAT(err2, Contains("; rccs needs pc_side: arm_manager, got 'rccs'"));
}

TEST_CASE("The registry rows say which events need the simulated plant and which PC side") {
  for (std::size_t i = 0; i < kNumEventTypes; ++i) {
    const EventAction a = makeEvent(i);
    CHECK(a.index() == i);
    CHECK(findEventType(kEventInfos[i].name) == static_cast<int>(i));
  }
  CHECK(findEventType("dance") == -1);
  CHECK(needsPlant(EventAction{InputEvent{}}));
  CHECK(needsPlant(EventAction{PushEvent{}}));
  CHECK(needsPlant(EventAction{ToolEvent{}}));
  CHECK(needsPlant(EventAction{FaultEvent{}}));
  CHECK_FALSE(needsPlant(EventAction{LinkEvent{}}));
  CHECK_FALSE(needsPlant(EventAction{RccsEvent{}}));
  CHECK(eventInfo(EventAction{LinkEvent{}}).side == EventSide::kArmManager);
  CHECK(eventInfo(EventAction{FeaturesEvent{}}).side == EventSide::kEither);
  CHECK(eventInfo(EventAction{JointSineEvent{}}).side == EventSide::kJointLevel);
}
