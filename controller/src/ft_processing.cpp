#include "remedi/controller/ft_processing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace remedi {

namespace {

// Set-up errors print numbers as a person would type them ("got 0", not "0.000000").
std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

[[noreturn]] void badParam(const std::string& what, const std::string& expected, double got) {
  throw std::invalid_argument("FtParams: " + what + ": expected " + expected + ", got " +
                              number(got));
}

void checkTool(const BodyInertia& tool) {
  if (!(std::isfinite(tool.mass) && tool.mass >= 0.0)) {
    throw std::invalid_argument("FtProcessor tool: mass: expected a finite value >= 0 kg, got " +
                                number(tool.mass));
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
    badParam("cutoff_hz", "0 (off) or in (0, " + number(nyquist) + ") Hz", params.cutoff_hz);
  }
  for (int i = 0; i < 6; ++i) {
    if (!(params.range[i] > 0.0))
      badParam("range[" + std::to_string(i) + "]", "> 0", params.range[i]);
  }
  if (params.frozen_ticks < 1) badParam("frozen_ticks", ">= 1", params.frozen_ticks);
  if (!gravity_S0.allFinite()) {
    throw std::invalid_argument("FtProcessor: gravity_S0: expected finite values, got NaN/inf");
  }
  checkTool(tool_in_ft);
  // Step-invariant discretisation of 1 / (s / (2 pi f_c) + 1): y += alpha (x - y).
  alpha_ = params.cutoff_hz > 0.0
               ? 1.0 - std::exp(-2.0 * std::numbers::pi * params.cutoff_hz * params.dt)
               : 1.0;
}

Vector6d FtProcessor::toolWeightWrench(const Matrix3d& R_S0_ft) const {
  // At rest the sensor holds the tool up against its weight m g: force -m g, and that
  // force's moment about the sensor origin cancels the weight's moment c x m g.
  const Vector3d f_ft = -tool_.mass * (R_S0_ft.transpose() * gravity_S0_);
  Vector6d w;
  w << f_ft, tool_.com.cross(f_ft);
  return w;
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
  status_.valid = finite;
  if (!finite) return status_;  // hold the last output; a NaN must never enter the filter

  const Matrix3d& R_S0_ft = X_S0_ft.linear();
  // Weight removed before the filter, so fast reorientation does not leak a lagged weight.
  const Vector6d remainder = w - toolWeightWrench(R_S0_ft);
  if (!filter_started_) {
    filtered_ft_ = remainder;
    filter_started_ = true;
  } else {
    filtered_ft_ += alpha_ * (remainder - filtered_ft_);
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
  bias_ft_ = filtered_ft_;
  h_s_.setZero();
  status_.tared = true;
  return true;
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
  last_raw_.setZero();
  last_counter_ = 0;
  have_last_ = false;
  h_s_.setZero();
  status_ = FtStatus{};
}

}  // namespace remedi
