// The arm's robot model as the controller reads it (models/remedi_arm.urdf), loaded once per
// test program, and the checks the IK and kinematics tests share.
#pragma once

#include <Eigen/SVD>

#include "remedi/controller/robot_model.hpp"
#include "support/mujoco_fixture.hpp"

namespace remedi::test {

inline const RobotModel& armModel() {
  static const RobotModel model = RobotModel::fromUrdfFile(projectPath("models/remedi_arm.urdf"));
  return model;
}

/// The smallest singular value of the 6x7 Jacobian: its distance from a singularity.
inline double minSingularValue(const Matrix67d& J) {
  return Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues().minCoeff();
}

/// True when every joint of q is at least `margin` [rad] inside the arm's limits.
inline bool awayFromLimits(const Vector7d& q, double margin) {
  for (int i = 0; i < kNumJoints; ++i) {
    if (q[i] < armModel().limits()[i].lower + margin ||
        q[i] > armModel().limits()[i].upper - margin) {
      return false;
    }
  }
  return true;
}

}  // namespace remedi::test
