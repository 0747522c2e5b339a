#include "remedi/controller/joint_firmware.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace remedi {
namespace {

bool drivesOn(JointSpaceCommand c) {
  return c == JointSpaceCommand::kHold || c == JointSpaceCommand::kTrack ||
         c == JointSpaceCommand::kHoming;
}

bool tracks(JointSpaceCommand c) {
  return c == JointSpaceCommand::kTrack || c == JointSpaceCommand::kHoming;
}

// The same command applied again (the board re-applies the last one in a period without a
// new one): bit-equal fields.
bool sameCommand(const FirmwareCommand& a, const FirmwareCommand& b) {
  return a.sequence == b.sequence && a.c_js == b.c_js && a.features == b.features &&
         a.q_sd == b.q_sd && a.dq_ff == b.dq_ff;
}

// Rounding room of the limit checks: a reference exactly at a limit is within it.
constexpr double kLimitSlack = 1e-9;  // [rad], [rad/s]

bool within(double value, double bound) {
  return value <= bound * (1.0 + 1e-9) + kLimitSlack;  // false for NaN
}

}  // namespace

const char* toString(CommandLimit r) {
  switch (r) {
    case CommandLimit::kNone:
      return "none";
    case CommandLimit::kPosition:
      return "position";
    case CommandLimit::kVelocity:
      return "velocity";
    case CommandLimit::kStep:
      return "step";
  }
  return "none";
}

JointFirmware::JointFirmware(const RobotModel& model, const FirmwareParams& params)
    : model_(model), params_(params) {}

void JointFirmware::powerUp(const FirmwareSample& sample) {
  // An incremental encoder only knows how far it turned since power-up: the counts at
  // power-up become the zero of the (unhomed) angle.
  for (int i = 0; i < kNumJoints; ++i) {
    offset_counts_[i] = sample.encoder_counts[i];
    last_counts_[i] = sample.encoder_counts[i];
    homed_[i] = false;
  }
  last_switches_ = sample.home_switches;
  switches_ = sample.home_switches;  // what the switches read at power-up
  started_ = true;
  integral_.setZero();
  dq_s_.setZero();
  last_mode_ = JointSpaceCommand::kDrivesOff;
  clearCommandState();
  updateEstimates(sample);
  q_hold_ = q_s_;
}

void JointFirmware::clearCommandState() {
  // A power cycle: no latched fault, no reference, the counters from zero.
  have_last_command_ = false;
  ref_tracking_ = false;
  rebased_ = 0;
  command_fault_.fill(CommandLimit::kNone);
  rejections_ = CommandRejections();
}

bool JointFirmware::commandFaulted() const {
  for (CommandLimit f : command_fault_) {
    if (f != CommandLimit::kNone) return true;
  }
  return false;
}

bool JointFirmware::refuse(const FirmwareCommand& command) {
  if (!tracks(command.c_js)) return false;  // q_sd and dq_ff are not used
  CommandLimit first = CommandLimit::kNone;
  for (int i = 0; i < kNumJoints; ++i) {
    const JointLimits& lim = model_.limits()[i];
    const double q = command.q_sd[i];
    CommandLimit r = CommandLimit::kNone;
    if (homed_[i] && !(q >= lim.lower - kLimitSlack && q <= lim.upper + kLimitSlack)) {
      r = CommandLimit::kPosition;  // an unhomed angle has no known limits
    } else if (!within(std::abs(command.dq_ff[i]), lim.velocity)) {
      r = CommandLimit::kVelocity;
    } else {
      // The step from the reference the joint followed: the last accepted tracking q_sd,
      // within what the velocity limit allows in the periods the sequence says elapsed; or,
      // when tracking begins (or the joint's zero moved at homing), from what the joint
      // held, within the following-error limit the firmware flags anyway plus one period.
      double from = 0.0, allowed = 0.0;
      if (ref_tracking_ && !(rebased_ & (1u << i))) {
        const std::int32_t d = static_cast<std::int32_t>(command.sequence - ref_sequence_);
        const double periods = d < 1 ? 1.0
                                     : static_cast<double>(std::min<std::uint32_t>(
                                           static_cast<std::uint32_t>(d), kMaxStepPeriods));
        from = q_ref_[i];
        allowed = lim.velocity * params_.dt * periods;
      } else {
        from = last_mode_ == JointSpaceCommand::kHold ? q_hold_[i] : q_s_[i];
        allowed = params_.joints[i].following_error_limit + lim.velocity * params_.dt;
      }
      if (!within(std::abs(q - from), allowed)) r = CommandLimit::kStep;
    }
    if (r == CommandLimit::kNone) continue;
    if (command_fault_[i] == CommandLimit::kNone) command_fault_[i] = r;
    if (first == CommandLimit::kNone) first = r;
  }
  switch (first) {
    case CommandLimit::kNone:
      return false;
    case CommandLimit::kPosition:
      ++rejections_.position;
      break;
    case CommandLimit::kVelocity:
      ++rejections_.velocity;
      break;
    case CommandLimit::kStep:
      ++rejections_.step;
      break;
  }
  return true;
}

void JointFirmware::setHomed(const FirmwareSample& sample, const Vector7d& q) {
  powerUp(sample);
  for (int i = 0; i < kNumJoints; ++i) {
    const double cpr = params_.joints[i].counts_per_rad;
    offset_counts_[i] = sample.encoder_counts[i] - std::llround(q[i] * cpr);
    homed_[i] = true;
  }
  updateEstimates(sample);
  q_hold_ = q_s_;
}

void JointFirmware::updateEstimates(const FirmwareSample& sample) {
  const double alpha =
      1.0 - std::exp(-2.0 * std::numbers::pi * params_.velocity_filter_hz * params_.dt);
  for (int i = 0; i < kNumJoints; ++i) {
    const double cpr = params_.joints[i].counts_per_rad;
    const std::int64_t counts = sample.encoder_counts[i];
    const double raw_velocity = static_cast<double>(counts - last_counts_[i]) / cpr / params_.dt;
    dq_s_[i] += alpha * (raw_velocity - dq_s_[i]);
    last_counts_[i] = counts;
    q_s_[i] = static_cast<double>(counts - offset_counts_[i]) / cpr;
  }
}

void JointFirmware::sense(const FirmwareSample& sample) {
  if (!started_) powerUp(sample);
  updateEstimates(sample);
  switches_ = sample.home_switches;
  emergency_stop_ = sample.emergency_stop;
  // Homing: at an edge of a joint's home switch, latch the offset that makes the angle
  // read the switch's known position. Only while the board is in homing mode.
  const std::uint16_t edges = static_cast<std::uint16_t>(sample.home_switches ^ last_switches_);
  last_switches_ = sample.home_switches;
  if (last_mode_ != JointSpaceCommand::kHoming) return;
  for (int i = 0; i < kNumJoints; ++i) {
    if (homed_[i] || !(edges & (1u << i))) continue;
    const double cpr = params_.joints[i].counts_per_rad;
    const double q_before = q_s_[i];
    offset_counts_[i] = sample.edge_counts[i] - std::llround(params_.joints[i].home_angle * cpr);
    homed_[i] = true;
    q_s_[i] = static_cast<double>(sample.encoder_counts[i] - offset_counts_[i]) / cpr;
    // Keep the hold position continuous across the jump of the angle's zero.
    q_hold_[i] += q_s_[i] - q_before;
    rebased_ |= static_cast<std::uint16_t>(1u << i);  // the PC's q_sd jumps with it
  }
}

std::uint16_t JointFirmware::sensedFlags(int i) const {
  std::uint16_t flags = 0;
  if (homed_[i]) flags |= joint_flags::kHomed;
  if (switches_ & (1u << i)) flags |= joint_flags::kHomeSwitch;
  if (homed_[i] && (q_s_[i] < model_.limits()[i].lower || q_s_[i] > model_.limits()[i].upper)) {
    flags |= joint_flags::kAtLimit;
  }
  if (command_fault_[i] != CommandLimit::kNone) {
    flags |= joint_flags::kFaultCommand | joint_flags::kFaultDrive;
  }
  // The home switch is a second, absolute measurement of each homed joint: on exactly above
  // home_angle. An angle on the wrong side of it by more than the tolerance means the
  // latched offset is wrong (a mis-captured edge).
  if (homed_[i] && params_.joints[i].home_tolerance > 0.0) {
    const JointLoopParams& p = params_.joints[i];
    const bool on = (switches_ & (1u << i)) != 0;
    const double d = q_s_[i] - p.home_angle;
    if ((on && d < -p.home_tolerance) || (!on && d > p.home_tolerance)) {
      flags |= joint_flags::kFaultHoming;
    }
  }
  return flags;
}

void JointFirmware::control(const FirmwareCommand& command, FirmwareOutput& out) {
  // A new command is checked against the limits once; a refused one is not applied and
  // latches the joint's fault, which holds the drives off until cleared.
  if (!have_last_command_ || !sameCommand(command, last_command_)) {
    const bool refused = refuse(command);
    if (!refused) {
      if (command.features & features::kClearFaults) command_fault_.fill(CommandLimit::kNone);
      ref_tracking_ = tracks(command.c_js);
      if (ref_tracking_) {
        q_ref_ = command.q_sd;
        ref_sequence_ = command.sequence;
        rebased_ = 0;
      }
    }
    last_command_ = command;
    have_last_command_ = true;
  }
  const JointSpaceCommand mode =
      (emergency_stop_ || commandFaulted()) ? JointSpaceCommand::kDrivesOff : command.c_js;
  bool all_homed = true;
  for (bool h : homed_) all_homed = all_homed && h;

  const bool enabled = drivesOn(mode);
  if (mode == JointSpaceCommand::kHold && last_mode_ != JointSpaceCommand::kHold) {
    q_hold_ = q_s_;
  }
  if (!enabled) {
    integral_.setZero();
  }
  last_mode_ = mode;

  // Gravity from the controller's model, only once the angles mean something.
  const bool gravity_on =
      enabled && all_homed && (command.features & features::kGravityCompensation);
  if (gravity_on) {
    forwardKinematics(model_, q_s_, kin_);
    out.tau_g = gravityTorque(model_, kin_);
  } else {
    out.tau_g.setZero();
  }
  const bool friction_on = enabled && (command.features & features::kFrictionCompensation);
  const bool track = mode == JointSpaceCommand::kTrack || mode == JointSpaceCommand::kHoming;

  for (int i = 0; i < kNumJoints; ++i) {
    const JointLoopParams& p = params_.joints[i];
    std::uint16_t flags = sensedFlags(i);
    if (!enabled) {
      out.tau_d[i] = 0.0;
      out.tau_f[i] = 0.0;
      out.joint_flags[i] = flags;
      continue;
    }
    flags |= joint_flags::kEnabled;
    const double q_ref = track ? command.q_sd[i] : q_hold_[i];
    const double position_error = q_ref - q_s_[i];
    if (std::abs(position_error) > p.following_error_limit) flags |= joint_flags::kFaultFollowing;

    // Position loop: P plus feed-forward, clamped (much slower until homed).
    const double v_max = homed_[i] ? p.velocity_limit : params_.homing_velocity_limit;
    const double ff = track ? command.dq_ff[i] : 0.0;
    const double dq_ref = std::clamp(p.kp_position * position_error + ff, -v_max, v_max);

    // Static-friction compensation, a feed-forward of the PC's planned velocity: the full
    // identified friction in the direction of the planned motion once |dq_ff| reaches the
    // threshold, proportionally less below it, none while the reference stands still. It
    // depends on the command only, never on the position error or the measured velocity,
    // so it adds no switching to the loop: a relay on dq_ref (which contains kp e) made a
    // limit cycle of +-threshold/kp around a slowly moving reference (docs/model-parameters.md).
    const double ramp = p.friction_threshold > 0.0
                            ? std::clamp(ff / p.friction_threshold, -1.0, 1.0)
                            : static_cast<double>((ff > 0.0) - (ff < 0.0));
    out.tau_f[i] = friction_on ? ramp * p.static_friction : 0.0;

    // Velocity loop: PI with a clamped integral and conditional integration.
    const double velocity_error = dq_ref - dq_s_[i];
    const double unsaturated =
        p.kp_velocity * velocity_error + integral_[i] + out.tau_g[i] + out.tau_f[i];
    const bool saturated_same_way =
        std::abs(unsaturated) >= p.torque_limit && unsaturated * velocity_error > 0.0;
    if (!saturated_same_way) {
      integral_[i] = std::clamp(integral_[i] + p.ki_velocity * velocity_error * params_.dt,
                                -p.integral_limit, p.integral_limit);
    }
    out.tau_d[i] =
        std::clamp(p.kp_velocity * velocity_error + integral_[i] + out.tau_g[i] + out.tau_f[i],
                   -p.torque_limit, p.torque_limit);
    out.joint_flags[i] = flags;
  }
  out.q_s = q_s_;
  out.dq_s = dq_s_;
  out.drives_enabled = enabled;
  out.brakes_engaged = mode == JointSpaceCommand::kDrivesOff;
}

}  // namespace remedi
