// Reads the firmware and plant parameter trees (models/firmware.yaml, models/plant.yaml, or
// the same trees after a scenario's overrides were merged in) into their structs. Values
// in degrees are converted to rad here, once. Unknown keys, wrong types and values out of
// range throw InputError naming file, line and key.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

#include "remedi/controller/joint_firmware.hpp"
#include "remedi/controller/robot_model.hpp"
#include "remedi/sim/plant_params.hpp"
#include "remedi/sim/tissue_params.hpp"

namespace remedi::scenarios {

/// `model` supplies defaults the file does not repeat (torque limits = URDF efforts,
/// velocity limits = URDF velocities).
FirmwareParams loadFirmwareParams(const YAML::Node& tree, const std::string& source,
                                  const RobotModel& model, const sim::PlantParams& plant);
sim::PlantParams loadPlantParams(const YAML::Node& tree, const std::string& source);
sim::PatientParams loadPatientParams(const YAML::Node& tree, const std::string& source);

}  // namespace remedi::scenarios
