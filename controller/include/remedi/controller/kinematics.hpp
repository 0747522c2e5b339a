// Forward kinematics, the geometric Jacobian at the probe tip and the gravity torques of
// the arm. Model and data apart (Pinocchio's Model/Data): the RobotModel is immutable,
// KinematicsData is the caller's workspace, and none of these functions allocates.
#pragma once

#include <array>

#include "remedi/controller/robot_model.hpp"

namespace remedi {

/// Results of forwardKinematics() for one configuration q. All poses in S0.
struct KinematicsData {
  std::array<Isometry3d, kNumJoints> X_S0_L;        ///< link i+1 frame (after joint i+1 rotates)
  std::array<Vector3d, kNumJoints> axis_S0;         ///< joint i+1 axis, unit [-]
  std::array<Vector3d, kNumJoints> p_S0_J;          ///< a point on joint i+1 axis [m]
  Isometry3d X_S0_flange = Isometry3d::Identity();  ///< DH frame 7
  Isometry3d X_S0_ft = Isometry3d::Identity();      ///< F/T sensor measuring frame
  Isometry3d X_S0_P = Isometry3d::Identity();       ///< probe tip P (x out of the face)
};

/// Fills `data` for joint angles q [rad].
void forwardKinematics(const RobotModel& model, const Vector7d& q, KinematicsData& data);

/// The same results, bit for bit, for a caller that keeps them itself and whose angles no
/// other caller asks for (the IK at its command): forwardKinematics() keeps its last two
/// results per thread for the next calls, this one leaves them as they are (it still
/// answers from them), which saves copying `data` into them.
void forwardKinematicsUnkept(const RobotModel& model, const Vector7d& q, KinematicsData& data);

/// Geometric Jacobian of a point p_S0 rigidly attached to link 7, in S0: rows 0-2 map
/// q' [rad/s] to the point's linear velocity [m/s], rows 3-5 to link 7's angular velocity
/// [rad/s]. Needs forwardKinematics() first.
Matrix67d pointJacobian(const KinematicsData& data, const Vector3d& p_S0);

/// pointJacobian() at the probe tip P.
inline Matrix67d tipJacobian(const KinematicsData& data) {
  return pointJacobian(data, data.X_S0_P.translation());
}

/// Joint torques [N m] that hold the arm still against gravity at the configuration of
/// `data` (MuJoCo's qfrc_bias at zero velocity). Needs forwardKinematics() first.
Vector7d gravityTorque(const RobotModel& model, const KinematicsData& data);

}  // namespace remedi
