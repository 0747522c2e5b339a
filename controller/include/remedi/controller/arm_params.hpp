// Named poses and tunable parameters of the arm that are not geometry (the URDF has that).
// Filled from models/arm_params.yaml by the scenarios library; plain data here so the
// controller never parses files in the tick.
#pragma once

#include "remedi/controller/types.hpp"

namespace remedi {

struct ArmParams {
  /// Init pose: the probe a few centimetres above the abdomen, pointing at it [rad].
  Vector7d q_init = Vector7d::Zero();
  /// Parking pose: folded beside the robot, where the assistant secures the arm [rad].
  Vector7d q_park = Vector7d::Zero();
};

}  // namespace remedi
