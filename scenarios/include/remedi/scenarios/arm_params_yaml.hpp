// Reads models/arm_params.yaml into ArmParams (degrees converted to rad here, once).
#pragma once

#include <string>

#include "remedi/controller/arm_params.hpp"

namespace remedi::scenarios {

/// Throws InputError naming file, line and key on any missing, unknown or invalid field.
ArmParams loadArmParams(const std::string& path);

}  // namespace remedi::scenarios
