#include "remedi/sim/teleop_network.hpp"

#include <cmath>

namespace remedi::sim {

TeleopNetwork::TeleopNetwork(const ChannelParams& params)
    : master_end_(params),
      forward_(params.forward, params.dt, "ChannelParams: forward"),
      backward_(params.backward, params.dt, "ChannelParams: backward") {
  // A line delivers at most what it holds: no delivery ever grows these.
  at_master_.reserve(backward_.capacity());
  at_slave_.reserve(forward_.capacity());
}

std::int64_t TeleopNetwork::tickOf(double t) const {
  return std::llround(t / master_end_.params().dt);
}

const MasterEnd& TeleopNetwork::masterStep(double t, const MasterSample& m) {
  const std::int64_t tick = tickOf(t);
  at_master_.clear();
  backward_.deliver(
      tick, [&](const SlaveMessage& msg, bool, std::int64_t) { at_master_.push_back(msg); });
  const MasterEnd& me = master_end_.step(t, at_master_, m);
  forward_.send(master_end_.message(), tick);
  return me;
}

std::span<const MasterMessage> TeleopNetwork::toSlave(double t) {
  // With zero latency a message arrives within its tick: the PC, which runs after the
  // master end, gets it now; its reply reaches the master end at the next masterStep().
  at_slave_.clear();
  forward_.deliver(tickOf(t),
                   [&](const MasterMessage& msg, bool, std::int64_t) { at_slave_.push_back(msg); });
  return at_slave_;
}

void TeleopNetwork::fromSlave(double t, const SlaveMessage& reply) {
  backward_.send(reply, tickOf(t));
}

}  // namespace remedi::sim
