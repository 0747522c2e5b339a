// The simulated doctor's hand on the haptic master (paper sections 2 and 2.1): scripted by
// keyframes, or regulating its push from the force f_s* that the device renders on it.
// What it produces, MasterSample, is what a real haptic interface measures (controller/
// master.hpp). Parameters: sim/doctor_params.hpp. docs/teleoperation.md has the equations.
#pragma once

#include <vector>

#include "remedi/controller/master.hpp"
#include "remedi/sim/doctor_params.hpp"

namespace remedi::sim {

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

}  // namespace remedi::sim
