#include "remedi/controller/ft_processing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "remedi/controller/param_check.hpp"

namespace remedi {

namespace {

[[noreturn]] void badParam(const std::string& what, const std::string& expected, double got) {
  throw std::invalid_argument("FtParams: " + what + ": expected " + expected + ", got " +
                              paramNumber(got));
}

void checkTool(const BodyInertia& tool) {
  if (!(std::isfinite(tool.mass) && tool.mass >= 0.0)) {
    throw std::invalid_argument("FtProcessor tool: mass: expected a finite value >= 0 kg, got " +
                                paramNumber(tool.mass));
  }
  if (!tool.com.allFinite()) {
    throw std::invalid_argument("FtProcessor tool: com: expected finite values, got NaN/inf");
  }
}

}  // namespace

FtProcessor::FtProcessor(const BodyInertia& tool_in_ft, const Vector3d& gravity_S0,
                         const FtParams& params)
    : tool_(tool_in_ft), gravity_S0_(gravity_S0), params_(params) {
  if (!(params.dt > 0.0)) badParam("dt", "> 0 s", params.dt);
  const double nyquist = 0.5 / params.dt;
  if (!(params.cutoff_hz >= 0.0 && params.cutoff_hz < nyquist)) {
    badParam("cutoff_hz", "0 (off) or in (0, " + paramNumber(nyquist) + ") Hz", params.cutoff_hz);
  }
  for (int i = 0; i < 6; ++i) {
    if (!(params.range[i] > 0.0))
      badParam("range[" + std::to_string(i) + "]", "> 0", params.range[i]);
  }
  if (params.frozen_ticks < 1) badParam("frozen_ticks", ">= 1", params.frozen_ticks);
  if (params.accel_window < 1 || params.accel_window > kMaxAccelWindow) {
    badParam("accel_window", "in [1, " + std::to_string(kMaxAccelWindow) + "]",
             params.accel_window);
  }
  if (params.tare_samples < 1) badParam("tare_samples", ">= 1", params.tare_samples);
  if (!(params.brake_hold_s >= 0.0 && params.brake_hold_s <= 10.0)) {
    badParam("brake_hold_s", "in [0, 10] s", params.brake_hold_s);
  }
  if (!gravity_S0.allFinite()) {
    throw std::invalid_argument("FtProcessor: gravity_S0: expected finite values, got NaN/inf");
  }
  checkTool(tool_in_ft);
  // Step-invariant discretisation of 1 / (s / (2 pi f_c) + 1): y += alpha (x - y).
  alpha_ = params.cutoff_hz > 0.0
               ? 1.0 - std::exp(-2.0 * std::numbers::pi * params.cutoff_hz * params.dt)
               : 1.0;
  brake_hold_ticks_ = static_cast<int>(std::lround(params.brake_hold_s / params.dt));
}

Vector6d FtProcessor::toolWeightWrench(const Matrix3d& R_S0_ft) const {
  // At rest the sensor holds the tool up against its weight m g: force -m g, and that
  // force's moment about the sensor origin cancels the weight's moment c x m g.
  const Vector3d f_ft = -tool_.mass * (R_S0_ft.transpose() * gravity_S0_);
  Vector6d w;
  w << f_ft, tool_.com.cross(f_ft);
  return w;
}

Vector6d FtProcessor::toolWrench(const Matrix3d& R_S0_ft, const FtMotion& motion) const {
  // Newton-Euler for the tool, about its centre of mass c: the sensor's force gives it
  // m (a_c - g); its moment about c gives I alpha + w x I w, and about O adds c x f.
  const Matrix3d Rt = R_S0_ft.transpose();
  const Vector3d w = Rt * motion.omega;
  const Vector3d dw = Rt * motion.alpha;
  const Vector3d& c = tool_.com;
  const Vector3d a_c = Rt * motion.a_O + dw.cross(c) + w.cross(w.cross(c));
  const Vector3d f_ft = tool_.mass * (a_c - Rt * gravity_S0_);
  const Matrix3d& I = tool_.inertia_com;
  Vector6d out;
  out << f_ft, c.cross(f_ft) + I * dw + w.cross(I * w);
  return out;
}

void FtProcessor::updateMotion(const Isometry3d& X_S0_ft) {
  if (!params_.inertia_compensation) return;  // motion_ stays zero
  const int n = params_.accel_window;
  const int span = 2 * n + 1;
  head_ = (head_ + 1) % span;
  ring_p_[static_cast<std::size_t>(head_)] = X_S0_ft.translation();
  ring_R_[static_cast<std::size_t>(head_)] = X_S0_ft.linear();
  poses_ = std::min(poses_ + 1, span);
  const auto k0 = static_cast<std::size_t>(head_);
  const auto k1 = static_cast<std::size_t>((head_ + span - n) % span);  // n ticks back
  const auto k2 = static_cast<std::size_t>((head_ + 1) % span);         // 2 n ticks back
  const double T = n * params_.dt;
  // The angular velocity over the last n ticks, from the relative rotation (S0).
  if (poses_ > n) {
    const Eigen::AngleAxisd turn(ring_R_[k1].transpose() * ring_R_[k0]);
    ring_omega_[k0] = ring_R_[k1] * (turn.axis() * (turn.angle() / T));
  }
  if (poses_ < span) {
    motion_ = FtMotion{};
    return;
  }
  // The two halves' angular velocities: the earlier one is the one computed n ticks ago
  // (then the later half: the same rotations, the same doubles), as poses_ was above n.
  const Vector3d& omega1 = ring_omega_[k0];
  const Vector3d& omega2 = ring_omega_[k1];
  // Centred on the middle pose, n ticks back; with n = 1 the acceleration of the step that
  // ended at this pose, which the F/T sample of this tick carries (docs/task-space.md).
  motion_.a_O = (ring_p_[k0] - 2.0 * ring_p_[k1] + ring_p_[k2]) / (T * T);
  motion_.alpha = (omega1 - omega2) / T;
  motion_.omega = 0.5 * (omega1 + omega2);
}

const FtStatus& FtProcessor::update(const FtRaw& raw, const Isometry3d& X_S0_ft,
                                    const Isometry3d& X_S0_P) {
  const Vector6d& w = raw.wrench_ft;
  std::uint8_t faults = 0;
  const bool finite = w.allFinite();
  if (!finite) {
    faults |= ft_fault::kNotFinite;
  } else if ((w.cwiseAbs().array() >= params_.range.array()).any()) {
    faults |= ft_fault::kSaturated;
  }
  if (raw.status != 0) faults |= ft_fault::kSensorStatus;

  // Real noise never repeats a sample bit for bit; a stuck counter means no new sample.
  const bool unchanged = have_last_ && (raw.counter == last_counter_ || w == last_raw_);
  status_.unchanged_run =
      unchanged ? std::min(status_.unchanged_run + 1, params_.frozen_ticks) : 0;  // no overflow
  if (status_.unchanged_run >= params_.frozen_ticks) faults |= ft_fault::kFrozen;
  last_raw_ = w;
  last_counter_ = raw.counter;
  have_last_ = true;

  status_.faults = faults;
  if ((faults & ft_fault::kSaturated) != 0) ++status_.saturated_ticks;
  if ((faults & ft_fault::kNotFinite) != 0) ++status_.not_finite_ticks;
  if ((faults & ft_fault::kFrozen) != 0) ++status_.frozen_ticks;
  if ((faults & ft_fault::kSensorStatus) != 0) ++status_.sensor_status_ticks;
  updateMotion(X_S0_ft);  // every tick, so that the pose history has no gaps
  status_.valid = finite;
  status_.held = hold_left_ > 0;
  if (status_.held) {
    // A brake is engaging: the shock is not a contact force. Hold, keep it out of the filter.
    --hold_left_;
    ++status_.held_ticks;
    status_.valid = false;
    return status_;
  }
  if (!finite) return status_;  // hold the last output; a NaN must never enter the filter

  const Matrix3d& R_S0_ft = X_S0_ft.linear();
  // Weight and inertia removed before the filter, so fast reorientation does not leak a
  // lagged weight, and the filter delays the compensation exactly as the reading.
  remainder_ = w - toolWrench(R_S0_ft, motion_);
  if (!filter_started_) {
    filtered_ft_ = remainder_;
    filter_started_ = true;
  } else {
    filtered_ft_ += alpha_ * (remainder_ - filtered_ft_);
  }
  if (status_.taring) {
    tare_sum_ += remainder_;
    if (++tare_count_ >= params_.tare_samples) finishTare();
  }
  // What is left is the sensor's reaction to the environment: the environment's wrench on
  // the tool, about the sensor origin, is its negative.
  const Vector6d sensor_on_tool = filtered_ft_ - bias_ft_;
  const Vector3d f_S0 = -(R_S0_ft * sensor_on_tool.head<3>());
  const Vector3d m_S0_about_ft = -(R_S0_ft * sensor_on_tool.tail<3>());
  // Moment about P = moment about the sensor origin O + (O - P) x f.
  const Vector3d r_P_ft = X_S0_ft.translation() - X_S0_P.translation();
  h_s_ << f_S0, m_S0_about_ft + r_P_ft.cross(f_S0);
  return status_;
}

bool FtProcessor::tare() {
  if (!filter_started_) return false;
  tare_sum_ = remainder_;  // the window starts with the last valid sample
  tare_count_ = 1;
  status_.taring = true;
  if (tare_count_ >= params_.tare_samples) finishTare();
  return true;
}

void FtProcessor::finishTare() {
  bias_ft_ = tare_sum_ / static_cast<double>(tare_count_);
  filtered_ft_ = bias_ft_;  // restart the filter at the mean: h_s is zero now
  h_s_.setZero();
  status_.taring = false;
  status_.tared = true;
}

void FtProcessor::brakeEngaged() {
  hold_left_ = brake_hold_ticks_;
}

void FtProcessor::setTool(const BodyInertia& tool_in_ft) {
  checkTool(tool_in_ft);
  tool_ = tool_in_ft;
  filter_started_ = false;  // the remainder jumps with the tool model: restart, no transient
}

void FtProcessor::reset() {
  filter_started_ = false;
  filtered_ft_.setZero();
  bias_ft_.setZero();
  remainder_.setZero();
  tare_sum_.setZero();
  tare_count_ = 0;
  hold_left_ = 0;
  restartMotion();
  last_raw_.setZero();
  last_counter_ = 0;
  have_last_ = false;
  h_s_.setZero();
  status_ = FtStatus{};
}

}  // namespace remedi
