// Position and orientation setpoints from the master (paper section 4, eqs 10-18).
//
// The clutch pedal couples master and slave on its press (rising edge) and latches x_sl,
// x_ml, R_sl, R_ml, phi_mxl, phi_sxl; releasing it decouples and freezes the reference;
// pressing again re-latches (clutching). While coupled, in S0:
//   position (10):     x_d = x_sl + s (x_m - x_ml)
//   incremental (13-14): R_d = (R_m R_ml^T) R_sl
//   direct (15-16):    R_d = R_m R_s(0)
//   mixed (17-18):     R_d = R_z(phi_mz) R_y(phi_my) R_x(phi_sx) R_s(0),
//                      phi_sx = phi_sxl + (phi_mx - phi_mxl)   (printed sign: optional)
// R_s(0) is the tip's orientation at q = 0 (FK of the tip frame P at q = 0).
// The direct and mixed methods couple only when synchronised: the orientation the method
// commands at the press must be within sync_tolerance of the real probe's R_s (direct), or
// the dummy's X axis within it of the real probe's X axis taken back through R_s(0)
// (mixed: phi_sz = phi_mz and phi_sy = phi_my with phi_s the Euler angles of R_s R_s(0)^T);
// otherwise the press is refused, reported and counted, and the reference does not move.
// docs/teleoperation.md derives the tests and explains the choices.
#pragma once

#include <cstdint>
#include <numbers>

#include "remedi/controller/master.hpp"

namespace remedi {

enum class OrientationMethod : std::uint8_t {
  kIncremental,  ///< eqs (13)-(14): no synchronisation needed
  kDirect,       ///< eqs (15)-(16): all axes synchronised at the press
  kMixed,        ///< eqs (17)-(18): the X axes synchronised at the press
};
const char* toString(OrientationMethod m);

enum class CouplingRefusal : std::uint8_t {
  kNone,             ///< the last press coupled (or there was none)
  kNotSynchronised,  ///< sync_error > sync_tolerance at the press
  kInvalidInput,     ///< a non-finite master sample or slave pose at the press
};
const char* toString(CouplingRefusal r);

struct SetpointParams {
  OrientationMethod method = OrientationMethod::kIncremental;
  double motion_scale = 1.0;                               ///< s of eq (10) [-]
  double sync_tolerance = 5.0 * std::numbers::pi / 180.0;  ///< [rad]
  bool eq18_as_printed = false;  ///< phi_sx = phi_sxl + phi_mxl - phi_mx: turns against the dummy
  Matrix3d R_S0_M0 = Matrix3d::Identity();  ///< fixed rotation M0 -> S0 (MasterFrame)
};

/// Values latched at the last accepted press, all in S0.
struct SetpointLatch {
  Vector3d x_sl = Vector3d::Zero();      ///< the held reference x_d at the press [m]
  Vector3d x_ml = Vector3d::Zero();      ///< x_m^so at the press [m]
  Matrix3d R_sl = Matrix3d::Identity();  ///< incremental: held R_d; else the measured R_s
  Matrix3d R_ml = Matrix3d::Identity();  ///< R_m^so at the press
  double phi_mxl = 0.0;                  ///< [rad]
  double phi_sxl = 0.0;                  ///< mixed: X angle that puts R_d closest to R_s [rad]
};

struct SetpointStatus {
  bool coupled = false;
  bool coupled_now = false;                          ///< this update's press was accepted
  bool decoupled_now = false;                        ///< this update's release decoupled
  CouplingRefusal refusal = CouplingRefusal::kNone;  ///< of the last press
  double sync_error = 0.0;                           ///< at the last press [rad]; 0 for incremental
  /// Mixed, at the last press: (phi_sy - phi_my, phi_sz - phi_mz) wrapped [rad], the
  /// paper's form of sync_error (phi_z difference meaningless when phi_y ~ +-90 deg).
  Eigen::Vector2d euler_error = Eigen::Vector2d::Zero();
  Vector3d phi_s = Vector3d::Zero();  ///< Euler angles of R_s R_s(0)^T at the last press [rad]
  double coupling_jump = 0.0;  ///< angle between R_d after and before the last coupling [rad]
  std::uint32_t couplings = 0;
  std::uint32_t refusals = 0;
  std::uint32_t rejected_inputs = 0;  ///< updates with non-finite inputs (reference held)
};

class Setpoint {
 public:
  /// R_s_zero: R_s(0), the tip's orientation in S0 at q = 0. Throws std::invalid_argument
  /// on a non-rotation or bad parameters ("SetpointParams: motion_scale: expected > 0, got 0").
  explicit Setpoint(const Matrix3d& R_s_zero, const SetpointParams& params = {});

  /// Decouples; the next update() holds the measured pose it is given. A pedal that is
  /// down at that update must be released and pressed again (a stuck pedal never couples).
  void reset();
  /// Decouples and holds the reference (x_d [m], R_d) in S0; same pedal rule.
  void reset(const Vector3d& x_d, const Matrix3d& R_d);

  /// One tick: the master sample as received (x_m*, phi_m*, pedal*, in M0) and the measured
  /// slave tip pose (x_s [m], R_s) in S0. Allocation-free, never throws.
  const SetpointStatus& update(const MasterSample& master_M0, const Vector3d& x_s,
                               const Matrix3d& R_s);

  bool coupled() const { return status_.coupled; }
  const Vector3d& x_d() const { return x_d_; }  ///< [m], S0
  const Matrix3d& R_d() const { return R_d_; }  ///< R_S0_d
  const SetpointStatus& status() const { return status_; }
  const SetpointLatch& latch() const { return latch_; }
  const SetpointParams& params() const { return params_; }
  const Matrix3d& R_s_zero() const { return R_s0_; }
  const MasterFrame& frame() const { return frame_; }

 private:
  bool tryCouple(const Vector3d& x_m, const Matrix3d& R_m, const Vector3d& phi_m,
                 const Matrix3d& R_s);
  void follow(const Vector3d& x_m, const Matrix3d& R_m, const Vector3d& phi_m);

  SetpointParams params_;
  Matrix3d R_s0_;
  MasterFrame frame_;
  SetpointStatus status_;
  SetpointLatch latch_;
  Vector3d x_d_ = Vector3d::Zero();
  Matrix3d R_d_ = Matrix3d::Identity();
  bool has_reference_ = false;
  bool pedal_known_ = false;
  bool pedal_prev_ = false;
  // The mixed method's eq (17) for the angles (phi_mz, phi_my, phi_sx) it was last computed
  // from (follow()).
  bool mixed_kept_ = false;
  Vector3d mixed_angles_ = Vector3d::Zero();
  Matrix3d mixed_R_d_ = Matrix3d::Identity();
};

}  // namespace remedi
