// libFuzzer target: arbitrary bytes through both decoders. Anything that decodes must
// re-encode to exactly the same bytes (the decoders accept one encoding per value: reserved
// bytes zero, no unknown flags, finite doubles) and decode again to the same fields.
//
// The first input byte selects a mode: odd = the rest is taken as is; even = the rest gets
// a correct CRC trailer first when it has a message's size, so that the field checks and
// the round trip are reached, not only the CRC check.
#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

#include "remedi/hal/wire.hpp"

using namespace remedi;
using namespace remedi::hal;
using namespace remedi::hal::wire;

namespace {

// Aborts the run on a broken invariant, so libFuzzer saves the input as a crash.
void require(bool ok) {
  if (!ok) __builtin_trap();
}

template <typename Vector>
bool bitEqual(const Vector& a, const Vector& b) {
  for (int i = 0; i < a.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

void reseal(std::span<std::uint8_t> bytes) {
  const std::uint32_t c = crc32(bytes.first(bytes.size() - kCrcSize));
  for (std::size_t i = 0; i < 4; ++i) {
    bytes[bytes.size() - kCrcSize + i] = static_cast<std::uint8_t>(c >> (8 * i));
  }
}

void commandRoundTrip(std::span<const std::uint8_t> in) {
  JointsCommand c;
  FrameInfo info;
  if (decodeCommand(in, c, &info) != DecodeResult::kOk) return;
  require(in.size() == kCommandSize);
  std::array<std::uint8_t, kCommandSize> out{};
  require(encodeCommand(c, info.tick, out, info.flags) == kCommandSize);
  require(std::equal(out.begin(), out.end(), in.begin()));
  JointsCommand again;
  FrameInfo info2;
  require(decodeCommand(out, again, &info2) == DecodeResult::kOk);
  require(again.sequence == c.sequence && again.c_js == c.c_js && again.features == c.features);
  require(bitEqual(again.q_sd, c.q_sd) && bitEqual(again.dq_ff, c.dq_ff));
  require(info2.tick == info.tick && info2.flags == info.flags && info2.sequence == c.sequence);
}

void stateRoundTrip(std::span<const std::uint8_t> in) {
  JointsState s;
  FrameInfo info;
  if (decodeState(in, s, &info) != DecodeResult::kOk) return;
  require(in.size() == kStateSize);
  std::array<std::uint8_t, kStateSize> out{};
  require(encodeState(s, info.sequence, out, info.flags) == kStateSize);
  require(std::equal(out.begin(), out.end(), in.begin()));
  JointsState again;
  FrameInfo info2;
  require(decodeState(out, again, &info2) == DecodeResult::kOk);
  require(again.sequence_echo == s.sequence_echo && again.board_tick == s.board_tick &&
          again.c_js == s.c_js && again.joint_flags == s.joint_flags &&
          again.digital_inputs == s.digital_inputs && again.ft.counter == s.ft.counter &&
          again.ft.status == s.ft.status);
  require(bitEqual(again.q_s, s.q_s) && bitEqual(again.dq_s, s.dq_s) &&
          bitEqual(again.tau_d, s.tau_d) && bitEqual(again.ft.wrench_ft, s.ft.wrench_ft));
  require(info2.sequence == info.sequence && info2.flags == info.flags &&
          info2.tick == s.board_tick);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool as_is = (data[0] & 1u) != 0;
  std::span<const std::uint8_t> in(data + 1, size - 1);
  std::array<std::uint8_t, kMaxDatagramSize> buffer{};
  if (!as_is && (in.size() == kCommandSize || in.size() == kStateSize)) {
    std::copy(in.begin(), in.end(), buffer.begin());
    reseal(std::span<std::uint8_t>(buffer.data(), in.size()));
    in = std::span<const std::uint8_t>(buffer.data(), in.size());
  }
  commandRoundTrip(in);
  stateRoundTrip(in);
  return 0;
}
