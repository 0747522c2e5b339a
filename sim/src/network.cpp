#include "remedi/sim/network.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "remedi/controller/param_check.hpp"
#include "remedi/controller/teleop_link.hpp"

namespace remedi::sim {

std::int64_t delayTicks(const LinkProfile& profile, double j, double dt) {
  // The first tick at or after the arrival (the tolerance absorbs the rounding of
  // latency / dt, e.g. 0.1 / 0.001 = 100.00000000000001).
  return static_cast<std::int64_t>(std::ceil((profile.latency + j) / dt - 1e-9));
}

template <class Message>
DelayLine<Message>::DelayLine(const LinkProfile& profile, double dt, const char* name,
                              int sends_per_tick)
    : profile_(profile), dt_(dt), rng_(profile.seed) {
  const std::string n(name);
  requireParam(std::isfinite(dt) && dt > 0.0, n + ".dt", "> 0 s", dt);
  requireParam(std::isfinite(profile.latency) && profile.latency >= 0.0, n + ".latency", ">= 0 s",
               profile.latency);
  requireParam(std::isfinite(profile.jitter) && profile.jitter >= 0.0, n + ".jitter", ">= 0 s",
               profile.jitter);
  requireParam(profile.loss >= 0.0 && profile.loss <= 1.0, n + ".loss", "in [0, 1]", profile.loss);
  requireParam(sends_per_tick >= 1, n + ".sends_per_tick", ">= 1", sends_per_tick);
  // At most one message per send for each tick of the longest delay, plus the tick itself.
  const auto most = static_cast<std::size_t>(delayTicks(profile.jitter) + 2);
  ring_.resize(most * static_cast<std::size_t>(sends_per_tick));
}

template class DelayLine<MasterMessage>;
template class DelayLine<SlaveMessage>;

}  // namespace remedi::sim
