#include "remedi/sim/sim_joints_controller.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "remedi/hal/firmware_command.hpp"

namespace remedi::sim {

namespace {

/// Whole encoder edges below `counts`, as a real counter register holds them: saturated at
/// +-2^62 (a diverged plant's angle must not overflow the cast, which is undefined), and a
/// non-finite angle reads as the lowest count, a jump that monitoring flags.
std::int64_t edgesBelow(double counts) {
  constexpr double kMaxCounts = 4611686018427387904.0;  // 2^62 [counts]
  if (!(counts > -kMaxCounts)) return -static_cast<std::int64_t>(kMaxCounts);
  if (counts >= kMaxCounts) return static_cast<std::int64_t>(kMaxCounts);
  return static_cast<std::int64_t>(std::floor(counts));
}

}  // namespace

SimJointsController::SimJointsController(Plant& plant, const RobotModel& model,
                                         const FirmwareParams& firmware, const PlantParams& params,
                                         std::uint64_t seed)
    : plant_(plant), model_(model), params_(params), firmware_(model, firmware), rng_(seed) {
  for (int i = 0; i < kNumJoints; ++i) counts_per_rad_[i] = countsPerRad(params_, i);
  reset(plant_.q(), false);
}

void SimJointsController::reset(const Vector7d& q, bool homed) {
  plant_.reset(q);
  tau_current_.setZero();
  tau_applied_.setZero();
  drive_fault_.fill(DriveFault::kNone);
  encoder_fault_.fill(EncoderFault::kNone);
  encoder_jump_.fill(0.0);
  slip_counts_.fill(0);
  ft_fault_ = FtFault::kNone;
  temperature_.fill(thermal_.ambient);
  extra_heat_.fill(0.0);
  over_temperature_.fill(false);
  brake_fraction_.fill(1.0);
  mis_homing_.fill(0.0);
  power_off_ticks_ = 0;
  estop_wire_cut_ = false;
  ft_drift_rate_ = 0.0;
  ft_drift_ = 0.0;
  // The encoder counter of each joint powers up at an arbitrary count: the joint's angle
  // is unknown to the board until homing (seeded, so runs are repeatable).
  std::uniform_int_distribution<std::int64_t> powerup(-200000, 200000);
  for (int i = 0; i < kNumJoints; ++i) {
    powerup_counts_[i] = powerup(rng_);
    brake_on_[i] = false;
  }
  sample();
  if (homed) {
    firmware_.setHomed(sample_, q);
  } else {
    firmware_.powerUp(sample_);
  }
  // Power-up state: drives off, brakes on.
  FirmwareCommand off;
  off.c_js = JointSpaceCommand::kDrivesOff;
  firmware_.control(off, out_);
  for (int i = 0; i < kNumJoints; ++i) applyBrake(i, true);
  state_ = hal::JointsState{};
  publish(0, JointSpaceCommand::kDrivesOff);
}

void SimJointsController::setDigitalInput(std::uint32_t bit, bool on) {
  inputs_ = on ? (inputs_ | bit) : (inputs_ & ~bit);
}

void SimJointsController::injectDriveFault(int joint, DriveFault fault) {
  drive_fault_[joint] = fault;
}

void SimJointsController::injectEncoderFault(int joint, EncoderFault fault, double jump_rad) {
  encoder_fault_[joint] = fault;
  if (fault == EncoderFault::kFrozen) frozen_counts_[joint] = sample_.encoder_counts[joint];
  if (fault == EncoderFault::kJump) encoder_jump_[joint] += jump_rad;
}

void SimJointsController::injectFtFault(FtFault fault) {
  ft_fault_ = fault;
}

void SimJointsController::applyBrake(int joint, bool engaged) {
  brake_on_[joint] = engaged;
  const double f = brake_fraction_[joint];
  plant_.setBrake(joint, engaged, f * params_.brake_torque[joint], f < 1.0);
}

void SimJointsController::injectBrakeSlip(int joint, double fraction) {
  brake_fraction_[joint] = fraction;
  if (brake_on_[joint]) applyBrake(joint, true);
}

void SimJointsController::injectPowerLoss(std::int64_t ticks) {
  power_off_ticks_ = std::max<std::int64_t>(ticks, 1);
}

void SimJointsController::injectMisHoming(int joint, double offset_rad) {
  mis_homing_[joint] = offset_rad;
}

void SimJointsController::powerOffPeriod() {
  // No power: no firmware, the drives' current decays to nothing at once, the spring-applied
  // brakes engage, the F/T electronics stop sampling. The board reports nothing (powered());
  // the state kept here is its ground truth: drives off, brakes on.
  tau_current_.setZero();
  tau_applied_.setZero();
  for (int i = 0; i < kNumJoints; ++i) {
    if (!brake_on_[i]) applyBrake(i, true);
  }
  plant_.setJointTorque(tau_applied_);
  plant_.step();
  sample();
  for (int i = 0; i < kNumJoints; ++i) {
    state_.joint_flags[i] = joint_flags::kBrakeEngaged;
  }
  if (--power_off_ticks_ > 0) return;
  // Power is back: the board boots. The encoder counters start from an arbitrary count
  // again (the angles unknown until homing), the firmware from power-up (no offsets, no
  // session, drives off), its period counter from 0.
  std::uniform_int_distribution<std::int64_t> powerup(-200000, 200000);
  for (int i = 0; i < kNumJoints; ++i) powerup_counts_[i] = powerup(rng_);
  sample();
  firmware_.powerUp(sample_);
  FirmwareCommand off;
  firmware_.control(off, out_);
  state_ = hal::JointsState{};
  publish(0, JointSpaceCommand::kDrivesOff);
}

hal::HalStatus SimJointsController::configure() {
  configured_ = true;
  return hal::HalStatus::kOk;
}

hal::HalStatus SimJointsController::activate() {
  if (!configured_) return hal::HalStatus::kNotActive;
  active_ = true;
  return hal::HalStatus::kOk;
}

hal::HalStatus SimJointsController::deactivate() {
  active_ = false;
  // Without a PC the board falls back to the safe state.
  FirmwareCommand off;
  firmware_.control(off, out_);
  for (int i = 0; i < kNumJoints; ++i) applyBrake(i, true);
  return hal::HalStatus::kOk;
}

hal::HalStatus SimJointsController::read(hal::JointsState& state) {
  if (!active_) return hal::HalStatus::kNotActive;
  state = state_;
  return hal::HalStatus::kOk;
}

void SimJointsController::sample() {
  const Vector7d q = plant_.q();
  sample_.home_switches = 0;
  // The emergency button's line: high only while the normally-closed loop is whole and
  // the button released; the input is active-low (a cut wire stops the arm).
  const bool line_high = !estop_wire_cut_ && !(inputs_ & digital_inputs::kEmergencyButton);
  sample_.emergency_stop = !line_high;
  for (int i = 0; i < kNumJoints; ++i) {
    // Counts are quantised to whole encoder edges on the motor shaft.
    const double true_counts = (q[i] + encoder_jump_[i]) * counts_per_rad_[i];
    std::int64_t counts = edgesBelow(true_counts) + powerup_counts_[i] + slip_counts_[i];
    if (encoder_fault_[i] == EncoderFault::kFrozen) counts = frozen_counts_[i];
    sample_.encoder_counts[i] = counts;
    // Home switch: a cam that is on for every angle above the switch's edge; the encoder
    // interface captures the count at which the edge passes.
    if (q[i] >= params_.home_angle[i]) sample_.home_switches |= static_cast<std::uint16_t>(1u << i);
    sample_.edge_counts[i] =
        edgesBelow((params_.home_angle[i] + encoder_jump_[i] + mis_homing_[i]) *
                   counts_per_rad_[i]) +
        powerup_counts_[i] + slip_counts_[i];
  }
}

void SimJointsController::sampleFt() {
  // The sensor electronics: MuJoCo's ideal wrench plus a constant bias and white noise,
  // saturated per channel at the sensor's range.
  const FtSample ideal = plant_.ftSample();
  hal::FtRawSample& ft = state_.ft;
  if (ft_fault_ == FtFault::kFrozen) return;  // no new sample: counter and values stay
  if (ft_fault_ == FtFault::kUnplugged) {
    // No transducer on the amplifier's input: it converts nothing, every channel reads 0,
    // and the electronics (which do not check the cable) keep counting and report no error.
    ft.status = 0;
    ft.wrench_ft.fill(0.0);
    ft.counter += 1;
    return;
  }
  ft.status = 0;
  for (int k = 0; k < 3; ++k) {
    ft.wrench_ft[k] =
        ideal.force_ft[k] + params_.ft_bias[k] + params_.ft_noise_force * unit_normal_(rng_);
    ft.wrench_ft[k + 3] =
        ideal.torque_ft[k] + params_.ft_bias[k + 3] + params_.ft_noise_torque * unit_normal_(rng_);
  }
  if (ft_drift_rate_ != 0.0) {
    ft_drift_ += ft_drift_rate_ * plant_.timestep();
    for (int k = 0; k < 3; ++k) ft.wrench_ft[k] += ft_drift_;
  }
  for (int k = 0; k < 6; ++k) {
    const double range = k < 3 ? params_.ft_range_force : params_.ft_range_torque;
    if (std::abs(ft.wrench_ft[k]) >= range) ft.status |= hal::ft_status::kSaturated;
    ft.wrench_ft[k] = std::clamp(ft.wrench_ft[k], -range, range);
  }
  if (ft_fault_ == FtFault::kSaturated) {
    ft.wrench_ft[2] = params_.ft_range_force;
    ft.status |= hal::ft_status::kSaturated;
  }
  if (ft_fault_ == FtFault::kNaN) ft.wrench_ft[0] = std::numeric_limits<double>::quiet_NaN();
  if (ft_fault_ == FtFault::kError) ft.status |= hal::ft_status::kError;
  ft.counter += 1;
}

void SimJointsController::publish(std::uint32_t sequence, JointSpaceCommand mode) {
  state_.sequence_echo = sequence;
  state_.c_js = mode;
  state_.q_s = firmware_.q_s();
  state_.dq_s = firmware_.dq_s();
  state_.tau_d = out_.tau_d;
  // The decoded inputs: the emergency bit is the line low (pressed or a broken wire).
  state_.digital_inputs = sample_.emergency_stop ? (inputs_ | digital_inputs::kEmergencyButton)
                                                 : (inputs_ & ~digital_inputs::kEmergencyButton);
  for (int i = 0; i < kNumJoints; ++i) {
    std::uint16_t flags = firmware_.sensedFlags(i);
    flags |= static_cast<std::uint16_t>(out_.joint_flags[i] &
                                        (joint_flags::kEnabled | joint_flags::kFaultFollowing));
    if (brake_on_[i]) flags |= joint_flags::kBrakeEngaged;
    if (drive_fault_[i] == DriveFault::kOverCurrent) flags |= joint_flags::kFaultOverCurrent;
    if (drive_fault_[i] == DriveFault::kDriveError) flags |= joint_flags::kFaultDrive;
    if (drive_fault_[i] != DriveFault::kNone) {
      flags &= static_cast<std::uint16_t>(~joint_flags::kEnabled);
    }
    if (encoder_fault_[i] == EncoderFault::kFrozen) flags |= joint_flags::kFaultEncoder;
    if (over_temperature_[i]) {
      flags |= joint_flags::kFaultOverTemperature;
      flags &= static_cast<std::uint16_t>(~joint_flags::kEnabled);
    }
    state_.joint_flags[i] = flags;
  }
  sampleFt();
}

hal::HalStatus SimJointsController::write(const hal::JointsCommand& command) {
  if (!active_) return hal::HalStatus::kNotActive;
  if (power_off_ticks_ > 0) {  // the board is off: the command goes nowhere
    powerOffPeriod();
    return hal::HalStatus::kOk;
  }
  // 1. The firmware: torque demands from the latest sample and this command.
  // (The sequence tells the firmware's limits a new command from the same one again.)
  firmware_.control(hal::firmwareCommand(command), out_);

  // 2. Drives: current loop (first-order lag), saturation at what the plant's motors can
  // apply (the MJCF's ranges, not the controller's URDF effort limits: they are the arm's
  // model, the MJCF is the arm), faults.
  const double dt = plant_.timestep();
  if (dt != lag_dt_) {  // the current loop's factor per period, once per timestep
    lag_dt_ = dt;
    lag_a_ = params_.current_time_constant > 0.0
                 ? 1.0 - std::exp(-dt / params_.current_time_constant)
                 : 1.0;
  }
  const double a = lag_a_;
  const ThermalParams& th = thermal_;
  for (int i = 0; i < kNumJoints; ++i) {
    const bool faulted = drive_fault_[i] != DriveFault::kNone || over_temperature_[i];
    const double demand = (out_.drives_enabled && !faulted) ? out_.tau_d[i] : 0.0;
    tau_current_[i] += a * (demand - tau_current_[i]);
    tau_applied_[i] =
        std::clamp(tau_current_[i], plant_.jointTorqueLower()[i], plant_.jointTorqueUpper()[i]);
    // The winding: copper losses of this period's torque plus any extra heat, cooled to the
    // ambient (explicit Euler: dt = 1 ms is 45 000 times below R C). The drive's thermal
    // protection trips above the limit and latches until the board reboots.
    const double copper = tau_applied_[i] / th.motor_constant;
    temperature_[i] += dt *
                       (copper * copper + extra_heat_[i] -
                        (temperature_[i] - th.ambient) / th.thermal_resistance) /
                       th.heat_capacity;
    if (temperature_[i] > th.limit) over_temperature_[i] = true;
    const bool brake = out_.brakes_engaged;
    if (brake != brake_on_[i]) applyBrake(i, brake);
  }
  plant_.setJointTorque(tau_applied_);

  // 3. One 1 ms period of physics.
  plant_.step();

  // 4. Sample the sensors; the firmware reads them, and that is the state the PC reads next.
  sample();
  firmware_.sense(sample_);
  state_.board_tick += 1;
  publish(command.sequence, firmware_.mode());
  return hal::HalStatus::kOk;
}

}  // namespace remedi::sim
