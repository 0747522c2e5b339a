// Reads models/arm_params.yaml into ArmParams (degrees converted to rad here, once).
#pragma once

#include <string>

#include "remedi/controller/arm_params.hpp"
#include "remedi/controller/robot_model.hpp"

namespace remedi::scenarios {

/// Throws InputError naming file, line and key on any missing, unknown or invalid field.
ArmParams loadArmParams(const std::string& path);
/// The same, and q_init, q_park within the model's joint limits.
ArmParams loadArmParams(const std::string& path, const RobotModel& model);

}  // namespace remedi::scenarios
