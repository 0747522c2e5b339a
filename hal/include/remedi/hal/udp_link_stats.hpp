// Link statistics of the UDP JointsController client: counters and a fixed-size
// round-trip-time histogram from which p50/p99 are read without allocation.
#pragma once

#include <array>
#include <cstdint>

#include "remedi/hal/wire_filter.hpp"

namespace remedi::hal {

/// Round-trip times in fixed bins: 1 us wide below 1 ms, 100 us wide from 1 ms to 100 ms,
/// then one overflow bin. Min, max and mean are exact; percentiles are bin upper edges
/// (at most 1 us or 100 us high), clamped to the maximum.
class RttHistogram {
 public:
  static constexpr int kFineBins = 1000;   // [0, 1 ms) in 1 us
  static constexpr int kCoarseBins = 990;  // [1 ms, 100 ms) in 100 us
  static constexpr int kNumBins = kFineBins + kCoarseBins + 1;

  void add(std::int64_t rtt_ns);
  void reset() { *this = RttHistogram(); }

  std::uint64_t count() const { return count_; }
  double minSeconds() const;   ///< [s], 0 when empty
  double maxSeconds() const;   ///< [s], 0 when empty
  double meanSeconds() const;  ///< [s], 0 when empty
  /// The p-quantile, p in [0, 1] [s]; 0 when empty.
  double percentileSeconds(double p) const;
  std::uint64_t bin(int i) const { return bins_[static_cast<std::size_t>(i)]; }

 private:
  std::array<std::uint64_t, kNumBins> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t min_ns_ = 0;
  std::int64_t max_ns_ = 0;
  double sum_ns_ = 0.0;
};

/// What the PC-side client counted since configure() (or resetStats()).
struct UdpLinkStats {
  std::uint64_t sent = 0;           ///< command datagrams sent (link starts included)
  std::uint64_t send_failures = 0;  ///< sends the kernel refused (buffer full): as lost
  std::uint64_t received = 0;       ///< datagrams received, valid or not
  std::uint64_t accepted = 0;       ///< valid new states
  wire::RejectCounters rejected;    ///< dropped datagrams by reason
  std::uint64_t lost = 0;           ///< commands never echoed: gaps in sequence_echo
  std::uint64_t state_gaps = 0;     ///< states never received: gaps in the state sequence
  std::uint64_t late = 0;           ///< states echoing a command older than the last sent
  std::uint64_t no_new_data = 0;    ///< read() calls that found no new valid state
  std::uint64_t timeouts = 0;       ///< times the state timeout tripped
  RttHistogram rtt;                 ///< send of a command -> receipt of its echoing state
  /// Link supervision: the most consecutive read() calls without a new state.
  std::uint64_t max_ticks_without_state = 0;
  /// The longest wall time between two read() calls that returned a new state [s].
  double max_fresh_gap_s = 0.0;
};

}  // namespace remedi::hal
