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
  // quintic(s), evaluated as s^3 (10 - 15 s + 6 s^2) as this generator always has: the
  // Horner order of quintic() differs from it in the last bit, and keeping this order keeps
  // the logs of every run through GoTo Init Pose or Parking byte-identical (the unit test
  // holds the two orders within 4e-15).
  const double s3 = s * s * s;
  const double pos = s3 * (10.0 - 15.0 * s + 6.0 * s * s);
  const double vel = quinticRate(s) / duration_;
  q = q0_ + (q1_ - q0_) * pos;
  dq = (q1_ - q0_) * vel;
}

}  // namespace remedi
