// The doctor's side of a scenario: a scripted hand on the haptic master, the channel to the
// slave, the clutch-pedal setpoint (paper section 4) and the force shown back on the dummy
// probe. Read from the scenario's `master:` section (docs/scenarios.md); every tick the
// runner calls step() before the arm controller's step, in the order of
// docs/teleoperation.md.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "remedi/controller/arm_controller.hpp"
#include "remedi/controller/channel.hpp"
#include "remedi/controller/force_feedback.hpp"
#include "remedi/controller/master.hpp"
#include "remedi/controller/setpoint.hpp"

namespace remedi::scenarios {

/// The `master:` section, resolved to SI.
struct MasterSpec {
  bool enabled = false;
  SetpointParams setpoint;
  ChannelParams channel;
  ForceFeedbackParams feedback;
  std::vector<HandKeyframe> keyframes;  ///< the doctor's hand, in M0
  bool regulate_force = false;          ///< a hand that regulates its push from the felt force
  ForceRegulatingHandParams regulation;
  /// The window of the stability metrics [s]: `metrics_window_s`, else regulate_force's
  /// [from_s, until_s], else the whole run (until clipped to the duration by the runner).
  double metrics_from = 0.0, metrics_until = 1e9;
};

/// Per-tick teleoperation state for the log and the video overlay.
struct TeleopTick {
  bool pedal = false;
  bool coupled = false;
  Vector3d f_feedback_M0 = Vector3d::Zero();  ///< f_s* on the dummy [N]
  Vector3d x_m = Vector3d::Zero();            ///< the hand's dummy position [m], M0
  Vector3d phi_m = Vector3d::Zero();          ///< its Euler angles of eq (11) [rad], M0
  bool master_fresh = true;
};

class TeleopDriver;

/// Stability of a teleoperated run (summary.json "teleop"), accumulated tick by tick,
/// allocation-free. The window [from, until] is split in two halves: an oscillation that
/// grows has a larger peak-to-peak in the second half. Positions are taken along the push
/// direction n (regulate_force's, else -z): the slave's tip in S0, the dummy in M0.
struct TeleopMetrics {
  double from = 0.0, until = 0.0;  ///< [s]
  double coupled_s = 0.0;          ///< time coupled over the run [s]
  std::uint32_t couplings = 0, refusals = 0;
  double last_sync_error_deg = 0.0;  ///< at the last press
  double contact_force_max_N = 0.0;  ///< |fc| over the whole run
  double window_force_max_N = 0.0;   ///< |fc| in the window
  double force_overshoot_N = 0.0;    ///< window max minus the hand's target (regulating)
  double force_min_N[2] = {1e300, 1e300}, force_max_N[2] = {0.0, 0.0};  ///< per half
  double slave_min_m[2] = {1e300, 1e300}, slave_max_m[2] = {-1e300, -1e300};
  double master_min_m[2] = {1e300, 1e300}, master_max_m[2] = {-1e300, -1e300};
  std::uint32_t feedback_saturated_ticks = 0;
  LinkStats forward, backward;

  void accumulate(double t, const MasterSpec& spec, const TeleopDriver& teleop,
                  const Vector3d& tip_S0, const Vector3d& fc_S0);
  void finish(const TeleopDriver& teleop);
  double p2p(const double* lo, const double* hi, int half) const {
    return hi[half] >= lo[half] ? hi[half] - lo[half] : 0.0;
  }
};

class TeleopDriver {
 public:
  /// `R_s_zero`: the tip's orientation at q = 0 (FK), which eqs (16)-(17) need.
  TeleopDriver(const MasterSpec& spec, const Matrix3d& R_s_zero);
  /// Before ArmController::step at time t: moves the hand, runs the channel both ways,
  /// updates the setpoint against the measured tip pose and hands x_d, R_d and the master
  /// link's status to the arm. `f_s_S0` is the processed F/T force of the last tick.
  /// Allocation-free.
  const TeleopTick& step(double t, const Isometry3d& X_S0_P, const Vector3d& f_s_S0,
                         bool remote_examination, ArmController& arm);
  const TeleopTick& tick() const { return tick_; }
  const Setpoint& setpoint() const { return setpoint_; }
  const Channel& channel() const { return channel_; }
  const MasterSpec& spec() const { return spec_; }
  const ForceFeedback& feedback() const { return feedback_; }
  /// Both directions of the channel lose every message until time `until` [s].
  void linkOutage(double until) { outage_until_ = until; }

 private:
  MasterSpec spec_;
  std::unique_ptr<ScriptedHand> hand_;
  std::unique_ptr<ForceRegulatingHand> regulated_;
  Channel channel_;
  Setpoint setpoint_;
  ForceFeedback feedback_;
  TeleopTick tick_;
  bool was_remote_ = false;
  double outage_until_ = -1.0;  // [s]
};

}  // namespace remedi::scenarios
