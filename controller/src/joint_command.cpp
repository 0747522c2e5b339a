#include "remedi/controller/joint_command.hpp"

namespace remedi {

const char* toString(JointSpaceCommand c) {
  switch (c) {
    case JointSpaceCommand::kDrivesOff: return "drives_off";
    case JointSpaceCommand::kRelax: return "relax";
    case JointSpaceCommand::kHold: return "hold";
    case JointSpaceCommand::kTrack: return "track";
    case JointSpaceCommand::kHoming: return "homing";
  }
  return "unknown";
}

}  // namespace remedi
