#include "remedi/controller/master.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "remedi/controller/param_check.hpp"

namespace remedi {

namespace {

constexpr double kPi = std::numbers::pi;

bool isRotation(const Matrix3d& R) {
  return R.allFinite() && (R.transpose() * R - Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9 &&
         R.determinant() > 0.0;
}

}  // namespace

Matrix3d rotationFromEuler(const Vector3d& phi) {
  return (Eigen::AngleAxisd(phi.z(), Vector3d::UnitZ()) *
          Eigen::AngleAxisd(phi.y(), Vector3d::UnitY()) *
          Eigen::AngleAxisd(phi.x(), Vector3d::UnitX()))
      .toRotationMatrix();
}

Vector3d eulerFromRotation(const Matrix3d& R, double phi_z_singular) {
  // R = Rz Ry Rx: last row (-sy, cy sx, cy cx).
  const double cy = std::hypot(R(2, 1), R(2, 2));
  const double phi_y = std::atan2(-R(2, 0), cy);
  if (cy > 1e-9) {
    // phi_x first, then phi_z from R Rx^T = Rz Ry, whose second column is (-sz, cz, 0):
    // near the pole an error in phi_x is then absorbed by phi_z and R is still reproduced.
    const double phi_x = std::atan2(R(2, 1), R(2, 2));
    const Vector3d m1 = std::cos(phi_x) * R.col(1) - std::sin(phi_x) * R.col(2);
    return Vector3d(phi_x, phi_y, std::atan2(-m1.x(), m1.y()));
  }
  // Gimbal lock, sy = sin(phi_y) = +-1: R(0,1) = sy sin(phi_x - sy phi_z) and
  // R(1,1) = cos(phi_x - sy phi_z); only that combination is defined.
  const double sy = R(2, 0) < 0.0 ? 1.0 : -1.0;
  const double combo = std::atan2(sy * R(0, 1), R(1, 1));  // phi_x - sy phi_z
  const double phi_z = wrapAngle(phi_z_singular);
  return Vector3d(wrapAngle(combo + sy * phi_z), sy * kPi / 2.0, phi_z);
}

double wrapAngle(double a) {
  double w = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  if (w <= -kPi) w += 2.0 * kPi;
  return w;
}

double rotationAngle(const Matrix3d& R) {
  // atan2 of |vee(R - R^T)| / 2 and (tr R - 1) / 2: accurate near 0 and near pi.
  const Vector3d s(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * s.norm(), 0.5 * (R.trace() - 1.0));
}

MasterFrame::MasterFrame(const Matrix3d& R_S0_M0) : R_S0_M0_(R_S0_M0) {
  if (!isRotation(R_S0_M0)) {
    throw std::invalid_argument(
        "MasterFrame: R_S0_M0: expected a rotation (R^T R = I, det = 1), got max|R^T R - I| = " +
        paramNumber((R_S0_M0.transpose() * R_S0_M0 - Matrix3d::Identity()).cwiseAbs().maxCoeff()) +
        ", det = " + paramNumber(R_S0_M0.determinant()));
  }
  about_z_ = std::abs(R_S0_M0(2, 2) - 1.0) < 1e-12;
  if (about_z_) yaw_ = std::atan2(R_S0_M0(1, 0), R_S0_M0(0, 0));
}

Matrix3d MasterFrame::rotationToS0(const Vector3d& phi_m) const {
  return R_S0_M0_ * rotationFromEuler(phi_m);
}

Vector3d MasterFrame::eulerToS0(const Vector3d& phi_m) const {
  // Rz(yaw) Rz(phi_z) Ry Rx = Rz(phi_z + yaw) Ry Rx: exact, keeps the encoders' continuity.
  if (about_z_) return Vector3d(phi_m.x(), phi_m.y(), phi_m.z() + yaw_);
  return eulerFromRotation(rotationToS0(phi_m), phi_m.z());
}

}  // namespace remedi
