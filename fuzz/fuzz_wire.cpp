// libFuzzer target: arbitrary bytes through both decoders, both protocol versions, with and
// without the pre-shared key. Anything that decodes must re-encode to exactly the same
// bytes (the decoders accept one encoding per value: reserved bytes zero, no unknown
// flags, finite doubles; with a key, a MAC only the key makes) and decode again to the
// same fields.
//
// The first input byte selects a mode: bit 0 set = the rest is taken as is; clear = the
// rest gets a correct CRC (and, with bit 1, MAC) trailer first when it has a message's
// size, so that the field checks and the round trip are reached, not only the CRC and MAC
// checks. Bit 1: decode (and reseal) with the fixed key bytes 0, 1, ..., 31 (the seeds
// with a MAC were made with it, in Python: fuzz/seeds/*_mac).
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

LinkKey fuzzKey() {
  LinkKey k;
  for (std::size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<std::uint8_t>(i);
  return k;
}

template <typename Vector>
bool bitEqual(const Vector& a, const Vector& b) {
  for (int i = 0; i < a.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

void putU32(std::uint8_t* p, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

// A correct CRC (and MAC) for a datagram of one of the message sizes; false otherwise.
bool reseal(std::span<std::uint8_t> bytes, const LinkKey* key) {
  const std::size_t n = bytes.size();
  const bool mac = n == kCommandSizeV2Auth || n == kStateSizeV2Auth;
  if (n != kCommandSize && n != kStateSize && n != kCommandSizeV2 && n != kStateSizeV2 && !mac) {
    return false;
  }
  const std::size_t base = mac ? n - kMacSize : n;
  putU32(bytes.data() + base - kCrcSize, crc32(bytes.first(base - kCrcSize)));
  if (mac && key != nullptr) {
    linkMac(*key, bytes.first(base),
            std::span<std::uint8_t, kMacSize>(bytes.data() + base, kMacSize));
  }
  return true;
}

FrameHeader headerOf(const FrameInfo& info) {
  FrameHeader h;
  h.flags = info.flags;
  h.session = info.session;
  h.nonce = info.nonce;
  h.tick = info.tick;
  return h;
}

void commandRoundTrip(std::span<const std::uint8_t> in, const LinkKey* key) {
  JointsCommand c;
  FrameInfo info;
  if (decodeCommand(in, c, &info, key) != DecodeResult::kOk) return;
  std::array<std::uint8_t, kMaxDatagramSize> out{};
  std::size_t n = 0;
  if (info.version == kVersion1) {
    require(key == nullptr && in.size() == kCommandSize && info.session == 0 && info.nonce == 0);
    n = encodeCommand(c, info.tick, std::span<std::uint8_t, kCommandSize>(out.data(), kCommandSize),
                      info.flags);
  } else {
    require(in.size() == (key ? kCommandSizeV2Auth : kCommandSizeV2));
    require(((info.flags & link_flags::kAuthenticated) != 0) == (key != nullptr));
    n = encodeCommandFrame(c, headerOf(info), out, key);
  }
  require(n == in.size() && std::equal(in.begin(), in.end(), out.begin()));
  JointsCommand again;
  FrameInfo info2;
  require(decodeCommand(std::span<const std::uint8_t>(out.data(), n), again, &info2, key) ==
          DecodeResult::kOk);
  require(again.sequence == c.sequence && again.c_js == c.c_js && again.features == c.features);
  require(bitEqual(again.q_sd, c.q_sd) && bitEqual(again.dq_ff, c.dq_ff));
  require(info2.tick == info.tick && info2.flags == info.flags && info2.sequence == c.sequence &&
          info2.version == info.version && info2.session == info.session &&
          info2.nonce == info.nonce);
  // Without the key (or with it, for a frame without a MAC) it is not authentic.
  JointsCommand other;
  if (key != nullptr) {
    require(decodeCommand(std::span<const std::uint8_t>(out.data(), n), other) ==
            DecodeResult::kBadAuth);
  } else if (info.version == kVersion2) {
    const LinkKey k = fuzzKey();
    require(decodeCommand(std::span<const std::uint8_t>(out.data(), n), other, nullptr, &k) ==
            DecodeResult::kBadAuth);
  }
}

void stateRoundTrip(std::span<const std::uint8_t> in, const LinkKey* key) {
  JointsState s;
  FrameInfo info;
  if (decodeState(in, s, &info, key) != DecodeResult::kOk) return;
  std::array<std::uint8_t, kMaxDatagramSize> out{};
  std::size_t n = 0;
  if (info.version == kVersion1) {
    require(key == nullptr && in.size() == kStateSize && info.session == 0 && info.nonce == 0);
    n = encodeState(s, info.sequence, std::span<std::uint8_t, kStateSize>(out.data(), kStateSize),
                    info.flags);
  } else {
    require(in.size() == (key ? kStateSizeV2Auth : kStateSizeV2));
    n = encodeStateFrame(s, info.sequence, headerOf(info), out, key);
  }
  require(n == in.size() && std::equal(in.begin(), in.end(), out.begin()));
  JointsState again;
  FrameInfo info2;
  require(decodeState(std::span<const std::uint8_t>(out.data(), n), again, &info2, key) ==
          DecodeResult::kOk);
  require(again.sequence_echo == s.sequence_echo && again.board_tick == s.board_tick &&
          again.c_js == s.c_js && again.joint_flags == s.joint_flags &&
          again.digital_inputs == s.digital_inputs && again.ft.counter == s.ft.counter &&
          again.ft.status == s.ft.status);
  require(bitEqual(again.q_s, s.q_s) && bitEqual(again.dq_s, s.dq_s) &&
          bitEqual(again.tau_d, s.tau_d) && bitEqual(again.ft.wrench_ft, s.ft.wrench_ft));
  require(info2.sequence == info.sequence && info2.flags == info.flags &&
          info2.tick == s.board_tick && info2.version == info.version &&
          info2.session == info.session && info2.nonce == info.nonce);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool as_is = (data[0] & 1u) != 0;
  static const LinkKey kKey = fuzzKey();
  const LinkKey* key = (data[0] & 2u) != 0 ? &kKey : nullptr;
  std::span<const std::uint8_t> in(data + 1, size - 1);
  std::array<std::uint8_t, kMaxDatagramSize> buffer{};
  if (!as_is && in.size() <= buffer.size()) {
    std::copy(in.begin(), in.end(), buffer.begin());
    if (reseal(std::span<std::uint8_t>(buffer.data(), in.size()), key)) {
      in = std::span<const std::uint8_t>(buffer.data(), in.size());
    }
  }
  commandRoundTrip(in, key);
  stateRoundTrip(in, key);
  return 0;
}
