// The simulated doctor's station's side of the channel: its master end and the network to
// the PC, the two DelayLines of ChannelParams. Per tick (docs/teleoperation.md, "One tick,
// in order"): masterStep() delivers the PC's replies that are due to the master end, which
// sends the hand's sample forward; toSlave() returns the master messages that reach the PC
// this tick, for ArmController::step; the PC's reply goes back with fromSlave().
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "remedi/sim/master_end.hpp"
#include "remedi/sim/network.hpp"

namespace remedi::sim {

class TeleopNetwork {
 public:
  /// Throws std::invalid_argument on bad parameters ("ChannelParams: forward.loss: ...").
  explicit TeleopNetwork(const ChannelParams& params = {});

  /// The master end's tick at t [s] with the hand's sample (M0): the PC's replies due,
  /// then the message forward. Allocation-free.
  const MasterEnd& masterStep(double t, const MasterSample& master_M0);
  /// The master messages that reach the PC at the tick of t [s], in arrival order (valid
  /// until the next call). Allocation-free.
  std::span<const MasterMessage> toSlave(double t);
  /// The PC's reply of the tick at t [s] onto the backward link. Allocation-free.
  void fromSlave(double t, const SlaveMessage& reply);

  /// Takes both directions down (every message lost) or back up.
  void setLinkDown(bool down) {
    forward_.setDown(down);
    backward_.setDown(down);
  }

  const MasterEnd& master() const { return master_end_.state(); }
  const MasterChannelEnd& masterEnd() const { return master_end_; }
  const LinkStats& forwardStats() const { return forward_.stats(); }
  const LinkStats& backwardStats() const { return backward_.stats(); }
  const DelayLine<MasterMessage>& forwardLine() const { return forward_; }
  const DelayLine<SlaveMessage>& backwardLine() const { return backward_; }
  const ChannelParams& params() const { return master_end_.params(); }

 private:
  std::int64_t tickOf(double t) const;

  MasterChannelEnd master_end_;
  DelayLine<MasterMessage> forward_;
  DelayLine<SlaveMessage> backward_;
  std::vector<SlaveMessage> at_master_;  // this tick's deliveries, capacity of the line
  std::vector<MasterMessage> at_slave_;
};

}  // namespace remedi::sim
