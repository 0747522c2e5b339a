// Sequence and validity filtering shared by both ends of the UDP link: drops stale and
// duplicate sequence numbers and forward jumps beyond a window (serial-number arithmetic,
// so the 32-bit counter may wrap) and counts every dropped datagram by reason.
// Allocation-free.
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
  kDuplicate,        ///< same sequence as the last accepted one
  kStale,            ///< older than the last accepted one
  kForeignPeer,      ///< from an address or port other than the peer's
  kNoSession,        ///< valid, but no session is open (board: no link start yet; PC: not linked)
  kBadAuth,          ///< no MAC or a wrong one (with a key), or a MAC without a key
  kWrongSession,     ///< v2: another session id than the session's (or another version)
  kPreviousSession,  ///< v2: the previous session's id: a datagram of a session that ended
  kWindow,           ///< newer, but further ahead of the last accepted one than the window
  kSessionBusy,      ///< board: a link start while a session is open (it must end first)
};
inline constexpr int kNumRejectReasons = 15;
const char* toString(RejectReason r);
/// The reason's class in the link statistics (`remedi emulate --stats`): "malformed",
/// "crc", "auth", "foreign", "stale", "replay" or "window".
const char* category(RejectReason r);
/// The reason for a failed decode (r must not be kOk).
RejectReason rejectReason(DecodeResult r);

/// Dropped datagrams by reason.
struct RejectCounters {
  std::array<std::uint64_t, kNumRejectReasons> by_reason{};
  void count(RejectReason r) { ++by_reason[static_cast<std::size_t>(r)]; }
  std::uint64_t operator[](RejectReason r) const { return by_reason[static_cast<std::size_t>(r)]; }
  std::uint64_t total() const;
};

enum class SequenceVerdict : std::uint8_t { kAccept, kDuplicate, kStale, kWindow };

/// Accepts a sequence number only if it is newer than the last accepted one and at most
/// `window` ahead of it. "Newer" is serial-number arithmetic on 32 bits: s is newer than
/// last when d = (s - last) mod 2^32 is in [1, 2^31 - 1], so 0 follows 0xFFFFFFFF; it is
/// accepted when d <= window (a forward jump within it is lost datagrams, reported as a
/// gap), refused as kWindow beyond.
class SequenceFilter {
 public:
  /// The largest forward jump serial arithmetic allows: no window.
  static constexpr std::uint32_t kNoWindow = 0x7FFFFFFFu;
  explicit SequenceFilter(std::uint32_t window = kNoWindow) { setWindow(window); }
  /// 1 .. kNoWindow (clamped).
  void setWindow(std::uint32_t window) {
    window_ = window < 1 ? 1u : (window > kNoWindow ? kNoWindow : window);
  }
  std::uint32_t window() const { return window_; }
  /// Forgets the last sequence: the next one is accepted whatever it is.
  void reset() { armed_ = false; }
  /// Classifies without remembering.
  SequenceVerdict check(std::uint32_t sequence) const;
  /// Classifies; an accepted sequence becomes the last one. Counts duplicates, stale ones
  /// and jumps beyond the window into `rejects` when given.
  SequenceVerdict accept(std::uint32_t sequence, RejectCounters* rejects = nullptr);

  bool armed() const { return armed_; }
  std::uint32_t last() const { return last_; }
  /// Sequence numbers skipped by the last accepted one (0 when it was last + 1 or the first).
  std::uint32_t lastGap() const { return last_gap_; }

 private:
  std::uint32_t last_ = 0;
  std::uint32_t last_gap_ = 0;
  std::uint32_t window_ = kNoWindow;
  bool armed_ = false;
};

/// (a - b) as a signed distance on the 32-bit circle: > 0 when a is newer than b.
inline std::int32_t serialDistance(std::uint32_t a, std::uint32_t b) {
  return static_cast<std::int32_t>(a - b);
}

}  // namespace remedi::hal::wire
