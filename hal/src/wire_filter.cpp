#include "remedi/hal/wire_filter.hpp"

namespace remedi::hal::wire {

const char* toString(RejectReason r) {
  switch (r) {
    case RejectReason::kWrongSize:
      return "wrong_size";
    case RejectReason::kBadMagic:
      return "bad_magic";
    case RejectReason::kBadVersion:
      return "bad_version";
    case RejectReason::kBadType:
      return "bad_type";
    case RejectReason::kBadCrc:
      return "bad_crc";
    case RejectReason::kBadValue:
      return "bad_value";
    case RejectReason::kDuplicate:
      return "duplicate";
    case RejectReason::kStale:
      return "stale";
    case RejectReason::kForeignPeer:
      return "foreign_peer";
    case RejectReason::kNoSession:
      return "no_session";
    case RejectReason::kBadAuth:
      return "bad_auth";
    case RejectReason::kWrongSession:
      return "wrong_session";
    case RejectReason::kPreviousSession:
      return "previous_session";
    case RejectReason::kWindow:
      return "window";
    case RejectReason::kSessionBusy:
      return "session_busy";
  }
  return "unknown";
}

const char* category(RejectReason r) {
  switch (r) {
    case RejectReason::kWrongSize:
    case RejectReason::kBadMagic:
    case RejectReason::kBadVersion:
    case RejectReason::kBadType:
    case RejectReason::kBadValue:
      return "malformed";
    case RejectReason::kBadCrc:
      return "crc";
    case RejectReason::kBadAuth:
      return "auth";
    case RejectReason::kForeignPeer:
    case RejectReason::kNoSession:
    case RejectReason::kWrongSession:
    case RejectReason::kSessionBusy:
      return "foreign";
    case RejectReason::kStale:
      return "stale";
    case RejectReason::kDuplicate:
    case RejectReason::kPreviousSession:
      return "replay";
    case RejectReason::kWindow:
      return "window";
  }
  return "malformed";
}

RejectReason rejectReason(DecodeResult r) {
  switch (r) {
    case DecodeResult::kWrongSize:
      return RejectReason::kWrongSize;
    case DecodeResult::kBadMagic:
      return RejectReason::kBadMagic;
    case DecodeResult::kBadVersion:
      return RejectReason::kBadVersion;
    case DecodeResult::kBadType:
      return RejectReason::kBadType;
    case DecodeResult::kBadCrc:
      return RejectReason::kBadCrc;
    case DecodeResult::kBadAuth:
      return RejectReason::kBadAuth;
    case DecodeResult::kBadValue:
    case DecodeResult::kOk:
      break;  // kOk is a caller bug; count it as a bad value
  }
  return RejectReason::kBadValue;
}

std::uint64_t RejectCounters::total() const {
  std::uint64_t sum = 0;
  for (auto n : by_reason) sum += n;
  return sum;
}

SequenceVerdict SequenceFilter::check(std::uint32_t sequence) const {
  if (!armed_) return SequenceVerdict::kAccept;
  const std::int32_t d = serialDistance(sequence, last_);
  if (d == 0) return SequenceVerdict::kDuplicate;
  // d == INT32_MIN (exactly half the circle away) is ambiguous: treated as stale.
  if (d < 0) return SequenceVerdict::kStale;
  return static_cast<std::uint32_t>(d) <= window_ ? SequenceVerdict::kAccept
                                                  : SequenceVerdict::kWindow;
}

SequenceVerdict SequenceFilter::accept(std::uint32_t sequence, RejectCounters* rejects) {
  const SequenceVerdict v = check(sequence);
  switch (v) {
    case SequenceVerdict::kAccept:
      last_gap_ = armed_ ? sequence - last_ - 1u : 0u;
      last_ = sequence;
      armed_ = true;
      break;
    case SequenceVerdict::kDuplicate:
      if (rejects != nullptr) rejects->count(RejectReason::kDuplicate);
      break;
    case SequenceVerdict::kStale:
      if (rejects != nullptr) rejects->count(RejectReason::kStale);
      break;
    case SequenceVerdict::kWindow:
      if (rejects != nullptr) rejects->count(RejectReason::kWindow);
      break;
  }
  return v;
}

}  // namespace remedi::hal::wire
