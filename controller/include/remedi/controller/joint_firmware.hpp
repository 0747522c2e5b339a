// The firmware twin: what the JointsController's main motion controller runs at 1 kHz
// (paper section 3.1, Fig. 7). Per joint, a position loop (P, plus velocity feed-forward)
// feeds a velocity loop (PI with anti-windup) whose output, plus gravity compensation from
// the controller's model, plus static-friction compensation (a feed-forward of the
// identified friction along the PC's planned velocity), is the torque demand sent to the drive,
// saturated at the joint's effort limit. The same code serves the simulated board and the UDP
// emulator.
//
// Encoder counts come in raw; the firmware turns them into angles with an offset that is
// unknown until homing latches it at the home-switch edge.
//
// The firmware enforces the joint limits on what it is told (as libfranka's robot does): a
// command that tracks (Track, Homing) with q_sd outside a homed joint's limits, a velocity
// feed-forward above the joint's velocity limit, or a step of q_sd larger than the velocity
// limit allows in the periods its sequence says elapsed, is refused: not applied, counted
// by reason, and the joint's fault latched (kFaultCommand | kFaultDrive); while one is
// latched the drives are off and the brakes on, until a valid command with
// features::kClearFaults.
#pragma once

#include <array>
#include <cstdint>

#include "remedi/controller/joint_command.hpp"
#include "remedi/controller/kinematics.hpp"
#include "remedi/controller/tick.hpp"

namespace remedi {

/// Gains and limits of one joint's cascade. Units in brackets.
struct JointLoopParams {
  double kp_position = 30.0;     ///< position loop gain [1/s]
  double kp_velocity = 40.0;     ///< velocity loop proportional gain [N m s/rad]
  double ki_velocity = 800.0;    ///< velocity loop integral gain [N m/rad]
  double integral_limit = 10.0;  ///< anti-windup clamp of the integral term [N m]
  double velocity_limit = 1.5;   ///< clamp of the demanded velocity [rad/s]
  double torque_limit = 80.0;    ///< torque demand saturation [N m]
  double static_friction = 0.0;  ///< identified static friction, compensated [N m]
  /// |dq_ff| from which the full static_friction is fed forward; linear below [rad/s].
  double friction_threshold = 0.01;
  double following_error_limit = 0.05;  ///< |q_sd - q_s| above this is a fault [rad]
  double counts_per_rad = 1.0;          ///< encoder counts per joint radian [1/rad]
  double home_angle = 0.0;              ///< joint angle at the home-switch edge [rad]
  /// A homed angle on the wrong side of home_angle by more than this, for the home switch's
  /// state, is a wrong latched offset (joint_flags::kFaultHoming) [rad]; 0 = no check (a
  /// board configured without home switches' positions).
  double home_tolerance = 0.0;
};

struct FirmwareParams {
  std::array<JointLoopParams, kNumJoints> joints;
  double dt = kTickPeriod_s;           ///< control period [s]
  double velocity_filter_hz = 150.0;   ///< first-order filter on the count-difference velocity [Hz]
  double homing_velocity_limit = 0.2;  ///< demanded-velocity clamp while not homed [rad/s]
};

/// Inputs the board samples each period.
struct FirmwareSample {
  std::array<std::int64_t, kNumJoints> encoder_counts{};  ///< raw incremental counts
  std::uint16_t home_switches = 0;                        ///< bit i: joint i's home switch on
  /// Counts captured by the encoder interface at each joint's last home-switch edge (a
  /// hardware capture input, so the latch does not depend on the joint's speed).
  std::array<std::int64_t, kNumJoints> edge_counts{};
  /// The emergency button's hardware interlock: drives off and brakes on in this period,
  /// whatever the PC commands. The board's input electronics decode the active-low line
  /// (digital_inputs::kEmergencyButton): true when the line is low, a pressed button or a
  /// broken wire.
  bool emergency_stop = false;
};

/// The command as the board applies it.
struct FirmwareCommand {
  JointSpaceCommand c_js = JointSpaceCommand::kDrivesOff;
  Vector7d q_sd = Vector7d::Zero();   ///< [rad]
  Vector7d dq_ff = Vector7d::Zero();  ///< [rad/s]
  std::uint8_t features = features::kDefault;
  /// The PC's command sequence (one more per PC tick): tells a new command from the same one
  /// applied again, and how many periods a step of q_sd may span.
  std::uint32_t sequence = 0;
};

/// Why the firmware refused a command (FirmwareCommand), per joint.
enum class CommandLimit : std::uint8_t {
  kNone = 0,
  kPosition,  ///< q_sd outside [lower, upper] of a homed joint
  kVelocity,  ///< |dq_ff| above the joint's velocity limit
  kStep,      ///< |q_sd - previous reference| above what the velocity limit allows
};
const char* toString(CommandLimit r);

/// Refused commands by reason (one count per command, by the first joint's reason).
struct CommandRejections {
  std::uint64_t position = 0, velocity = 0, step = 0;
  std::uint64_t total() const { return position + velocity + step; }
};

/// What the board computed this period.
struct FirmwareOutput {
  Vector7d q_s = Vector7d::Zero();    ///< angles from counts and offsets [rad]
  Vector7d dq_s = Vector7d::Zero();   ///< filtered velocity estimate [rad/s]
  Vector7d tau_d = Vector7d::Zero();  ///< saturated torque demand [N m]
  Vector7d tau_g = Vector7d::Zero();  ///< gravity compensation part [N m]
  Vector7d tau_f = Vector7d::Zero();  ///< static-friction compensation part [N m]
  bool drives_enabled = false;
  bool brakes_engaged = true;
  std::array<std::uint16_t, kNumJoints> joint_flags{};  ///< homed, limit, following error
};

class JointFirmware {
 public:
  JointFirmware(const RobotModel& model, const FirmwareParams& params);

  /// Power-up: counts at power-up become the zero of the unhomed angle; drives off.
  void powerUp(const FirmwareSample& sample);
  /// Declares the joints homed with offsets such that the current counts read `q` (for
  /// scenarios that start "homed"); also sets the hold position to q.
  void setHomed(const FirmwareSample& sample, const Vector7d& q);

  /// Reads a new sample: angles from counts and offsets, the velocity estimate, and (while
  /// the board is homing) offsets latched at home-switch edges. Allocation-free.
  void sense(const FirmwareSample& sample);
  /// Computes the torque demand for `command` from the current estimates. Allocation-free.
  void control(const FirmwareCommand& command, FirmwareOutput& out);
  /// sense() then control(): one control period.
  void step(const FirmwareSample& sample, const FirmwareCommand& command, FirmwareOutput& out) {
    sense(sample);
    control(command, out);
  }

  const Vector7d& q_s() const { return q_s_; }    ///< [rad]
  const Vector7d& dq_s() const { return dq_s_; }  ///< [rad/s]
  /// joint_flags:: bits the firmware reports whatever it drives: homed, home switch, at
  /// limit, and a latched command fault (kFaultCommand | kFaultDrive).
  std::uint16_t sensedFlags(int joint) const;
  /// Commands refused so far, by reason.
  const CommandRejections& commandRejections() const { return rejections_; }
  /// The latched command fault of a joint (kNone when none).
  CommandLimit commandFault(int joint) const { return command_fault_[joint]; }
  bool commandFaulted() const;
  /// A step of q_sd may span at most this many sequence numbers (the board's N2: a longer
  /// gap ends the session) [periods].
  static constexpr std::uint32_t kMaxStepPeriods = 100;

  /// For a twin that follows a board from its published states (the shadow's firmware twin,
  /// docs/shadow.md); the board never calls it. Sets what one sample cannot give: the
  /// velocity estimate's filter state `dq_s` [rad/s] (the board's published dq_s) and the
  /// velocity loop's integral term [N m], as given (not clamped: a value beyond
  /// integral_limit is the board's, to be shown). Allocation-free.
  void syncLoopState(const Vector7d& dq_s, const Vector7d& integral) {
    dq_s_ = dq_s;
    integral_ = integral;
  }
  /// The velocity loop's integral term after the last control() [N m].
  const Vector7d& velocityIntegral() const { return integral_; }

  const FirmwareParams& params() const { return params_; }
  bool homed(int joint) const { return homed_[joint]; }
  /// The mode the board is in: the command's, or drives off under the emergency interlock.
  JointSpaceCommand mode() const { return last_mode_; }

 private:
  void updateEstimates(const FirmwareSample& sample);
  // Checks a new command against the limits; latches and counts a refusal (true = refused).
  bool refuse(const FirmwareCommand& command);
  void clearCommandState();

  const RobotModel& model_;
  FirmwareParams params_;
  KinematicsData kin_;
  std::array<std::int64_t, kNumJoints> offset_counts_{};
  std::array<std::int64_t, kNumJoints> last_counts_{};
  std::array<bool, kNumJoints> homed_{};
  std::uint16_t last_switches_ = 0;
  std::uint16_t switches_ = 0;
  bool emergency_stop_ = false;
  bool started_ = false;
  Vector7d q_s_ = Vector7d::Zero();
  Vector7d dq_s_ = Vector7d::Zero();
  Vector7d integral_ = Vector7d::Zero();  // velocity-loop integral term [N m]
  Vector7d q_hold_ = Vector7d::Zero();
  JointSpaceCommand last_mode_ = JointSpaceCommand::kDrivesOff;
  // Limits: the last command seen (a repeat is not checked or counted again), the last
  // accepted tracking reference and its sequence, joints whose zero moved since.
  FirmwareCommand last_command_;
  bool have_last_command_ = false;
  Vector7d q_ref_ = Vector7d::Zero();
  std::uint32_t ref_sequence_ = 0;
  bool ref_tracking_ = false;
  std::uint16_t rebased_ = 0;
  std::array<CommandLimit, kNumJoints> command_fault_{};
  CommandRejections rejections_;
};

}  // namespace remedi
