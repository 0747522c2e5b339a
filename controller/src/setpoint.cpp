#include "remedi/controller/setpoint.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "remedi/controller/param_check.hpp"

namespace remedi {

namespace {

void check(bool ok, const char* what, const char* expected, double got) {
  if (!ok) {
    throw std::invalid_argument(std::string("SetpointParams: ") + what + ": expected " + expected +
                                ", got " + paramNumber(got));
  }
}

Matrix3d checkedRotation(const Matrix3d& R) {
  const double err = R.allFinite()
                         ? (R.transpose() * R - Matrix3d::Identity()).cwiseAbs().maxCoeff()
                         : std::nan("");
  if (!(err < 1e-9) || R.determinant() < 0.0) {
    throw std::invalid_argument(
        "Setpoint: R_s_zero: expected a rotation (R^T R = I to 1e-9, det = 1), got "
        "max|R^T R - I| = " +
        paramNumber(err) + ", det = " + paramNumber(R.determinant()));
  }
  return R;
}

Matrix3d Rz(double a) {
  return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix();
}
Matrix3d Ry(double a) {
  return Eigen::AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix();
}
Matrix3d Rx(double a) {
  return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix();
}

double angleBetween(const Vector3d& a, const Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

const char* toString(OrientationMethod m) {
  switch (m) {
    case OrientationMethod::kIncremental:
      return "incremental";
    case OrientationMethod::kDirect:
      return "direct";
    case OrientationMethod::kMixed:
      return "mixed";
  }
  return "?";
}

const char* toString(CouplingRefusal r) {
  switch (r) {
    case CouplingRefusal::kNone:
      return "none";
    case CouplingRefusal::kNotSynchronised:
      return "not_synchronised";
    case CouplingRefusal::kInvalidInput:
      return "invalid_input";
  }
  return "?";
}

Setpoint::Setpoint(const Matrix3d& R_s_zero, const SetpointParams& params)
    : params_(params), R_s0_(checkedRotation(R_s_zero)), frame_(params.R_S0_M0) {
  check(std::isfinite(params.motion_scale) && params.motion_scale > 0.0, "motion_scale", "> 0",
        params.motion_scale);
  check(std::isfinite(params.sync_tolerance) && params.sync_tolerance > 0.0 &&
            params.sync_tolerance <= std::numbers::pi,
        "sync_tolerance", "in (0, pi] rad", params.sync_tolerance);
  const auto m = static_cast<int>(params.method);
  check(m >= 0 && m <= 2, "method", "incremental, direct or mixed (0-2)", m);
}

void Setpoint::reset() {
  const std::uint32_t c = status_.couplings, r = status_.refusals, j = status_.rejected_inputs;
  status_ = SetpointStatus{};
  status_.couplings = c;
  status_.refusals = r;
  status_.rejected_inputs = j;
  has_reference_ = false;
  pedal_known_ = false;
}

void Setpoint::reset(const Vector3d& x_d, const Matrix3d& R_d) {
  reset();
  x_d_ = x_d;
  R_d_ = R_d;
  has_reference_ = x_d.allFinite() && R_d.allFinite();
}

const SetpointStatus& Setpoint::update(const MasterSample& master_M0, const Vector3d& x_s,
                                       const Matrix3d& R_s) {
  status_.coupled_now = false;
  status_.decoupled_now = false;
  const bool pedal = master_M0.pedal;
  const bool rising = pedal_known_ && pedal && !pedal_prev_;
  const bool falling = pedal_known_ && !pedal && pedal_prev_;
  pedal_prev_ = pedal;
  pedal_known_ = true;

  const bool master_ok = master_M0.x_m.allFinite() && master_M0.phi_m.allFinite();
  const bool slave_ok = x_s.allFinite() && R_s.allFinite();
  if (!has_reference_ && slave_ok) {  // nothing held yet: hold where the probe is
    x_d_ = x_s;
    R_d_ = R_s;
    has_reference_ = true;
  }
  if (falling && status_.coupled) {  // clutch out: the reference stays where it is
    status_.coupled = false;
    status_.decoupled_now = true;
  }
  if (!master_ok || !slave_ok || !has_reference_) {
    ++status_.rejected_inputs;
    if (rising) {
      status_.refusal = CouplingRefusal::kInvalidInput;
      ++status_.refusals;
    }
    return status_;  // reference held
  }

  const Vector3d x_m = frame_.toS0(master_M0.x_m);
  // R_m only where it is used: the press (tryCouple) and the incremental and direct methods'
  // follow(). The mixed one follows the Euler angles alone, and R_m costs three sines and
  // cosines a tick.
  const bool need_R_m = rising || params_.method != OrientationMethod::kMixed;
  const Matrix3d R_m = need_R_m ? frame_.rotationToS0(master_M0.phi_m) : Matrix3d::Identity();
  const Vector3d phi_m = frame_.eulerToS0(master_M0.phi_m);
  if (rising && !tryCouple(x_m, R_m, phi_m, R_s)) return status_;
  if (status_.coupled) {
    const Matrix3d R_before = R_d_;
    follow(x_m, R_m, phi_m);
    if (status_.coupled_now) status_.coupling_jump = rotationAngle(R_d_ * R_before.transpose());
  }
  return status_;
}

bool Setpoint::tryCouple(const Vector3d& x_m, const Matrix3d& R_m, const Vector3d& phi_m,
                         const Matrix3d& R_s) {
  status_.sync_error = 0.0;
  status_.euler_error.setZero();
  const Matrix3d B = R_s * R_s0_.transpose();  // the probe's turn from its q = 0 orientation
  status_.phi_s = eulerFromRotation(B, phi_m.z());
  double phi_sxl = 0.0;
  switch (params_.method) {
    case OrientationMethod::kIncremental:
      break;
    case OrientationMethod::kDirect:
      // The jump the press would command: R_m R_s(0) against the real probe.
      status_.sync_error = rotationAngle(R_m * R_s0_ * R_s.transpose());
      break;
    case OrientationMethod::kMixed: {
      // Continuity at the press needs R_s = Rz(phi_mz) Ry(phi_my) Rx(phi_sxl) R_s(0) for
      // some phi_sxl, i.e. B e1 = Rz Ry e1 = R_m e1: the X axes agree (Euler form:
      // phi_sz = phi_mz, phi_sy = phi_my). phi_sxl is the X angle that brings
      // A Rx(phi) closest to B (max trace of Rx(phi)^T A^T B); the jump is then the angle
      // between the X axes, and it equals B's Euler X angle when they agree exactly.
      status_.sync_error = angleBetween(B.col(0), R_m.col(0));
      status_.euler_error = Eigen::Vector2d(wrapAngle(status_.phi_s.y() - phi_m.y()),
                                            wrapAngle(status_.phi_s.z() - phi_m.z()));
      const Matrix3d C = (Rz(phi_m.z()) * Ry(phi_m.y())).transpose() * B;
      phi_sxl = std::atan2(C(2, 1) - C(1, 2), C(1, 1) + C(2, 2));
      break;
    }
  }
  if (!(status_.sync_error <= params_.sync_tolerance)) {
    status_.refusal = CouplingRefusal::kNotSynchronised;
    ++status_.refusals;
    return false;
  }
  latch_.x_sl = x_d_;
  latch_.x_ml = x_m;
  latch_.R_sl = params_.method == OrientationMethod::kIncremental ? R_d_ : R_s;
  latch_.R_ml = R_m;
  latch_.phi_mxl = phi_m.x();
  latch_.phi_sxl = phi_sxl;
  status_.refusal = CouplingRefusal::kNone;
  status_.coupled = true;
  status_.coupled_now = true;
  ++status_.couplings;
  return true;
}

void Setpoint::follow(const Vector3d& x_m, const Matrix3d& R_m, const Vector3d& phi_m) {
  x_d_ = latch_.x_sl + params_.motion_scale * (x_m - latch_.x_ml);  // eq (10)
  switch (params_.method) {
    case OrientationMethod::kIncremental:
      R_d_ = R_m * latch_.R_ml.transpose() * latch_.R_sl;  // eqs (13)-(14)
      break;
    case OrientationMethod::kDirect:
      R_d_ = R_m * R_s0_;  // eq (16)
      break;
    case OrientationMethod::kMixed: {
      const double turn = phi_m.x() - latch_.phi_mxl;
      const double phi_sx = latch_.phi_sxl + (params_.eq18_as_printed ? -turn : turn);  // (18)
      // Eq (17) is a function of the three angles alone (R_s0_ is fixed): while the dummy's
      // angles keep their bits, as between the samples of a still hand, the kept product is
      // the one the expression would give, bit for bit.
      const Vector3d angles(phi_m.z(), phi_m.y(), phi_sx);
      if (!mixed_kept_ ||
          std::memcmp(angles.data(), mixed_angles_.data(), sizeof(double) * 3) != 0) {
        mixed_R_d_ = Rz(phi_m.z()) * Ry(phi_m.y()) * Rx(phi_sx) * R_s0_;  // eq (17)
        mixed_angles_ = angles;
        mixed_kept_ = true;
      }
      R_d_ = mixed_R_d_;
      break;
    }
  }
}

}  // namespace remedi
