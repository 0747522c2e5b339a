// The scenario format: units converted once, defaults filled in, overrides merged, the
// resolved scenario reading back to the same scenario, and the errors the CLI tests do not
// already cover.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/yaml_util.hpp"

using namespace remedi;
using namespace remedi::scenarios;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string writeTemp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("remedi_format_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

Scenario load(const std::string& name, const std::string& text, LoadOptions opt = {}) {
  opt.root = REMEDI_TEST_ROOT;
  return loadScenario(writeTemp(name, text), opt);
}

}  // namespace

TEST_CASE("Defaults are filled in and units converted to SI once") {
  const Scenario sc = load("defaults.yaml", R"(duration: 2.5
pc_side: joint_level
timeline:
  - t: 0.5
    event: joint_sine
    joints: [2, 5]
    amplitude_deg: [1, 2]
    frequency_hz: 0.5
    phase_mrad: 100
  - t: 1
    event: joint_move
    joints: 4
    q_deg: -40
    duration: 0.5
  - t: 2
    event: input
    arm_secured: true
expect:
  - signal: tip_z
    stat: final
    equals_mm: 78
    tolerance_mm: 0.5
  - signal: following_error
    joints: [1, 7]
    stat: rms
    below_deg: 0.01
)");
  CHECK(sc.name == "defaults");  // from the file name
  CHECK(sc.description.empty());
  CHECK(sc.seed == 1);
  CHECK(sc.decimate == 1);
  CHECK(sc.ticks == 2500);
  CHECK(sc.initial == InitialCondition::kQInitHomedEnabled);
  CHECK(sc.q0 == sc.q_init);
  CHECK(sc.q_init[0] == Approx(-16 * kDeg));
  REQUIRE(sc.timeline.size() == 3);
  CHECK(sc.timeline[0].tick == 500);
  const auto& sine = std::get<JointSineEvent>(sc.timeline[0].action);
  CHECK(sine.joints == 0b0010010);
  CHECK(sine.amplitude[1] == Approx(1 * kDeg));
  CHECK(sine.amplitude[4] == Approx(2 * kDeg));
  CHECK(sine.amplitude[0] == 0.0);
  CHECK(sine.frequency_hz[4] == 0.5);
  CHECK(sine.phase[1] == Approx(0.1));
  CHECK(sine.around_current);
  const auto& move = std::get<JointMoveEvent>(sc.timeline[1].action);
  CHECK(move.joints == 0b0001000);
  CHECK(move.q[3] == Approx(-40 * kDeg));
  CHECK_FALSE(move.relative);
  CHECK(std::get<InputEvent>(sc.timeline[2].action).arm_secured == 1);
  CHECK(std::get<InputEvent>(sc.timeline[2].action).emergency_button == -1);
  REQUIRE(sc.expectations.size() == 2);
  CHECK(sc.expectations[0].limit == Approx(0.078));
  CHECK(sc.expectations[0].tolerance == Approx(0.0005));
  CHECK(sc.expectations[0].from_tick == 0);
  CHECK(sc.expectations[0].to_tick == 2500);
  CHECK(sc.expectations[1].limit == Approx(0.01 * kDeg));
  CHECK(sc.expectations[1].joints == 0b1000001);
  CHECK_FALSE(sc.expectations[1].name.empty());
  // The parameter trees are the defaults from models/, loaded into the typed structs.
  REQUIRE(sc.parameters.size() == 4);  // plant, firmware, patient, controller
  CHECK(sc.parameters[0].name == "plant");
  CHECK(sc.plant.encoder_lines == 500);
  CHECK(sc.firmware.joints[0].kp_position == 40.0);  // models/firmware.yaml
}

TEST_CASE("Parameter overrides and --set merge onto the defaults") {
  LoadOptions opt;
  opt.sets = {"firmware.kp_velocity.2=99", "plant.ft.noise_force=0.5", "duration=0.25",
              "initial=power_off", "description=set from the command line"};
  opt.seed = 42;
  opt.decimate = 5;
  const Scenario sc = load("overrides.yaml", R"(duration: 1
seed: 3
plant:
  encoder_lines: 1000
  brake_torque: 99
firmware:
  kp_position: {1: 10, 7: 12}
)",
                           opt);
  CHECK(sc.plant.encoder_lines == 1000);
  CHECK(sc.plant.brake_torque[3] == 99.0);
  CHECK(sc.plant.ft_noise_force == 0.5);
  CHECK(sc.plant.gear_ratio[0] == 160.0);  // untouched default
  CHECK(sc.firmware.joints[0].kp_position == 10.0);
  CHECK(sc.firmware.joints[1].kp_position == 40.0);
  CHECK(sc.firmware.joints[6].kp_position == 12.0);
  CHECK(sc.firmware.joints[1].kp_velocity == 99.0);
  CHECK(sc.duration_s == 0.25);
  CHECK(sc.initial == InitialCondition::kPowerOff);
  CHECK(sc.seed == 42);
  CHECK(sc.decimate == 5);
  CHECK(sc.description == "set from the command line");
}

TEST_CASE("The resolved scenario reads back to the same scenario") {
  const Scenario a = load("resolve_me.yaml", R"(name: resolve_me
duration: 3
pc_side: joint_level
initial:
  condition: q_init_homed_enabled
  q_deg: [-10, 20, 10, -50, 5, -60, -90]
plant:
  ft: {bias: [0, 0, 0, 0, 0, 0]}
timeline:
  - {t: 0, event: features, friction_compensation: false}
  - {t: 0.1, event: joint_sine, amplitude_deg: 2, frequency_hz: [1, 1, 1, 1, 1, 1, 2], around: init}
  - {t: 1.5, event: joint_hold, joints: [1, 2]}
  - {t: 2, event: joint_move, q_deg: 1, relative: true, duration: 0.7}
  - {t: 2.5, event: joint_command, mode: hold}
  - {t: 2.9, event: input, emergency_button: true}
expect:
  - {signal: q3, stat: at, at: 1, equals_deg: 10, tolerance_deg: 0.1}
  - {signal: state, stat: visits, equals: JointLevel, from: 1}
  - {signal: tau, joints: [2], stat: max_abs, above_Nm: 0}
)");
  const std::string text = resolvedScenarioYaml(a);
  const Scenario b = load("resolved.yaml", text);
  auto body = [](const std::string& s) { return s.substr(s.find('\n')); };  // past the header
  CHECK(body(resolvedScenarioYaml(b)) == body(text));
  CHECK(b.name == a.name);
  CHECK(b.q0 == a.q0);
  CHECK(b.plant.ft_bias.isZero());
  REQUIRE(b.timeline.size() == a.timeline.size());
  const auto& sa = std::get<JointSineEvent>(a.timeline[1].action);
  const auto& sb = std::get<JointSineEvent>(b.timeline[1].action);
  CHECK(sb.amplitude == sa.amplitude);  // bit for bit: shortest round-trip printing
  CHECK(sb.center == a.q_init);         // "around: init" is written as the center it meant
  CHECK_FALSE(sb.around_current);
  CHECK(std::get<JointMoveEvent>(b.timeline[3].action).relative);
  REQUIRE(b.expectations.size() == 3);
  CHECK(b.expectations[0].limit == a.expectations[0].limit);
  CHECK(b.expectations[0].tolerance == a.expectations[0].tolerance);
  CHECK(b.expectations[1].text_value == "JointLevel");
  CHECK(b.expectations[2].to_s == 3.0);
}

TEST_CASE("More invalid scenarios each naming its line and key") {
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {"duration: 1\npatient:\n  stiffness: 3\n", ":3: patient.stiffness"},
      {"duration: 1\ntimeline:\n  - {t: 0, event: joint_sine, amplitude_deg: 1, frequency_hz: 1,"
       " around: init, center_deg: 0}\n",
       ":3: timeline[0].around"},
      {"duration: 1\nexpect:\n  - {signal: q1, stat: max, below_rad: 1, tolerance_rad: 0.1}\n",
       ":3: expect[0].tolerance_rad"},
      {"duration: 1\nexpect:\n  - {signal: state, stat: visits, below: 1}\n",
       ":3: expect[0].below"},
      {"duration: 1\nexpect:\n  - {signal: q1, stat: max, at: 0.5, below_rad: 1}\n",
       ":3: expect[0].at"},
      {"duration: 1\nexpect:\n  - {signal: tip_z, joints: all, stat: max, below_m: 1}\n",
       ":3: expect[0].joints"},
      {"duration: 1\nexpect:\n  - {signal: tip_z, stat: max, below_deg: 1}\n",
       ":3: expect[0].below_deg"},
      {"duration: 1\nexpect:\n  - {signal: q2, stat: max, below_rad: 1, above_rad: 0}\n",
       ":3: expect[0]"},
      {"duration: 1\ntimeline:\n  - {t: 0, event: joint_move, joints: [3, 2], q_deg: 0, duration: "
       "1}\n",
       ":3: timeline[0].joints[1]"},
      {"duration: 1\ntimeline:\n  - {t: 0, event: joint_command, mode: fly}\n",
       ":3: timeline[0].mode"},
      {"duration: 1\ntimeline:\n  - {t: 0, event: input}\n", ":3: timeline[0].arm_secured"},
      {"duration: 1\nname: has space\n", ":2: name"},
      {"duration: 1\nseed: -4\n", ":2: seed"},
      {"duration: 1\nlog: {decimate: 0}\n", ":2: log.decimate"},
      {"duration: 1\ntimeline:\n  t: 0\n", ":3: timeline"},
      {"duration: 1\nfirmware:\n  kp_position: {8: 1}\n", ":3: firmware.kp_position.8"},
      {"duration: 1\nfirmware: 3\n", ":2: firmware"},
      {"- duration: 1\n", ":1: (top level)"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const std::string name = "invalid_" + std::to_string(i++) + ".yaml";
    INFO(c.text);
    CHECK_THROWS_AS(load(name, c.text), InputError);
    CHECK_THROWS_WITH(load(name, c.text), Contains(name + c.message));
  }
}
