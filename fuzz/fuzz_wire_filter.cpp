// libFuzzer target for the sequence filter (hal/src/wire_filter.cpp): the input is a sequence
// of datagram sequence numbers (4 bytes each, little endian; a first byte 0xFF before one
// resets the filter, as a reconnect does; 0xFE followed by 4 bytes sets the forward window).
// Each verdict is checked against serial-number arithmetic written out here, independently:
// with d = (s - last) mod 2^32, accepted iff the filter is unarmed or d in [1, window];
// d = 0 is a duplicate, d >= 2^31 stale, d in (window, 2^31) beyond the window; each
// refusal counted by reason.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "remedi/hal/wire_filter.hpp"

using namespace remedi::hal::wire;

namespace {

std::uint32_t getU32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  SequenceFilter f;
  RejectCounters rejects;
  bool armed = false;
  std::uint32_t last = 0, window = 0x7FFFFFFFu;
  std::uint64_t duplicates = 0, stale = 0, beyond = 0;
  for (std::size_t i = 0; i < size;) {
    if (data[i] == 0xFF) {
      f.reset();
      armed = false;
      ++i;
      continue;
    }
    if (data[i] == 0xFE) {
      if (i + 5 > size) break;
      const std::uint32_t w = getU32(data + i + 1);
      f.setWindow(w);
      window = w < 1 ? 1u : (w > 0x7FFFFFFFu ? 0x7FFFFFFFu : w);
      if (f.window() != window) std::abort();
      i += 5;
      continue;
    }
    if (i + 4 > size) break;
    const std::uint32_t s = getU32(data + i);
    i += 4;
    const std::uint32_t d = s - last;  // mod 2^32
    SequenceVerdict expected = SequenceVerdict::kAccept;
    if (armed && d == 0) expected = SequenceVerdict::kDuplicate;
    if (armed && d >= 0x80000000u) expected = SequenceVerdict::kStale;
    if (armed && d > window && d < 0x80000000u) expected = SequenceVerdict::kWindow;
    if (f.check(s) != expected) std::abort();
    if (f.accept(s, &rejects) != expected) std::abort();
    if (expected == SequenceVerdict::kAccept) {
      if (f.lastGap() != (armed ? d - 1 : 0)) std::abort();
      armed = true;
      last = s;
    } else {
      ++(expected == SequenceVerdict::kDuplicate ? duplicates
         : expected == SequenceVerdict::kStale   ? stale
                                                 : beyond);
    }
    if (f.armed() != armed || (armed && f.last() != last)) std::abort();
  }
  if (rejects[RejectReason::kDuplicate] != duplicates || rejects[RejectReason::kStale] != stale ||
      rejects[RejectReason::kWindow] != beyond || rejects.total() != duplicates + stale + beyond) {
    std::abort();
  }
  return 0;
}
