// Sequence and validity filtering shared by both ends of the UDP link: drops stale and
// duplicate sequence numbers (serial-number arithmetic, so the 32-bit counter may wrap)
// and counts every dropped datagram by reason. Allocation-free.
#pragma once

#include <array>
#include <cstdint>

#include "remedi/hal/wire.hpp"

namespace remedi::hal::wire {

/// Why a received datagram was dropped.
enum class RejectReason : std::uint8_t {
  kWrongSize = 0,
  kBadMagic,
  kBadVersion,
  kBadType,
  kBadCrc,
  kBadValue,
  kDuplicate,    ///< same sequence as the last accepted one
  kStale,        ///< older than the last accepted one
  kForeignPeer,  ///< from an address or port other than the peer's
  kNoSession,    ///< valid, but no session is open (board: no link start yet; PC: not linked)
};
inline constexpr int kNumRejectReasons = 10;
const char* toString(RejectReason r);
/// The reason for a failed decode (r must not be kOk).
RejectReason rejectReason(DecodeResult r);

/// Dropped datagrams by reason.
struct RejectCounters {
  std::array<std::uint64_t, kNumRejectReasons> by_reason{};
  void count(RejectReason r) { ++by_reason[static_cast<std::size_t>(r)]; }
  std::uint64_t operator[](RejectReason r) const { return by_reason[static_cast<std::size_t>(r)]; }
  std::uint64_t total() const;
};

enum class SequenceVerdict : std::uint8_t { kAccept, kDuplicate, kStale };

/// Accepts a sequence number only if it is newer than the last accepted one. "Newer" is
/// serial-number arithmetic on 32 bits: s is newer than last when (s - last) mod 2^32 is
/// in [1, 2^31 - 1], so 0 follows 0xFFFFFFFF. A forward jump (lost datagrams) is accepted
/// and reported as a gap.
class SequenceFilter {
 public:
  /// Forgets the last sequence: the next one is accepted whatever it is.
  void reset() { armed_ = false; }
  /// Classifies without remembering.
  SequenceVerdict check(std::uint32_t sequence) const;
  /// Classifies; an accepted sequence becomes the last one. Counts duplicates and stale
  /// ones into `rejects` when given.
  SequenceVerdict accept(std::uint32_t sequence, RejectCounters* rejects = nullptr);

  bool armed() const { return armed_; }
  std::uint32_t last() const { return last_; }
  /// Sequence numbers skipped by the last accepted one (0 when it was last + 1 or the first).
  std::uint32_t lastGap() const { return last_gap_; }

 private:
  std::uint32_t last_ = 0;
  std::uint32_t last_gap_ = 0;
  bool armed_ = false;
};

/// (a - b) as a signed distance on the 32-bit circle: > 0 when a is newer than b.
inline std::int32_t serialDistance(std::uint32_t a, std::uint32_t b) {
  return static_cast<std::int32_t>(a - b);
}

}  // namespace remedi::hal::wire
