#include "remedi/sim/doctor_hand.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "remedi/controller/joint_trajectory.hpp"
#include "remedi/controller/param_check.hpp"

namespace remedi::sim {

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& expected, double got) {
  throw std::invalid_argument(where + ": expected " + expected + ", got " + paramNumber(got));
}

void check(bool ok, const char* where, const char* expected, double got) {
  if (!ok) fail(where, expected, got);
}

}  // namespace

ScriptedHand::ScriptedHand(std::vector<HandKeyframe> keyframes, HandInterpolation interpolation)
    : keyframes_(std::move(keyframes)), interpolation_(interpolation) {
  if (keyframes_.empty()) fail("ScriptedHand: keyframes", "at least 1 keyframe", 0.0);
  for (std::size_t i = 0; i < keyframes_.size(); ++i) {
    const HandKeyframe& k = keyframes_[i];
    const std::string where = "ScriptedHand: keyframes[" + std::to_string(i) + "]";
    check(std::isfinite(k.t), (where + ".t").c_str(), "finite s", k.t);
    if (!k.x_m.allFinite()) fail(where + ".x_m", "finite m", k.x_m.sum());
    if (!k.phi_m.allFinite()) fail(where + ".phi_m", "finite rad", k.phi_m.sum());
    if (i > 0 && !(k.t > keyframes_[i - 1].t)) {
      fail(where + ".t", "> " + paramNumber(keyframes_[i - 1].t) + " s", k.t);
    }
  }
  last_ = sample(keyframes_.front().t);
}

MasterSample ScriptedHand::sample(double t) const {
  MasterSample m;
  const HandKeyframe& first = keyframes_.front();
  const HandKeyframe& last = keyframes_.back();
  if (!(t > first.t) || keyframes_.size() == 1) {  // also NaN: rest at the first keyframe
    m.x_m = first.x_m;
    m.phi_m = first.phi_m;
    m.pedal = first.pedal && t >= first.t;
    return m;
  }
  if (t >= last.t) {
    m.x_m = last.x_m;
    m.phi_m = last.phi_m;
    m.pedal = last.pedal;
    return m;
  }
  // The segment [k0, k1) that holds t: binary search, no allocation.
  const auto it = std::upper_bound(keyframes_.begin(), keyframes_.end(), t,
                                   [](double v, const HandKeyframe& k) { return v < k.t; });
  const HandKeyframe& k1 = *it;
  const HandKeyframe& k0 = *(it - 1);
  const double T = k1.t - k0.t;
  const double s = (t - k0.t) / T;
  double h = s, dh = 1.0 / T;
  if (interpolation_ == HandInterpolation::kQuintic) {
    h = quintic(s);
    dh = quinticRate(s) / T;
  }
  m.x_m = k0.x_m + h * (k1.x_m - k0.x_m);
  m.dx_m = dh * (k1.x_m - k0.x_m);
  m.phi_m = k0.phi_m + h * (k1.phi_m - k0.phi_m);
  m.pedal = k0.pedal;
  return m;
}

const MasterSample& ScriptedHand::step(double t, const Vector3d& /*f_rendered_M0*/) {
  last_ = sample(t);
  return last_;
}

ForceRegulatingHand::ForceRegulatingHand(ScriptedHand script,
                                         const ForceRegulatingHandParams& params)
    : script_(std::move(script)), params_(params) {
  const ForceRegulatingHandParams& p = params;
  const double n = p.push_dir_M0.norm();
  check(p.push_dir_M0.allFinite() && std::abs(n - 1.0) < 1e-6,
        "ForceRegulatingHandParams: push_dir_M0", "a unit vector, |n| = 1", n);
  check(std::isfinite(p.target_force) && p.target_force >= 0.0,
        "ForceRegulatingHandParams: target_force", ">= 0 N", p.target_force);
  check(std::isfinite(p.kp) && p.kp >= 0.0, "ForceRegulatingHandParams: kp", ">= 0 m/N", p.kp);
  check(std::isfinite(p.ki) && p.ki >= 0.0, "ForceRegulatingHandParams: ki", ">= 0 m/(N s)", p.ki);
  check(std::isfinite(p.max_offset) && p.max_offset >= 0.0, "ForceRegulatingHandParams: max_offset",
        ">= 0 m", p.max_offset);
  check(!std::isnan(p.start_time), "ForceRegulatingHandParams: start_time", "a time in s",
        p.start_time);
  if (!(p.stop_time >= p.start_time)) {
    fail("ForceRegulatingHandParams: stop_time",
         ">= start_time = " + paramNumber(p.start_time) + " s", p.stop_time);
  }
  check(std::isfinite(p.dt) && p.dt > 0.0, "ForceRegulatingHandParams: dt", "> 0 s", p.dt);
  check(std::isfinite(p.motor_lag) && p.motor_lag >= 0.0, "ForceRegulatingHandParams: motor_lag",
        ">= 0 s", p.motor_lag);
  sample_ = script_.sample(script_.keyframes().front().t);
}

const MasterSample& ForceRegulatingHand::step(double t, const Vector3d& f_rendered_M0) {
  const ForceRegulatingHandParams& p = params_;
  const Vector3d& n = p.push_dir_M0;
  push_force_ = f_rendered_M0.allFinite() ? -f_rendered_M0.dot(n) : 0.0;
  const double delta_prev = delta_;
  if (t >= p.start_time && t < p.stop_time) {
    const double e = p.target_force - push_force_;
    const double integral = integral_ + e * p.dt;
    const double raw = p.kp * e + p.ki * integral;
    demand_ = std::clamp(raw, 0.0, p.max_offset);
    // Anti-windup: stop integrating while the clamp holds and the error pushes further.
    const bool winding = (raw > p.max_offset && e > 0.0) || (raw < 0.0 && e < 0.0);
    if (!winding) integral_ = integral;
  }
  // The motor lag, discretised exactly for a demand held over the tick.
  delta_ = p.motor_lag > 0.0 ? delta_ + (1.0 - std::exp(-p.dt / p.motor_lag)) * (demand_ - delta_)
                             : demand_;
  const MasterSample& s = script_.step(t, f_rendered_M0);
  sample_ = s;
  sample_.x_m += delta_ * n;
  sample_.dx_m += (delta_ - delta_prev) / p.dt * n;
  return sample_;
}

}  // namespace remedi::sim
