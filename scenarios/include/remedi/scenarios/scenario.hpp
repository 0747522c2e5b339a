// A scenario, resolved: read from YAML (docs/scenarios.md), validated, every default filled
// in, units converted to SI, parameter trees merged onto models/*.yaml and loaded into the
// typed parameter structs. Nothing here runs; runner.hpp does.
//
// Later issues add vocabulary by addition: a new event is one more struct in EventAction
// with its parser (scenario_timeline.cpp), writer (scenario_emit.cpp) and handler (runner);
// a new parameter section is one more row in the section table (scenario_params.cpp).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "remedi/controller/joint_command.hpp"
#include "remedi/controller/joint_firmware.hpp"
#include "remedi/controller/robot_model.hpp"
#include "remedi/scenarios/expectation.hpp"
#include "remedi/sim/sim_joints_controller.hpp"
#include "remedi/sim/tissue.hpp"

namespace remedi::scenarios {

inline constexpr double kTickSeconds = 0.001;  ///< the board's period [s]

/// Named starting points, so that focused scenarios need not start from power-off.
enum class InitialCondition : std::uint8_t {
  kQInitHomedEnabled,  ///< at q, homed; the first command (t = 0) is Track at q
  kQInitHomedOff,      ///< at q, homed, drives off, brakes on
  kPowerOff,           ///< at q, not homed, drives off, brakes on
};
const char* toString(InitialCondition c);

/// Joints an event applies to: bit i is joint i+1.
using JointMask = std::uint8_t;
inline constexpr JointMask kAllJoints = 0x7f;

/// Keep the reference of the selected joints where it is, at rest.
struct JointHoldEvent {
  JointMask joints = kAllJoints;
};
enum class MoveProfile : std::uint8_t { kQuintic };
/// Move the reference of the selected joints to q (or by q) over `duration_s`, at rest at
/// both ends.
struct JointMoveEvent {
  JointMask joints = kAllJoints;
  Vector7d q = Vector7d::Zero();  ///< target, or offset when relative [rad]
  bool relative = false;
  double duration_s = 1.0;  ///< [s]
  MoveProfile profile = MoveProfile::kQuintic;
};
/// q_ref = center + amplitude sin(2 pi f (t - t0) + phase) on the selected joints.
struct JointSineEvent {
  JointMask joints = kAllJoints;
  Vector7d amplitude = Vector7d::Zero();     ///< [rad]
  Vector7d frequency_hz = Vector7d::Zero();  ///< [Hz]
  Vector7d phase = Vector7d::Zero();         ///< [rad]
  bool around_current = true;                ///< center = the reference when the event starts
  Vector7d center = Vector7d::Zero();        ///< otherwise [rad]
};
/// Change the joint-space command c_js sent to the board.
struct JointCommandEvent {
  JointSpaceCommand mode = JointSpaceCommand::kTrack;
};
/// Switch features of the board's cascade (JointsCommand::features). -1 leaves it as is.
struct FeaturesEvent {
  std::int8_t friction_compensation = -1;
  std::int8_t gravity_compensation = -1;
};
/// Set digital inputs of the arm (plant side). -1 leaves it as is.
struct InputEvent {
  std::int8_t arm_secured = -1;
  std::int8_t emergency_button = -1;
};

using EventAction = std::variant<JointHoldEvent, JointMoveEvent, JointSineEvent, JointCommandEvent,
                                 FeaturesEvent, InputEvent>;

struct TimedEvent {
  double t = 0.0;         ///< [s]
  std::int64_t tick = 0;  ///< t / 1 ms
  EventAction action;
};

/// A parameter tree: models/<name>.yaml with the scenario's overrides merged in.
struct ParameterSection {
  std::string name;          ///< plant, firmware, patient
  std::string default_file;  ///< models/<name>.yaml
  YAML::Node tree;           ///< merged
};

struct Scenario {
  std::string source;  ///< the file read
  std::string root;    ///< project folder with models/
  std::string name;    ///< [A-Za-z0-9_.-]+, names the default output folder
  std::string description;
  std::uint64_t seed = 1;
  double duration_s = 0.0;  ///< [s]
  std::int64_t ticks = 0;   ///< duration / 1 ms
  int decimate = 1;         ///< log every n-th tick

  InitialCondition initial = InitialCondition::kQInitHomedEnabled;
  Vector7d q0 = Vector7d::Zero();      ///< initial joint angles [rad]
  Vector7d q_init = Vector7d::Zero();  ///< models/arm_params.yaml's q_init [rad]

  std::vector<ParameterSection> parameters;
  sim::PlantParams plant;
  FirmwareParams firmware;
  sim::PatientParams patient;
  std::shared_ptr<const RobotModel> model;
  std::string urdf_path, scene_path;

  std::vector<TimedEvent> timeline;  ///< in time order
  std::vector<ExpectationSpec> expectations;
};

struct LoadOptions {
  std::string root;               ///< project folder holding models/
  std::vector<std::string> sets;  ///< "key.path=value", applied in order
  std::optional<std::uint64_t> seed;
  std::optional<int> decimate;
};

/// Reads, validates and resolves a scenario. Throws InputError naming file, line and key.
Scenario loadScenario(const std::string& path, const LoadOptions& options);

/// The resolved scenario as YAML: every default filled in, SI units, the merged parameter
/// trees and the seed. Loading it again gives the same run.
std::string resolvedScenarioYaml(const Scenario& scenario);

}  // namespace remedi::scenarios
