// Reads the controller's parameter tree (models/controller.yaml, or the same tree after a
// scenario's `controller:` overrides were merged in) into ArmControllerParams. Unknown keys,
// wrong types and values out of range throw InputError naming file, line and key; the
// ranges are the ones the controller's own constructors enforce, so a file that loads
// never makes the ArmController throw.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

#include "remedi/controller/arm_controller.hpp"
#include "remedi/controller/joint_firmware.hpp"

namespace remedi::scenarios {

/// `arm` supplies the poses (q_init is also the IK's null-space posture); `firmware` the
/// following-error limits when the file says `following_error_limit_deg: firmware`.
ArmControllerParams loadControllerParams(const YAML::Node& tree, const std::string& source,
                                         const ArmParams& arm, const FirmwareParams& firmware);

}  // namespace remedi::scenarios
