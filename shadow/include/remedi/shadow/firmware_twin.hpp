// The board's firmware, twinned (issue 18): the shadow runs a JointFirmware with the board's
// parameters (the scenario's `firmware` section) on every mirrored command and the encoder
// angles and velocity the board had sampled when it applied it, and predicts the torque the
// board should have demanded. The measured demand minus the prediction is the firmware
// residual (docs/shadow.md): a wrong gain, another firmware, a saturation the model does not
// expect. The collision, friction or payload the observer looks for change the motion, not
// the firmware's function of the measured motion: they leave this residual at zero.
//
// Synchronisation: a published state carries the angles and the velocity estimate but not
// the velocity loop's integral. At the first compared period (the shadow's start, after a
// resync, after any period not observed) the twin takes the angles as homed with zero
// offsets, the board's velocity estimate, and back-solves the integral from the measured
// demand: integral = tau_d - (kp_v e_v + gravity + friction compensation), exact for an
// unsaturated demand (JointFirmware::syncLoopState). From then on it runs on its own state.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "remedi/controller/joint_firmware.hpp"
#include "remedi/controller/robot_model.hpp"
#include "remedi/hal/joints_controller.hpp"

namespace remedi::shadow {

/// What one period gave.
enum class TwinStatus : std::uint8_t {
  kNotSynced = 0,  ///< nothing compared: not in sync and could not sync this period
  kSynced,         ///< synchronised on this period (its residual is zero by construction)
  kCompared,       ///< predicted from the twin's own state: comparable with the measurement
};

class FirmwareTwin {
 public:
  /// The board's robot model (its gravity compensation) and firmware parameters.
  FirmwareTwin(std::shared_ptr<const RobotModel> model, const FirmwareParams& params);

  /// A period the shadow does not observe, or a gap: the next period synchronises again.
  void desync() { synced_ = false; }
  bool synced() const { return synced_; }

  /// One board period: `s0` is the state the board had sampled when it applied `command`
  /// (the mirrored tick k), `s1` the state it published after it (tick k+1, whose tau_d is the
  /// demand). `predicted` gets the twin's demand when the result is kCompared. Requires both
  /// states homed, enabled and fault-free (the shadow's observed ticks). Allocation-free.
  TwinStatus step(const hal::JointsState& s0, const hal::JointsCommand& command,
                  const hal::JointsState& s1, Vector7d& predicted);

  std::uint64_t syncCount() const { return syncs_; }
  const JointFirmware& firmware() const { return firmware_; }

 private:
  void sampleOf(const hal::JointsState& s);

  std::shared_ptr<const RobotModel> model_;
  JointFirmware firmware_;
  std::array<double, kNumJoints> cpr_{};
  std::array<double, kNumJoints> torque_limit_{};
  FirmwareSample sample_;
  FirmwareOutput out_;
  bool synced_ = false;
  std::uint64_t syncs_ = 0;
};

}  // namespace remedi::shadow
