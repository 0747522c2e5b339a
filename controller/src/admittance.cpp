#include "remedi/controller/admittance.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "remedi/controller/param_check.hpp"

namespace remedi {

namespace {

void requirePositive(double value, const char* name, const char* unit) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw std::invalid_argument(std::string("AdmittanceParams: ") + name + ": expected > 0 " +
                                unit + ", got " + paramNumber(value));
  }
}

void checkParams(const AdmittanceParams& p) {
  requirePositive(p.mass, "mass", "kg");
  requirePositive(p.damping, "damping", "N s/m");
  requirePositive(p.stiffness, "stiffness", "N/m");
  requirePositive(p.inertia_o, "inertia_o", "kg m^2");
  requirePositive(p.damping_o, "damping_o", "N m s/rad");
  requirePositive(p.stiffness_o, "stiffness_o", "N m/rad");
  requirePositive(p.dt, "dt", "s");
}

// exp(A) by scaling and squaring with a Taylor series: set-up only, 3x3, so plain and
// accurate to machine precision is better than clever.
Eigen::Matrix3d expm(const Eigen::Matrix3d& A) {
  const double norm = A.cwiseAbs().rowwise().sum().maxCoeff();
  int squarings = 0;
  double scale = 1.0;
  while (norm * scale > 0.25) {
    scale *= 0.5;
    ++squarings;
  }
  const Eigen::Matrix3d As = A * scale;
  Eigen::Matrix3d term = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d sum = Eigen::Matrix3d::Identity();
  for (int n = 1; n <= 20; ++n) {
    term = term * As / n;
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = sum * sum;
  return sum;
}

Vector3d translationUpdate(const SecondOrderZoh& z, const Vector3d& y, const Vector3d& v,
                           const Vector3d& u, Vector3d& v_next) {
  v_next = z.Phi(1, 0) * y + z.Phi(1, 1) * v + z.Gamma(1) * u;
  return z.Phi(0, 0) * y + z.Phi(0, 1) * v + z.Gamma(0) * u;
}

}  // namespace

Vector3d orientationError(const Matrix3d& R_d, const Matrix3d& R_sd) {
  Eigen::Quaterniond q(R_d * R_sd.transpose());
  if (q.w() < 0.0) q.coeffs() *= -1.0;  // shortest way round: angle in [0, pi]
  const Vector3d v = q.vec();
  const double s = v.norm();  // sin(angle / 2)
  if (s < 1e-9) return (2.0 / q.w()) * v;
  return (2.0 * std::atan2(s, q.w()) / s) * v;
}

Matrix3d rotationFromVector(const Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) {
    Matrix3d R = Matrix3d::Identity();
    R(0, 1) = -phi.z();
    R(0, 2) = phi.y();
    R(1, 0) = phi.z();
    R(1, 2) = -phi.x();
    R(2, 0) = -phi.y();
    R(2, 1) = phi.x();
    return R;
  }
  return Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
}

SecondOrderZoh SecondOrderZoh::make(double m, double d, double k, double dt) {
  if (!(m > 0.0))
    throw std::invalid_argument("SecondOrderZoh: m: expected > 0, got " + paramNumber(m));
  if (!(dt > 0.0))
    throw std::invalid_argument("SecondOrderZoh: dt: expected > 0 s, got " + paramNumber(dt));
  // Augmented system [y; y'; u]' = [[0 1 0]; [-k/m -d/m 1/m]; [0 0 0]] [y; y'; u]:
  // its exponential over dt holds Phi (top left) and Gamma (top right).
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  A(0, 1) = 1.0;
  A(1, 0) = -k / m;
  A(1, 1) = -d / m;
  A(1, 2) = 1.0 / m;
  const Eigen::Matrix3d E = expm(A * dt);
  SecondOrderZoh z;
  z.Phi = E.topLeftCorner<2, 2>();
  z.Gamma = E.topRightCorner<2, 1>();
  return z;
}

Admittance::Admittance(const AdmittanceParams& params) {
  setParams(params);
}

void Admittance::setParams(const AdmittanceParams& params) {
  checkParams(params);
  params_ = params;
  zoh_ = SecondOrderZoh::make(params.mass, params.damping, params.stiffness, params.dt);
  zoh_o_ = SecondOrderZoh::make(params.inertia_o, params.damping_o, params.stiffness_o, params.dt);
}

void Admittance::reset(const Vector3d& x_sd, const Matrix3d& R_sd) {
  setPose(x_sd, R_sd);
  v_sd_.setZero();
  w_sd_.setZero();
  twist_sd_.setZero();
  x_d_last_ = x_sd_;
  R_d_last_ = R_sd_;
}

void Admittance::setPose(const Vector3d& x_sd, const Matrix3d& R_sd) {
  x_sd_ = x_sd;
  R_sd_ = Eigen::Quaterniond(R_sd).normalized().toRotationMatrix();
}

void Admittance::step(const Vector3d& x_d, const Matrix3d& R_d, const Vector6d& h_s) {
  if (x_d.allFinite() && R_d.allFinite()) {
    x_d_last_ = x_d;
    R_d_last_ = R_d;
  } else {
    ++rejected_;
  }
  Vector6d h = Vector6d::Zero();
  if (enabled_) {
    if (h_s.allFinite()) {
      h = h_s;
    } else {
      ++rejected_;
    }
  }
  const double dt = params_.dt;

  // Translation, eq (8), in error coordinates y = x_sd - x_d:  M y'' + D y' + K y = f_s.
  Vector3d v_next;
  const Vector3d y_next = translationUpdate(zoh_, x_sd_ - x_d_last_, v_sd_, h.head<3>(), v_next);
  const Vector3d x_next = x_d_last_ + y_next;
  twist_sd_.head<3>() = (x_next - x_sd_) / dt;
  x_sd_ = x_next;
  v_sd_ = v_next;

  // Rotation, eq (9), in phi = -e_o (R_sd = Exp(phi) R_d):  M_o phi'' + D_o phi' + K_o phi
  // = mu_s. The pose moves by the increment of phi, exact about a fixed axis.
  const Vector3d phi = -orientationError(R_d_last_, R_sd_);
  Vector3d w_next;
  const Vector3d phi_next = translationUpdate(zoh_o_, phi, w_sd_, h.tail<3>(), w_next);
  const Vector3d dphi = phi_next - phi;
  twist_sd_.tail<3>() = dphi / dt;
  R_sd_ = Eigen::Quaterniond(rotationFromVector(dphi) * R_sd_).normalized().toRotationMatrix();
  w_sd_ = w_next;
}

}  // namespace remedi
