// The simulated network between the doctor's station and the arm's PC (paper section 2,
// Fig. 2; ref. [14]), as plain parameters that the scenario format reads without MuJoCo:
// one LinkProfile per direction (constant latency, uniform jitter, loss, seed), the
// counters a link keeps, and ChannelParams, the whole channel of a simulated run: the PC's
// end as it is configured (its base, SlaveChannelParams), the doctor's end's feedback
// watchdog and the two links. sim/network.hpp and sim/master_end.hpp run them;
// docs/teleoperation.md has the model.
#pragma once

#include <cstddef>
#include <cstdint>

#include "remedi/controller/teleop_slave.hpp"
#include "remedi/controller/tick.hpp"

namespace remedi::sim {

/// One direction of the network.
struct LinkProfile {
  double latency = 0.0;    ///< constant one-way delay, the minimum [s]
  double jitter = 0.0;     ///< extra delay, uniform in [0, jitter] [s]; causes reordering
  double loss = 0.0;       ///< probability that a message is lost [-]
  std::uint64_t seed = 1;  ///< of this direction's generator
};

struct LinkStats {
  std::uint64_t sent = 0;
  std::uint64_t lost = 0;
  std::uint64_t delivered = 0;  ///< arrived newer than anything before (fresh)
  std::uint64_t stale = 0;      ///< arrived after a newer one: reordered, not used
  std::uint64_t overflow = 0;   ///< dropped because the queue was full (never expected)
  std::size_t max_in_flight = 0;
};

/// The channel of a simulated run. The base is what the PC's end is given
/// (ArmController::enableTeleoperation); the doctor's end uses its mode, wave_impedance
/// and wave_hold_ticks too.
struct ChannelParams : SlaveChannelParams {
  LinkProfile forward;   ///< master -> slave
  LinkProfile backward;  ///< slave -> master
  /// The master end takes a slave silent for longer than this (plus the backward link's
  /// jitter, on the grid) as not coupled, so the device renders nothing: a silent slave may
  /// have decoupled or failed, and a stale force must not stay on the hand [ticks].
  int feedback_timeout_ticks = 20;
  double max_delay = 5.0;     ///< latency + jitter at most [s] (bounds the queues)
  double dt = kTickPeriod_s;  ///< tick period [s]
};

}  // namespace remedi::sim
