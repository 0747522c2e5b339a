#include "remedi/controller/ik.hpp"

#include "remedi/controller/param_check.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "remedi/controller/admittance.hpp"

namespace remedi {

namespace {

void check(bool ok, const char* what, const char* expected, double got) {
  requireParam(ok, "IkParams", what, expected, got);
}

}  // namespace

Matrix6d timesTranspose(const Matrix67d& J) {
  // Eigen's J * J.transpose() sums each coefficient in order from its first product, and
  // a b = b a: the product is symmetric to the bit. So only the packets of rows (0, 1),
  // (2, 3), (4, 5) that reach the lower triangle are computed, each as Eigen computes it,
  // then mirrored: 12 packets of Eigen's 18.
#if defined(__SSE2__)
  Matrix6d G;
  const double* a = J.data();  // column-major: J(i, k) = a[i + 6 k]
  for (int j = 0; j < 6; ++j) {
    for (int i = (j / 2) * 2; i < 6; i += 2) {
      __m128d s = _mm_mul_pd(_mm_loadu_pd(a + i), _mm_set1_pd(a[j]));
      for (int k = 1; k < kNumJoints; ++k) {
        s = _mm_add_pd(_mm_mul_pd(_mm_loadu_pd(a + i + 6 * k), _mm_set1_pd(a[j + 6 * k])), s);
      }
      _mm_storeu_pd(G.data() + i + 6 * j, s);
    }
  }
  for (int j = 1; j < 6; ++j) {
    for (int i = 0; i < j; ++i) G(i, j) = G(j, i);
  }
  return G;
#else
  return J * J.transpose();
#endif
}

double dampedPseudoInverse(const Matrix67d& J, double sigma_threshold, double lambda_max,
                           Eigen::SelfAdjointEigenSolver<Matrix6d>& solver, Matrix76d& J_pinv,
                           double& lambda) {
  // J J^T = U S^2 U^T, so J^T (J J^T + lambda^2 I)^-1 = J^T U diag(1 / (s_i^2 + lambda^2)) U^T.
  const Matrix6d JJt = timesTranspose(J);
  solver.compute(JJt, Eigen::ComputeEigenvectors);
  const Vector6d s2 = solver.eigenvalues().cwiseMax(0.0);  // ascending
  const double sigma_min = std::sqrt(s2[0]);
  lambda = 0.0;
  if (sigma_min < sigma_threshold) {
    const double r = sigma_min / sigma_threshold;
    lambda = lambda_max * std::sqrt(1.0 - r * r);
  }
  Vector6d inv;
  for (int i = 0; i < 6; ++i) {
    const double den = s2[i] + lambda * lambda;
    inv[i] = den > 0.0 ? 1.0 / den : 0.0;  // lambda_max = 0 at an exact singularity: truncate
  }
  const Matrix6d& U = solver.eigenvectors();
  J_pinv.noalias() = J.transpose() * (U * inv.asDiagonal() * U.transpose());
  return sigma_min;
}

Vector7d jointLimitGradient(const RobotModel& model, const Vector7d& q) {
  Vector7d grad;
  for (int i = 0; i < kNumJoints; ++i) {
    const double l = model.limits()[i].lower;
    const double u = model.limits()[i].upper;
    const double range = u - l;
    const double margin = 1e-6 * range;  // the cost is infinite on the limit itself
    const double qi = std::clamp(q[i], l + margin, u - margin);
    const double a = u - qi;
    const double b = qi - l;
    grad[i] = range * range * (2.0 * qi - u - l) / (4.0 * a * a * b * b);
  }
  return grad;
}

InverseKinematics::InverseKinematics(const RobotModel& model, const IkParams& params)
    : model_(model), params_(params) {
  check(params.dt > 0.0, "dt", "> 0 s", params.dt);
  check(params.sigma_threshold >= 0.0, "sigma_threshold", ">= 0", params.sigma_threshold);
  check(params.lambda_max >= 0.0, "lambda_max", ">= 0", params.lambda_max);
  check(params.velocity_fraction > 0.0 && params.velocity_fraction <= 1.0, "velocity_fraction",
        "in (0, 1]", params.velocity_fraction);
  check(params.nullspace_fraction >= 0.0 && params.nullspace_fraction <= 1.0, "nullspace_fraction",
        "in [0, 1]", params.nullspace_fraction);
  check(params.limit_gain >= 0.0, "limit_gain", ">= 0 rad^2/s", params.limit_gain);
  check(params.posture_gain >= 0.0, "posture_gain", ">= 0 1/s", params.posture_gain);
  check(params.clik_gain >= 0.0 && params.clik_gain * params.dt < 1.0, "clik_gain",
        "in [0, 1/dt) 1/s", params.clik_gain);
  if (!params.q_posture.allFinite()) {
    throw std::invalid_argument("IkParams: q_posture: expected finite values, got NaN/inf");
  }
  for (int i = 0; i < kNumJoints; ++i) {
    const double v = model.limits()[i].velocity;
    check(v > 0.0, "joint velocity limit (URDF)", "> 0 rad/s", v);
    velocity_limit_[i] = params.velocity_fraction * v;
  }
  reset(Vector7d::Zero());
}

void InverseKinematics::reset(const Vector7d& q_sd) {
  for (int i = 0; i < kNumJoints; ++i) {
    q_sd_[i] = std::clamp(q_sd[i], model_.limits()[i].lower, model_.limits()[i].upper);
  }
  dq_sd_.setZero();
  status_ = IkStatus{};
  forwardKinematics(model_, q_sd_, data_);
  J_ = tipJacobian(data_);
}

const IkStatus& InverseKinematics::step(const Vector6d& twist_sd) {
  status_ = IkStatus{};
  return stepImpl(twist_sd);
}

const IkStatus& InverseKinematics::step(const Vector6d& twist_sd, const Vector3d& x_target,
                                        const Matrix3d& R_target) {
  status_ = IkStatus{};
  Vector6d twist = twist_sd;
  if (x_target.allFinite() && R_target.allFinite() && twist_sd.allFinite()) {
    // Error against where the feedforward alone would end this tick: zero while FK(q_sd)
    // is on track, so the feedback corrects drift without adding to the commanded motion.
    const double dt = params_.dt;
    const Isometry3d& X = data_.X_S0_P;
    const Vector3d p_pred = X.translation() + twist_sd.head<3>() * dt;
    const Matrix3d R_pred = rotationFromVector(twist_sd.tail<3>() * dt) * X.linear();
    twist.head<3>() += params_.clik_gain * (x_target - p_pred);
    twist.tail<3>() += params_.clik_gain * orientationError(R_target, R_pred);
  } else {
    status_.input_rejected = true;
  }
  stepImpl(twist);
  if (x_target.allFinite() && R_target.allFinite()) {
    const Isometry3d& X = data_.X_S0_P;
    status_.residual_position = (x_target - X.translation()).norm();
    status_.residual_orientation = orientationError(R_target, X.linear()).norm();
  }
  return status_;
}

const IkStatus& InverseKinematics::stepImpl(const Vector6d& twist_in) {
  Vector6d twist = twist_in;
  if (!twist.allFinite()) {
    twist.setZero();
    status_.input_rejected = true;
  }
  // data_ holds FK(q_sd) from the previous tick (or reset): one FK per tick.
  J_ = tipJacobian(data_);
  // Away from singularities (sigma_min above the threshold, so no damping): J# = J^T (J J^T)^-1
  // by Cholesky. J J^T - threshold^2 I is positive definite exactly when every singular value
  // is above the threshold, which its own Cholesky factorisation tells. Only otherwise the
  // eigenvalues are needed (sigma_min, lambda), and J# comes from them.
  const Matrix6d JJt = timesTranspose(J_);
  const double t2 = params_.sigma_threshold * params_.sigma_threshold;
  bool regular = false;
  shifted_.factor(JJt - t2 * Matrix6d::Identity());
  if (shifted_.info() == Eigen::Success) {
    cholesky_.factor(JJt);
    regular = cholesky_.info() == Eigen::Success;
  }
  double lambda = 0.0;
  if (regular) {
    // sigma_min for the status: the Rayleigh quotient of one inverse-iteration step from the
    // last tick's direction, an upper bound of sigma_min^2 (and above threshold^2 here).
    const Vector6d w = cholesky_.solve(v_min_);
    if (w.allFinite() && w.norm() > 0.0) v_min_ = w.normalized();
    status_.sigma_min = std::sqrt(std::max(v_min_.dot(JJt * v_min_), 0.0));
  } else {
    status_.sigma_min = dampedPseudoInverse(J_, params_.sigma_threshold, params_.lambda_max,
                                            solver_, J_pinv_, lambda);
    v_min_ = solver_.eigenvectors().col(0);
  }
  status_.lambda = lambda;

  // Secondary objective, capped so it can never dominate the velocity budget.
  Vector7d dq0 = params_.posture_gain * (params_.q_posture - q_sd_) -
                 params_.limit_gain * jointLimitGradient(model_, q_sd_);
  const double cap = params_.nullspace_fraction;
  double ratio0 = 0.0;
  for (int i = 0; i < kNumJoints; ++i) {
    ratio0 = std::max(ratio0, std::abs(dq0[i]) / velocity_limit_[i]);
  }
  if (cap <= 0.0) {
    dq0.setZero();
  } else if (ratio0 > cap) {
    dq0 *= cap / ratio0;
  }

  // Eq (1). (I - J# J) dq0 without forming the 7x7 projector: J# twist + dq0 - J# J dq0.
  const Vector6d J_dq0 = J_ * dq0;
  Vector7d dq;
  if (regular) {
    dq = J_.transpose() * cholesky_.solve(twist - J_dq0) + dq0;
  } else {
    dq = J_pinv_ * twist + dq0 - J_pinv_ * J_dq0;
  }
  if (!dq.allFinite()) {
    dq.setZero();
    status_.input_rejected = true;
  }

  // Uniform scaling keeps the direction of q'_sd and hence of the tip twist.
  double ratio = 0.0;
  for (int i = 0; i < kNumJoints; ++i) {
    ratio = std::max(ratio, std::abs(dq[i]) / velocity_limit_[i]);
  }
  if (ratio > 1.0) {
    status_.scale = 1.0 / ratio;
    dq *= status_.scale;
  }

  // Integrate; the position clamp is the last safety stage, not a control law.
  const double dt = params_.dt;
  Vector7d q_next = q_sd_ + dq * dt;
  for (int i = 0; i < kNumJoints; ++i) {
    const double lo = model_.limits()[i].lower;
    const double hi = model_.limits()[i].upper;
    if (q_next[i] < lo || q_next[i] > hi) {
      q_next[i] = std::clamp(q_next[i], lo, hi);
      status_.clamped_joints = static_cast<std::uint8_t>(status_.clamped_joints | (1u << i));
    }
  }
  dq_sd_ = (q_next - q_sd_) / dt;
  double ratio_out = 0.0;
  for (int i = 0; i < kNumJoints; ++i) {
    ratio_out = std::max(ratio_out, std::abs(dq_sd_[i]) / velocity_limit_[i]);
  }
  status_.max_velocity_ratio = ratio_out;
  q_sd_ = q_next;
  // Kept here (data_) until the next step: the thread's FK memo keeps the measured angles'.
  forwardKinematicsUnkept(model_, q_sd_, data_);
  return status_;
}

}  // namespace remedi
