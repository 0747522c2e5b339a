// libFuzzer target for the sequence filter (hal/src/wire_filter.cpp): the input is a sequence
// of datagram sequence numbers (4 bytes each, little endian; a first byte 0xFF before one
// resets the filter, as a reconnect does). Each verdict is checked against serial-number
// arithmetic written out here, independently: accepted iff the filter is unarmed or
// (s - last) mod 2^32 is in [1, 2^31 - 1]; duplicates and stale ones counted by reason.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "remedi/hal/wire_filter.hpp"

using namespace remedi::hal::wire;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  SequenceFilter f;
  RejectCounters rejects;
  bool armed = false;
  std::uint32_t last = 0;
  std::uint64_t duplicates = 0, stale = 0;
  for (std::size_t i = 0; i < size;) {
    if (data[i] == 0xFF) {
      f.reset();
      armed = false;
      ++i;
      continue;
    }
    if (i + 4 > size) break;
    const std::uint32_t s = static_cast<std::uint32_t>(data[i]) |
                            static_cast<std::uint32_t>(data[i + 1]) << 8 |
                            static_cast<std::uint32_t>(data[i + 2]) << 16 |
                            static_cast<std::uint32_t>(data[i + 3]) << 24;
    i += 4;
    const std::uint32_t d = s - last;  // mod 2^32
    SequenceVerdict expected = SequenceVerdict::kAccept;
    if (armed && d == 0) expected = SequenceVerdict::kDuplicate;
    if (armed && d >= 0x80000000u) expected = SequenceVerdict::kStale;
    if (f.check(s) != expected) std::abort();
    if (f.accept(s, &rejects) != expected) std::abort();
    if (expected == SequenceVerdict::kAccept) {
      if (f.lastGap() != (armed ? d - 1 : 0)) std::abort();
      armed = true;
      last = s;
    } else {
      ++(expected == SequenceVerdict::kDuplicate ? duplicates : stale);
    }
    if (f.armed() != armed || (armed && f.last() != last)) std::abort();
  }
  if (rejects.total() != duplicates + stale) std::abort();
  return 0;
}
