#include "remedi/controller/monitoring.hpp"

#include <cmath>
#include <cstdio>

#include "remedi/controller/ft_processing.hpp"
#include "remedi/controller/joint_command.hpp"

namespace remedi {
namespace {
constexpr int kTickCounterMax = 1000000000;
constexpr const char* kNames[kNumFaultCodes] = {
    "",
    "emergency_button",
    "drive_fault",
    "over_current",
    "encoder_fault",
    "encoder_jump",
    "following_error",
    "joint_limit",
    "ft_saturated",
    "ft_not_finite",
    "ft_frozen",
    "ft_sensor_error",
    "contact_force",
    "board_silent",
    "master_silent",
    "task_space_error",
    "command_not_finite",
    "brake_slip",
    "over_temperature",
    "homing_fault",
    "command_refused",
    "ft_implausible",
    "haptic_jump",
};
}  // namespace

const char* toString(FaultCode c) {
  return kNames[static_cast<int>(c)];
}

std::size_t formatFault(const Fault& f, char* buf, std::size_t size) {
  if (size == 0) return 0;
  int n = f.joint >= 0 ? std::snprintf(buf, size, "%s:j%d", toString(f.code), f.joint + 1)
                       : std::snprintf(buf, size, "%s", toString(f.code));
  if (n < 0) n = 0;
  return std::min(static_cast<std::size_t>(n), size - 1);
}

Monitoring::Monitoring(const RobotModel& model, const MonitoringParams& params)
    : model_(model), params_(params) {}

void Monitoring::reset() {
  latched_ = Fault{};
  current_ = Fault{};
  have_last_q_ = false;
  ticks_since_last_q_ = 0;
  board_silent_ = 0;
  master_silent_ = 0;
  task_space_over_ = 0;
  braked_mask_ = 0;
}

const Fault& Monitoring::check(const MonitoringInputs& in) {
  current_ = firstFault(in);
  if (!latched_.active() && current_.active()) latched_ = current_;
  return latched_;
}

double Monitoring::jumpTicks(std::uint64_t board_tick) const {
  // The board's count only when it advanced (0 = a board that does not report it).
  const std::uint64_t board =
      board_tick > last_board_tick_ && last_board_tick_ > 0 ? board_tick - last_board_tick_ : 0;
  const std::uint64_t pc = static_cast<std::uint64_t>(std::max(ticks_since_last_q_, 1));
  return static_cast<double>(std::max(board, pc));
}

Fault Monitoring::firstFault(const MonitoringInputs& in) {
  auto fault = [](FaultCode code, int joint = -1, double value = 0.0, double limit = 0.0) {
    return Fault{code, joint, value, limit};
  };
  if (ticks_since_last_q_ < kTickCounterMax) ++ticks_since_last_q_;  // saturates
  if (in.emergency_button) return fault(FaultCode::kEmergencyButton);

  // Watchdog on the JointsController: its state must keep coming.
  board_silent_ = in.board_fresh ? 0 : board_silent_ + 1;
  if (in.board_error || board_silent_ > params_.board_timeout_ticks) {
    return fault(FaultCode::kBoardSilent, -1, board_silent_, params_.board_timeout_ticks);
  }
  master_silent_ = (!in.master_required || in.master_fresh) ? 0 : master_silent_ + 1;
  if (master_silent_ > params_.master_timeout_ticks) {
    return fault(FaultCode::kMasterSilent, -1, master_silent_, params_.master_timeout_ticks);
  }
  // The doctor's device: a sample no hand can produce (docs/decision-maker.md, haptic_jump).
  if (in.master_in_use && in.master_jump) {
    return fault(FaultCode::kHapticJump, -1, in.master_step, in.master_step_limit);
  }

  // The PC's own command: a non-finite value that the safety stage had to replace.
  if (in.command_not_finite > 0) {
    return fault(FaultCode::kCommandNotFinite, in.command_not_finite_joint, in.command_not_finite,
                 0.0);
  }

  if (in.joint_flags && in.board_fresh) {
    for (int i = 0; i < kNumJoints; ++i) {
      const std::uint16_t f = (*in.joint_flags)[i];
      if (f & joint_flags::kFaultOverCurrent) return fault(FaultCode::kOverCurrent, i);
      // A refusal is reported with the drive-fault bit (the board took the drive off):
      // named for what it is, the PC's command outside the board's limits.
      if (f & joint_flags::kFaultCommand) return fault(FaultCode::kCommandRefused, i);
      if (f & joint_flags::kFaultDrive) return fault(FaultCode::kDriveFault, i);
      if (f & joint_flags::kFaultEncoder) return fault(FaultCode::kEncoderFault, i);
      if (f & joint_flags::kFaultOverTemperature) return fault(FaultCode::kOverTemperature, i);
      if (f & joint_flags::kFaultHoming) return fault(FaultCode::kHomingFault, i);
    }
  }
  if (in.q_s && in.board_fresh) {
    const Vector7d& q = *in.q_s;
    for (int i = 0; i < kNumJoints; ++i) {
      if (!std::isfinite(q[i])) return fault(FaultCode::kEncoderFault, i);
    }
    // Encoders: a change no drive could produce in the time between the two samples is a
    // fault of the encoder. That time is the board's ticks between them (its own period
    // counter; states withheld or delayed on the link still count) or the PC's ticks since
    // the last fresh state, whichever is longer: after a stall the angle has moved by up to
    // that many ticks of motion. Not across a homing latch, where the angle's zero moves
    // by design.
    std::uint16_t homed_mask = 0;
    if (in.joint_flags) {
      for (int i = 0; i < kNumJoints; ++i) {
        if ((*in.joint_flags)[i] & joint_flags::kHomed) homed_mask |= 1u << i;
      }
    }
    const std::uint16_t stable = homed_mask & last_homed_mask_;
    last_homed_mask_ = homed_mask;
    if (have_last_q_ && in.homed) {
      const double ticks = jumpTicks(in.board_tick);
      for (int i = 0; i < kNumJoints; ++i) {
        if (in.joint_flags && !(stable & (1u << i))) continue;
        const double limit = std::max(
            params_.encoder_jump_floor,
            params_.encoder_jump_factor * model_.limits()[i].velocity * params_.dt * ticks);
        const double jump = std::abs(q[i] - last_q_[i]);
        if (jump > limit) return fault(FaultCode::kEncoderJump, i, jump, limit);
      }
    }
    last_q_ = q;
    have_last_q_ = true;
    last_board_tick_ = in.board_tick;
    ticks_since_last_q_ = 0;
    if (in.homed) {
      for (int i = 0; i < kNumJoints; ++i) {
        const JointLimits& lim = model_.limits()[i];
        if (q[i] < lim.lower - params_.joint_limit_margin ||
            q[i] > lim.upper + params_.joint_limit_margin) {
          return fault(FaultCode::kJointLimit, i, q[i], q[i] < lim.lower ? lim.lower : lim.upper);
        }
      }
    }
    // Brakes: a joint the board reports braked must stay where its brake caught it. A joint
    // that creeps away is held by nothing but its failed brake (and, in Failure, by
    // nothing at all: docs/decision-maker.md, brake_slip).
    if (in.joint_flags) {
      for (int i = 0; i < kNumJoints; ++i) {
        const std::uint16_t bit = static_cast<std::uint16_t>(1u << i);
        if (!((*in.joint_flags)[i] & joint_flags::kBrakeEngaged)) {
          braked_mask_ &= static_cast<std::uint16_t>(~bit);
          continue;
        }
        if (!(braked_mask_ & bit)) {
          braked_mask_ |= bit;
          brake_q_[i] = q[i];
          continue;
        }
        const double moved = std::abs(q[i] - brake_q_[i]);
        if (moved > params_.brake_slip_limit) {
          return fault(FaultCode::kBrakeSlip, i, moved, params_.brake_slip_limit);
        }
      }
    }
    if (in.tracking && in.q_sd) {
      for (int i = 0; i < kNumJoints; ++i) {
        const double e = std::abs((*in.q_sd)[i] - q[i]);
        if (e > params_.following_error_limit[i]) {
          return fault(FaultCode::kFollowingError, i, e, params_.following_error_limit[i]);
        }
      }
    }
  }
  // Task space: the tip must follow x_sd, R_sd. A short excursion is the joint loops' lag;
  // one that lasts is a pose the IK cannot reach (joints at their limits) or an arm that
  // does not follow. NaN counts as over. Stale board data neither counts nor clears.
  if (!in.task_space) {
    task_space_over_ = 0;
  } else if (in.board_fresh) {
    const bool over_p = !(in.task_space_error <= params_.task_space_error_limit);
    const bool over_o = !(in.task_space_orientation_error <= params_.task_space_orientation_limit);
    task_space_over_ = (over_p || over_o) ? task_space_over_ + 1 : 0;
    if (static_cast<double>(task_space_over_) * params_.dt >
        params_.task_space_error_time + 0.5 * params_.dt) {
      return over_p ? fault(FaultCode::kTaskSpaceError, -1, in.task_space_error,
                            params_.task_space_error_limit)
                    : fault(FaultCode::kTaskSpaceError, -1, in.task_space_orientation_error,
                            params_.task_space_orientation_limit);
    }
  }
  if (in.drives_active) {
    if (in.ft_faults & ft_fault::kNotFinite) return fault(FaultCode::kFtNotFinite);
    if (in.ft_faults & ft_fault::kSaturated) return fault(FaultCode::kFtSaturated);
    if (in.ft_faults & ft_fault::kFrozen) return fault(FaultCode::kFtFrozen);
    if (in.ft_faults & ft_fault::kSensorStatus) return fault(FaultCode::kFtSensorError);
    if (in.contact_force > params_.contact_force_limit) {
      return fault(FaultCode::kContactForce, -1, in.contact_force, params_.contact_force_limit);
    }
    // Plausibility: a contact at the tip makes no moment about the tip; an offset of the
    // sensor's force channels (a drift) does, with the lever from the sensor to the tip.
    if (in.tip_moment > params_.tip_moment_limit) {
      return fault(FaultCode::kFtImplausible, -1, in.tip_moment, params_.tip_moment_limit);
    }
  }
  return Fault{};
}

}  // namespace remedi
