// The arm monitoring system (paper 3.4): detects and isolates faults from what the PC knows
// each tick, and reports the first one (latched until reset) to the decision maker, which
// puts the arm in Failure in the same tick. Allocation-free, never throws.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "remedi/controller/robot_model.hpp"
#include "remedi/controller/tick.hpp"

namespace remedi {

enum class FaultCode : std::uint8_t {
  kNone,
  kEmergencyButton,
  kDriveFault,      ///< a drive reports a fault
  kOverCurrent,     ///< a drive tripped on over-current
  kEncoderFault,    ///< the encoder interface reports an error
  kEncoderJump,     ///< an implausible jump of a joint angle between two ticks
  kFollowingError,  ///< |q_sd - q_s| above the limit
  kJointLimit,      ///< a joint beyond its limit (plus margin)
  kFtSaturated,
  kFtNotFinite,
  kFtFrozen,
  kFtSensorError,
  kContactForce,    ///< |f_s| above the arm's 40 N
  kBoardSilent,     ///< no state from the JointsController for too long
  kMasterSilent,    ///< no message from the master for too long during teleoperation
  kTaskSpaceError,  ///< the tip away from x_sd (or turned from R_sd) beyond a bound for too long
  /// The safety stage had to replace a non-finite value of the PC's own command (it held the
  /// joint at its last command instead): a computation upstream went wrong.
  kCommandNotFinite,
  // Issue 15.
  kBrakeSlip,        ///< a braked joint moved beyond brake_slip_limit: its brake does not hold
  kOverTemperature,  ///< a drive's thermal protection tripped (joint_flags::kFaultOverTemperature)
  kHomingFault,      ///< a homed angle disagrees with its home switch (joint_flags::kFaultHoming)
  /// The board refused a command for the joint (joint_flags::kFaultCommand, its limits):
  /// the PC's own command was wrong, not the drive.
  kCommandRefused,
  /// The F/T's wrench at the probe tip has a moment no contact at the tip can make: the
  /// sensor's offset drifts (or the tool model is wrong).
  kFtImplausible,
  /// The haptic device's x_m stepped between two master samples further than a hand can
  /// move in that time (TeleopSlave's plausibility check): its encoder jumped.
  kHapticJump,
};
inline constexpr int kNumFaultCodes = 23;
const char* toString(FaultCode c);  ///< "drive_fault", "encoder_jump", ...

struct Fault {
  FaultCode code = FaultCode::kNone;
  int joint = -1;      ///< 0-based joint index, -1 when not a joint's
  double value = 0.0;  ///< what was measured (units of the check)
  double limit = 0.0;  ///< the threshold it crossed
  bool active() const { return code != FaultCode::kNone; }
};

/// Writes "drive_fault:j3" (1-based joint) or "ft_frozen" into buf; returns its length.
std::size_t formatFault(const Fault& f, char* buf, std::size_t size);

struct MonitoringParams {
  std::array<double, kNumJoints> following_error_limit{};  ///< [rad]
  double joint_limit_margin = 0.035;                       ///< allowed beyond the URDF limits [rad]
  /// A jump is a change of a joint angle between two fresh states above factor x velocity
  /// limit x dt x the ticks between the two samples [-] ...
  double encoder_jump_factor = 3.0;
  double encoder_jump_floor = 0.005;  ///< ... and above this [rad]
  double contact_force_limit = 40.0;  ///< [N]
  int board_timeout_ticks = 10;       ///< [ticks]
  int master_timeout_ticks = 300;     ///< [ticks]
  double dt = kTickPeriod_s;          ///< [s]
  /// Task-space following error: |p_tip - x_sd| above task_space_error_limit, or the angle
  /// between R_tip and R_sd above task_space_orientation_limit, on every tick for longer
  /// than task_space_error_time (more than time / dt consecutive ticks) is a fault.
  double task_space_error_limit = 0.02;       ///< [m]
  double task_space_orientation_limit = 0.1;  ///< [rad]
  double task_space_error_time = 0.1;         ///< [s]
  /// A joint whose brake the board reports engaged may not move further than this from
  /// where it was when the brake engaged [rad] (issue 15).
  double brake_slip_limit = 0.01;
  /// The probe touches the patient only at its tip, so the processed wrench moved to the tip
  /// has (almost) no moment there; |mu_s| above this is ft_implausible [N m] (issue 15).
  double tip_moment_limit = 1.0;
};

/// What monitoring looks at in one tick.
struct MonitoringInputs {
  bool board_fresh = true;         ///< a valid state arrived this tick
  bool board_error = false;        ///< the link reports an error
  const Vector7d* q_s = nullptr;   ///< measured joint angles [rad]
  const Vector7d* q_sd = nullptr;  ///< the command the board is tracking [rad]
  const std::array<std::uint16_t, kNumJoints>* joint_flags = nullptr;
  bool tracking = false;  ///< drives on and homed: following error applies
  bool homed = false;     ///< angles are absolute: limits and jumps apply
  bool emergency_button = false;
  /// Drives commanded on (Track, Homing): F/T faults and the contact force apply. With
  /// drives off a glitch, such as the jolt of the brakes engaging, cannot push on anyone.
  bool drives_active = true;
  std::uint8_t ft_faults = 0;    ///< ft_fault:: bits from the F/T processing
  double contact_force = 0.0;    ///< |f_s| [N]
  double tip_moment = 0.0;       ///< |mu_s|, the processed moment at the tip [N m]
  bool master_required = false;  ///< teleoperation coupled: the master link matters
  bool master_fresh = true;      ///< a master message arrived this tick
  /// Remote Examination: the arm takes the master's samples (coupled or not). A haptic
  /// fault below is only read while it is true.
  bool master_in_use = false;
  bool master_jump = false;        ///< TeleopSlaveOutputs::master_jump, this tick
  double master_step = 0.0;        ///< [m]
  double master_step_limit = 0.0;  ///< [m]
  /// A task-space mode ran last tick (Remote Examination, Hand Lead) with drives tracking:
  /// the tip must follow x_sd, R_sd. The errors below are only read while it is true.
  bool task_space = false;
  double task_space_error = 0.0;              ///< |p_tip - x_sd| [m]
  double task_space_orientation_error = 0.0;  ///< angle of Log(R_sd R_tip^T) [rad]
  /// Values (q_sd, dq_ff) that the safety stage found non-finite and replaced in the last
  /// tick's command [-], and the first joint they were on (-1: none). Any is a fault.
  int command_not_finite = 0;
  int command_not_finite_joint = -1;
  /// The board's period counter when q_s was sampled (JointsState::board_tick) [ticks];
  /// 0 = unknown. Between two fresh states the encoder jump check allows the motion of
  /// max(board ticks, PC ticks) elapsed between them.
  std::uint64_t board_tick = 0;
};

class Monitoring {
 public:
  Monitoring(const RobotModel& model, const MonitoringParams& params);
  /// Checks this tick; returns the latched fault (the first since reset()).
  const Fault& check(const MonitoringInputs& in);
  const Fault& latched() const { return latched_; }
  /// The fault found in the last check, even when another one was latched earlier.
  const Fault& current() const { return current_; }
  /// Acknowledge (RESET): forgets the latched fault and the watchdog counters.
  void reset();
  const MonitoringParams& params() const { return params_; }

 private:
  Fault firstFault(const MonitoringInputs& in);
  /// Ticks between last_q_ and this tick's sample, for the encoder jump check.
  double jumpTicks(std::uint64_t board_tick) const;

  const RobotModel& model_;
  MonitoringParams params_;
  Fault latched_, current_;
  Vector7d last_q_ = Vector7d::Zero();
  bool have_last_q_ = false;
  std::uint64_t last_board_tick_ = 0;  // board_tick of last_q_
  int ticks_since_last_q_ = 0;         // check() calls since last_q_ was taken
  std::uint16_t last_homed_mask_ = 0;
  int board_silent_ = 0;
  int master_silent_ = 0;
  int task_space_over_ = 0;  // consecutive ticks with the task-space error over its bound
  // Brake supervision: the angle of each joint when its brake engaged.
  Vector7d brake_q_ = Vector7d::Zero();
  std::uint16_t braked_mask_ = 0;
};

}  // namespace remedi
