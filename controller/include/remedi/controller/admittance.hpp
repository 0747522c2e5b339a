// Admittance control (paper section 3.3, eqs 8 and 9): a virtual mass-spring-damper at the
// probe tip, in S0, for position and orientation:
//   M   x''_sd + D   x'_sd = f_s  + K   (x_d - x_sd)        (8)
//   M_o w'_sd  + D_o w_sd  = mu_s + K_o e_o                 (9)
// with e_o = Log(R_d R_sd^T), the rotation vector (angle-axis, angle in [0, pi]) that turns
// R_sd into R_d, in S0; for small errors it equals 2 vec(q_d q_sd^-1). With f_s = mu_s = 0
// this is the second-order low-pass filter of eqs (4)-(5) with f_c = sqrt(K/M) / (2 pi).
//
// Discretisation: exact (zero-order hold). Over one tick the inputs x_d, R_d, f_s, mu_s are
// held, and the state (x_sd - x_d, x'_sd) moves by the 2x2 matrix exponential of eq (8),
// computed once at set-up. The rotation uses the same exact update in the coordinates
// phi = -e_o, which is exact for rotation about a fixed axis. docs/task-space.md has more.
#pragma once

#include "remedi/controller/tick.hpp"
#include "remedi/controller/types.hpp"

namespace remedi {

struct AdmittanceParams {
  double mass = 4.0;          ///< M [kg]
  double damping = 63.0;      ///< D [N s/m]
  double stiffness = 500.0;   ///< K [N/m]
  double inertia_o = 0.04;    ///< M_o [kg m^2]
  double damping_o = 1.3;     ///< D_o [N m s/rad]
  double stiffness_o = 10.0;  ///< K_o [N m/rad]
  double dt = kTickPeriod_s;  ///< tick period [s]
};

/// e_o = Log(R_d R_sd^T) [rad], the shortest rotation from R_sd to R_d as a vector in S0.
Vector3d orientationError(const Matrix3d& R_d, const Matrix3d& R_sd);
/// Exp of a rotation vector [rad] (Rodrigues), the inverse of orientationError's Log.
Matrix3d rotationFromVector(const Vector3d& phi);

/// Exact zero-order-hold discretisation of  m y'' + d y' + k y = u  over dt: the state
/// [y; y'] advances as Phi [y; y'] + Gamma u. Set-up only (throws on non-positive m, dt).
struct SecondOrderZoh {
  Eigen::Matrix2d Phi = Eigen::Matrix2d::Identity();
  Eigen::Vector2d Gamma = Eigen::Vector2d::Zero();
  static SecondOrderZoh make(double m, double d, double k, double dt);
};

class Admittance {
 public:
  /// Throws std::invalid_argument ("AdmittanceParams: mass: expected > 0 kg, got -1").
  explicit Admittance(const AdmittanceParams& params = {});

  /// Changes the parameters (a scenario event); the state is kept. Throws as above.
  void setParams(const AdmittanceParams& params);
  /// Starts at pose (x [m], R) in S0 with zero velocity.
  void reset(const Vector3d& x_sd, const Matrix3d& R_sd);
  /// Replaces the pose, keeping the velocity: closes the loop through FK(q_sd) as in
  /// Fig. 5 when the IK could not follow exactly (velocity scaling, damping, clamping).
  void setPose(const Vector3d& x_sd, const Matrix3d& R_sd);
  /// Off: f_s and mu_s are ignored and the block is the pure filter of eqs (4)-(5).
  void setEnabled(bool enabled) { enabled_ = enabled; }
  bool enabled() const { return enabled_; }

  /// One tick towards reference (x_d [m], R_d) under the measured h_s = [f_s [N]; mu_s
  /// [N m]] at P in S0. Allocation-free, never throws; non-finite inputs are treated as
  /// zero wrench / unchanged reference and counted in rejectedInputs().
  void step(const Vector3d& x_d, const Matrix3d& R_d, const Vector6d& h_s);

  /// X'_sd = [x'_sd [m/s]; w_sd [rad/s]] in S0: the mean twist over the last tick, which
  /// takes the previous pose exactly to the new one; what the IK integrates (eq 1).
  const Vector6d& twist_sd() const { return twist_sd_; }
  const Vector3d& x_sd() const { return x_sd_; }  ///< [m], S0
  const Matrix3d& R_sd() const { return R_sd_; }  ///< R_S0_sd
  const Vector3d& v_sd() const { return v_sd_; }  ///< state velocity at tick end [m/s]
  const Vector3d& w_sd() const { return w_sd_; }  ///< state angular velocity [rad/s]
  const AdmittanceParams& params() const { return params_; }
  unsigned rejectedInputs() const { return rejected_; }

 private:
  AdmittanceParams params_;
  SecondOrderZoh zoh_;    // translation, eq (8), input force per unit [N]
  SecondOrderZoh zoh_o_;  // rotation, eq (9), input moment per unit [N m]
  bool enabled_ = true;
  Vector3d x_sd_ = Vector3d::Zero();
  Matrix3d R_sd_ = Matrix3d::Identity();
  Vector3d v_sd_ = Vector3d::Zero();
  Vector3d w_sd_ = Vector3d::Zero();
  Vector6d twist_sd_ = Vector6d::Zero();
  Vector3d x_d_last_ = Vector3d::Zero();  // last finite reference, held on a bad input
  Matrix3d R_d_last_ = Matrix3d::Identity();
  unsigned rejected_ = 0;
};

}  // namespace remedi
