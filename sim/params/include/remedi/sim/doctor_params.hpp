// The simulated doctor's side, as plain parameters that the scenario format reads without
// MuJoCo: the scripted hand's keyframes, the force-regulating hand, and the haptic device's
// force rendering. sim/doctor_hand.hpp and sim/force_feedback.hpp run them;
// docs/teleoperation.md has the equations.
#pragma once

#include "remedi/controller/tick.hpp"
#include "remedi/controller/types.hpp"

namespace remedi::sim {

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

/// The haptic device's force rendering (its force controller, paper section 2.1).
struct ForceFeedbackParams {
  double scale = 1.0;       ///< f_s* / f_s [-]
  double max_force = 10.0;  ///< the haptic device's maximum force [N]
};

}  // namespace remedi::sim
