// F/T processing (paper section 3.3, h_s): turns the raw six-axis sensor sample into the
// wrench h_s = [f_s; mu_s] that the ENVIRONMENT exerts on the probe, at the tip P, in S0.
// Steps, per tick: fault checks -> remove the tool's weight (current orientation) ->
// first-order low-pass in the sensor frame -> subtract the tared bias -> negate, rotate to
// S0 and transfer the moment from the sensor origin to P. docs/task-space.md derives the
// signs. The controller cannot include hal/, so FtRaw mirrors hal::FtRawSample.
#pragma once

#include <cstdint>

#include "remedi/controller/robot_model.hpp"

namespace remedi {

/// One raw sample, as hal::FtRawSample: the wrench that the SENSOR exerts on the TOOL below
/// it, in the sensor frame, about the frame's origin, bias and noise included.
struct FtRaw {
  Vector6d wrench_ft = Vector6d::Zero();  ///< [f_x f_y f_z] [N], [m_x m_y m_z] [N m]
  std::uint32_t counter = 0;              ///< increments with every new sample [-]
  std::uint8_t status = 0;                ///< sensor status bits (hal::ft_status), 0 healthy
};

struct FtParams {
  double dt = 0.001;        ///< tick period [s]
  double cutoff_hz = 30.0;  ///< first-order low-pass cut-off [Hz]; 0 turns the filter off
  /// |channel| at or above this is saturation: [N] x3, [N m] x3.
  Vector6d range = (Vector6d() << 200.0, 200.0, 200.0, 10.0, 10.0, 10.0).finished();
  int frozen_ticks = 20;  ///< identical sample or stuck counter this many ticks = frozen [-]
};

/// Fault bits of one tick (FtStatus::faults).
namespace ft_fault {
inline constexpr std::uint8_t kSaturated = 1u << 0;     ///< a channel at or above its range
inline constexpr std::uint8_t kNotFinite = 1u << 1;     ///< NaN or inf in the sample
inline constexpr std::uint8_t kFrozen = 1u << 2;        ///< no change for frozen_ticks ticks
inline constexpr std::uint8_t kSensorStatus = 1u << 3;  ///< the sensor's own status bits set
}  // namespace ft_fault

/// What the last update() saw. Counters run since construction or reset().
struct FtStatus {
  std::uint8_t faults = 0;                ///< ft_fault:: bits of this tick
  bool valid = false;                     ///< h_s was updated from this sample (false: held)
  bool tared = false;                     ///< tare() has succeeded since the last reset
  int unchanged_run = 0;                  ///< ticks without a new sample, up to frozen_ticks
  std::uint32_t saturated_ticks = 0;      ///< [-]
  std::uint32_t not_finite_ticks = 0;     ///< [-]
  std::uint32_t frozen_ticks = 0;         ///< [-]
  std::uint32_t sensor_status_ticks = 0;  ///< [-]
};

class FtProcessor {
 public:
  /// `tool_in_ft`: mass and centre of mass of what hangs below the sensor, in the F/T frame
  /// (RobotModel::toolBelowFt()); `gravity_S0` [m/s^2]. Throws std::invalid_argument on
  /// bad parameters ("FtParams: cutoff_hz: expected ..., got ...").
  FtProcessor(const BodyInertia& tool_in_ft, const Vector3d& gravity_S0,
              const FtParams& params = {});

  /// One tick: raw sample plus the current poses of the F/T frame and the tip P in S0
  /// (FK of the measured q_s). Allocation-free, never throws. On a NaN/inf sample the
  /// output holds its last value and status().valid is false.
  const FtStatus& update(const FtRaw& raw, const Isometry3d& X_S0_ft, const Isometry3d& X_S0_P);

  /// Stores the current filtered reading, with the tool's weight removed, as the bias, so
  /// that h_s is zero at this instant. Call in free space at rest (end of GoTo Init Pose).
  /// Returns false (nothing changes) before the first valid sample.
  bool tare();
  /// Swaps the tool model (tool change). The bias is the sensor's and is kept; the filter
  /// restarts at the next sample. Re-tare after the change for best accuracy. Set-up only:
  /// throws std::invalid_argument on a negative or non-finite mass or centre of mass.
  void setTool(const BodyInertia& tool_in_ft);
  /// Forgets bias, filter state and counters.
  void reset();

  /// Wrench of the environment on the probe at P in S0: [f_s [N]; mu_s [N m]].
  const Vector6d& h_s() const { return h_s_; }
  Vector3d f_s() const { return h_s_.head<3>(); }
  Vector3d mu_s() const { return h_s_.tail<3>(); }
  const FtStatus& status() const { return status_; }
  const Vector6d& bias_ft() const { return bias_ft_; }  ///< tared bias, sensor frame
  const BodyInertia& tool() const { return tool_; }
  const FtParams& params() const { return params_; }

  /// What the sensor exerts on the tool at rest in free space, in the F/T frame, about its
  /// origin, for sensor orientation R_S0_ft: [-m R^T g; c x (-m R^T g)].
  Vector6d toolWeightWrench(const Matrix3d& R_S0_ft) const;

 private:
  BodyInertia tool_;
  Vector3d gravity_S0_;
  FtParams params_;
  double alpha_ = 1.0;  // filter gain per tick [-]
  bool filter_started_ = false;
  Vector6d filtered_ft_ = Vector6d::Zero();  // low-passed raw minus tool weight, F/T frame
  Vector6d bias_ft_ = Vector6d::Zero();
  Vector6d last_raw_ = Vector6d::Zero();
  std::uint32_t last_counter_ = 0;
  bool have_last_ = false;
  Vector6d h_s_ = Vector6d::Zero();
  FtStatus status_;
};

}  // namespace remedi
