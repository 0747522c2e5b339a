// Force feedback to the doctor (paper sections 2 and 2.1): the force the haptic interface's
// force controller renders on the dummy probe, f_s* = scale * f_s, clamped in magnitude to
// what the device can produce (direction kept), and zero while master and slave are
// decoupled. It runs on the doctor's side, after the channel: the input is what the master
// end delivers in M0 (f_s, or its wave-variable counterpart -F_m), so the device's clamp
// bounds what the hand feels whatever the channel adds. Parameters: sim/doctor_params.hpp.
#pragma once

#include <cstdint>

#include "remedi/controller/types.hpp"
#include "remedi/sim/doctor_params.hpp"

namespace remedi::sim {

class ForceFeedback {
 public:
  /// Throws std::invalid_argument ("ForceFeedbackParams: max_force: expected > 0 N, got 0").
  explicit ForceFeedback(const ForceFeedbackParams& params = {});

  /// f_s* [N] in M0 from the force received f [N] in M0 and whether the slave is coupled.
  /// Allocation-free, never throws; a non-finite f renders zero and is counted.
  const Vector3d& update(const Vector3d& f_M0, bool coupled);

  const Vector3d& force() const { return f_; }   ///< last f_s* [N] in M0
  bool saturated() const { return saturated_; }  ///< the last update hit max_force
  std::uint32_t saturatedTicks() const { return saturated_ticks_; }
  std::uint32_t rejectedInputs() const { return rejected_; }
  const ForceFeedbackParams& params() const { return params_; }

 private:
  ForceFeedbackParams params_;
  Vector3d f_ = Vector3d::Zero();
  bool saturated_ = false;
  std::uint32_t saturated_ticks_ = 0;
  std::uint32_t rejected_ = 0;
};

}  // namespace remedi::sim
