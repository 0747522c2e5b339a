// The simulated JointsController board: firmware twin + drives + encoders + brakes + F/T
// electronics over the MuJoCo plant, behind the same seam as the real board. Each write()
// is one 1 ms board period: the firmware computes torques from the latest sample and the
// command, the drives apply them, the plant steps, and the sensors are sampled for the
// state that the next read() returns.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "remedi/controller/joint_firmware.hpp"
#include "remedi/hal/joints_controller.hpp"
#include "remedi/sim/plant.hpp"
#include "remedi/sim/plant_params.hpp"

namespace remedi::sim {

/// Faults the scenarios can inject into the simulated hardware.
enum class DriveFault : std::uint8_t { kNone, kOverCurrent, kDriveError };
enum class EncoderFault : std::uint8_t { kNone, kFrozen, kJump };
enum class FtFault : std::uint8_t { kNone, kSaturated, kNaN, kFrozen, kError, kUnplugged };

/// First-order thermal model of each joint's motor winding (issue 15): C dT/dt =
/// (tau / k_m)^2 + P_extra - (T - T_ambient) / R. Engineering estimates
/// (docs/model-parameters.md), the same for every joint.
struct ThermalParams {
  double motor_constant = 8.0;      ///< k_m at the joint, tau / sqrt(P_copper) [N m / sqrt(W)]
  double heat_capacity = 15.0;      ///< C, winding and stator [J/K]
  double thermal_resistance = 3.0;  ///< R, winding to ambient [K/W]
  double ambient = 25.0;            ///< T_ambient, also the start temperature [degC]
  double limit = 120.0;             ///< the drive's thermal trip [degC]
};

class SimJointsController : public hal::JointsController {
 public:
  /// `plant` and `model` must outlive this object. `seed` drives the sensor noise.
  SimJointsController(Plant& plant, const RobotModel& model, const FirmwareParams& firmware,
                      const PlantParams& params, std::uint64_t seed);

  /// Puts the plant at rest at q. homed: the board has already latched its offsets (a
  /// "homed, ready" initial condition); otherwise the encoders start with the unknown
  /// power-up offset. Drives stay off and brakes on until the first command says otherwise.
  void reset(const Vector7d& q, bool homed);

  // Plant-side signals that scenarios drive.
  void setDigitalInput(std::uint32_t bit, bool on);
  void injectDriveFault(int joint, DriveFault fault);
  void injectEncoderFault(int joint, EncoderFault fault, double jump_rad = 0.1);
  void injectFtFault(FtFault fault);
  // Issue 15's faults.
  /// The emergency button's wire is cut: the active-low line reads "pressed".
  void cutEstopWire(bool cut = true) { estop_wire_cut_ = cut; }
  /// The joint's brake holds only `fraction` of its rated torque, without its stiction.
  void injectBrakeSlip(int joint, double fraction = 0.02);
  /// The board loses power for `ticks` periods: drives off, the spring brakes on, no
  /// firmware, no state; then it reboots: unhomed, new encoder zero, its counters from 0.
  void injectPowerLoss(std::int64_t ticks);
  /// The board has power (false during a power loss: its state is not sent).
  bool powered() const { return power_off_ticks_ == 0; }
  /// The next homing latch of `joint` captures its edge off by `offset_rad`.
  void injectMisHoming(int joint, double offset_rad);
  /// The F/T's force channels drift: each offset grows by `rate` [N/s] from now on (a
  /// strain-gauge bridge warming up), on top of the other faults.
  void injectFtDrift(double rate_N_s) { ft_drift_rate_ = rate_N_s; }
  /// Issue 18: the joint's encoder slips by `counts` whole edges from now on (its disc
  /// turns on the motor shaft): the count read, and the count at the home switch's edge, are
  /// off by that many; the arm does not move. Adds up over slips.
  void injectEncoderSlip(int joint, std::int64_t counts) { slip_counts_[joint] += counts; }
  /// The slips so far [counts].
  const std::array<std::int64_t, kNumJoints>& encoderSlip() const { return slip_counts_; }
  /// Counts per joint radian of each encoder (models/plant.yaml).
  double encoderCountsPerRad(int joint) const { return counts_per_rad_[joint]; }
  /// Extra heat in the joint's winding from now on [W].
  void injectHeat(int joint, double watts) { extra_heat_[joint] += watts; }
  /// The winding temperatures [degC].
  const std::array<double, kNumJoints>& windingTemperature() const { return temperature_; }
  const ThermalParams& thermal() const { return thermal_; }

  // hal::JointsController
  hal::HalStatus configure() override;
  hal::HalStatus activate() override;
  hal::HalStatus deactivate() override;
  hal::HalStatus read(hal::JointsState& state) override;
  hal::HalStatus write(const hal::JointsCommand& command) override;

  /// Ground truth for logs and tests (never used by the PC side).
  const Plant& plant() const { return plant_; }
  Plant& plant() { return plant_; }
  const JointFirmware& firmware() const { return firmware_; }
  const Vector7d& appliedTorque() const { return tau_applied_; }

 private:
  void sample();    // plant -> encoder counts, home switches
  void sampleFt();  // plant -> F/T electronics
  void publish(std::uint32_t sequence, JointSpaceCommand mode);

  Plant& plant_;
  const RobotModel& model_;
  PlantParams params_;
  JointFirmware firmware_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  std::array<double, kNumJoints> counts_per_rad_{};
  std::array<std::int64_t, kNumJoints> powerup_counts_{};
  std::array<DriveFault, kNumJoints> drive_fault_{};
  std::array<EncoderFault, kNumJoints> encoder_fault_{};
  std::array<std::int64_t, kNumJoints> frozen_counts_{};
  std::array<double, kNumJoints> encoder_jump_{};
  std::array<std::int64_t, kNumJoints> slip_counts_{};
  FtFault ft_fault_ = FtFault::kNone;
  FirmwareSample sample_;
  FirmwareOutput out_;
  hal::JointsState state_;
  Vector7d tau_current_ = Vector7d::Zero();  // drive current-loop state [N m]
  Vector7d tau_applied_ = Vector7d::Zero();
  double lag_dt_ = 0.0, lag_a_ = 1.0;  // the current loop's 1 - exp(-dt / T) at timestep lag_dt_
  // Issue 15.
  void applyBrake(int joint, bool engaged);
  void powerOffPeriod();
  ThermalParams thermal_;
  std::array<double, kNumJoints> temperature_{};  // [degC]
  std::array<double, kNumJoints> extra_heat_{};   // [W]
  std::array<bool, kNumJoints> over_temperature_{};
  std::array<double, kNumJoints> brake_fraction_{};  // 1 = a sound brake
  std::array<double, kNumJoints> mis_homing_{};      // [rad]
  std::int64_t power_off_ticks_ = 0;
  double ft_drift_rate_ = 0.0;  // [N/s]
  double ft_drift_ = 0.0;       // [N]
  bool estop_wire_cut_ = false;
  bool configured_ = false, active_ = false, brakes_applied_ = false;
  std::array<bool, kNumJoints> brake_on_{};
  std::uint32_t inputs_ = 0;
};

}  // namespace remedi::sim
