#include "remedi/controller/decision_maker.hpp"

#include <array>

namespace remedi {
namespace {

constexpr std::array<const char*, kNumArmStates> kStateNames = {
    "Startup",
    "Active.WaitForArmUnsecure",
    "Active.Homing",
    "Active.RestMode",
    "Active.GoToInitPose",
    "Active.HoldPose",
    "Active.HandLead",
    "Active.ToolChange",
    "Active.RemoteExamination",
    "Active.Parking",
    "Shutdown",
    "Failure",
};

constexpr std::array<const char*, kNumRccsCommands> kCommandNames = {
    "NONE",
    "STARTUP",
    "SHUTDOWN",
    "FAILURE",
    "RESET",
    "HOLD",
    "GOTO_INIT_POSE",
    "HAND_LEAD",
    "TOOL_CHANGE",
    "TOOL_CHANGE_DONE",
    "REMOTE_EXAMINATION",
    "PARKING",
};

}  // namespace

const char* stateName(ArmState s) {
  return kStateNames[static_cast<int>(s)];
}

bool isActive(ArmState s) {
  return s != ArmState::kStartup && s != ArmState::kShutdown && s != ArmState::kFailure;
}

const char* toString(RccsCommand c) {
  return kCommandNames[static_cast<int>(c)];
}

bool parseRccsCommand(std::string_view text, RccsCommand& out) {
  for (int i = 1; i < kNumRccsCommands; ++i) {
    if (text == kCommandNames[i]) {
      out = static_cast<RccsCommand>(i);
      return true;
    }
  }
  return false;
}

const char* toString(TaskSpaceMode m) {
  switch (m) {
    case TaskSpaceMode::kNone:
      return "none";
    case TaskSpaceMode::kHoming:
      return "homing";
    case TaskSpaceMode::kJointTrajectory:
      return "joint_trajectory";
    case TaskSpaceMode::kHold:
      return "hold";
    case TaskSpaceMode::kHandLead:
      return "hand_lead";
    case TaskSpaceMode::kTeleoperation:
      return "teleoperation";
  }
  return "unknown";
}

void DecisionMaker::enter(ArmState s, std::uint8_t row) {
  out_.previous = out_.state;
  out_.state = s;
  out_.entered = true;
  out_.row = row;
  stopped_ = false;
}

void DecisionMaker::startIn(ArmState s) {
  out_ = DecisionOutputs{};
  out_.state = s;
  out_.previous = s;
  stopped_ = false;
  setModes();
}

const DecisionOutputs& DecisionMaker::step(const DecisionInputs& in) {
  out_.entered = false;
  out_.command_rejected = false;
  out_.tool_changed = false;
  out_.row = 0;
  const ArmState s = out_.state;
  const RccsCommand cmd = in.command;
  bool consumed = cmd == RccsCommand::kNone;

  // Rows 1-3: failures win from anywhere, in the tick they are seen.
  if (s != ArmState::kFailure) {
    if (in.emergency_button) {
      enter(ArmState::kFailure, 1);
    } else if (in.fault) {
      enter(ArmState::kFailure, 2);
    } else if (cmd == RccsCommand::kFailure) {
      enter(ArmState::kFailure, 3);
      consumed = true;
    }
  }
  // Row 4: a controlled shutdown from Startup or any Active state.
  if (!out_.entered && cmd == RccsCommand::kShutdown && s != ArmState::kShutdown &&
      s != ArmState::kFailure) {
    enter(ArmState::kShutdown, 4);
    consumed = true;
  }

  if (!out_.entered) {
    switch (s) {
      case ArmState::kStartup:
        if (cmd == RccsCommand::kStartup && in.startup_done) {
          // Rows 5-8: the Active entry state from Homing_DONE and ArmSecured.
          if (!in.homing_done && in.arm_secured)
            enter(ArmState::kWaitForArmUnsecure, 5);
          else if (!in.homing_done)
            enter(ArmState::kHoming, 6);
          else if (in.arm_secured)
            enter(ArmState::kRestMode, 7);
          else
            enter(ArmState::kGoToInitPose, 8);
          consumed = true;
        }
        break;
      case ArmState::kWaitForArmUnsecure:
        if (!in.arm_secured) enter(ArmState::kHoming, 9);  // row 9
        break;
      case ArmState::kHoming:
        if (in.arm_secured)
          enter(ArmState::kWaitForArmUnsecure, 10);  // row 10
        else if (in.homing_done)
          enter(ArmState::kGoToInitPose, 11);  // row 11
        break;
      case ArmState::kGoToInitPose:
        if (in.motion_done) enter(ArmState::kHoldPose, 12);  // row 12
        break;
      case ArmState::kHoldPose:
        switch (cmd) {  // rows 13-17: Hold Pose is the hub
          case RccsCommand::kHandLead:
            enter(ArmState::kHandLead, 13);
            consumed = true;
            break;
          case RccsCommand::kToolChange:
            enter(ArmState::kToolChange, 14);
            consumed = true;
            break;
          case RccsCommand::kRemoteExamination:
            enter(ArmState::kRemoteExamination, 15);
            consumed = true;
            break;
          case RccsCommand::kParking:
            enter(ArmState::kParking, 16);
            consumed = true;
            break;
          case RccsCommand::kGoToInitPose:
            enter(ArmState::kGoToInitPose, 17);
            consumed = true;
            break;
          default:
            break;
        }
        break;
      case ArmState::kHandLead:
        if (cmd == RccsCommand::kHold) {
          enter(ArmState::kHoldPose, 18);
          consumed = true;
        }
        break;
      case ArmState::kToolChange:
        if (cmd == RccsCommand::kToolChangeDone) {
          enter(ArmState::kHoldPose, 19);  // the new tool's parameters apply, F/T re-tared
          out_.tool_changed = true;
          consumed = true;
        } else if (cmd == RccsCommand::kHold) {
          enter(ArmState::kHoldPose, 20);  // aborted: the old tool stays
          consumed = true;
        }
        break;
      case ArmState::kRemoteExamination:
        if (cmd == RccsCommand::kHold) {
          enter(ArmState::kHoldPose, 21);
          consumed = true;
        } else if (cmd == RccsCommand::kParking) {
          enter(ArmState::kParking, 22);
          consumed = true;
        }
        break;
      case ArmState::kParking:
        if (in.motion_done && in.arm_secured)
          enter(ArmState::kRestMode, 23);  // row 23
        else if (cmd == RccsCommand::kHold) {
          enter(ArmState::kHoldPose, 24);
          consumed = true;
        }
        break;
      case ArmState::kRestMode:
        if (cmd == RccsCommand::kGoToInitPose && !in.arm_secured) {
          enter(ArmState::kGoToInitPose, 25);
          consumed = true;
        }
        break;
      case ArmState::kShutdown:
        if (!stopped_ && in.motion_done) {
          stopped_ = true;  // row 26: at rest, drives off and brakes on; Shutdown is final
          out_.row = 26;
        }
        break;
      case ArmState::kFailure:
        if (cmd == RccsCommand::kReset && !in.emergency_button && !in.fault) {
          enter(ArmState::kStartup, 27);  // row 27: acknowledged, re-initialise
          consumed = true;
        }
        break;
    }
  }
  if (!consumed) {  // row 28: a command that does not apply here changes nothing
    out_.command_rejected = true;
    ++rejected_;
    last_rejected_ = cmd;
    last_rejected_state_ = s;
  }
  setModes();
  return out_;
}

void DecisionMaker::setModes() {
  using J = JointSpaceCommand;
  using T = TaskSpaceMode;
  switch (out_.state) {
    case ArmState::kStartup:
    case ArmState::kWaitForArmUnsecure:
    case ArmState::kRestMode:
    case ArmState::kFailure:
      out_.c_ts = T::kNone;
      out_.c_js = J::kDrivesOff;
      break;
    case ArmState::kHoming:
      out_.c_ts = T::kHoming;
      out_.c_js = J::kHoming;
      break;
    case ArmState::kGoToInitPose:
    case ArmState::kParking:
      out_.c_ts = T::kJointTrajectory;
      out_.c_js = J::kTrack;
      break;
    case ArmState::kHoldPose:
    case ArmState::kToolChange:
      out_.c_ts = T::kHold;
      out_.c_js = J::kTrack;
      break;
    case ArmState::kHandLead:
      out_.c_ts = T::kHandLead;
      out_.c_js = J::kTrack;
      break;
    case ArmState::kRemoteExamination:
      out_.c_ts = T::kTeleoperation;
      out_.c_js = J::kTrack;
      break;
    case ArmState::kShutdown:
      out_.c_ts = stopped_ ? T::kNone : T::kHold;
      out_.c_js = stopped_ ? J::kDrivesOff : J::kTrack;
      break;
  }
}

}  // namespace remedi
