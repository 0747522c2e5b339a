#include "remedi/controller/force_limit.hpp"

#include "remedi/controller/param_check.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace remedi {

namespace {

void check(bool ok, const char* what, const char* expected, double got) {
  requireParam(ok, "ForceCapParams", what, expected, got);
}

}  // namespace

ForceCap::ForceCap(const ForceCapParams& params) : params_(params) {
  check(std::isfinite(params.force_cap) && params.force_cap > 0.0, "force_cap", "> 0 N",
        params.force_cap);
  check(std::isfinite(params.contact_threshold) && params.contact_threshold > 0.0,
        "contact_threshold", "> 0 N", params.contact_threshold);
  check(params.approach_speed > 0.0, "approach_speed", "> 0 m/s (inf: off)", params.approach_speed);
  check(std::isfinite(params.dt) && params.dt > 0.0, "dt", "> 0 s", params.dt);
}

void ForceCap::reset(const Vector3d& x) {
  x_prev_ = x;
  started_ = x.allFinite();
}

Vector3d ForceCap::limit(const Vector3d& x_d, const Vector3d& x_sd, const Vector3d& f_s,
                         const Vector3d& x_axis_P_S0, double stiffness) {
  status_ = ForceCapStatus{};
  const bool finite = x_d.allFinite() && x_sd.allFinite() && f_s.allFinite() &&
                      x_axis_P_S0.allFinite() && std::isfinite(stiffness) && stiffness > 0.0;
  if (!finite) {
    status_.lead_limited = true;
    if (x_sd.allFinite()) reset(x_sd);
    return x_sd.allFinite() ? x_sd : x_d;  // no lead at all: the safest reference there is
  }
  if (!started_) reset(x_sd);
  const double f_norm = f_s.norm();
  status_.in_contact = f_norm > params_.contact_threshold;
  // In contact the probe pushes opposite to the force it feels; at equilibrium of eq (8)
  // that is also the direction of the lead. In free space, guard the face's direction.
  const double axis_norm = x_axis_P_S0.norm();
  Vector3d n = Vector3d::UnitX();
  if (status_.in_contact) {
    n = -f_s / f_norm;
  } else if (axis_norm > 0.0) {
    n = x_axis_P_S0 / axis_norm;
  }
  status_.push_dir_S0 = n;
  status_.push_force = std::max(0.0, -f_s.dot(n));

  // Stage 1: the reference advances along n no faster than approach_speed.
  Vector3d x = x_d;
  const double step = (x - x_prev_).dot(n);
  const double max_step = params_.approach_speed * params_.dt;  // inf when off
  if (step > max_step) {
    x -= (step - max_step) * n;
    status_.rate_limited = true;
  }
  // Stage 2: the lead over x_sd along n demands at most F_cap from the virtual spring.
  status_.allowed_lead = params_.force_cap / stiffness;
  status_.lead = (x - x_sd).dot(n);
  if (status_.lead > status_.allowed_lead) {
    x -= (status_.lead - status_.allowed_lead) * n;
    status_.lead_limited = true;
  }
  x_prev_ = x;
  return x;
}

ForceMonitor::ForceMonitor(const ForceMonitorParams& params) : params_(params) {
  requireParam(std::isfinite(params.limit) && params.limit > 0.0, "ForceMonitorParams", "limit",
               "> 0 N", params.limit);
}

bool ForceMonitor::check(const Vector3d& f_s) {
  if (!f_s.allFinite()) {
    ++over_;
    return true;
  }
  last_ = f_s.norm();
  max_ = std::max(max_, last_);
  const bool over = last_ > params_.limit;
  if (over) ++over_;
  return over;
}

void ForceMonitor::reset() {
  last_ = 0.0;
  max_ = 0.0;
  over_ = 0;
}

}  // namespace remedi
