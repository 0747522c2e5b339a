// The simulated doctor's side of a scenario: a scripted hand on the haptic master, the
// master end of the channel and the network to the arm's PC (sim/teleop_network.hpp), and
// the force the haptic device shows back on the dummy probe. Read from the scenario's
// `master:` section (master_spec.hpp). The PC side (the slave end of the channel and the
// clutch-pedal setpoint) runs inside ArmController::step (controller/teleop_slave.hpp);
// every tick the runner calls step(), which steps the doctor's side, the arm and the
// network back, in the order of docs/teleoperation.md.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "remedi/controller/arm_controller.hpp"
#include "remedi/controller/teleop_slave.hpp"
#include "remedi/hal/master_link.hpp"
#include "remedi/scenarios/master_spec.hpp"
#include "remedi/scenarios/teleop_metrics.hpp"
#include "remedi/sim/doctor_hand.hpp"
#include "remedi/sim/force_feedback.hpp"
#include "remedi/sim/teleop_network.hpp"

namespace remedi::scenarios {

/// Per-tick teleoperation state for the log and the video overlay.
struct TeleopTick {
  bool pedal = false;
  bool coupled = false;
  Vector3d f_feedback_M0 = Vector3d::Zero();  ///< f_s* on the dummy [N]
  Vector3d x_m = Vector3d::Zero();            ///< the hand's dummy position [m], M0
  Vector3d phi_m = Vector3d::Zero();          ///< its Euler angles of eq (11) [rad], M0
  bool master_fresh = true;
};

class TeleopDriver {
 public:
  /// Throws std::invalid_argument on bad parameters. The arm it drives needs
  /// ArmController::enableTeleoperation(teleopSlaveParams(spec)).
  explicit TeleopDriver(const MasterSpec& spec);
  /// The PC's side of a networked run (issue 17): with `remote` (not owned; null = the
  /// simulated doctor) the master messages are those the link accepted this tick and the
  /// PC's reply goes back over it. The log's pedal, x_m and phi_m are then those of the
  /// newest message received, f_m the f_s the PC sent (the station logs what it rendered).
  TeleopDriver(const MasterSpec& spec, hal::mlink::MasterLinkArm* remote);

  /// One tick at time t: toArm(), ArmController::step with the master messages that
  /// arrived, fromArm() with its reply. Allocation-free.
  const ArmOutputs& step(double t, const ArmFeedback& fb, ArmController& arm);

  /// The doctor's half before the PC's step: the hand moves (feeling last tick's f_s*), the
  /// master end delivers the PC's replies and sends, the device's force is updated; returns
  /// what reaches the PC this tick (valid until the next call). Allocation-free.
  std::span<const MasterMessage> toArm(double t);
  /// After the PC's step: its reply onto the backward link, and the tick's record.
  const TeleopTick& fromArm(double t, const TeleopSlave& pc);

  const TeleopTick& tick() const { return tick_; }
  /// The master messages the last step() gave the PC (toArm()'s, valid until the next step).
  std::span<const MasterMessage> arrived() const { return arrived_; }
  /// The setpoint of the PC side this driver talks to (its last fromArm()).
  const Setpoint* setpoint() const { return pc_ ? &pc_->setpoint() : nullptr; }
  const sim::TeleopNetwork& network() const { return network_; }
  const MasterSpec& spec() const { return spec_; }
  const sim::ForceFeedback& feedback() const { return feedback_; }
  /// Both directions of the channel lose every message until time `until` [s].
  void linkOutage(double until) { outage_until_ = until; }
  /// The simulated haptic device's encoder jumps: the x_m it reports (and the log's x_m) is
  /// off by step [m] (M0) from the next tick on, on top of any earlier jump. No effect on a
  /// remote station (its device is its own).
  void hapticJump(const Vector3d& step_M0) {
    haptic_offset_ += step_M0;
    haptic_jumped_ = true;
  }
  /// Master-silent faults latched while this driver ran (rising edges).
  std::uint64_t watchdogTrips() const { return watchdog_trips_; }
  bool remote() const { return remote_ != nullptr; }

 private:
  MasterSpec spec_;
  sim::TeleopNetwork network_;
  sim::ForceFeedback feedback_;
  std::unique_ptr<sim::ScriptedHand> hand_;
  std::unique_ptr<sim::ForceRegulatingHand> regulated_;
  const TeleopSlave* pc_ = nullptr;
  TeleopTick tick_;
  std::span<const MasterMessage> arrived_;
  double outage_until_ = -1.0;                 // [s]
  Vector3d haptic_offset_ = Vector3d::Zero();  // the device encoder's jump [m], M0
  bool haptic_jumped_ = false;
  MasterSample device_;  // the device's report this tick, after a jump
  hal::mlink::MasterLinkArm* remote_ = nullptr;
  std::uint32_t newest_seq_ = 0;
  std::uint64_t watchdog_trips_ = 0;
  bool master_silent_ = false;
};

}  // namespace remedi::scenarios
