#include "remedi/controller/force_limit.hpp"

#include "remedi/controller/param_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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

Vector3d ForceCap::boundLead(const Vector3d& x, const Vector3d& anchor, const Vector3d& n) {
  // Along n the lead is at most F_cap / K, as it always was. In contact the whole lead is
  // bounded too, the push first: what the push leaves of the budget,
  // sqrt((F_cap/K)^2 - lead_n^2), is all the lead along the skin may have. Bounding only the
  // part along n left the sideways part free: on curved skin it drove the probe along the
  // surface (down the flank) into places where it became normal load (issue 12). At the cap,
  // then, the spring pushes along n alone and the probe does not slide. In free space the
  // sideways part is left alone (stage 1 bounds its speed; docs/task-space.md).
  const double allowed = status_.allowed_lead;
  const Vector3d lead = x - anchor;
  double lead_n = lead.dot(n);
  Vector3d lead_t = lead - lead_n * n;
  bool limited = false;
  if (lead_n > allowed) {
    lead_n = allowed;
    limited = true;
  }
  if (status_.in_contact) {
    const double pushing = std::max(0.0, lead_n);
    const double budget = std::sqrt(std::max(0.0, allowed * allowed - pushing * pushing));
    const double t_norm = lead_t.norm();
    if (t_norm > budget) {
      lead_t *= budget / t_norm;
      limited = true;
    }
  }
  if (!limited) return x;
  status_.lead_limited = true;
  return anchor + lead_n * n + lead_t;
}

Vector3d ForceCap::limit(const Vector3d& x_d, const Vector3d& x_sd, const Vector3d& f_s,
                         const Vector3d& x_axis_P_S0, double stiffness) {
  return limit(x_d, x_sd, Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()), f_s,
               x_axis_P_S0, stiffness);
}

Vector3d ForceCap::limit(const Vector3d& x_d, const Vector3d& x_sd, const Vector3d& x_s,
                         const Vector3d& f_s, const Vector3d& x_axis_P_S0, double stiffness) {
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

  // Stage 1: the shaped reference moves no faster than approach_speed in any direction,
  // except straight back along -n (away from the skin), which is never held back. Limiting
  // only the advance along n is not enough on curved skin: a fast sideways motion becomes a
  // fast approach wherever the skin is tilted (the flank), and the impact overshoots.
  Vector3d x = x_d;
  const Vector3d delta = x_d - x_prev_;
  const double back = std::min(0.0, delta.dot(n));  // the part that retreats along -n [m]
  const Vector3d rest = delta - back * n;
  const double max_step = params_.approach_speed * params_.dt;  // inf when off
  const double rest_norm = rest.norm();
  if (rest_norm > max_step) {
    x = x_prev_ + back * n + (max_step / rest_norm) * rest;
    status_.rate_limited = true;
  }
  // Stage 2: the lead demands at most F_cap from the virtual spring (boundLead), measured
  // from x_sd and, when given, from the measured tip x_s as well.
  status_.allowed_lead = params_.force_cap / stiffness;
  status_.lead = (x - x_sd).dot(n);
  x = boundLead(x, x_sd, n);
  if (x_s.allFinite()) x = boundLead(x, x_s, n);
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
