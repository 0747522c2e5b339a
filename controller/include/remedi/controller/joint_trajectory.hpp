// Joint-space trajectory generator for GoTo Init Pose and Parking (paper 3.4): a smooth
// (quintic, zero velocity and acceleration at both ends) motion from q0 to q1, all joints
// synchronised, its duration scaled so that the slowest joint stays within its velocity and
// acceleration limits. Evaluation is allocation-free.
#pragma once

#include "remedi/controller/types.hpp"

namespace remedi {

/// The rest-to-rest quintic blend s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 of the normalised
/// time tau in [0, 1] [-]: s goes from 0 to 1 with zero velocity and acceleration at both
/// ends. Every smooth move of the twin uses it (joint trajectories, scenario references and
/// joint moves, the scripted master's motions).
inline double quintic(double tau) {
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}
/// Its derivative ds/dtau = 30 tau^2 (1 - tau)^2 [-]; divide by the duration for d/dt [1/s].
inline double quinticRate(double tau) {
  return 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
}

class JointTrajectory {
 public:
  /// Plans q0 -> q1 starting at time t0 [s]. v_max [rad/s] and a_max [rad/s^2] per joint;
  /// min_duration [s] keeps tiny moves from being instantaneous.
  void plan(const Vector7d& q0, const Vector7d& q1, double t0, const Vector7d& v_max,
            const Vector7d& a_max, double min_duration = 0.1);
  /// Position [rad] and velocity [rad/s] at time t (clamped to the ends).
  void sample(double t, Vector7d& q, Vector7d& dq) const;
  bool done(double t) const { return t >= t0_ + duration_; }
  double duration() const { return duration_; }  ///< [s]
  const Vector7d& goal() const { return q1_; }

  /// The quintic's peak velocity and acceleration per unit of distance and duration:
  /// v_peak = 15/8 d/T, a_peak = 10/sqrt(3) d/T^2.
  static constexpr double kPeakVelocity = 15.0 / 8.0;
  static constexpr double kPeakAcceleration = 5.773502691896258;

 private:
  Vector7d q0_ = Vector7d::Zero(), q1_ = Vector7d::Zero();
  double t0_ = 0.0, duration_ = 0.0;
};

}  // namespace remedi
