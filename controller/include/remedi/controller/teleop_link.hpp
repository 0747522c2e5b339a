// What crosses the network between the doctor's station and the arm's PC (paper section 2,
// Fig. 2; ref. [14]), and what both ends of the channel share. The messages are plain
// structs with no transport in them: the sender stamps seq and t_send, a receiver uses a
// message only if it is newer than every one before (seq), so loss, delay and reordering
// are the network's business. A real doctor's station over UDP (issue 17) and the
// simulated one (sim/teleop_network.hpp) send and receive exactly these.
//
// Both ends run the same wave receiver in wave mode (Niemeyer & Slotine): every arrival,
// fresh or stale, brings its energy 1/2 dt |w|^2 per axis, and the wave held is scaled down
// to the energy that has arrived, so the channel stays passive under loss, jitter and
// reordering. docs/teleoperation.md has the equations and the passivity argument.
#pragma once

#include <cstdint>

#include "remedi/controller/types.hpp"

namespace remedi {

/// Master -> slave, one per tick of the doctor's station.
struct MasterMessage {
  std::uint32_t seq = 0;              ///< 1, 2, ... stamped by the sender
  double t_send = 0.0;                ///< [s]
  Vector3d x_m = Vector3d::Zero();    ///< [m], M0
  Vector3d dx_m = Vector3d::Zero();   ///< [m/s], M0
  Vector3d phi_m = Vector3d::Zero();  ///< [rad]
  bool pedal = false;
  Vector3d u = Vector3d::Zero();  ///< wave u_m [sqrt(W)], wave mode
};

/// Slave -> master, one per tick of the PC.
struct SlaveMessage {
  std::uint32_t seq = 0;            ///< 1, 2, ... stamped by the sender
  double t_send = 0.0;              ///< [s]
  Vector3d f_s = Vector3d::Zero();  ///< force of the patient on the probe [N], M0
  Vector3d v = Vector3d::Zero();    ///< wave v_s [sqrt(W)], wave mode
  bool coupled = false;             ///< the slave follows the master (its setpoint's state)
};

enum class ChannelMode : std::uint8_t { kDirect, kWave };
const char* toString(ChannelMode m);

/// The newest wave received, output with at most the energy that arrived (per axis).
class WaveReceiver {
 public:
  /// A message's wave w arrived: its energy joins the budget; a fresh one is held.
  void arrive(const Vector3d& w, bool fresh, double dt);
  /// This tick's wave: the one held (none once it is older than hold_ticks), scaled down
  /// per axis to the budget, which it spends. Allocation-free.
  Vector3d output(double dt, int hold_ticks);

 private:
  Vector3d held_ = Vector3d::Zero();
  Vector3d budget_ = Vector3d::Zero();  // [J]
  std::int64_t age_ = 0;                // ticks since held_ arrived
};

}  // namespace remedi
