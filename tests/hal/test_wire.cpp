// The wire format: CRC-32, bit-exact round trips, the documented byte layout, and every
// rejection reason of the decoders and of the sequence filter.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <span>
#include <string_view>
#include <vector>

#include <catch2/catch.hpp>

#include "remedi/hal/udp_link_stats.hpp"
#include "remedi/hal/wire.hpp"
#include "remedi/hal/wire_filter.hpp"

using namespace remedi;
using namespace remedi::hal;
using namespace remedi::hal::wire;

namespace {

// Any finite double, from random bit patterns (so subnormals, -0 and huge values occur).
double randomFinite(std::mt19937_64& rng) {
  for (;;) {
    const double d = std::bit_cast<double>(rng());
    if (std::isfinite(d)) return d;
  }
}

template <int N>
void fillRandom(Eigen::Matrix<double, N, 1>& v, std::mt19937_64& rng) {
  for (int i = 0; i < N; ++i) v[i] = randomFinite(rng);
}

template <int N>
bool bitEqual(const Eigen::Matrix<double, N, 1>& a, const Eigen::Matrix<double, N, 1>& b) {
  for (int i = 0; i < N; ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  }
  return true;
}

JointsCommand randomCommand(std::mt19937_64& rng) {
  JointsCommand c;
  c.sequence = static_cast<std::uint32_t>(rng());
  c.c_js = static_cast<JointSpaceCommand>(rng() % kNumJointSpaceCommands);
  fillRandom(c.q_sd, rng);
  fillRandom(c.dq_ff, rng);
  c.features = static_cast<std::uint8_t>(rng() & 0x07u);
  return c;
}

JointsState randomState(std::mt19937_64& rng) {
  JointsState s;
  s.sequence_echo = static_cast<std::uint32_t>(rng());
  s.board_tick = rng();
  s.c_js = static_cast<JointSpaceCommand>(rng() % kNumJointSpaceCommands);
  fillRandom(s.q_s, rng);
  fillRandom(s.dq_s, rng);
  fillRandom(s.tau_d, rng);
  for (auto& f : s.joint_flags) f = static_cast<std::uint16_t>(rng());
  s.digital_inputs = static_cast<std::uint32_t>(rng());
  fillRandom(s.ft.wrench_ft, rng);
  s.ft.counter = static_cast<std::uint32_t>(rng());
  s.ft.status = static_cast<std::uint8_t>(rng());
  return s;
}

// Recomputes the CRC trailer after a test edited a field.
template <std::size_t N>
void reseal(std::array<std::uint8_t, N>& bytes) {
  const std::uint32_t c = crc32(std::span<const std::uint8_t>(bytes.data(), N - kCrcSize));
  for (int i = 0; i < 4; ++i) bytes[N - kCrcSize + i] = static_cast<std::uint8_t>(c >> (8 * i));
}

template <std::size_t N>
void putDouble(std::array<std::uint8_t, N>& bytes, std::size_t at, double v) {
  const auto u = std::bit_cast<std::uint64_t>(v);
  for (int i = 0; i < 8; ++i) bytes[at + i] = static_cast<std::uint8_t>(u >> (8 * i));
}

// What flipping a byte at `at` must give: the header checks come before the CRC.
DecodeResult expectedForFlip(std::size_t at) {
  if (at < 4) return DecodeResult::kBadMagic;
  if (at < 6) return DecodeResult::kBadVersion;
  if (at == 6) return DecodeResult::kBadType;
  return DecodeResult::kBadCrc;
}

}  // namespace

TEST_CASE("CRC-32 matches the IEEE 802.3 check value", "[wire]") {
  constexpr std::string_view kCheck = "123456789";
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(kCheck.data());
  CHECK(crc32(std::span<const std::uint8_t>(bytes, kCheck.size())) == 0xCBF43926u);
  CHECK(crc32(std::span<const std::uint8_t>()) == 0u);
  const std::array<std::uint8_t, 4> zeros{};
  CHECK(crc32(zeros) == 0x2144DF1Cu);  // CRC-32 of four zero bytes
}

TEST_CASE("Commands round-trip bit-exactly", "[wire]") {
  std::mt19937_64 rng(1);
  std::array<std::uint8_t, kCommandSize> bytes{};
  for (int n = 0; n < 2000; ++n) {
    const JointsCommand in = randomCommand(rng);
    const std::uint64_t tick = rng();
    const std::uint8_t flags = static_cast<std::uint8_t>(rng() & link_flags::kKnownV1);
    REQUIRE(encodeCommand(in, tick, bytes, flags) == kCommandSize);
    JointsCommand out;
    FrameInfo info;
    REQUIRE(decodeCommand(bytes, out, &info) == DecodeResult::kOk);
    CHECK(out.sequence == in.sequence);
    CHECK(out.c_js == in.c_js);
    CHECK(out.features == in.features);
    CHECK(bitEqual(out.q_sd, in.q_sd));
    CHECK(bitEqual(out.dq_ff, in.dq_ff));
    CHECK(info.sequence == in.sequence);
    CHECK(info.tick == tick);
    CHECK(info.flags == flags);
  }
}

TEST_CASE("States round-trip bit-exactly", "[wire]") {
  std::mt19937_64 rng(2);
  std::array<std::uint8_t, kStateSize> bytes{};
  for (int n = 0; n < 2000; ++n) {
    const JointsState in = randomState(rng);
    const auto sequence = static_cast<std::uint32_t>(rng());
    REQUIRE(encodeState(in, sequence, bytes) == kStateSize);
    JointsState out;
    FrameInfo info;
    REQUIRE(decodeState(bytes, out, &info) == DecodeResult::kOk);
    CHECK(out.sequence_echo == in.sequence_echo);
    CHECK(out.board_tick == in.board_tick);
    CHECK(out.c_js == in.c_js);
    CHECK(bitEqual(out.q_s, in.q_s));
    CHECK(bitEqual(out.dq_s, in.dq_s));
    CHECK(bitEqual(out.tau_d, in.tau_d));
    CHECK(out.joint_flags == in.joint_flags);
    CHECK(out.digital_inputs == in.digital_inputs);
    CHECK(bitEqual(out.ft.wrench_ft, in.ft.wrench_ft));
    CHECK(out.ft.counter == in.ft.counter);
    CHECK(out.ft.status == in.ft.status);
    CHECK(info.sequence == sequence);
    CHECK(info.tick == in.board_tick);
    CHECK(info.flags == 0);
  }
}

TEST_CASE("The byte layout is the documented one", "[wire]") {
  JointsCommand c;
  c.sequence = 0x11223344u;
  c.c_js = JointSpaceCommand::kTrack;
  c.features = features::kDefault;
  c.q_sd[0] = 1.0;
  c.dq_ff[6] = -2.0;
  std::array<std::uint8_t, kCommandSize> b{};
  encodeCommand(c, 0x0102030405060708u, b, link_flags::kLinkStart);
  const std::vector<std::uint8_t> header(b.begin(), b.begin() + 24);
  CHECK(header == std::vector<std::uint8_t>{'R', 'M', 'J', 'C', 1, 0, 1, 1, 0x44, 0x33, 0x22, 0x11,
                                            0,   0,   0,   0,   8, 7, 6, 5, 4,    3,    2,    1});
  CHECK(b[24] == 3);
  CHECK(b[25] == 3);
  // 1.0 = 0x3FF0000000000000, little-endian at q_sd[0].
  CHECK(std::vector<std::uint8_t>(b.begin() + 32, b.begin() + 40) ==
        std::vector<std::uint8_t>{0, 0, 0, 0, 0, 0, 0xF0, 0x3F});
  CHECK(b[88 + 48 + 7] == 0xC0);  // -2.0 = 0xC000000000000000 at dq_ff[6]
  const std::uint32_t crc = crc32(std::span<const std::uint8_t>(b.data(), 144));
  CHECK(b[144] == (crc & 0xFFu));
  CHECK(b[147] == (crc >> 24));

  JointsState s;
  s.sequence_echo = 7;
  s.joint_flags[6] = 0xABCD;
  s.ft.counter = 0x01020304u;
  std::array<std::uint8_t, kStateSize> t{};
  encodeState(s, 9, t);
  CHECK(t[6] == 2);
  CHECK(t[8] == 9);
  CHECK(t[24] == 7);
  CHECK(t[36] == 4);
  CHECK(t[39] == 1);
  CHECK(t[256 + 12] == 0xCD);
  CHECK(t[256 + 13] == 0xAB);
}

TEST_CASE("Datagrams of the wrong size are rejected", "[wire]") {
  std::mt19937_64 rng(3);
  std::array<std::uint8_t, kStateSize + 64> big{};
  encodeState(randomState(rng), 1, std::span<std::uint8_t, kStateSize>(big.data(), kStateSize));
  std::array<std::uint8_t, kCommandSize + 64> cmd{};
  encodeCommand(randomCommand(rng), 1,
                std::span<std::uint8_t, kCommandSize>(cmd.data(), kCommandSize));
  JointsState s;
  JointsCommand c;
  for (std::size_t n = 0; n < big.size(); ++n) {
    if (n == kStateSize) continue;
    INFO("size " << n);
    CHECK(decodeState(std::span<const std::uint8_t>(big.data(), n), s) == DecodeResult::kWrongSize);
  }
  for (std::size_t n = 0; n < cmd.size(); ++n) {
    if (n == kCommandSize) continue;
    INFO("size " << n);
    CHECK(decodeCommand(std::span<const std::uint8_t>(cmd.data(), n), c) ==
          DecodeResult::kWrongSize);
  }
}

TEST_CASE("Magic, version and type are checked", "[wire]") {
  std::array<std::uint8_t, kCommandSize> c{};
  std::array<std::uint8_t, kStateSize> s{};
  encodeCommand(JointsCommand(), 0, c);
  encodeState(JointsState(), 0, s);
  JointsCommand cmd;
  JointsState st;
  // A message of the other type is a bad type, whatever its size.
  CHECK(decodeState(c, st) == DecodeResult::kBadType);
  CHECK(decodeCommand(s, cmd) == DecodeResult::kBadType);

  auto bad = c;
  bad[0] = 'X';
  reseal(bad);
  CHECK(decodeCommand(bad, cmd) == DecodeResult::kBadMagic);
  bad = c;
  bad[4] = 3;  // version 3
  reseal(bad);
  CHECK(decodeCommand(bad, cmd) == DecodeResult::kBadVersion);
  bad = c;
  bad[4] = 2;  // version 2 with the size of version 1
  reseal(bad);
  CHECK(decodeCommand(bad, cmd) == DecodeResult::kWrongSize);
  for (std::uint8_t type : std::array<std::uint8_t, 3>{0, 3, 255}) {
    bad = c;
    bad[6] = type;
    reseal(bad);
    CHECK(decodeCommand(bad, cmd) == DecodeResult::kBadType);
  }
}

TEST_CASE("Flipping any bit of any byte is detected", "[wire]") {
  std::mt19937_64 rng(4);
  std::array<std::uint8_t, kCommandSize> c{};
  std::array<std::uint8_t, kStateSize> s{};
  encodeCommand(randomCommand(rng), 42, c);
  encodeState(randomState(rng), 43, s);
  const JointsCommand sentinel_c = randomCommand(rng);
  const JointsState sentinel_s = randomState(rng);
  for (std::size_t at = 0; at < kCommandSize; ++at) {
    for (int bit = 0; bit < 8; ++bit) {
      auto bad = c;
      bad[at] ^= static_cast<std::uint8_t>(1u << bit);
      JointsCommand out = sentinel_c;
      INFO("command byte " << at << " bit " << bit);
      REQUIRE(decodeCommand(bad, out) == expectedForFlip(at));
      REQUIRE(out.sequence == sentinel_c.sequence);  // untouched on failure
    }
  }
  for (std::size_t at = 0; at < kStateSize; ++at) {
    for (int bit = 0; bit < 8; ++bit) {
      auto bad = s;
      bad[at] ^= static_cast<std::uint8_t>(1u << bit);
      JointsState out = sentinel_s;
      INFO("state byte " << at << " bit " << bit);
      REQUIRE(decodeState(bad, out) == expectedForFlip(at));
      REQUIRE(out.board_tick == sentinel_s.board_tick);
    }
  }
}

TEST_CASE("Invalid field values behind a good CRC are rejected", "[wire]") {
  std::array<std::uint8_t, kCommandSize> c{};
  std::array<std::uint8_t, kStateSize> s{};
  encodeCommand(JointsCommand(), 0, c);
  encodeState(JointsState(), 0, s);
  JointsCommand cmd;
  JointsState st;
  const auto commandWith = [&](auto edit) {
    auto b = c;
    edit(b);
    reseal(b);
    return decodeCommand(b, cmd);
  };
  const auto stateWith = [&](auto edit) {
    auto b = s;
    edit(b);
    reseal(b);
    return decodeState(b, st);
  };
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();

  CHECK(commandWith([](auto& b) { b[offset::kCmdCjs] = 4; }) == DecodeResult::kOk);
  CHECK(commandWith([](auto& b) { b[offset::kCmdCjs] = 5; }) == DecodeResult::kBadValue);
  CHECK(commandWith([](auto& b) { b[offset::kCmdCjs] = 255; }) == DecodeResult::kBadValue);
  CHECK(commandWith([](auto& b) { b[offset::kCmdFeatures] = 0x08; }) == DecodeResult::kBadValue);
  CHECK(commandWith([](auto& b) { b[offset::kFlags] = 0x02; }) == DecodeResult::kBadValue);
  CHECK(commandWith([](auto& b) { b[offset::kReserved + 3] = 1; }) == DecodeResult::kBadValue);
  for (std::size_t i = 0; i < 6; ++i) {
    CHECK(commandWith([i](auto& b) { b[offset::kCmdReserved + i] = 1; }) ==
          DecodeResult::kBadValue);
  }
  for (std::size_t at : {offset::kCmdQsd, offset::kCmdDqff}) {
    for (std::size_t j = 0; j < 7; ++j) {
      for (double v : {kNan, kInf, -kInf}) {
        INFO("command offset " << at + 8 * j << " value " << v);
        CHECK(commandWith([&](auto& b) { putDouble(b, at + 8 * j, v); }) ==
              DecodeResult::kBadValue);
      }
    }
  }

  CHECK(stateWith([](auto& b) { b[offset::kStCjs] = 5; }) == DecodeResult::kBadValue);
  CHECK(stateWith([](auto& b) { b[offset::kStReserved] = 1; }) == DecodeResult::kBadValue);
  CHECK(stateWith([](auto& b) { b[offset::kStReserved2 + 1] = 1; }) == DecodeResult::kBadValue);
  CHECK(stateWith([](auto& b) { b[offset::kFlags] = 0x80; }) == DecodeResult::kBadValue);
  // Flags, inputs and F/T status are the hardware's: every bit passes.
  CHECK(stateWith([](auto& b) { b[offset::kStFlags] = 0xFF; }) == DecodeResult::kOk);
  CHECK(stateWith([](auto& b) { b[offset::kStFtStatus] = 0xFF; }) == DecodeResult::kOk);
  const std::array<std::pair<std::size_t, std::size_t>, 4> vectors{
      {{offset::kStQs, 7}, {offset::kStDqs, 7}, {offset::kStTaud, 7}, {offset::kStWrench, 6}}};
  for (auto [at, n] : vectors) {
    for (std::size_t j = 0; j < n; ++j) {
      for (double v : {kNan, kInf, -kInf}) {
        INFO("state offset " << at + 8 * j << " value " << v);
        CHECK(stateWith([&](auto& b) { putDouble(b, at + 8 * j, v); }) == DecodeResult::kBadValue);
      }
    }
  }
}

TEST_CASE("Every decode result and reject reason has a name", "[wire]") {
  for (int i = 0; i < kNumDecodeResults; ++i) {
    CHECK(std::string_view(toString(static_cast<DecodeResult>(i))) != "unknown");
  }
  for (int i = 0; i < kNumRejectReasons; ++i) {
    CHECK(std::string_view(toString(static_cast<RejectReason>(i))) != "unknown");
  }
  CHECK(rejectReason(DecodeResult::kBadCrc) == RejectReason::kBadCrc);
  CHECK(rejectReason(DecodeResult::kWrongSize) == RejectReason::kWrongSize);
}

TEST_CASE("The sequence filter drops duplicate and stale numbers", "[wire][sequence]") {
  SequenceFilter f;
  RejectCounters rejects;
  CHECK(f.accept(1000, &rejects) == SequenceVerdict::kAccept);  // the first: anything
  CHECK(f.accept(1001, &rejects) == SequenceVerdict::kAccept);
  CHECK(f.lastGap() == 0);
  CHECK(f.accept(1001, &rejects) == SequenceVerdict::kDuplicate);
  CHECK(f.accept(1000, &rejects) == SequenceVerdict::kStale);
  CHECK(f.accept(5, &rejects) == SequenceVerdict::kStale);
  CHECK(f.accept(1005, &rejects) == SequenceVerdict::kAccept);
  CHECK(f.lastGap() == 3);
  CHECK(f.accept(1003, &rejects) == SequenceVerdict::kStale);
  CHECK(rejects[RejectReason::kDuplicate] == 1);
  CHECK(rejects[RejectReason::kStale] == 3);
  CHECK(rejects.total() == 4);
  CHECK(f.last() == 1005);
  f.reset();
  CHECK_FALSE(f.armed());
  CHECK(f.accept(3) == SequenceVerdict::kAccept);
  CHECK(f.lastGap() == 0);
}

TEST_CASE("The sequence filter handles 32-bit wrap-around", "[wire][sequence]") {
  SequenceFilter f;
  RejectCounters rejects;
  for (std::uint32_t s : {0xFFFFFFFDu, 0xFFFFFFFEu, 0xFFFFFFFFu, 0u, 1u}) {
    INFO("sequence " << s);
    CHECK(f.accept(s, &rejects) == SequenceVerdict::kAccept);
  }
  CHECK(f.accept(0xFFFFFFFFu, &rejects) == SequenceVerdict::kStale);
  CHECK(f.accept(0u, &rejects) == SequenceVerdict::kStale);
  CHECK(f.accept(1u, &rejects) == SequenceVerdict::kDuplicate);
  // A jump of 10 across the wrap is a gap of 9.
  f.reset();
  CHECK(f.accept(0xFFFFFFFAu) == SequenceVerdict::kAccept);
  CHECK(f.accept(4u) == SequenceVerdict::kAccept);
  CHECK(f.lastGap() == 9);
  // Newer by up to 2^31 - 1; exactly half the circle away counts as stale.
  CHECK(f.check(4u + 0x7FFFFFFFu) == SequenceVerdict::kAccept);
  CHECK(f.check(4u + 0x80000000u) == SequenceVerdict::kStale);
  CHECK(rejects[RejectReason::kStale] == 2);
  CHECK(rejects[RejectReason::kDuplicate] == 1);
}

TEST_CASE("The RTT histogram gives exact extremes and binned percentiles", "[wire][stats]") {
  RttHistogram h;
  CHECK(h.percentileSeconds(0.5) == 0.0);
  for (int us = 1; us <= 100; ++us) h.add(std::int64_t{us} * 1000 + 500);  // 1.5 .. 100.5 us
  h.add(5'000'000);                                                        // one 5 ms outlier
  h.add(2'000'000'000);  // and one beyond the last bin (2 s)
  CHECK(h.count() == 102);
  CHECK(h.minSeconds() == Approx(1.5e-6));
  CHECK(h.maxSeconds() == Approx(2.0));
  CHECK(h.percentileSeconds(0.5) == Approx(52e-6));    // 51st sample 51.5 us, bin edge 52 us
  CHECK(h.percentileSeconds(0.99) == Approx(5.1e-3));  // the 5 ms outlier's 100 us bin edge
  CHECK(h.percentileSeconds(1.0) == Approx(2.0));
  CHECK(h.percentileSeconds(0.0) == Approx(2e-6));
  CHECK(h.meanSeconds() == Approx((5050.0e3 + 50e3 + 5e6 + 2e9) / 102 * 1e-9));
}

TEST_CASE("The fuzzer's seeds, encoded independently in Python, decode as documented", "[wire]") {
  const auto load = [](const char* name) {
    std::ifstream f(std::string(REMEDI_TEST_ROOT) + "/fuzz/seeds/" + name, std::ios::binary);
    REQUIRE(f.good());
    std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)),
                                    std::istreambuf_iterator<char>());
    REQUIRE(!bytes.empty());
    return std::vector<std::uint8_t>(bytes.begin() + 1, bytes.end());  // drop the mode byte
  };
  const auto cmd_bytes = load("command_track");
  JointsCommand c;
  FrameInfo info;
  REQUIRE(decodeCommand(cmd_bytes, c, &info) == DecodeResult::kOk);
  CHECK(c.sequence == 5);
  CHECK(info.tick == 1000);
  CHECK(info.flags == link_flags::kLinkStart);
  CHECK(c.c_js == JointSpaceCommand::kTrack);
  CHECK(c.features == features::kDefault);
  CHECK(c.q_sd[6] == 0.1 * 6);
  CHECK(c.dq_ff[3] == -0.01 * 3);

  const auto state_bytes = load("state_hold");
  JointsState s;
  REQUIRE(decodeState(state_bytes, s, &info) == DecodeResult::kOk);
  CHECK(info.sequence == 9);
  CHECK(s.board_tick == 123456);
  CHECK(s.sequence_echo == 5);
  CHECK(s.digital_inputs == 3);
  CHECK(s.c_js == JointSpaceCommand::kHold);
  CHECK(s.ft.counter == 77);
  CHECK(s.q_s[5] == 0.2 * 5);
  CHECK(s.tau_d[6] == 1.5 * 6);
  CHECK(s.ft.wrench_ft[5] == 0.3);
  CHECK(s.joint_flags[6] == 5);
}

// ---- Version 2: session id, link nonce, the optional MAC (issue 15) ---------------------

namespace {

// A seed of fuzz/seeds/ without its mode byte.
std::vector<std::uint8_t> seed(const char* name) {
  std::ifstream f(std::string(REMEDI_TEST_ROOT) + "/fuzz/seeds/" + name, std::ios::binary);
  REQUIRE(f.good());
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)),
                                  std::istreambuf_iterator<char>());
  REQUIRE(bytes.size() > 1);
  return std::vector<std::uint8_t>(bytes.begin() + 1, bytes.end());
}

// The key the *_mac seeds were made with, in Python (bytes 0, 1, ..., 31).
LinkKey seedKey() {
  LinkKey k;
  for (std::size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<std::uint8_t>(i);
  return k;
}

void resealCrc(std::vector<std::uint8_t>& b, std::size_t base) {
  const std::uint32_t c = crc32(std::span<const std::uint8_t>(b.data(), base - kCrcSize));
  for (std::size_t i = 0; i < 4; ++i)
    b[base - kCrcSize + i] = static_cast<std::uint8_t>(c >> (8 * i));
}

}  // namespace

TEST_CASE("Version 2 seeds, encoded independently in Python, decode as documented", "[wire]") {
  JointsCommand c;
  FrameInfo info;
  const auto track = seed("command_track_v2");
  REQUIRE(track.size() == kCommandSizeV2);
  REQUIRE(decodeCommand(track, c, &info) == DecodeResult::kOk);
  CHECK(info.version == 2);
  CHECK(info.session == 0x5E551011u);
  CHECK(info.nonce == 0);
  CHECK(info.tick == 1000);
  CHECK(c.sequence == 5);
  CHECK(c.c_js == JointSpaceCommand::kTrack);
  CHECK(c.q_sd[6] == 0.1 * 6);
  const auto link = seed("command_link_start_v2");
  REQUIRE(decodeCommand(link, c, &info) == DecodeResult::kOk);
  CHECK(info.flags == link_flags::kLinkStart);
  CHECK(info.session == 0);
  CHECK(info.nonce == 0xC0FFEE01u);
  JointsState s;
  const auto answer = seed("state_link_answer_v2");
  REQUIRE(answer.size() == kStateSizeV2);
  REQUIRE(decodeState(answer, s, &info) == DecodeResult::kOk);
  CHECK(info.flags == link_flags::kLinkStart);
  CHECK(info.session == 0x5E551011u);
  CHECK(info.nonce == 0xC0FFEE01u);
  CHECK(s.sequence_echo == 5);
  CHECK(s.board_tick == 123456);
  CHECK(s.joint_flags[6] == 5);
}

TEST_CASE("Version 2 frames round-trip, with and without a MAC", "[wire]") {
  std::mt19937_64 rng(21);
  const LinkKey key = seedKey();
  for (int i = 0; i < 500; ++i) {
    const bool mac = i % 2 == 0;
    const JointsCommand c = randomCommand(rng);
    FrameHeader h;
    h.flags = static_cast<std::uint8_t>(rng() & (link_flags::kLinkStart | link_flags::kLinkEnd));
    h.session = static_cast<std::uint32_t>(rng());
    h.nonce = static_cast<std::uint32_t>(rng());
    h.tick = rng();
    std::array<std::uint8_t, kMaxDatagramSize> out{};
    const std::size_t n = encodeCommandFrame(c, h, out, mac ? &key : nullptr);
    REQUIRE(n == (mac ? kCommandSizeV2Auth : kCommandSizeV2));
    JointsCommand back;
    FrameInfo info;
    REQUIRE(decodeCommand(std::span<const std::uint8_t>(out.data(), n), back, &info,
                          mac ? &key : nullptr) == DecodeResult::kOk);
    CHECK(bitEqual(back.q_sd, c.q_sd));
    CHECK(back.sequence == c.sequence);
    CHECK(info.session == h.session);
    CHECK(info.nonce == h.nonce);
    CHECK(info.tick == h.tick);
    CHECK(info.flags == (mac ? (h.flags | link_flags::kAuthenticated) : h.flags));

    const JointsState st = randomState(rng);
    const std::size_t m =
        encodeStateFrame(st, static_cast<std::uint32_t>(i), h, out, mac ? &key : nullptr);
    REQUIRE(m == (mac ? kStateSizeV2Auth : kStateSizeV2));
    JointsState sback;
    REQUIRE(decodeState(std::span<const std::uint8_t>(out.data(), m), sback, &info,
                        mac ? &key : nullptr) == DecodeResult::kOk);
    CHECK(bitEqual(sback.q_s, st.q_s));
    CHECK(info.session == h.session);
    CHECK(info.sequence == static_cast<std::uint32_t>(i));
  }
}

TEST_CASE("The MAC: Python's HMAC-SHA512-256 validates - no MAC, a wrong key or a change fail",
          "[wire][auth]") {
  const LinkKey key = seedKey();
  LinkKey other = key;
  other.bytes[31] ^= 1u;
  JointsCommand c;
  JointsState s;
  const auto cmd = seed("command_track_v2_mac");
  const auto state = seed("state_hold_v2_mac");
  REQUIRE(cmd.size() == kCommandSizeV2Auth);
  REQUIRE(state.size() == kStateSizeV2Auth);
  CHECK(decodeCommand(cmd, c, nullptr, &key) == DecodeResult::kOk);
  CHECK(c.sequence == 5);
  CHECK(decodeState(state, s, nullptr, &key) == DecodeResult::kOk);
  CHECK(s.ft.counter == 78);
  // Another key; no key at all (a MAC that cannot be checked); a frame without a MAC.
  CHECK(decodeCommand(cmd, c, nullptr, &other) == DecodeResult::kBadAuth);
  CHECK(decodeCommand(cmd, c) == DecodeResult::kBadAuth);
  CHECK(decodeState(state, s, nullptr, &other) == DecodeResult::kBadAuth);
  CHECK(decodeCommand(seed("command_track_v2"), c, nullptr, &key) == DecodeResult::kBadAuth);
  std::array<std::uint8_t, kCommandSize> v1{};
  encodeCommand(JointsCommand(), 0, v1);
  CHECK(decodeCommand(v1, c, nullptr, &key) == DecodeResult::kBadAuth);
  // Any byte changed before the MAC, with a correct CRC again (what a forger can do), and
  // any byte of the MAC itself.
  for (std::size_t at = 8; at < kCommandSizeV2Auth; ++at) {
    if (at == offset::kFlags || (at >= offset::kCmdCrcV2 && at < kCommandSizeV2)) continue;
    auto bad = cmd;
    bad[at] ^= 0x01;
    if (at < kCommandSizeV2) resealCrc(bad, kCommandSizeV2);
    INFO("byte " << at);
    CHECK(decodeCommand(bad, c, nullptr, &key) == DecodeResult::kBadAuth);
  }
  // A datagram whose session id or sequence was changed is not authentic: both are covered.
  auto moved = state;
  moved[offset::kSession] ^= 0x80;
  resealCrc(moved, kStateSizeV2);
  CHECK(decodeState(moved, s, nullptr, &key) == DecodeResult::kBadAuth);
}

TEST_CASE("The sequence filter refuses forward jumps beyond its window", "[wire][sequence]") {
  SequenceFilter f(1000);
  RejectCounters rejects;
  CHECK(f.accept(10, &rejects) == SequenceVerdict::kAccept);
  CHECK(f.accept(1010, &rejects) == SequenceVerdict::kAccept);  // exactly the window
  CHECK(f.lastGap() == 999);
  CHECK(f.accept(2011, &rejects) == SequenceVerdict::kWindow);
  CHECK(f.accept(1010u + 0x7FFFFFFFu, &rejects) == SequenceVerdict::kWindow);
  CHECK(f.accept(1011, &rejects) == SequenceVerdict::kAccept);  // the window did not move
  CHECK(rejects[RejectReason::kWindow] == 2);
  CHECK(std::string(toString(RejectReason::kWindow)) == "window");
  CHECK(std::string(category(RejectReason::kPreviousSession)) == "replay");
  CHECK(std::string(category(RejectReason::kDuplicate)) == "replay");
  CHECK(std::string(category(RejectReason::kWrongSession)) == "foreign");
  CHECK(std::string(category(RejectReason::kBadAuth)) == "auth");
  CHECK(std::string(category(RejectReason::kBadCrc)) == "crc");
  CHECK(std::string(category(RejectReason::kBadVersion)) == "malformed");
}
