// libFuzzer target for the mirror's datagram decoder (hal/src/mirror.cpp,
// docs/mirror-protocol.md): `remedi shadow` decodes whatever arrives on its port, from any
// sender, so arbitrary bytes must decode to kInvalid or to a datagram, never read out of
// bounds or hit undefined behaviour. Whatever decodes must survive the round trip: its
// re-encoding decodes again, to the same type, and encoding that gives the same bytes (the
// first encoding normalises what the layout does not carry: padding, the name's last byte).
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "remedi/hal/mirror.hpp"

using namespace remedi::hal;

namespace {

std::size_t encodeAs(mirror::Decoded d, const mirror::StartInfo& s, const mirror::TickInfo& t,
                     const mirror::EndInfo& e, std::span<std::uint8_t, mirror::kMaxSize> out) {
  switch (d) {
    case mirror::Decoded::kStart:
      return mirror::encode(s, out);
    case mirror::Decoded::kTick:
      return mirror::encode(t, out);
    case mirror::Decoded::kEnd:
      return mirror::encode(e, out);
    case mirror::Decoded::kInvalid:
      break;
  }
  std::abort();
}

std::size_t expectedSize(mirror::Decoded d) {
  switch (d) {
    case mirror::Decoded::kStart:
      return mirror::kStartSize;
    case mirror::Decoded::kTick:
      return mirror::kTickSize;
    case mirror::Decoded::kEnd:
      return mirror::kEndSize;
    case mirror::Decoded::kInvalid:
      break;
  }
  return 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mirror::StartInfo start;
  mirror::TickInfo tick;
  mirror::EndInfo end;
  const mirror::Decoded d =
      mirror::decode(std::span<const std::uint8_t>(data, size), start, tick, end);
  if (d == mirror::Decoded::kInvalid) return 0;
  if (size != expectedSize(d)) std::abort();  // decoded from a datagram of the wrong size

  std::array<std::uint8_t, mirror::kMaxSize> first{}, second{};
  const std::size_t n1 = encodeAs(d, start, tick, end, first);
  if (n1 != size) std::abort();
  mirror::StartInfo start2;
  mirror::TickInfo tick2;
  mirror::EndInfo end2;
  const mirror::Decoded d2 =
      mirror::decode(std::span<const std::uint8_t>(first.data(), n1), start2, tick2, end2);
  if (d2 != d) std::abort();  // an encoding the decoder refuses, or reads as another type
  const std::size_t n2 = encodeAs(d2, start2, tick2, end2, second);
  if (n2 != n1 || std::memcmp(first.data(), second.data(), n1) != 0) std::abort();
  return 0;
}
