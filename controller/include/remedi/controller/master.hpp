// The master's signals as the PC uses them (paper sections 2 and 2.1): the haptic
// interface's x_m, x'_m, phi_m and the clutch pedal, in the master base frame M0; the Euler
// angles of eq (11), R_m = R_z(phi_z) R_y(phi_y) R_x(phi_x); the fixed rotation M0 -> S0
// (identity by default: the paper aligns the frames through the visual feedback, section
// 4). The doctor's hands that produce them in a simulated run are in sim/doctor_hand.hpp.
// docs/teleoperation.md has the equations.
#pragma once

#include "remedi/controller/types.hpp"

namespace remedi {

/// Euler angles are stored as phi = (phi_x, phi_y, phi_z) [rad]: phi.x() is the angle
/// about X (the dummy probe's axis), applied first, as in eq (11).
/// R = R_z(phi.z()) R_y(phi.y()) R_x(phi.x()).
Matrix3d rotationFromEuler(const Vector3d& phi);

/// Inverse of rotationFromEuler: phi_y in [-pi/2, pi/2], phi_x, phi_z in (-pi, pi].
/// At the singularity (|cos phi_y| < 1e-9, the X axis along -+z) only phi_z -+ phi_x is
/// defined; phi_z is then set to `phi_z_singular` [rad] and phi_x solves for R exactly.
Vector3d eulerFromRotation(const Matrix3d& R, double phi_z_singular = 0.0);

/// a wrapped to (-pi, pi] [rad].
double wrapAngle(double a);

/// The rotation angle of R [rad], in [0, pi].
double rotationAngle(const Matrix3d& R);

/// One sample of the haptic interface, in M0 (what the master sends, paper section 2).
struct MasterSample {
  Vector3d x_m = Vector3d::Zero();    ///< dummy probe tip position [m]
  Vector3d dx_m = Vector3d::Zero();   ///< its velocity x'_m [m/s]
  Vector3d phi_m = Vector3d::Zero();  ///< Euler angles (phi_x, phi_y, phi_z) of eq (11) [rad]
  bool pedal = false;                 ///< clutch pedal pressed
};

/// The fixed rotation R_S0_M0 between the master base M0 and the slave base S0. Every
/// master quantity is taken to S0 before the setpoint equations (paper section 4):
/// x^so = R_S0_M0 x, R_m^so = R_S0_M0 R_m^mo.
class MasterFrame {
 public:
  /// Throws std::invalid_argument unless R_S0_M0 is a rotation (orthonormal to 1e-9, det 1).
  explicit MasterFrame(const Matrix3d& R_S0_M0 = Matrix3d::Identity());

  Vector3d toS0(const Vector3d& v_M0) const { return R_S0_M0_ * v_M0; }
  Vector3d toM0(const Vector3d& v_S0) const { return R_S0_M0_.transpose() * v_S0; }
  /// R_m^so = R_S0_M0 R(phi_m).
  Matrix3d rotationToS0(const Vector3d& phi_m) const;
  /// Euler angles of R_m^so [rad]. Exact and unwrapped when R_S0_M0 is a rotation about z
  /// (phi_z shifted by the yaw; identity: phi_m itself); otherwise extracted, wrapped.
  Vector3d eulerToS0(const Vector3d& phi_m) const;

  const Matrix3d& R_S0_M0() const { return R_S0_M0_; }
  bool aboutZ() const { return about_z_; }

 private:
  Matrix3d R_S0_M0_;
  bool about_z_ = true;
  double yaw_ = 0.0;  // [rad] when about_z_
};

}  // namespace remedi
