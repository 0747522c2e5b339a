// The doctor's station's end of the channel (paper section 2, Fig. 2; ref. [14]), the
// counterpart of the PC's SlaveChannelEnd (controller/teleop_slave.hpp). Direct mode sends
// x_m, x'_m, phi_m and the pedal, and holds the newest f_s the slave sent back. Wave mode
// (Niemeyer & Slotine), per axis in M0 with wave impedance b:
//   u_m = sqrt(2b) x'_m - v_m,   F_m = b x'_m - sqrt(2b) v_m,   f_s* = -F_m
// with v_m the energy-limited wave received. A watchdog takes a slave silent for longer
// than the feedback timeout as not coupled, so that the device renders nothing.
// docs/teleoperation.md has the derivation, the passivity argument and the bounds.
#pragma once

#include <cstdint>
#include <span>

#include "remedi/controller/master.hpp"
#include "remedi/controller/teleop_link.hpp"
#include "remedi/sim/network_params.hpp"

namespace remedi::sim {

/// Throws std::invalid_argument on bad parameters ("ChannelParams: forward.latency +
/// jitter: expected <= max_delay, got 6"); the links' own fields are the DelayLines'.
const ChannelParams& checkChannelParams(const ChannelParams& params);

/// What the master end knows after a tick.
struct MasterEnd {
  Vector3d f_s = Vector3d::Zero();  ///< f_s* [N] in M0: direct: latest f_s; wave: -F_m
  /// The slave's latest flag, and false once the slave has been silent for longer than the
  /// feedback timeout: render f_s only while it is true.
  bool coupled = false;
  bool timed_out = false;  ///< silent for longer than the feedback timeout
  bool fresh = false;      ///< a newer slave message arrived this tick
  bool received_any = false;
  std::int64_t silent_ticks = 0;  ///< ticks since the last fresh message (or the start)
  double age = 0.0;               ///< t - t_send of the latest message [s]
};

/// The master end's wave bookkeeping (M0) and energies [J].
struct MasterWave {
  Vector3d u_m = Vector3d::Zero(), v_m = Vector3d::Zero(), F_m = Vector3d::Zero();
  Vector3d dx_m = Vector3d::Zero();  ///< master port velocity [m/s]
  double master_port = 0.0;          ///< sum of x'_m . F_m dt: into the channel
  double forward_sent = 0.0;         ///< sum of |u_m|^2 / 2 dt
  double backward_out = 0.0;         ///< sum of |v_m|^2 / 2 dt
};

class MasterChannelEnd {
 public:
  /// Checks the whole channel (checkChannelParams).
  explicit MasterChannelEnd(const ChannelParams& params = {});

  /// One tick at t [s]: the slave messages that arrived since the last tick, in arrival
  /// order (a stale one brings its wave's energy, nothing else), then the message for the
  /// slave from the master sample (M0). Allocation-free, never throws.
  const MasterEnd& step(double t, std::span<const SlaveMessage> arrived,
                        const MasterSample& master_M0);

  const MasterEnd& state() const { return master_; }
  const MasterMessage& message() const { return message_; }  ///< to send, this tick's
  const MasterWave& wave() const { return wave_; }
  const ChannelParams& params() const { return params_; }

 private:
  ChannelParams params_;
  MasterEnd master_;
  MasterWave wave_;
  WaveReceiver rx_v_;
  MasterMessage message_;
  Vector3d f_back_ = Vector3d::Zero();  // direct: latest f_s received [N]
  bool coupled_back_ = false;           // the latest slave flag received
  std::int64_t feedback_timeout_ = 0;   // [ticks], jitter included
  std::uint32_t newest_seq_ = 0, next_seq_ = 1;
};

}  // namespace remedi::sim
