#include "remedi/controller/joint_trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace remedi {

void JointTrajectory::plan(const Vector7d& q0, const Vector7d& q1, double t0, const Vector7d& v_max,
                           const Vector7d& a_max, double min_duration) {
  q0_ = q0;
  q1_ = q1;
  t0_ = t0;
  duration_ = min_duration;
  for (int i = 0; i < kNumJoints; ++i) {
    const double d = std::abs(q1[i] - q0[i]);
    // The slowest joint sets the time for all: T such that its peaks meet the limits.
    duration_ = std::max(
        {duration_, kPeakVelocity * d / v_max[i], std::sqrt(kPeakAcceleration * d / a_max[i])});
  }
}

void JointTrajectory::sample(double t, Vector7d& q, Vector7d& dq) const {
  const double s = std::clamp((t - t0_) / duration_, 0.0, 1.0);
  // s(t) = 10 s^3 - 15 s^4 + 6 s^5: zero velocity and acceleration at both ends.
  const double s3 = s * s * s;
  const double pos = s3 * (10.0 - 15.0 * s + 6.0 * s * s);
  const double vel = 30.0 * s * s * (1.0 - s) * (1.0 - s) / duration_;
  q = q0_ + (q1_ - q0_) * pos;
  dq = (q1_ - q0_) * vel;
}

}  // namespace remedi
