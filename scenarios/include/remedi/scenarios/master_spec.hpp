// The scenario's `master:` section resolved to SI (docs/scenarios.md): the PC side's
// parameters (the setpoint, the slave end of the channel, controller/) and the simulated
// doctor's side's (the hand, the haptic device's rendering, the network, sim/params/).
// Plain data, no MuJoCo: the scenario format reads and writes it without the run library.
#pragma once

#include <vector>

#include "remedi/controller/setpoint.hpp"
#include "remedi/controller/teleop_slave.hpp"
#include "remedi/sim/doctor_params.hpp"
#include "remedi/sim/network_params.hpp"

namespace remedi::scenarios {

// The simulated world's parameter types, by the names the format's readers use.
using sim::ChannelParams;
using sim::ForceFeedbackParams;
using sim::ForceRegulatingHandParams;
using sim::HandInterpolation;
using sim::HandKeyframe;
using sim::LinkProfile;
using sim::LinkStats;

struct MasterSpec {
  bool enabled = false;
  SetpointParams setpoint;
  ChannelParams channel;  ///< the network, both ends; its base is the PC's end
  ForceFeedbackParams feedback;
  std::vector<HandKeyframe> keyframes;  ///< the doctor's hand, in M0
  bool regulate_force = false;          ///< a hand that regulates its push from the felt force
  ForceRegulatingHandParams regulation;
  /// The window of the stability metrics [s]: `metrics_window_s`, else regulate_force's
  /// [from_s, until_s], else the whole run (until clipped to the duration by the runner).
  double metrics_from = 0.0, metrics_until = 1e9;
};

/// What the arm's PC is given (ArmController::enableTeleoperation): the setpoint and its
/// end of the channel.
inline TeleopSlaveParams teleopSlaveParams(const MasterSpec& spec) {
  TeleopSlaveParams p;
  p.channel = static_cast<const SlaveChannelParams&>(spec.channel);  // the base: the PC's end
  p.setpoint = spec.setpoint;
  return p;
}

}  // namespace remedi::scenarios
