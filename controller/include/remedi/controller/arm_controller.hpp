// The PC side of the arm, one 1 kHz tick at a time (DESIGN.md, "One 1 kHz tick", steps 2-6):
// F/T processing -> monitoring -> decision maker -> the active mode (trajectory generator,
// homing, hold, hand lead, or setpoint -> 40 N cap -> admittance -> IK) -> the command's
// safety stage (finite check, limit, rate limit; ArmController::safetyStage). Plain inputs
// and outputs, so the same object runs against the simulated board and the real one.
// Allocation-free in step().
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "remedi/controller/admittance.hpp"
#include "remedi/controller/arm_params.hpp"
#include "remedi/controller/decision_maker.hpp"
#include "remedi/controller/force_limit.hpp"
#include "remedi/controller/ft_processing.hpp"
#include "remedi/controller/ik.hpp"
#include "remedi/controller/joint_trajectory.hpp"
#include "remedi/controller/monitoring.hpp"
#include "remedi/controller/teleop_slave.hpp"
#include "remedi/controller/tick.hpp"

namespace remedi {

/// Hand Lead (paper 3.4): the assistant's push on the probe becomes a demanded velocity,
/// an admittance without spring: v = f / D outside a dead band, with speed limits.
struct HandLeadParams {
  double damping = 40.0;           ///< D [N s/m]: 8 N push -> 0.2 m/s before the limit
  double damping_o = 2.0;          ///< D_o [N m s/rad]
  double dead_band_force = 2.0;    ///< [N]
  double dead_band_torque = 0.15;  ///< [N m]
  double max_speed = 0.1;          ///< [m/s]
  double max_angular_speed = 0.4;  ///< [rad/s]
};

struct ArmControllerParams {
  ArmParams arm;
  MonitoringParams monitoring;
  AdmittanceParams admittance;
  IkParams ik;
  ForceCapParams force_cap;
  FtParams ft;
  HandLeadParams hand_lead;
  double homing_speed = 0.05;                 ///< joint speed while searching home switches [rad/s]
  double trajectory_velocity_fraction = 0.4;  ///< of the URDF velocity limits [-]
  double trajectory_acceleration = 0.8;       ///< [rad/s^2]
  double settle_tolerance = 0.002;            ///< trajectory done when |q_s - goal| below [rad]
  double rest_velocity = 0.002;               ///< Shutdown: the arm is at rest below this [rad/s]
  double dt = kTickPeriod_s;                  ///< [s]
};

/// What the PC knows of the arm this tick (the JointsController's state, plain).
struct ArmFeedback {
  bool fresh = false;       ///< a new valid state arrived this tick
  bool link_error = false;  ///< the link to the board reports an error
  /// The board's period counter at the sample (JointsState::board_tick), 0 = unknown: how
  /// many ticks passed between two fresh states, for the encoder jump check.
  std::uint64_t board_tick = 0;
  Vector7d q_s = Vector7d::Zero();   ///< [rad]
  Vector7d dq_s = Vector7d::Zero();  ///< [rad/s]
  std::array<std::uint16_t, kNumJoints> joint_flags{};
  std::uint32_t digital_inputs = 0;
  FtRaw ft;
};

/// The tick's command and what the controller computed, for the board and for logs.
struct ArmOutputs {
  JointSpaceCommand c_js = JointSpaceCommand::kDrivesOff;
  Vector7d q_sd = Vector7d::Zero();   ///< [rad]
  Vector7d dq_ff = Vector7d::Zero();  ///< [rad/s]
  std::uint8_t features = features::kDefault;
  ArmState state = ArmState::kStartup;
  TaskSpaceMode c_ts = TaskSpaceMode::kNone;
  Fault fault;                                 ///< latched fault (ACS_STAT)
  Isometry3d X_S0_P = Isometry3d::Identity();  ///< measured tip pose, FK(q_s)
  Vector3d x_d = Vector3d::Zero();             ///< reference x_d [m] (NaN when none)
  Matrix3d R_d = Matrix3d::Identity();
  Vector3d x_sd = Vector3d::Zero();  ///< after admittance [m] (NaN when none)
  Matrix3d R_sd = Matrix3d::Identity();
  Vector6d h_s = Vector6d::Zero();  ///< processed F/T at P in S0 [N, N m]
  /// h_s is from this tick's sample (false: zero before homing and tare; held at its last
  /// value on a NaN sample or while a brake engages, FtStatus::held). Hand Lead stands still.
  bool h_s_valid = false;
  bool reference_valid = false;  ///< x_d/x_sd mean something in this mode
};

/// What the safety stage changed in the commands it let through, since construction.
struct SafetyCounts {
  std::uint64_t non_finite = 0;    ///< non-finite q_sd or dq_ff values replaced (each a fault)
  std::uint64_t limited = 0;       ///< q_sd values clamped into the joint's URDF range
  std::uint64_t rate_limited = 0;  ///< q_sd steps cut to the rate limit
  /// Ticks whose command went out as drives off because a joint had no finite value to hold.
  std::uint64_t forced_off = 0;
};

class ArmController {
 public:
  /// The safety stage's rate limit: q_sd moves at most this multiple of the joint's URDF
  /// velocity limit per tick [-]. The modes stay within the limit (trajectories at
  /// trajectory_velocity_fraction, the IK at its velocity_fraction), so only a jump is cut.
  static constexpr double kRateLimitFactor = 1.5;
  /// Shutdown: the arm is at rest once every joint has stayed below rest_velocity for this
  /// many consecutive ticks (50 ms) [ticks].
  static constexpr int kRestTicks = 50;

  /// Throws std::invalid_argument on bad parameters (set-up only).
  ArmController(const RobotModel& model, const ArmControllerParams& params);

  /// Queues an RCCS command for the next step().
  void command(RccsCommand c) { pending_command_ = c; }
  /// The Cartesian reference x_d, R_d (S0) that teleoperation follows.
  void setReference(const Vector3d& x_d, const Matrix3d& R_d);
  /// Feature switches sent to the board (features:: bits).
  void setFeatures(std::uint8_t f) { out_.features = f; }
  void setAdmittanceEnabled(bool on) { admittance_.setEnabled(on); }
  void setAdmittanceParams(const AdmittanceParams& p) { admittance_.setParams(p); }
  /// The tool that TOOL_CHANGE_DONE will apply (mass and centre of mass in the F/T frame).
  void setNextTool(const BodyInertia& tool_in_ft) { next_tool_ = tool_in_ft; }
  /// Set-up only: from now on every step() first runs the PC side of teleoperation
  /// (TeleopSlave: the slave end of the channel, the setpoint) on the master messages it
  /// is given, and follows its reference in Remote Examination. Throws
  /// std::invalid_argument on bad parameters.
  void enableTeleoperation(const TeleopSlaveParams& params);
  /// Scenario set-up only: start in `state` as if the arm had got there, at the measured
  /// pose of `fb` (homed, F/T tared when the state implies it).
  void startIn(ArmState state, const ArmFeedback& fb);

  /// One tick. `master`: the master messages that arrived since the last tick, in arrival
  /// order (none: the master is silent), for the PC side of teleoperation; their reply is
  /// teleop()->reply(). Allocation-free, never throws.
  const ArmOutputs& step(double t, const ArmFeedback& fb,
                         std::span<const MasterMessage> master = {});

  const ArmOutputs& outputs() const { return out_; }
  const DecisionMaker& decisionMaker() const { return dm_; }
  const Monitoring& monitoring() const { return monitoring_; }
  const FtProcessor& ft() const { return ft_; }
  const Admittance& admittance() const { return admittance_; }
  const InverseKinematics& ik() const { return ik_; }
  const ForceCap& forceCap() const { return force_cap_; }
  /// The PC side of teleoperation, nullptr until enableTeleoperation().
  const TeleopSlave* teleop() const { return teleop_ ? &*teleop_ : nullptr; }
  const SafetyCounts& safetyCounts() const { return safety_; }
  const ArmControllerParams& params() const { return params_; }

 private:
  void onEnter(ArmState s, ArmState previous, double t);
  void startTeleoperation();
  void runTeleoperation(double t, std::span<const MasterMessage> master);
  void runMode(double t, const ArmFeedback& fb);
  void safetyStage();
  bool allHomed(const ArmFeedback& fb) const;
  static std::uint16_t brakeMask(const ArmFeedback& fb);

  const RobotModel& model_;
  ArmControllerParams params_;
  DecisionMaker dm_;
  Monitoring monitoring_;
  FtProcessor ft_;
  Admittance admittance_;
  InverseKinematics ik_;
  ForceCap force_cap_;
  JointTrajectory trajectory_;
  KinematicsData kin_s_;  // FK of the measured joints
  ArmOutputs out_;
  RccsCommand pending_command_ = RccsCommand::kNone;
  Vector3d x_d_ = Vector3d::Zero();
  Matrix3d R_d_ = Matrix3d::Identity();
  BodyInertia next_tool_;
  std::optional<TeleopSlave> teleop_;
  bool master_coupled_ = false, master_fresh_ = true;
  bool master_jump_ = false;  // the haptic device's plausibility, this tick (issue 15)
  double master_step_ = 0.0, master_step_limit_ = 0.0;
  bool started_ = false;
  Vector7d q_sd_prev_ = Vector7d::Zero();
  Vector7d v_limit_ = Vector7d::Zero();
  std::uint16_t homed_mask_ = 0;
  std::uint16_t brake_mask_ = 0x7f;  // brakes seen engaged last tick; power-up: all on
  int at_rest_ticks_ = 0;
  SafetyCounts safety_;
  int non_finite_last_ = 0;         // values the safety stage replaced in the last tick
  int non_finite_joint_last_ = -1;  // the first joint among them, -1 none
};

}  // namespace remedi
