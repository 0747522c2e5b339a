// The Arm Decision Maker (ADM): the finite-state machine of paper section 3.4 (Figs. 8-9,
// which the text lacks; docs/decision-maker.md has the completed transition table, every
// row of which has a test in tests/controller/test_decision_maker.cpp).
//
// One step per 1 kHz tick, after monitoring: inputs are this tick's RCCS command and the
// signals of the arm; outputs are the state, the task-space mode c_ts and the joint-space
// command c_js. Allocation-free, never throws.
#pragma once

#include <cstdint>
#include <string_view>

#include "remedi/controller/joint_command.hpp"

namespace remedi {

enum class ArmState : std::uint8_t {
  kStartup,
  kWaitForArmUnsecure,
  kHoming,
  kRestMode,
  kGoToInitPose,
  kHoldPose,
  kHandLead,
  kToolChange,
  kRemoteExamination,
  kParking,
  kShutdown,
  kFailure,
};
inline constexpr int kNumArmStates = 12;
/// "Startup", "Active.Homing", ..., "Shutdown", "Failure" (the log's state column).
const char* stateName(ArmState s);
bool isActive(ArmState s);

/// Commands of the ReMeDi Robot Central Control System (RCCS_CMD).
enum class RccsCommand : std::uint8_t {
  kNone,
  kStartup,
  kShutdown,
  kFailure,
  kReset,  ///< acknowledge a failure (leaves Failure when it is safe)
  kHold,   ///< end the current action: back to Hold Pose
  kGoToInitPose,
  kHandLead,
  kToolChange,
  kToolChangeDone,  ///< the assistant has mounted the new tool
  kRemoteExamination,
  kParking,
};
inline constexpr int kNumRccsCommands = 12;
const char* toString(RccsCommand c);  ///< "STARTUP", "HAND_LEAD", ...
/// Parses "STARTUP", "HAND_LEAD", ... (the scenario vocabulary); false when unknown.
bool parseRccsCommand(std::string_view text, RccsCommand& out);

/// What the task-space part of the controller does (c_ts).
enum class TaskSpaceMode : std::uint8_t {
  kNone,             ///< nothing moves (drives off)
  kHoming,           ///< the homing procedure drives the joints
  kJointTrajectory,  ///< a joint-space trajectory generator (GoTo Init Pose, Parking)
  kHold,             ///< hold the current pose
  kHandLead,         ///< F/T wrench -> demanded velocity
  kTeleoperation,    ///< setpoints from the master -> admittance -> IK
};
const char* toString(TaskSpaceMode m);

struct DecisionInputs {
  RccsCommand command = RccsCommand::kNone;  ///< this tick's command, if any
  bool startup_done = false;                 ///< low-level components initialised (Startup_Done)
  bool homing_done = false;                  ///< every joint homed (Homing_DONE)
  bool arm_secured = false;                  ///< ArmSecured sensor
  bool emergency_button = false;             ///< emergency button pressed
  bool fault = false;                        ///< monitoring reports a component failure
  bool motion_done = false;  ///< the active generator reached its goal / the arm stopped
};

struct DecisionOutputs {
  ArmState state = ArmState::kStartup;
  TaskSpaceMode c_ts = TaskSpaceMode::kNone;
  JointSpaceCommand c_js = JointSpaceCommand::kDrivesOff;
  bool entered = false;  ///< the state changed this tick
  ArmState previous = ArmState::kStartup;
  bool command_rejected = false;  ///< this tick's command does not apply in this state
  /// TOOL_CHANGE_DONE ended a tool change this tick (row 19; not a HOLD, row 20): the new
  /// tool's mass parameters apply and the F/T sensor is re-tared.
  bool tool_changed = false;
  std::uint8_t row = 0;  ///< transition-table row that fired (0: none), for reports and tests
};

class DecisionMaker {
 public:
  /// Power on: Startup.
  DecisionMaker() = default;
  const DecisionOutputs& step(const DecisionInputs& in);
  /// Scenario set-up only: starts in `s` as if the arm had got there (no row fires).
  void startIn(ArmState s);
  const DecisionOutputs& outputs() const { return out_; }
  ArmState state() const { return out_.state; }
  std::uint32_t rejectedCommands() const { return rejected_; }
  RccsCommand lastRejected() const { return last_rejected_; }
  /// The state the last rejected command was refused in (the state before this tick's
  /// step: a tick may refuse a command and then enter Failure by row 1 or 2).
  ArmState lastRejectedState() const { return last_rejected_state_; }

 private:
  void enter(ArmState s, std::uint8_t row);
  void setModes();

  DecisionOutputs out_;
  bool stopped_ = false;  // Shutdown: the arm has come to rest, drives may go off
  std::uint32_t rejected_ = 0;
  RccsCommand last_rejected_ = RccsCommand::kNone;
  ArmState last_rejected_state_ = ArmState::kStartup;
};

}  // namespace remedi
