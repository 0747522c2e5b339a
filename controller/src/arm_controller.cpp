#include "remedi/controller/arm_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace remedi {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Shrinks a vector's magnitude by a dead band (zero inside it), keeping its direction.
Vector3d deadBand(const Vector3d& v, double band) {
  const double n = v.norm();
  return n <= band ? Vector3d::Zero() : Vector3d(v * ((n - band) / n));
}

Vector3d clampNorm(const Vector3d& v, double max) {
  const double n = v.norm();
  return n <= max ? v : Vector3d(v * (max / n));
}

}  // namespace

ArmController::ArmController(const RobotModel& model, const ArmControllerParams& params)
    : model_(model),
      params_(params),
      monitoring_(model, params.monitoring),
      ft_(model.toolBelowFt(), model.gravity_S0(), params.ft),
      admittance_(params.admittance),
      ik_(model, params.ik),
      force_cap_(params.force_cap),
      next_tool_(model.toolBelowFt()) {
  for (int i = 0; i < kNumJoints; ++i) v_limit_[i] = model.limits()[i].velocity;
  out_.x_d.setConstant(kNaN);
  out_.x_sd.setConstant(kNaN);
}

void ArmController::setReference(const Vector3d& x_d, const Matrix3d& R_d) {
  x_d_ = x_d;
  R_d_ = R_d;
}

void ArmController::enableTeleoperation(const TeleopSlaveParams& params) {
  // Eqs (16)-(17) need R_s(0), the tip's orientation with every joint at zero.
  KinematicsData zero;
  forwardKinematics(model_, Vector7d::Zero(), zero);
  teleop_.emplace(zero.X_S0_P.linear(), params, params_.dt);
}

void ArmController::runTeleoperation(double t, std::span<const MasterMessage> master) {
  // From what the PC knew at the end of the last tick (docs/teleoperation.md, "One tick,
  // in order"): the measured tip pose, the processed force and the state.
  const TeleopSlaveOutputs& o = teleop_->step(t, master, out_.X_S0_P, out_.h_s.head<3>(),
                                              out_.state == ArmState::kRemoteExamination);
  if (o.remote) setReference(teleop_->x_d(), teleop_->R_d());
  master_coupled_ = o.coupled;  // the master-silent watchdog's inputs
  master_fresh_ = o.fresh;
  master_jump_ = o.master_jump;
  master_step_ = o.master_step;
  master_step_limit_ = o.master_step_limit;
}

std::uint16_t ArmController::brakeMask(const ArmFeedback& fb) {
  std::uint16_t mask = 0;
  for (int i = 0; i < kNumJoints; ++i) {
    if (fb.joint_flags[i] & joint_flags::kBrakeEngaged) mask |= static_cast<std::uint16_t>(1u << i);
  }
  return mask;
}

bool ArmController::allHomed(const ArmFeedback& fb) const {
  for (auto f : fb.joint_flags) {
    if (!(f & joint_flags::kHomed)) return false;
  }
  return true;
}

void ArmController::startIn(ArmState state, const ArmFeedback& fb) {
  brake_mask_ = brakeMask(fb);
  forwardKinematics(model_, fb.q_s, kin_s_);
  ft_.update(fb.ft, kin_s_.X_S0_ft, kin_s_.X_S0_P);
  if (state != ArmState::kStartup && state != ArmState::kWaitForArmUnsecure &&
      state != ArmState::kHoming) {
    ft_.tare();  // the state implies GoTo Init Pose has run, which tares the sensor
  }
  dm_.startIn(state);
  started_ = true;
  q_sd_prev_ = fb.q_s;
  out_.q_sd = fb.q_s;
  homed_mask_ = 0;
  for (int i = 0; i < kNumJoints; ++i) {
    if (fb.joint_flags[i] & joint_flags::kHomed) homed_mask_ |= static_cast<std::uint16_t>(1u << i);
  }
  onEnter(state, state, 0.0);
}

void ArmController::onEnter(ArmState s, ArmState previous, double t) {
  const Vector7d v_max = v_limit_ * params_.trajectory_velocity_fraction;
  const Vector7d a_max = Vector7d::Constant(params_.trajectory_acceleration);
  switch (s) {
    case ArmState::kGoToInitPose:
      trajectory_.plan(q_sd_prev_, params_.arm.q_init, t, v_max, a_max);
      break;
    case ArmState::kParking:
      trajectory_.plan(q_sd_prev_, params_.arm.q_park, t, v_max, a_max);
      break;
    case ArmState::kHoldPose:
      if (previous == ArmState::kGoToInitPose) ft_.tare();  // paper 3.4: F/T initialised here
      if (dm_.outputs().tool_changed) {
        ft_.setTool(next_tool_);
        ft_.tare();
      }
      break;
    case ArmState::kHandLead:
      ik_.reset(q_sd_prev_);
      break;
    case ArmState::kRemoteExamination:
      startTeleoperation();
      break;
    case ArmState::kStartup:
      monitoring_.reset();
      break;
    case ArmState::kShutdown:
      at_rest_ticks_ = 0;
      break;
    default:
      break;
  }
}

void ArmController::startTeleoperation() {
  ik_.reset(q_sd_prev_);
  const Isometry3d& X = ik_.data().X_S0_P;
  admittance_.reset(X.translation(), X.linear());
  force_cap_.reset(X.translation());
  // A new examination starts where the probe is: the reference of an earlier one is stale
  // (the setpoint or the scenario sends a fresh one from the next tick on).
  x_d_ = X.translation();
  R_d_ = X.linear();
}

const ArmOutputs& ArmController::step(double t, const ArmFeedback& fb,
                                      std::span<const MasterMessage> master) {
  if (teleop_) runTeleoperation(t, master);
  if (fb.fresh) started_ = true;
  // A joint that has just homed has a new zero: what the board tracks moved with it.
  for (int i = 0; i < kNumJoints; ++i) {
    const bool homed_now = fb.joint_flags[i] & joint_flags::kHomed;
    if (homed_now && !(homed_mask_ & (1u << i))) {
      q_sd_prev_[i] = fb.q_s[i];
      ft_.restartMotion();  // the angle jumped to its new zero: not a motion
    }
    if (homed_now)
      homed_mask_ |= static_cast<std::uint16_t>(1u << i);
    else
      homed_mask_ &= static_cast<std::uint16_t>(~(1u << i));
  }
  forwardKinematics(model_, fb.q_s, kin_s_);
  out_.X_S0_P = kin_s_.X_S0_P;
  const bool homed = allHomed(fb);
  // A brake that engages jolts the F/T within one tick (docs/task-space.md): hold it.
  const std::uint16_t brakes = brakeMask(fb);
  if ((brakes & ~brake_mask_) != 0) ft_.brakeEngaged();
  brake_mask_ = brakes;
  const FtStatus& ft = ft_.update(fb.ft, kin_s_.X_S0_ft, kin_s_.X_S0_P);
  out_.h_s = (homed && ft.tared) ? ft_.h_s() : Vector6d::Zero();
  out_.h_s_valid = homed && ft.tared && ft.valid;

  const RccsCommand command = pending_command_;
  pending_command_ = RccsCommand::kNone;
  const bool button = fb.digital_inputs & digital_inputs::kEmergencyButton;
  if (command == RccsCommand::kReset && dm_.state() == ArmState::kFailure) monitoring_.reset();

  MonitoringInputs mi;
  mi.board_fresh = fb.fresh || !started_;
  mi.board_error = fb.link_error;
  mi.q_s = &fb.q_s;
  mi.board_tick = fb.board_tick;
  mi.q_sd = &q_sd_prev_;
  mi.joint_flags = &fb.joint_flags;
  mi.tracking = homed && out_.c_js == JointSpaceCommand::kTrack;
  mi.homed = homed;
  mi.emergency_button = button;
  mi.drives_active =
      out_.c_js == JointSpaceCommand::kTrack || out_.c_js == JointSpaceCommand::kHoming;
  mi.ft_faults = ft.faults;
  mi.contact_force = out_.h_s.head<3>().norm();
  mi.tip_moment = out_.h_s.tail<3>().norm();
  mi.master_required = master_coupled_ && dm_.state() == ArmState::kRemoteExamination;
  mi.master_fresh = master_fresh_;
  mi.master_in_use = teleop_.has_value() && dm_.state() == ArmState::kRemoteExamination;
  mi.master_jump = master_jump_;
  mi.master_step = master_step_;
  mi.master_step_limit = master_step_limit_;
  mi.command_not_finite = non_finite_last_;  // the safety stage's replacements, last tick
  mi.command_not_finite_joint = non_finite_joint_last_;
  // Task space (the mode of the last tick): the tip measured now against the x_sd, R_sd
  // that the command being tracked was computed from, as q_sd_prev_ for the joints.
  mi.task_space = mi.tracking && out_.reference_valid;
  if (mi.task_space) {
    mi.task_space_error = (kin_s_.X_S0_P.translation() - out_.x_sd).norm();
    mi.task_space_orientation_error = orientationError(out_.R_sd, kin_s_.X_S0_P.linear()).norm();
  }
  const Fault& fault = monitoring_.check(mi);

  DecisionInputs di;
  di.command = command;
  di.startup_done = started_;
  di.homing_done = homed;
  di.arm_secured = fb.digital_inputs & digital_inputs::kArmSecured;
  di.emergency_button = button;
  di.fault = fault.active();
  di.motion_done = false;
  if (dm_.outputs().c_ts == TaskSpaceMode::kJointTrajectory) {
    di.motion_done = trajectory_.done(t) &&
                     (fb.q_s - trajectory_.goal()).cwiseAbs().maxCoeff() < params_.settle_tolerance;
  } else if (dm_.state() == ArmState::kShutdown) {
    at_rest_ticks_ = fb.dq_s.cwiseAbs().maxCoeff() < params_.rest_velocity ? at_rest_ticks_ + 1 : 0;
    di.motion_done = at_rest_ticks_ >= kRestTicks;
  }
  const DecisionOutputs& d = dm_.step(di);
  if (d.entered) onEnter(d.state, d.previous, t);

  out_.state = d.state;
  out_.c_ts = d.c_ts;
  out_.c_js = d.c_js;
  out_.fault = fault;
  runMode(t, fb);
  safetyStage();
  q_sd_prev_ = out_.q_sd;
  return out_;
}

void ArmController::runMode(double t, const ArmFeedback& fb) {
  const double dt = params_.dt;
  out_.reference_valid = false;
  out_.dq_ff.setZero();
  switch (out_.c_ts) {
    case TaskSpaceMode::kNone:
      out_.q_sd = fb.q_s;  // drives off: the command follows the arm, so enabling holds it
      break;
    case TaskSpaceMode::kHoming:
      out_.q_sd = q_sd_prev_;
      for (int i = 0; i < kNumJoints; ++i) {
        if (fb.joint_flags[i] & joint_flags::kHomed) continue;
        // Towards the switch's edge: down while it is on, up while it is off.
        const double dir = (fb.joint_flags[i] & joint_flags::kHomeSwitch) ? -1.0 : 1.0;
        out_.dq_ff[i] = dir * params_.homing_speed;
        out_.q_sd[i] += out_.dq_ff[i] * dt;
      }
      break;
    case TaskSpaceMode::kJointTrajectory:
      trajectory_.sample(t + dt, out_.q_sd, out_.dq_ff);
      break;
    case TaskSpaceMode::kHold:
      out_.q_sd = q_sd_prev_;
      break;
    case TaskSpaceMode::kHandLead: {
      const HandLeadParams& hl = params_.hand_lead;
      Vector6d twist = Vector6d::Zero();  // no valid push (F/T held or NaN): stand still
      if (out_.h_s_valid) {
        twist.head<3>() =
            clampNorm(deadBand(out_.h_s.head<3>(), hl.dead_band_force) / hl.damping, hl.max_speed);
        twist.tail<3>() = clampNorm(
            deadBand(out_.h_s.tail<3>(), hl.dead_band_torque) / hl.damping_o, hl.max_angular_speed);
      }
      ik_.step(twist);
      out_.q_sd = ik_.q_sd();
      out_.dq_ff = ik_.dq_sd();
      out_.x_sd = ik_.data().X_S0_P.translation();
      out_.R_sd = ik_.data().X_S0_P.linear();
      out_.x_d.setConstant(kNaN);
      out_.reference_valid = true;
      break;
    }
    case TaskSpaceMode::kTeleoperation: {
      const Vector3d f_s = out_.h_s.head<3>();
      const Vector3d x_d_capped =
          force_cap_.limit(x_d_, admittance_.x_sd(), kin_s_.X_S0_P.translation(), f_s,
                           kin_s_.X_S0_P.linear().col(0), admittance_.params().stiffness);
      admittance_.step(x_d_capped, R_d_, out_.h_s);
      ik_.step(admittance_.twist_sd(), admittance_.x_sd(), admittance_.R_sd());
      out_.q_sd = ik_.q_sd();
      out_.dq_ff = ik_.dq_sd();
      out_.x_d = x_d_;
      out_.R_d = R_d_;
      out_.x_sd = admittance_.x_sd();
      out_.R_sd = admittance_.R_sd();
      out_.reference_valid = true;
      break;
    }
  }
  if (!out_.reference_valid) {
    out_.x_d.setConstant(kNaN);
    out_.x_sd.setConstant(kNaN);
  }
}

void ArmController::safetyStage() {
  // finite check -> limit -> rate limit, before anything leaves the PC; every change is
  // counted (safetyCounts()). The finite check comes first because the clamps cannot do its
  // job: std::clamp passes NaN through, and turns +-inf into a move to the joint's limit at
  // the full rate. A non-finite q_sd is replaced by the last command (the joint holds), a
  // non-finite dq_ff by 0, and monitoring reports command_not_finite in the next tick. When
  // even the last command is not finite (a non-finite angle taken at start-up or at a homing
  // latch), there is nothing to hold: the command goes out as drives off, brakes on.
  non_finite_last_ = 0;
  non_finite_joint_last_ = -1;
  bool nothing_to_hold = false;
  for (int i = 0; i < kNumJoints; ++i) {
    const int before = non_finite_last_;
    if (!std::isfinite(out_.q_sd[i])) {
      ++non_finite_last_;
      out_.q_sd[i] = q_sd_prev_[i];
      if (!std::isfinite(out_.q_sd[i])) {
        out_.q_sd[i] = 0.0;  // any finite value: the drives go off
        nothing_to_hold = true;
      }
    }
    if (!std::isfinite(out_.dq_ff[i])) {
      ++non_finite_last_;
      out_.dq_ff[i] = 0.0;
    }
    if (non_finite_last_ > before && non_finite_joint_last_ < 0) non_finite_joint_last_ = i;
  }
  safety_.non_finite += static_cast<std::uint64_t>(non_finite_last_);
  if (nothing_to_hold) {
    out_.c_js = JointSpaceCommand::kDrivesOff;
    ++safety_.forced_off;
  }

  const bool drives_on =
      out_.c_js == JointSpaceCommand::kTrack || out_.c_js == JointSpaceCommand::kHoming;
  if (!drives_on) return;  // the command follows the arm or is not applied
  for (int i = 0; i < kNumJoints; ++i) {
    double q = out_.q_sd[i];
    if (out_.c_js == JointSpaceCommand::kTrack) {
      const JointLimits& lim = model_.limits()[i];
      const double limited = std::clamp(q, lim.lower, lim.upper);
      if (limited != q) ++safety_.limited;
      q = limited;
    }
    const double step = kRateLimitFactor * v_limit_[i] * params_.dt;
    const double rate_limited = std::clamp(q, q_sd_prev_[i] - step, q_sd_prev_[i] + step);
    if (rate_limited != q) ++safety_.rate_limited;
    out_.q_sd[i] = rate_limited;
  }
}

}  // namespace remedi
