// The simulated network between the doctor's station and the arm's PC (paper section 2,
// Fig. 2; ref. [14]): one DelayLine per direction with a constant latency, jitter, loss and
// the reordering that jitter causes, from a seeded profile (std::mt19937_64, deterministic
// on every platform), on the 1 ms grid; fixed-capacity queues preallocated at set-up. The
// line carries messages as their sender stamped them (seq, t_send) and only delays, loses
// and reorders them. Parameters: sim/network_params.hpp; docs/teleoperation.md.
#pragma once

#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "remedi/sim/network_params.hpp"

namespace remedi::sim {

/// Delay in ticks of a message whose extra delay is j [s]: latency + j on the tick grid of
/// period dt [s], the first tick at or after the arrival.
std::int64_t delayTicks(const LinkProfile& profile, double j, double dt);

/// A delay line of one direction: loses, delays and delivers messages on the tick grid.
/// Message must have `std::uint32_t seq` (stamped by the sender, 1, 2, ...).
template <class Message>
class DelayLine {
 public:
  /// Throws std::invalid_argument on a bad profile or dt; preallocates for the most
  /// messages that can be in flight at one send per tick, `sends_per_tick` times over.
  DelayLine(const LinkProfile& profile, double dt, const char* name, int sends_per_tick = 2);

  /// Sends `msg` at tick `tick`. Allocation-free: a full queue drops the message and
  /// counts it.
  void send(Message msg, std::int64_t tick);

  /// Delivers every message due by `tick`, in arrival order, as on(const Message&, bool
  /// fresh, std::int64_t send_tick); fresh = newer than every message delivered before
  /// (what the receiver will find from seq; counted in stats()).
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
  std::int64_t delayTicks(double j) const { return sim::delayTicks(profile_, j, dt_); }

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
  std::uint32_t newest_seq_ = 0;
  LinkStats stats_;
};

// ---- DelayLine, a template ----

template <class Message>
double DelayLine<Message>::uniform() {
  return static_cast<double>(rng_() >> 11) * 0x1.0p-53;
}

template <class Message>
void DelayLine<Message>::send(Message msg, std::int64_t tick) {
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

}  // namespace remedi::sim
