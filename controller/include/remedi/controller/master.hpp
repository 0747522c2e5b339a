// The master side of the teleoperation (paper sections 2 and 2.1): the haptic interface's
// signals x_m, x'_m, phi_m and the clutch pedal, in the master base frame M0; the Euler
// angles of eq (11), R_m = R_z(phi_z) R_y(phi_y) R_x(phi_x); the fixed rotation M0 -> S0
// (identity by default: the paper aligns the frames through the visual feedback, section
// 4); and the doctor's hand, scripted by keyframes or regulating its push from the force
// f_s* that the device renders on it. docs/teleoperation.md has the equations.
#pragma once

#include <vector>

#include "remedi/controller/tick.hpp"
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

/// A keyframe of the doctor's hand: where the dummy probe is at time t, and the pedal state
/// from t until the next keyframe.
struct HandKeyframe {
  double t = 0.0;                     ///< [s]
  Vector3d x_m = Vector3d::Zero();    ///< [m] in M0
  Vector3d phi_m = Vector3d::Zero();  ///< (phi_x, phi_y, phi_z) [rad], not wrapped
  bool pedal = false;
};

enum class HandInterpolation {
  kQuintic,  ///< rest to rest between keyframes: h(s) = 10 s^3 - 15 s^4 + 6 s^5 (C2)
  kLinear,   ///< constant velocity between keyframes
};

/// A scripted hand: x_m and phi_m interpolated between keyframes, componentwise in the
/// Euler angles (not quaternions), so a 0 -> pi turn about X is one keyframe step; before
/// the first keyframe and after the last the hand rests there. The pedal steps at keyframe
/// times. The hand is stiff: the rendered force does not move it.
class ScriptedHand {
 public:
  /// Throws std::invalid_argument on no keyframes, non-finite values or times that do not
  /// strictly increase ("ScriptedHand: keyframes[2].t: expected > 1.5 s, got 1").
  explicit ScriptedHand(std::vector<HandKeyframe> keyframes,
                        HandInterpolation interpolation = HandInterpolation::kQuintic);

  /// The hand at time t [s], velocity from the interpolant's derivative. Allocation-free.
  MasterSample sample(double t) const;
  /// Same as sample(t); the rendered force f_s* [N] is ignored (uniform with the other hand).
  const MasterSample& step(double t, const Vector3d& f_rendered_M0);

  const std::vector<HandKeyframe>& keyframes() const { return keyframes_; }
  double duration() const { return keyframes_.back().t - keyframes_.front().t; }

 private:
  std::vector<HandKeyframe> keyframes_;
  HandInterpolation interpolation_;
  MasterSample last_;
};

/// A hand that pushes along a direction until it feels a target force: the offset
/// delta [m] along push_dir is added to the script's position by a PI controller on the
/// push force F = -f_s* . push_dir that the device renders (the contact pushing back).
struct ForceRegulatingHandParams {
  Vector3d push_dir_M0 = -Vector3d::UnitZ();  ///< unit direction of the push in M0 [-]
  double target_force = 5.0;                  ///< [N]
  double kp = 2e-4;                           ///< proportional gain [m/N]
  double ki = 4e-3;                           ///< integral gain [m/(N s)]
  double max_offset = 0.05;                   ///< delta is clamped to [0, max_offset] [m]
  double start_time = 0.0;                    ///< regulation active from [s]
  double stop_time = 1e9;                     ///< until [s]; outside, delta is held
  /// The hand's motor lag: delta follows the PI's demand through a first-order lag with this
  /// time constant [s]; 0 = none (delta is the PI's output). A hand cannot move a step in a
  /// millisecond: without a lag, the P term meets a wave channel's damper b at 1 kHz with a
  /// loop gain b k_p / dt (4 with the defaults) and rings at the Nyquist frequency.
  double motor_lag = 0.0;
  double dt = kTickPeriod_s;  ///< tick period [s]
};

class ForceRegulatingHand {
 public:
  /// Throws std::invalid_argument on bad parameters (non-unit direction, negative gains...).
  ForceRegulatingHand(ScriptedHand script, const ForceRegulatingHandParams& params = {});

  /// One tick at time t [s] with the force the device rendered last tick, f_s* [N] in M0.
  /// Allocation-free, never throws; a non-finite force is taken as zero.
  const MasterSample& step(double t, const Vector3d& f_rendered_M0);

  double offset() const { return delta_; }          ///< delta [m]
  double pushForce() const { return push_force_; }  ///< last felt F [N]
  const ScriptedHand& script() const { return script_; }
  const ForceRegulatingHandParams& params() const { return params_; }

 private:
  ScriptedHand script_;
  ForceRegulatingHandParams params_;
  MasterSample sample_;
  double delta_ = 0.0;     // [m]
  double demand_ = 0.0;    // the PI's delta before the motor lag [m]
  double integral_ = 0.0;  // integral of the force error [N s]
  double push_force_ = 0.0;
};

}  // namespace remedi
