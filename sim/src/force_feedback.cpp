#include "remedi/sim/force_feedback.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include "remedi/controller/param_check.hpp"

namespace remedi::sim {

namespace {

void check(bool ok, const char* what, const char* expected, double got) {
  requireParam(ok, "ForceFeedbackParams", what, expected, got);
}

}  // namespace

ForceFeedback::ForceFeedback(const ForceFeedbackParams& params) : params_(params) {
  check(std::isfinite(params.scale) && params.scale >= 0.0, "scale", ">= 0", params.scale);
  check(std::isfinite(params.max_force) && params.max_force > 0.0, "max_force", "> 0 N",
        params.max_force);
}

const Vector3d& ForceFeedback::update(const Vector3d& f_M0, bool coupled) {
  saturated_ = false;
  if (!f_M0.allFinite()) {
    ++rejected_;
    f_.setZero();
    return f_;
  }
  if (!coupled) {
    f_.setZero();
    return f_;
  }
  f_ = params_.scale * f_M0;
  const double n = f_.norm();
  if (n > params_.max_force) {  // the device saturates: keep the direction
    f_ *= params_.max_force / n;
    saturated_ = true;
    ++saturated_ticks_;
  }
  return f_;
}

}  // namespace remedi::sim
