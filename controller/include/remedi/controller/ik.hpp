// Inverse kinematics (paper section 3.2, eq 1, and the integrator and FK of Fig. 5):
//   q'_sd = J# X'_sd + (I - J# J) q'_sd0,   q_sd += q'_sd dt,   (x_sd, R_sd) = FK(q_sd)
// J is the 6x7 tip Jacobian in S0. J# = J^T (J J^T + lambda^2 I)^-1: the Moore-Penrose
// pseudoinverse (lambda = 0) while the smallest singular value sigma_min of J is above
// sigma_threshold, solved by Cholesky of J J^T (a Cholesky of J J^T - threshold^2 I tells that
// case); below it damped least squares with lambda^2 = (1 - (sigma_min/threshold)^2)
// lambda_max^2 from the eigenvalues of the 6x6 J J^T (Nakamura & Hanafusa 1986; Maciejewski &
// Klein 1988). Fixed size, no allocation. q'_sd0 = -k_l grad H(q) +
// k_p (q_posture - q), H the joint-limit cost of Zghal et al. (1990), scaled so that no
// joint exceeds nullspace_fraction of its velocity limit. Joint velocity limits are met by
// scaling the whole q'_sd; the joint position limits clamp q_sd only as a last safety stage.
#pragma once

#include <cstdint>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "remedi/controller/kinematics.hpp"
#include "remedi/controller/llt6.hpp"
#include "remedi/controller/tick.hpp"

namespace remedi {

struct IkParams {
  double dt = kTickPeriod_s;        ///< tick period [s]
  double sigma_threshold = 0.05;    ///< sigma_min below which damping starts [m/rad, mixed]
  double lambda_max = 0.05;         ///< damping lambda at sigma_min = 0 [same unit]
  double velocity_fraction = 1.0;   ///< of the URDF joint velocity limits used, (0, 1] [-]
  double nullspace_fraction = 0.5;  ///< cap of |q'_sd0,i| / velocity limit_i, [0, 1] [-]
  double limit_gain = 0.2;          ///< k_l on grad H, H dimensionless [rad^2/s]
  double posture_gain = 1.0;        ///< k_p towards q_posture [1/s]
  double clik_gain = 20.0;          ///< pose error feedback when a target is given [1/s]
  /// Posture the null space pulls to [rad]: set it to q_init (ArmParams). The zero default is
  /// the stretched arm, q4 = 0, a singular posture.
  Vector7d q_posture = Vector7d::Zero();
};

/// What the last step() did.
struct IkStatus {
  /// Smallest singular value of J [m/rad, mixed]: exact at or below sigma_threshold (the step
  /// decomposed J J^T); above it an upper bound that converges to it (one inverse-iteration
  /// step a tick from the last direction).
  double sigma_min = 0.0;
  double lambda = 0.0;              ///< damping used [same unit]; 0 = exact pseudoinverse
  double scale = 1.0;               ///< uniform velocity scale applied, (0, 1] [-]
  double max_velocity_ratio = 0.0;  ///< max_i |q'_sd,i| / limit_i after scaling [-]
  std::uint8_t clamped_joints = 0;  ///< bit i: joint i clamped at a position limit
  bool input_rejected = false;      ///< non-finite twist or target, treated as zero motion
  /// Residual of the step with a target: |x_target - x_sd| [m] and the angle of
  /// Log(R_target R_sd^T) [rad], with (x_sd, R_sd) = FK(q_sd) after the step. What the IK
  /// could not reach (joint limits, velocity scaling, singular damping); 0 without a (finite)
  /// target.
  double residual_position = 0.0;
  double residual_orientation = 0.0;
};

/// J J^T, bit for bit Eigen's J * J.transpose(), with about two thirds of its operations
/// (the product is symmetric to the bit).
Matrix6d timesTranspose(const Matrix67d& J);

/// Damped pseudoinverse of J as above, into J_pinv; returns sigma_min, sets lambda.
/// Allocation-free; `solver` is the caller's workspace.
double dampedPseudoInverse(const Matrix67d& J, double sigma_threshold, double lambda_max,
                           Eigen::SelfAdjointEigenSolver<Matrix6d>& solver, Matrix76d& J_pinv,
                           double& lambda);

/// Gradient of H(q) = sum_i (u_i - l_i)^2 / (4 (u_i - q_i)(q_i - l_i)) [1/rad], which is 1
/// per joint at mid-range and grows without bound at a limit. q is kept a hair inside.
Vector7d jointLimitGradient(const RobotModel& model, const Vector7d& q);

class InverseKinematics {
 public:
  /// Throws std::invalid_argument on bad parameters ("IkParams: dt: expected > 0 s, got 0").
  InverseKinematics(const RobotModel& model, const IkParams& params);

  /// Starts at q_sd [rad] (clamped into the limits) and computes FK there.
  void reset(const Vector7d& q_sd);
  /// One tick with the desired twist X'_sd = [x'_sd [m/s]; w_sd [rad/s]] in S0.
  const IkStatus& step(const Vector6d& twist_sd);
  /// Same, plus closed-loop IK. The target is the pose the tip should reach at the END of
  /// this tick (the admittance's new x_sd, R_sd after its step); clik_gain times the error
  /// between it and where FK(q_sd) moved by the twist alone would end is added to the
  /// twist, so integration drift does not build up and a tip on track gets no correction.
  const IkStatus& step(const Vector6d& twist_sd, const Vector3d& x_target,
                       const Matrix3d& R_target);
  /// Replaces the null-space posture (e.g. after a new q_init).
  void setPosture(const Vector7d& q_posture) { params_.q_posture = q_posture; }

  const Vector7d& q_sd() const { return q_sd_; }    ///< [rad]
  const Vector7d& dq_sd() const { return dq_sd_; }  ///< last q'_sd after scaling [rad/s]
  /// FK(q_sd): X_S0_P is (x_sd, R_sd) of Fig. 5; X_S0_L[3] the elbow.
  const KinematicsData& data() const { return data_; }
  const Matrix67d& jacobian() const { return J_; }  ///< J at q_sd, before the last step
  const IkStatus& status() const { return status_; }
  const IkParams& params() const { return params_; }

 private:
  const IkStatus& stepImpl(const Vector6d& twist_sd);

  const RobotModel& model_;
  IkParams params_;
  Vector7d velocity_limit_ = Vector7d::Zero();  // [rad/s]
  Vector7d q_sd_ = Vector7d::Zero();
  Vector7d dq_sd_ = Vector7d::Zero();
  KinematicsData data_;
  Matrix67d J_ = Matrix67d::Zero();
  Matrix76d J_pinv_ = Matrix76d::Zero();
  Eigen::SelfAdjointEigenSolver<Matrix6d> solver_;
  Llt6 shifted_, cholesky_;             // of J J^T - threshold^2 I and of J J^T
  Vector6d v_min_ = Vector6d::Unit(0);  // last estimate of J J^T's lowest eigenvector
  IkStatus status_;
};

}  // namespace remedi
