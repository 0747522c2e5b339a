// A plain damped-least-squares position+orientation solver for tests: places the tip at a
// target pose so tests can set up contacts at known positions. Deliberately independent of
// the controller's IK (which is under test elsewhere).
#pragma once

#include <Eigen/Dense>

#include "remedi/controller/kinematics.hpp"

namespace remedi::test {

/// The probe pointing straight down (x_P = -z of S0), its transducer array along +x of S0.
inline Matrix3d probeDown() {
  Matrix3d R;
  R.col(0) = -Vector3d::UnitZ();
  R.col(1) = Vector3d::UnitX();
  R.col(2) = R.col(0).cross(R.col(1));
  return R;
}

/// Returns q with X_S0_P(q) = (p_target, R_target) starting from q0; `converged` tells.
inline Vector7d solveTipPose(const RobotModel& model, const Vector7d& q0, const Vector3d& p_target,
                             const Matrix3d& R_target, bool* converged = nullptr) {
  Vector7d q = q0;
  KinematicsData data;
  for (int it = 0; it < 500; ++it) {
    forwardKinematics(model, q, data);
    Vector6d e;
    e.head<3>() = p_target - data.X_S0_P.translation();
    const Eigen::AngleAxisd aa(R_target * data.X_S0_P.linear().transpose());
    e.tail<3>() = aa.angle() * aa.axis();
    if (e.norm() < 1e-12) break;
    const Matrix67d J = tipJacobian(data);
    const Matrix6d A = J * J.transpose() + 1e-6 * Matrix6d::Identity();
    Vector7d step = J.transpose() * A.ldlt().solve(e);
    if (step.norm() > 0.1) step *= 0.1 / step.norm();
    q += step;
  }
  forwardKinematics(model, q, data);
  if (converged) {
    *converged = (data.X_S0_P.translation() - p_target).norm() < 1e-9 &&
                 (data.X_S0_P.linear() - R_target).norm() < 1e-9;
  }
  return q;
}

}  // namespace remedi::test
