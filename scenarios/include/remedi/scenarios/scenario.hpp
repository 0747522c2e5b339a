// A scenario, resolved: read from YAML (docs/scenarios.md), validated, every default filled
// in, units converted to SI, parameter trees merged onto models/*.yaml and loaded into the
// typed parameter structs. Nothing here runs; runner.hpp does.
//
// Later issues add vocabulary by addition: a new event is one more struct with its row in
// the registry (scenario_events.hpp) and its handler in the runner; a new parameter section
// is one more row in the section table (scenario_params.cpp). Plain data and YAML: no MuJoCo
// (the library remedi_scenario_format is built without it).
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
#include "remedi/scenarios/expectation_spec.hpp"
#include "remedi/scenarios/master_spec.hpp"
#include "remedi/scenarios/scenario_events.hpp"
#include "remedi/sim/plant_params.hpp"
#include "remedi/sim/tissue_params.hpp"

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
/// One parameter section of it, "NAME:" and its merged tree, the same bytes as yaml-cpp's
/// emitter writes for it at the top level (without a trailing newline). Trees of plain block
/// maps, block sequences, flow collections and plain scalars are written directly (yaml-cpp's
/// emitter checks each scalar's characters against its regular expressions: most of a short
/// run's time in writing scenario.yaml); anything else goes through the emitter.
std::string parameterSectionYaml(const ParameterSection& section);

}  // namespace remedi::scenarios
