// The communication channel between master and slave (paper section 2, Fig. 2; ref. [14]):
// both directions with a constant latency, jitter, loss and the reordering that jitter
// causes, from a seeded profile (std::mt19937_64, deterministic on every platform), on the
// 1 ms grid; fixed-capacity queues preallocated at set-up; a watchdog count per end.
//
// Two modes. Direct: x_m, x'_m, phi_m and the pedal forward, f_s back. Wave variables
// (Niemeyer & Slotine), per axis in M0 with wave impedance b:
//   master:  u_m = sqrt(2b) x'_m - v_m,          F_m = b x'_m - sqrt(2b) v_m,   f_s* = -F_m
//   slave:   x'_sd = (sqrt(2b) u_s - F_e) / (2b),  F_s = b x'_sd + F_e,  v_s = -F_e / sqrt(2b)
// i.e. u = (b x' + F)/sqrt(2b), v = (b x' - F)/sqrt(2b) at both ends, the slave end matched
// (a damper b in its port, so nothing reflects in free space), F_e = -f_s the force the
// probe exerts on the patient. Each receiver limits the energy of its output wave to the
// energy received (passive under loss, jitter and reordering). The slave integrates x'_sd
// into x_m* and pulls it slowly towards the master's delayed position (drift correction).
// docs/teleoperation.md has the derivation, the passivity argument and the bounds.
#pragma once

#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "remedi/controller/master.hpp"
#include "remedi/controller/tick.hpp"

namespace remedi {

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

/// A delay line of one direction: stamps, loses, delays and delivers messages on the tick
/// grid. Message must have `std::uint32_t seq` and `double t_send`.
template <class Message>
class DelayLine {
 public:
  /// Throws std::invalid_argument on a bad profile or dt; preallocates for the most
  /// messages that can be in flight at one send per tick, `sends_per_tick` times over.
  DelayLine(const LinkProfile& profile, double dt, const char* name, int sends_per_tick = 2);

  /// Sends `msg` at tick `tick` (time t_send [s]); seq is stamped here (1, 2, ...).
  /// Allocation-free: a full queue drops the message and counts it.
  void send(Message msg, std::int64_t tick, double t_send);

  /// Delivers every message due by `tick`, in arrival order, as on(const Message&, bool
  /// fresh, std::int64_t send_tick); fresh = newer than every message delivered before.
  template <class F>
  void deliver(std::int64_t tick, F&& on);

  /// A link that is down (an outage: a cable pulled, a route lost) loses every message
  /// sent, counted in `lost`; the random draws go on, so the pattern after the outage is
  /// the one without it.
  void setDown(bool down) { down_ = down; }
  const LinkStats& stats() const { return stats_; }
  const LinkProfile& profile() const { return profile_; }
  std::size_t inFlight() const { return size_; }
  std::size_t capacity() const { return ring_.size(); }
  /// Delay in ticks of a message whose extra delay is j [s] (latency + j on the grid).
  std::int64_t delayTicks(double j) const;

 private:
  struct Packet {
    Message msg;
    double arrival = 0.0;  // [ticks], for the order
    std::int64_t arrival_tick = 0;
    std::int64_t send_tick = 0;
  };
  double uniform();  // [0, 1), 53 bits, the same on every standard library

  LinkProfile profile_;
  double dt_;
  std::mt19937_64 rng_;
  bool down_ = false;
  std::vector<Packet> ring_;  // sorted by arrival from head_, fixed size
  std::size_t head_ = 0, size_ = 0;
  std::uint32_t next_seq_ = 1, newest_seq_ = 0;
  LinkStats stats_;
};

/// Master -> slave.
struct MasterMessage {
  std::uint32_t seq = 0;
  double t_send = 0.0;                ///< [s]
  Vector3d x_m = Vector3d::Zero();    ///< [m], M0
  Vector3d dx_m = Vector3d::Zero();   ///< [m/s], M0
  Vector3d phi_m = Vector3d::Zero();  ///< [rad]
  bool pedal = false;
  Vector3d u = Vector3d::Zero();  ///< wave u_m [sqrt(W)], wave mode
};

/// Slave -> master.
struct SlaveMessage {
  std::uint32_t seq = 0;
  double t_send = 0.0;              ///< [s]
  Vector3d f_s = Vector3d::Zero();  ///< force of the patient on the probe [N], M0
  Vector3d v = Vector3d::Zero();    ///< wave v_s [sqrt(W)], wave mode
  bool coupled = false;             ///< the setpoint's state
};

enum class ChannelMode : std::uint8_t { kDirect, kWave };
const char* toString(ChannelMode m);

struct ChannelParams {
  ChannelMode mode = ChannelMode::kDirect;
  LinkProfile forward;            ///< master -> slave
  LinkProfile backward;           ///< slave -> master
  double wave_impedance = 20.0;   ///< b [N s/m]
  double drift_gain = 1.0;        ///< lambda of the drift correction [1/s]; 0 = off
  double drift_max_speed = 0.02;  ///< bound on the correction's speed [m/s]
  int wave_hold_ticks = 20;       ///< a wave is held at most this long without news [ticks]
  /// The master end takes a slave silent for longer than this (plus the backward link's
  /// jitter, on the grid) as not coupled, so the device renders nothing: a silent slave may
  /// have decoupled or failed, and a stale force must not stay on the hand [ticks].
  int feedback_timeout_ticks = 20;
  Matrix3d R_S0_M0 = Matrix3d::Identity();  ///< the slave's f_s goes to M0 with it
  double max_delay = 5.0;                   ///< latency + jitter at most [s] (bounds the queues)
  double dt = kTickPeriod_s;                ///< tick period [s]
};

/// What the master end knows after masterStep().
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

/// What the slave end knows after slaveStep(): the master as reconstructed, for eq (10).
struct SlaveEnd {
  MasterSample master;                      ///< x_m*, x'_m*, phi_m*, pedal* in M0
  Vector3d x_m_delayed = Vector3d::Zero();  ///< x_m of the latest message [m]
  bool fresh = false;
  bool received_any = false;
  std::int64_t silent_ticks = 0;
  double age = 0.0;  ///< [s]
};

/// Wave-mode bookkeeping: the current wave and port variables (M0) and energies [J].
struct WaveState {
  Vector3d u_m = Vector3d::Zero(), v_m = Vector3d::Zero(), F_m = Vector3d::Zero();
  Vector3d u_s = Vector3d::Zero(), v_s = Vector3d::Zero(), F_s = Vector3d::Zero();
  Vector3d dx_m = Vector3d::Zero();        ///< master port velocity [m/s]
  Vector3d dx_sd = Vector3d::Zero();       ///< slave port velocity [m/s]
  Vector3d correction = Vector3d::Zero();  ///< drift correction velocity [m/s]
  double master_port = 0.0;                ///< sum of x'_m . F_m dt: into the channel
  double slave_port = 0.0;                 ///< sum of x'_sd . F_s dt: out of it
  double forward_sent = 0.0;               ///< sum of |u_m|^2 / 2 dt
  double forward_out = 0.0;                ///< sum of |u_s|^2 / 2 dt
  double backward_sent = 0.0;              ///< sum of |v_s|^2 / 2 dt
  double backward_out = 0.0;               ///< sum of |v_m|^2 / 2 dt
  double correction_work = 0.0;  ///< sum of correction . F_e dt (outside the passive part)
  /// Energy the channel holds: master_port - slave_port >= 0 when passive.
  double stored() const { return master_port - slave_port; }
};

class Channel {
 public:
  /// Throws std::invalid_argument on bad parameters ("ChannelParams: forward.loss: ...").
  explicit Channel(const ChannelParams& params = {});

  /// Master end of one tick at t [s]: delivers the slave's messages due, then sends the
  /// master sample (M0). Allocation-free, never throws.
  const MasterEnd& masterStep(double t, const MasterSample& master_M0);
  /// Slave end of one tick (after masterStep of the same tick): delivers the master's
  /// messages due, reconstructs x_m*, then sends f_s [N] (S0) and the coupled flag; while
  /// not coupled the message carries zero force (and, in wave mode, F_e = 0).
  const SlaveEnd& slaveStep(double t, const Vector3d& f_s_S0, bool coupled);

  const MasterEnd& master() const { return master_; }
  const SlaveEnd& slave() const { return slave_; }
  const WaveState& wave() const { return wave_; }
  const LinkStats& forwardStats() const { return forward_.stats(); }
  const LinkStats& backwardStats() const { return backward_.stats(); }
  const DelayLine<MasterMessage>& forwardLine() const { return forward_; }
  const DelayLine<SlaveMessage>& backwardLine() const { return backward_; }
  const ChannelParams& params() const { return params_; }
  /// Takes both directions down (every message lost) or back up.
  void setLinkDown(bool down) {
    forward_.setDown(down);
    backward_.setDown(down);
  }

 private:
  /// The newest wave received, output with at most the energy that arrived (per axis).
  struct WaveReceiver {
    Vector3d held = Vector3d::Zero();
    Vector3d budget = Vector3d::Zero();  // [J]
    std::int64_t age = 0;                // ticks since held arrived
    void arrive(const Vector3d& w, bool fresh, double dt);
    Vector3d output(double dt, int hold_ticks);
  };

  std::int64_t tickOf(double t) const;

  ChannelParams params_;
  MasterFrame frame_;
  DelayLine<MasterMessage> forward_;
  DelayLine<SlaveMessage> backward_;
  MasterEnd master_;
  SlaveEnd slave_;
  WaveState wave_;
  WaveReceiver rx_u_, rx_v_;
  Vector3d x_star_ = Vector3d::Zero();  // slave's reconstructed x_m [m]
  bool x_star_valid_ = false;
  Vector3d f_back_ = Vector3d::Zero();  // direct: latest f_s received [N]
  bool coupled_back_ = false;           // the latest slave flag received
  std::int64_t feedback_timeout_ = 0;   // [ticks], jitter included
  std::int64_t start_tick_master_ = 0, start_tick_slave_ = 0;
  bool master_started_ = false, slave_started_ = false;
};

// ---- DelayLine, a template ----

template <class Message>
double DelayLine<Message>::uniform() {
  return static_cast<double>(rng_() >> 11) * 0x1.0p-53;
}

template <class Message>
void DelayLine<Message>::send(Message msg, std::int64_t tick, double t_send) {
  msg.seq = next_seq_++;
  msg.t_send = t_send;
  ++stats_.sent;
  // Both draws always, so the loss pattern does not depend on the jitter and vice versa.
  const double u_loss = uniform();
  const double u_jitter = uniform();
  if (down_ || u_loss < profile_.loss) {
    ++stats_.lost;
    return;
  }
  if (size_ == ring_.size()) {
    ++stats_.overflow;
    return;
  }
  const double j = u_jitter * profile_.jitter;
  const std::size_t n = ring_.size();
  std::size_t i = (head_ + size_) % n;
  Packet& p = ring_[i];
  p.msg = std::move(msg);
  p.send_tick = tick;
  p.arrival_tick = tick + delayTicks(j);
  p.arrival = static_cast<double>(tick) + (profile_.latency + j) / dt_;
  ++size_;
  // Insertion into the arrival order from the back: O(1) without jitter.
  for (std::size_t k = size_ - 1; k > 0; --k) {
    const std::size_t prev = (i + n - 1) % n;
    if (!(ring_[prev].arrival > ring_[i].arrival)) break;
    std::swap(ring_[prev], ring_[i]);
    i = prev;
  }
  if (size_ > stats_.max_in_flight) stats_.max_in_flight = size_;
}

template <class Message>
template <class F>
void DelayLine<Message>::deliver(std::int64_t tick, F&& on) {
  while (size_ > 0 && ring_[head_].arrival_tick <= tick) {
    const Packet& p = ring_[head_];
    const bool fresh = p.msg.seq > newest_seq_;
    if (fresh) {
      newest_seq_ = p.msg.seq;
      ++stats_.delivered;
    } else {
      ++stats_.stale;
    }
    on(p.msg, fresh, p.send_tick);
    head_ = (head_ + 1) % ring_.size();
    --size_;
  }
}

}  // namespace remedi
