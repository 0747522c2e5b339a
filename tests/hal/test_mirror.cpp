// The mirror (hal/mirror.hpp, docs/mirror-protocol.md): the tick datagram's bytes at the
// documented offsets, decode(encode(x)) == x, the decorator forwards every call unchanged,
// sends one datagram per tick without allocating, and a shadow that is not there costs
// nothing but a counter.
#include <catch2/catch.hpp>
#include <cstring>

#include "remedi/hal/mirror.hpp"
#include "support/alloc_counter.hpp"

using namespace remedi;
using namespace remedi::hal;

namespace {

// A board that records what it was given and returns a fixed state.
class FakeBoard : public JointsController {
 public:
  HalStatus configure() override { return HalStatus::kOk; }
  HalStatus activate() override { return HalStatus::kOk; }
  HalStatus deactivate() override {
    deactivated = true;
    return HalStatus::kOk;
  }
  HalStatus read(JointsState& s) override {
    s = state;
    return HalStatus::kOk;
  }
  HalStatus write(const JointsCommand& c) override {
    last = c;
    writes += 1;
    return HalStatus::kOk;
  }
  JointsState state;
  JointsCommand last;
  int writes = 0;
  bool deactivated = false;
};

template <class T>
T at(const std::uint8_t* p, std::size_t offset) {
  T v;
  std::memcpy(&v, p + offset, sizeof(T));
  return v;
}

mirror::TickInfo sampleTick() {
  mirror::TickInfo t;
  t.run_id = 0x1122334455667788ull;
  t.tick = 4242;
  t.t = 4.242;
  t.command.sequence = 77;
  t.command.c_js = JointSpaceCommand::kTrack;
  t.command.features = 3;
  for (int j = 0; j < kNumJoints; ++j) {
    t.command.q_sd[j] = 0.1 * (j + 1);
    t.command.dq_ff[j] = -0.01 * (j + 1);
    t.state.q_s[j] = 0.2 * (j + 1);
    t.state.dq_s[j] = 0.02 * (j + 1);
    t.state.tau_d[j] = 1.5 * (j + 1);
    t.state.joint_flags[static_cast<std::size_t>(j)] = static_cast<std::uint16_t>(0x105 + j);
  }
  t.state.sequence_echo = 76;
  t.state.board_tick = 99999;
  t.state.c_js = JointSpaceCommand::kTrack;
  t.state.digital_inputs = 2;
  for (int k = 0; k < 6; ++k) t.state.ft.wrench_ft[k] = 10.0 - k;
  t.state.ft.counter = 5;
  t.state.ft.status = 1;
  return t;
}

}  // namespace

TEST_CASE("mirror tick datagram: the documented layout, little-endian") {
  std::array<std::uint8_t, mirror::kMaxSize> buf{};
  const mirror::TickInfo t = sampleTick();
  REQUIRE(mirror::encode(t, buf) == 408);
  const std::uint8_t* p = buf.data();
  // The offsets of docs/mirror-protocol.md, typed in from the table.
  CHECK(std::memcmp(p, "RMSH", 4) == 0);
  CHECK(at<std::uint16_t>(p, 4) == 1);
  CHECK(at<std::uint16_t>(p, 6) == 2);
  CHECK(at<std::uint64_t>(p, 8) == 0x1122334455667788ull);
  CHECK(at<std::uint64_t>(p, 16) == 4242);
  CHECK(at<double>(p, 24) == 4.242);
  CHECK(p[34] == static_cast<std::uint8_t>(JointSpaceCommand::kTrack));
  CHECK(p[35] == 3);
  CHECK(at<std::uint32_t>(p, 36) == 77);
  CHECK(at<double>(p, 40 + 8 * 6) == Approx(0.7));
  CHECK(at<double>(p, 96) == Approx(-0.01));
  CHECK(at<std::uint32_t>(p, 152) == 76);
  CHECK(at<std::uint32_t>(p, 156) == 2);
  CHECK(at<std::uint64_t>(p, 160) == 99999);
  CHECK(p[169] == 1);
  CHECK(at<std::uint32_t>(p, 172) == 5);
  CHECK(at<double>(p, 176) == Approx(0.2));
  CHECK(at<double>(p, 232 + 8) == Approx(0.04));
  CHECK(at<double>(p, 288 + 8 * 6) == Approx(10.5));
  CHECK(at<double>(p, 344 + 8 * 5) == Approx(5.0));
  CHECK(at<std::uint16_t>(p, 392 + 2 * 6) == 0x10B);

  mirror::StartInfo s;
  mirror::TickInfo back;
  mirror::EndInfo e;
  REQUIRE(mirror::decode(std::span<const std::uint8_t>(p, 408), s, back, e) ==
          mirror::Decoded::kTick);
  CHECK(back.tick == t.tick);
  CHECK(back.command.q_sd == t.command.q_sd);
  CHECK(back.state.tau_d == t.state.tau_d);
  CHECK(back.state.ft.wrench_ft == t.state.ft.wrench_ft);
  CHECK(back.state.joint_flags == t.state.joint_flags);
  // A datagram of another size, magic or version is not a tick.
  CHECK(mirror::decode(std::span<const std::uint8_t>(p, 407), s, back, e) ==
        mirror::Decoded::kInvalid);
  buf[4] = 2;
  CHECK(mirror::decode(std::span<const std::uint8_t>(p, 408), s, back, e) ==
        mirror::Decoded::kInvalid);
}

TEST_CASE("mirror decorator: forwards unchanged, one datagram a tick, no allocation, no shadow") {
  FakeBoard board;
  board.state = sampleTick().state;
  MirrorJointsController m;
  m.setInner(board);
  // The shadow's address: a port nobody listens on (bound, noted, closed).
  UdpSocket probe;
  std::string error;
  UdpAddress local;
  local.ipv4 = 0x7F000001;
  REQUIRE(probe.open(local, error));
  UdpAddress to = probe.localAddress();
  probe.close();
  mirror::StartInfo start;
  start.run_id = 7;
  REQUIRE(m.open(to, start, error));
  REQUIRE(m.configure() == HalStatus::kOk);
  REQUIRE(m.activate() == HalStatus::kOk);
  JointsState s;
  JointsCommand c = sampleTick().command;
  {
    test::AllocationCounter alloc;
    for (int k = 0; k < 1000; ++k) {
      REQUIRE(m.read(s) == HalStatus::kOk);
      c.sequence = static_cast<std::uint32_t>(k);
      REQUIRE(m.write(c) == HalStatus::kOk);
    }
    CHECK(alloc.count() == 0);
  }
  CHECK(s.q_s == board.state.q_s);
  CHECK(board.writes == 1000);
  CHECK(board.last.q_sd == c.q_sd);
  CHECK(board.last.sequence == 999);
  REQUIRE(m.deactivate() == HalStatus::kOk);
  CHECK(board.deactivated);
  CHECK(m.stats().ticks == 1000);
  // The start datagram, 1000 ticks, 3 end markers: each sent or counted as an error.
  CHECK(m.stats().sent + m.stats().send_errors == 1004);
}
