// F/T processing (paper section 3.3, h_s): turns the raw six-axis sensor sample into the
// wrench h_s = [f_s; mu_s] that the ENVIRONMENT exerts on the probe, at the tip P, in S0.
// Steps, per tick: fault checks -> the sensor frame's accelerations from its last three
// poses -> remove the tool's weight and inertial wrench (Newton-Euler) -> first-order
// low-pass in the sensor frame -> subtract the tared bias -> negate, rotate to S0 and
// transfer the moment from the sensor origin to P. While a brake engages the output is held
// (status().held). docs/task-space.md derives the signs and states the brake decision. The
// controller cannot include hal/, so FtRaw mirrors hal::FtRawSample.
#pragma once

#include <array>
#include <cstdint>

#include "remedi/controller/robot_model.hpp"
#include "remedi/controller/tick.hpp"

namespace remedi {

/// One raw sample, as hal::FtRawSample: the wrench that the SENSOR exerts on the TOOL below
/// it, in the sensor frame, about the frame's origin, bias and noise included.
struct FtRaw {
  Vector6d wrench_ft = Vector6d::Zero();  ///< [f_x f_y f_z] [N], [m_x m_y m_z] [N m]
  std::uint32_t counter = 0;              ///< increments with every new sample [-]
  std::uint8_t status = 0;                ///< sensor status bits (hal::ft_status), 0 healthy
};

inline constexpr int kMaxAccelWindow = 50;  ///< FtParams::accel_window's upper bound [-]

struct FtParams {
  double dt = kTickPeriod_s;  ///< tick period [s]
  double cutoff_hz = 30.0;    ///< first-order low-pass cut-off [Hz]; 0 turns the filter off
  /// |channel| at or above this is saturation: [N] x3, [N m] x3.
  Vector6d range = (Vector6d() << 200.0, 200.0, 200.0, 10.0, 10.0, 10.0).finished();
  int frozen_ticks = 20;  ///< identical sample or stuck counter this many ticks = frozen [-]
  /// Subtract the tool's inertial wrench m a_c, I alpha + w x I w, with the sensor frame's
  /// accelerations from the second difference of its poses (FK of the encoders).
  bool inertia_compensation = true;
  /// The second difference spans 2 x this many ticks, (p_k - 2 p_(k-n) + p_(k-2n)) / (n dt)^2:
  /// one encoder count in a tick is 1/n^2 of the one-tick difference's spike, at the cost
  /// of n ticks of lag [-], 1 ... kMaxAccelWindow.
  int accel_window = 20;
  /// tare() averages the weight-compensated, unfiltered samples of this many ticks, from
  /// the one before the call on [-]; 1 = that sample alone.
  int tare_samples = 100;
  /// After brakeEngaged() the output is held and the samples skip the filter this long [s].
  double brake_hold_s = 0.03;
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
  std::uint8_t faults = 0;  ///< ft_fault:: bits of this tick
  bool valid = false;       ///< h_s was updated from this sample (false: held)
  bool tared = false;       ///< a tare has completed since the last reset
  bool taring = false;      ///< a tare window is collecting samples
  bool held = false;        ///< brake hold: h_s is the value before the brake engaged (valid false)
  int unchanged_run = 0;    ///< ticks without a new sample, up to frozen_ticks
  std::uint32_t saturated_ticks = 0;      ///< [-]
  std::uint32_t not_finite_ticks = 0;     ///< [-]
  std::uint32_t frozen_ticks = 0;         ///< [-]
  std::uint32_t sensor_status_ticks = 0;  ///< [-]
  std::uint32_t held_ticks = 0;           ///< ticks held for a brake [-]
};

/// The sensor frame's motion as the F/T processing estimates it from the poses, in S0.
struct FtMotion {
  Vector3d a_O = Vector3d::Zero();    ///< acceleration of the sensor origin O [m/s^2]
  Vector3d omega = Vector3d::Zero();  ///< angular velocity [rad/s]
  Vector3d alpha = Vector3d::Zero();  ///< angular acceleration [rad/s^2]
};

class FtProcessor {
 public:
  /// `tool_in_ft`: mass and centre of mass of what hangs below the sensor, in the F/T frame
  /// (RobotModel::toolBelowFt()); `gravity_S0` [m/s^2]. Throws std::invalid_argument on
  /// bad parameters ("FtParams: cutoff_hz: expected ..., got ...").
  FtProcessor(const BodyInertia& tool_in_ft, const Vector3d& gravity_S0,
              const FtParams& params = {});

  /// One tick: raw sample plus the current poses of the F/T frame and the tip P in S0
  /// (FK of the measured q_s). Allocation-free, never throws. On a NaN/inf sample, and for
  /// brake_hold_s after brakeEngaged(), the output holds its last value and
  /// status().valid is false. The poses of consecutive calls give the accelerations: the
  /// second difference (p_k - 2 p_(k-1) + p_(k-2)) / dt^2 is the acceleration of the step
  /// that ended at pose k, which the sample of that tick carries (docs/task-space.md).
  const FtStatus& update(const FtRaw& raw, const Isometry3d& X_S0_ft, const Isometry3d& X_S0_P);

  /// Starts a tare: the mean of the weight-compensated raw samples of the last tick and the
  /// next tare_samples - 1 valid ones becomes the bias, and the filter restarts from it (h_s
  /// is zero when the window completes). Until then the old bias stays (status().tared stays
  /// false at the first tare; status().taring is true). Call in free space at rest (end of
  /// GoTo Init Pose). Returns false (nothing changes) before the first valid sample.
  bool tare();
  /// The board reports a brake engaging: the shock is not a contact force, and happens
  /// within a tick, faster than the encoders can show. Holds h_s at its last value and keeps
  /// the samples out of the filter (and a tare window) for brake_hold_s; a new call restarts
  /// the hold.
  void brakeEngaged();
  /// The poses jump for a reason other than motion (a joint homed: new encoder zero): the
  /// acceleration estimate restarts from the next pose instead of seeing a jump.
  void restartMotion() {
    poses_ = 0;
    motion_ = FtMotion{};
  }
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
  /// The motion estimate of the last update() (zero until three poses, or without
  /// inertia_compensation).
  const FtMotion& motion() const { return motion_; }

  /// What the sensor exerts on the tool at rest in free space, in the F/T frame, about its
  /// origin, for sensor orientation R_S0_ft: [-m R^T g; c x (-m R^T g)].
  Vector6d toolWeightWrench(const Matrix3d& R_S0_ft) const;
  /// What the sensor exerts on the tool moving with `motion` in free space (Newton-Euler),
  /// in the F/T frame, about its origin: [m (a_c - g); c x m (a_c - g) + I alpha + w x I w],
  /// a_c = a_O + alpha x c + w x (w x c), all in the F/T frame. Zero motion: the weight.
  Vector6d toolWrench(const Matrix3d& R_S0_ft, const FtMotion& motion) const;

 private:
  BodyInertia tool_;
  Vector3d gravity_S0_;
  FtParams params_;
  void updateMotion(const Isometry3d& X_S0_ft);
  void finishTare();

  double alpha_ = 1.0;  // filter gain per tick [-]
  int brake_hold_ticks_ = 0;
  int hold_left_ = 0;  // ticks of the brake hold still to run
  // Motion estimate: a ring of the last 2 accel_window + 1 sensor poses.
  static constexpr int kRing = 2 * kMaxAccelWindow + 1;
  int poses_ = 0;  // poses in the ring, up to 2 accel_window + 1
  int head_ = 0;   // ring index of the newest pose
  std::array<Vector3d, kRing> ring_p_{};
  std::array<Matrix3d, kRing> ring_R_{};
  // ring_omega_[k]: the angular velocity over the accel_window ticks that ended at pose k
  // (S0), once that many poses came before it: the later half of a window is the earlier
  // half of the one accel_window ticks on, so each is computed once.
  std::array<Vector3d, kRing> ring_omega_{};
  FtMotion motion_;
  // Tare window: sum and count of weight-compensated raw samples.
  Vector6d remainder_ = Vector6d::Zero();  // this tick's raw minus tool wrench, F/T frame
  Vector6d tare_sum_ = Vector6d::Zero();
  int tare_count_ = 0;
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
