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
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "remedi/controller/arm_controller.hpp"
#include "remedi/controller/decision_maker.hpp"
#include "remedi/controller/joint_command.hpp"
#include "remedi/controller/joint_firmware.hpp"
#include "remedi/controller/robot_model.hpp"
#include "remedi/controller/tick.hpp"
#include "remedi/scenarios/expectation.hpp"
#include "remedi/scenarios/teleop.hpp"
#include "remedi/sim/sim_joints_controller.hpp"
#include "remedi/sim/tissue.hpp"

namespace remedi::scenarios {

/// The tick period under the format's name [s]: remedi::kTickPeriod_s (controller/tick.hpp).
inline constexpr double kTickSeconds = kTickPeriod_s;

/// Named starting points, so that focused scenarios need not start from power-off.
enum class InitialCondition : std::uint8_t {
  kQInitHomedEnabled,  ///< at q, homed; the first command (t = 0) is Track at q
  kQInitHomedOff,      ///< at q, homed, drives off, brakes on
  kPowerOff,           ///< at q, not homed, drives off, brakes on
};
const char* toString(InitialCondition c);

/// What runs on the PC side of the seam (docs/scenarios.md, "PC side").
enum class PcSide : std::uint8_t {
  kArmManager,  ///< the ArmController: decision maker, monitoring, task space (the default)
  kJointLevel,  ///< an engineering bench mode: joint events straight to the board
};
const char* toString(PcSide p);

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

// ---- Events of the arm manager (pc_side: arm_manager) -------------------------------------

/// An RCCS command for the decision maker (RCCS_CMD).
struct RccsEvent {
  RccsCommand command = RccsCommand::kHold;
};
/// A Cartesian reference x_d, R_d for the probe tip (S0), reached over `duration_s` by a
/// quintic (rest to rest) or at once (duration 0). Position and orientation are each
/// unchanged, absolute, or relative to the current reference.
struct ReferenceEvent {
  enum class Position : std::uint8_t { kKeep, kAbsolute, kOffset } position_mode = Position::kKeep;
  Vector3d position = Vector3d::Zero();  ///< the target, or the offset, in S0 [m]
  enum class Rotation : std::uint8_t {
    kKeep,
    kRelative,
    kAbsolute
  } rotation_mode = Rotation::kKeep;
  /// kRelative: rotation vector about the probe's own axes (the current reference's frame)
  /// [rad]; R_1 = R_0 Exp(rotation).
  Vector3d rotation = Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< kAbsolute: R_d itself
  double duration_s = 0.0;                                          ///< [s]; 0 = a step
};
/// Admittance on/off and parameter changes; NaN (or -1 for `enabled`) leaves a value as is.
struct AdmittanceEvent {
  std::int8_t enabled = -1;
  double mass = std::numeric_limits<double>::quiet_NaN();         ///< M [kg]
  double damping = std::numeric_limits<double>::quiet_NaN();      ///< D [N s/m]
  double stiffness = std::numeric_limits<double>::quiet_NaN();    ///< K [N/m]
  double inertia_o = std::numeric_limits<double>::quiet_NaN();    ///< M_o [kg m^2]
  double damping_o = std::numeric_limits<double>::quiet_NaN();    ///< D_o [N m s/rad]
  double stiffness_o = std::numeric_limits<double>::quiet_NaN();  ///< K_o [N m/rad]
};

// ---- Plant-side events (the assistant, faults) --------------------------------------------

/// The assistant pushes the probe tip with a force (S0) for `duration_s` (0: until the next
/// push event).
struct PushEvent {
  Vector3d force = Vector3d::Zero();  ///< [N]
  double duration_s = 0.0;            ///< [s]
};
/// The assistant mounts another probe: its mass and centre of mass in the F/T frame.
/// `declare`: the controller is told (ArmController::setNextTool; TOOL_CHANGE_DONE applies
/// it); false only to show what a wrong tool model does.
struct ToolEvent {
  double mass = 0.35;               ///< [kg]
  Vector3d com = Vector3d::Zero();  ///< [m], F/T frame
  bool declare = true;
};
/// The master link goes down (both directions lose every message) for `outage_s`: the
/// doctor's side and the arm stop hearing each other. Needs a `master:` section.
struct LinkEvent {
  double outage_s = 0.0;  ///< [s]
};
enum class FaultType : std::uint8_t {
  kDrive,
  kOverCurrent,
  kEncoderFrozen,
  kEncoderJump,
  kFtSaturated,
  kFtNan,
  kFtFrozen,
  kFtError,
  kBoardSilent,
};
const char* toString(FaultType f);
/// A fault injected into the simulated hardware, from this tick on.
struct FaultEvent {
  FaultType type = FaultType::kDrive;
  int joint = -1;         ///< 0-based, for the joint faults; -1 otherwise
  double jump_rad = 0.0;  ///< kEncoderJump [rad]
};

using EventAction = std::variant<JointHoldEvent, JointMoveEvent, JointSineEvent, JointCommandEvent,
                                 FeaturesEvent, InputEvent, RccsEvent, ReferenceEvent,
                                 AdmittanceEvent, PushEvent, ToolEvent, FaultEvent, LinkEvent>;
/// Events that need the simulated plant (a real board has no PlantSide).
bool needsPlant(const EventAction& a);

struct TimedEvent {
  double t = 0.0;         ///< [s]
  std::int64_t tick = 0;  ///< t / 1 ms
  EventAction action;
  int line = 0;  ///< 1-based line of the event in the file (0: not from a file's line)
};

/// A parameter tree: models/<name>.yaml with the scenario's overrides merged in.
struct ParameterSection {
  std::string name;          ///< plant, firmware, patient, controller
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

  PcSide pc_side = PcSide::kArmManager;
  InitialCondition initial = InitialCondition::kQInitHomedEnabled;
  /// arm_manager: the decision maker's state at t = 0 (startIn unless Startup).
  ArmState initial_state = ArmState::kHoldPose;
  Vector7d q0 = Vector7d::Zero();      ///< initial joint angles [rad]
  Vector7d q_init = Vector7d::Zero();  ///< models/arm_params.yaml's q_init [rad]
  Vector7d q_park = Vector7d::Zero();  ///< models/arm_params.yaml's q_park [rad]

  std::vector<ParameterSection> parameters;
  sim::PlantParams plant;
  FirmwareParams firmware;
  sim::PatientParams patient;
  ArmControllerParams controller;  ///< models/controller.yaml + overrides, arm poses filled in
  std::shared_ptr<const RobotModel> model;
  std::string urdf_path, scene_path;

  MasterSpec master;                 ///< the doctor's side (`master:`); disabled when absent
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
