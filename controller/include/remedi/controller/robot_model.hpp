// The controller's immutable model of the arm, loaded once from the URDF
// (models/remedi_arm.urdf). Everything the real-time PC knows about the arm's geometry
// and masses comes from here; the MuJoCo plant has its own copy in the MJCF, and tests
// check that the two agree.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "remedi/controller/types.hpp"

namespace remedi {

/// Thrown by the loaders; the message reads "source: what: expected X, got Y".
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Limits of one joint, as in the URDF <limit> element.
struct JointLimits {
  double lower = 0.0;     ///< [rad]
  double upper = 0.0;     ///< [rad]
  double velocity = 0.0;  ///< [rad/s]
  double effort = 0.0;    ///< [N m]
};

/// Mass properties of one body, expressed in that body's frame.
struct BodyInertia {
  double mass = 0.0;                               ///< [kg]
  Vector3d com = Vector3d::Zero();                 ///< centre of mass [m]
  Matrix3d inertia_com = Matrix3d::Zero();         ///< inertia about the centre of mass [kg m^2]
};

/// The 7-DoF serial arm: base (frame S0) -> joint 1 ... joint 7 -> flange -> F/T -> tip P.
///
/// Joint i rotates link i about the z axis of its joint frame, whose fixed pose in the
/// parent link is X_parent_joint[i]. Fixed links behind a moving link (flange, F/T sensor,
/// probe) are merged into it, so `links[6]` carries link 7 with the sensor and the probe.
class RobotModel {
 public:
  /// Loads the URDF at `path`. Throws ModelError on a missing file, malformed XML or a
  /// chain that is not 7 revolute joints from `base_link` to `tip_link`.
  static RobotModel fromUrdfFile(const std::string& path, const std::string& base_link = "base_link",
                                 const std::string& tip_link = "tip");
  /// Same, from a string; `source` names it in error messages.
  static RobotModel fromUrdfString(const std::string& urdf_xml, const std::string& source,
                                   const std::string& base_link = "base_link",
                                   const std::string& tip_link = "tip");

  const std::array<std::string, kNumJoints>& jointNames() const { return joint_names_; }
  const std::array<JointLimits, kNumJoints>& limits() const { return limits_; }
  /// Pose of joint i's frame in its parent link's frame (the URDF joint origin).
  const std::array<Isometry3d, kNumJoints>& jointOrigins() const { return X_parent_joint_; }
  /// Joint i's unit axis in its own joint frame.
  const std::array<Vector3d, kNumJoints>& jointAxes() const { return axis_joint_; }
  /// Mass properties of link i+1 (moving link of joint i+1), fixed children merged.
  const std::array<BodyInertia, kNumJoints>& links() const { return links_; }
  /// Fixed frames relative to link 7: flange (DH frame 7), F/T sensor frame, probe tip P.
  const Isometry3d& X_L7_flange() const { return X_L7_flange_; }
  const Isometry3d& X_L7_ft() const { return X_L7_ft_; }
  const Isometry3d& X_L7_tip() const { return X_L7_tip_; }
  /// Mass properties of everything mounted below the F/T frame (probe and mount), in the F/T
  /// frame: what the F/T sensor weighs.
  const BodyInertia& toolBelowFt() const { return tool_below_ft_; }
  /// Gravity acceleration in S0 [m/s^2]; (0, 0, -9.81) with S0's z up.
  const Vector3d& gravity_S0() const { return gravity_S0_; }
  double totalMass() const;

  /// Checks q against the position limits; returns the first joint outside, or -1.
  int firstJointOutsideLimits(const Vector7d& q) const;

  /// A number unique to this model among the process's loaded models (its copies share it:
  /// they hold the same values). Results computed from the model can be kept by it.
  std::uint64_t instance() const { return instance_; }

 private:
  RobotModel() = default;
  static std::uint64_t nextInstance();
  std::uint64_t instance_ = nextInstance();

  std::array<std::string, kNumJoints> joint_names_;
  std::array<JointLimits, kNumJoints> limits_;
  std::array<Isometry3d, kNumJoints> X_parent_joint_;
  std::array<Vector3d, kNumJoints> axis_joint_;
  std::array<BodyInertia, kNumJoints> links_;
  Isometry3d X_L7_flange_ = Isometry3d::Identity();
  Isometry3d X_L7_ft_ = Isometry3d::Identity();
  Isometry3d X_L7_tip_ = Isometry3d::Identity();
  BodyInertia tool_below_ft_;
  Vector3d gravity_S0_{0.0, 0.0, -9.81};
};

/// Mass properties of two bodies combined, both given in the same frame.
BodyInertia combine(const BodyInertia& a, const BodyInertia& b);
/// Mass properties of a body expressed in frame A, given X_AB and the body in frame B.
BodyInertia transformed(const Isometry3d& X_AB, const BodyInertia& in_B);

}  // namespace remedi
