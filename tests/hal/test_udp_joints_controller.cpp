// UdpJointsController on loopback (127.0.0.1 only) against a minimal fake board in a
// thread, written from the protocol document with the wire functions alone. Outcomes are
// deterministic: every wait ends early when the awaited datagram arrives, and losses are
// chosen by the fake board, not by timing. Nothing asserts on speed.
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include "remedi/hal/udp_joints_controller.hpp"
#include "remedi/hal/udp_socket.hpp"
#include "remedi/hal/wire.hpp"
#include "support/alloc_counter.hpp"

using namespace remedi;
using namespace remedi::hal;
using std::chrono::microseconds;

namespace {

constexpr std::uint32_t kLoopback = 0x7F000001u;

// Answers each valid command with one state echoing it: q_s = q_sd, dq_s = dq_ff, and the
// link-start flag on answers to link starts, in the version of the command (version 2: the
// session id it gave at the link start, the link nonce echoed; a MAC with a key). Loss,
// garbage and silence are scripted.
class FakeBoard {
 public:
  explicit FakeBoard(const LinkKey* key = nullptr) {
    if (key != nullptr) key_ = *key;
    has_key_ = key != nullptr;
    std::string error;
    REQUIRE(socket_.open(UdpAddress{kLoopback, 0}, error));
    thread_ = std::thread([this] { run(); });
  }
  ~FakeBoard() {
    stop_ = true;
    thread_.join();
  }
  std::uint16_t port() const { return socket_.localAddress().port; }

  std::atomic<bool> silent{false};
  std::atomic<int> drop_percent{0};                        // drops states of ~this % of commands
  std::atomic<std::uint32_t> drop_first{1}, drop_last{0};  // drops states of this range
  std::atomic<int> garbage_per_state{0};                   // random datagrams before each state
  std::atomic<std::uint32_t> slow_first{1}, slow_last{0};  // answers these commands late
  std::atomic<int> slow_ms{0};                             // ... by this long [ms]
  std::atomic<std::uint64_t> dropped{0}, garbage_sent{0}, commands{0}, link_starts{0};
  std::atomic<std::uint32_t> session{0x5E551011u};  // the session id its link starts give
  std::atomic<bool> wrong_session{false};           // states carry another session id
  std::atomic<bool> wrong_nonce{false};             // link answers carry another nonce
  std::atomic<std::uint64_t> link_ends{0};          // commands flagged link end

 private:
  bool shouldDrop(std::uint32_t seq) const {
    if (seq >= drop_first.load() && seq <= drop_last.load()) return true;
    // A fixed hash of the sequence: the same commands are dropped on every run.
    const std::uint32_t h = (seq * 2654435761u) >> 16;
    return static_cast<int>(h % 100u) < drop_percent.load();
  }

  void sendGarbage(const UdpAddress& to) {
    std::array<std::uint8_t, 700> junk{};
    const std::size_t size = rng_() % junk.size();
    for (std::size_t i = 0; i < size; ++i) junk[i] = static_cast<std::uint8_t>(rng_());
    if (size >= wire::kHeaderSize && rng_() % 2 == 0) {
      // A real header over random payload, so the deeper checks run too.
      wire::encodeState(hal::JointsState(), 0, state_bytes_);
      for (std::size_t i = 0; i < wire::kHeaderSize; ++i) junk[i] = state_bytes_[i];
    }
    socket_.sendTo(std::span<const std::uint8_t>(junk.data(), size), to);
    ++garbage_sent;
  }

  void run() {
    while (!stop_) {
      if (!socket_.waitReadable(microseconds(2000))) continue;
      std::size_t size = 0;
      UdpAddress from;
      while (socket_.receiveFrom(rx_, size, from) == UdpSocket::Receive::kDatagram) {
        JointsCommand c;
        wire::FrameInfo info;
        if (size > rx_.size() ||
            wire::decodeCommand(std::span<const std::uint8_t>(rx_.data(), size), c, &info,
                                has_key_ ? &key_ : nullptr) != wire::DecodeResult::kOk) {
          continue;
        }
        const bool link = (info.flags & wire::link_flags::kLinkStart) != 0;
        link ? ++link_starts : ++commands;
        if ((info.flags & wire::link_flags::kLinkEnd) != 0) ++link_ends;
        if (silent) continue;
        if (!link && shouldDrop(c.sequence)) {
          ++dropped;
          continue;
        }
        if (!link && c.sequence >= slow_first.load() && c.sequence <= slow_last.load()) {
          std::this_thread::sleep_for(std::chrono::milliseconds(slow_ms.load()));
        }
        for (int g = 0; g < garbage_per_state; ++g) sendGarbage(from);
        state_.sequence_echo = c.sequence;
        state_.board_tick = ++tick_;
        state_.c_js = c.c_js;
        state_.q_s = c.q_sd;
        state_.dq_s = c.dq_ff;
        state_.ft.counter = static_cast<std::uint32_t>(tick_);
        if (info.version == wire::kVersion1) {
          wire::encodeState(state_, state_sequence_++, state_bytes_,
                            link ? wire::link_flags::kLinkStart : std::uint8_t{0});
          socket_.sendTo(state_bytes_, from);
        } else {
          wire::FrameHeader h;
          h.flags = link ? wire::link_flags::kLinkStart : std::uint8_t{0};
          h.session = wrong_session ? session.load() + 1u : session.load();
          h.nonce = link ? (wrong_nonce ? info.nonce + 1u : info.nonce) : 0u;
          const std::size_t n = wire::encodeStateFrame(state_, state_sequence_++, h, frame_,
                                                       has_key_ ? &key_ : nullptr);
          socket_.sendTo(std::span<const std::uint8_t>(frame_.data(), n), from);
        }
      }
    }
  }

  UdpSocket socket_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::array<std::uint8_t, wire::kMaxDatagramSize> rx_{};
  std::array<std::uint8_t, wire::kStateSize> state_bytes_{};
  std::array<std::uint8_t, wire::kMaxDatagramSize> frame_{};
  LinkKey key_;
  bool has_key_ = false;
  JointsState state_;
  std::uint64_t tick_ = 0;
  std::uint32_t state_sequence_ = 0;
  std::mt19937 rng_{7};
};

UdpJointsControllerConfig configFor(const FakeBoard& board, int receive_wait_us) {
  UdpJointsControllerConfig c;
  c.board_host = "127.0.0.1";
  c.board_port = board.port();
  c.local_host = "127.0.0.1";
  c.receive_wait_us = receive_wait_us;
  c.state_timeout_ms = 10;
  c.activate_timeout_ms = 2000;
  return c;
}

JointsCommand commandFor(std::uint32_t seq) {
  JointsCommand c;
  c.sequence = seq;
  c.c_js = JointSpaceCommand::kTrack;
  for (int j = 0; j < kNumJoints; ++j) {
    c.q_sd[j] = 0.001 * seq + 0.1 * j;
    c.dq_ff[j] = -0.5 * j;
  }
  return c;
}

}  // namespace

TEST_CASE("UDP client: configuration errors are reported clearly", "[udp]") {
  UdpJointsControllerConfig c;
  c.board_port = 0;
  UdpJointsController a(c);
  CHECK(a.configure() == HalStatus::kError);
  CHECK(std::string(a.lastError()) == "udp config: board_port: expected 1..65535, got 0");

  c.board_port = 5000;
  c.state_timeout_ms = 0;
  UdpJointsController b(c);
  CHECK(b.configure() == HalStatus::kError);
  CHECK(std::string(b.lastError()).find("state_timeout_ms") != std::string::npos);

  c.state_timeout_ms = 10;
  c.board_host = "no such host!";
  UdpJointsController d(c);
  CHECK(d.configure() == HalStatus::kError);
  CHECK(std::string(d.lastError()) ==
        "udp config: board_host: host: expected an IPv4 address or a host name, got "
        "'no such host!'");
  c.board_host = "";
  UdpJointsController any(c);
  CHECK(any.configure() == HalStatus::kError);
  CHECK(std::string(any.lastError()).find("board_host: expected the board's address") !=
        std::string::npos);

  c.board_host = "127.0.0.1";
  c.local_host = "127.0.0.1";
  UdpJointsController e(c);
  CHECK(e.activate() == HalStatus::kError);  // before configure()
  CHECK(e.configure() == HalStatus::kOk);
  JointsState s;
  CHECK(e.read(s) == HalStatus::kNotActive);
  CHECK(e.write(JointsCommand()) == HalStatus::kNotActive);

  std::string host;
  std::uint16_t port = 0;
  std::string error;
  CHECK(parseHostPort("127.0.0.1:6000", "--hal", host, port, error));
  CHECK((host == "127.0.0.1" && port == 6000));
  CHECK_FALSE(parseHostPort("127.0.0.1", "--hal", host, port, error));
  CHECK(error == "--hal: expected HOST:PORT with PORT in 1..65535, got '127.0.0.1'");
  CHECK_FALSE(parseHostPort("localhost:70000", "--hal", host, port, error));
  CHECK_FALSE(parseHostPort("localhost:0", "--hal", host, port, error));
  CHECK(parseHostPort("localhost:0", "--listen", host, port, error, true));
}

TEST_CASE("UDP client: a board that never answers fails activate()", "[udp]") {
  UdpSocket mute;  // bound, but nobody reads it
  std::string error;
  REQUIRE(mute.open(UdpAddress{kLoopback, 0}, error));
  UdpJointsControllerConfig c;
  c.board_port = mute.localAddress().port;
  c.local_host = "127.0.0.1";
  c.activate_timeout_ms = 30;
  UdpJointsController pc(c);
  REQUIRE(pc.configure() == HalStatus::kOk);
  CHECK(pc.activate() == HalStatus::kError);
  CHECK(std::string(pc.lastError()).find("link start within 30 ms") != std::string::npos);
  CHECK(pc.stats().sent >= 1);
}

TEST_CASE("UDP client: one exchange per tick, with RTT statistics", "[udp]") {
  FakeBoard board;
  UdpJointsController pc(configFor(board, 200000));
  REQUIRE(pc.configure() == HalStatus::kOk);
  CHECK(pc.localAddress().ipv4 == kLoopback);
  REQUIRE(pc.activate() == HalStatus::kOk);

  JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);  // the answer to the link start
  CHECK(s.c_js == JointSpaceCommand::kHold);
  CHECK(pc.read(s) == HalStatus::kNoNewData);  // nothing new until a command goes out

  constexpr int kTicks = 500;
  for (std::uint32_t seq = 1; seq <= kTicks; ++seq) {
    const JointsCommand cmd = commandFor(seq);
    REQUIRE(pc.write(cmd) == HalStatus::kOk);
    REQUIRE(pc.read(s) == HalStatus::kOk);
    REQUIRE(s.sequence_echo == seq);
    REQUIRE(s.q_s == cmd.q_sd);
    REQUIRE(s.dq_s == cmd.dq_ff);
  }
  const UdpLinkStats& st = pc.stats();
  // And the link start, repeated when its answer took longer than link_start_retry_ms.
  CHECK(st.sent == kTicks + board.link_starts.load());
  CHECK(st.accepted == kTicks + board.link_starts.load());
  CHECK(st.rejected.total() == 0);
  CHECK(st.lost == 0);
  CHECK(st.state_gaps == 0);
  CHECK(st.late == 0);
  REQUIRE(st.rtt.count() == kTicks);
  CHECK(st.rtt.minSeconds() > 0.0);
  CHECK(st.rtt.minSeconds() <= st.rtt.percentileSeconds(0.5));
  CHECK(st.rtt.percentileSeconds(0.5) <= st.rtt.percentileSeconds(0.99));
  CHECK(st.rtt.percentileSeconds(0.99) <= st.rtt.maxSeconds());
  CHECK(st.rtt.meanSeconds() <= st.rtt.maxSeconds());
  std::printf("loopback RTT over %d ticks [us]: min %.1f mean %.1f p50 %.1f p99 %.1f max %.1f\n",
              kTicks, st.rtt.minSeconds() * 1e6, st.rtt.meanSeconds() * 1e6,
              st.rtt.percentileSeconds(0.5) * 1e6, st.rtt.percentileSeconds(0.99) * 1e6,
              st.rtt.maxSeconds() * 1e6);

  // Sequence numbers wrap around without a hiccup.
  pc.deactivate();
  REQUIRE(pc.activate() == HalStatus::kOk);
  REQUIRE(pc.read(s) == HalStatus::kOk);
  for (std::uint32_t seq = 0xFFFFFFF0u; seq != 16u; ++seq) {
    REQUIRE(pc.write(commandFor(seq)) == HalStatus::kOk);
    REQUIRE(pc.read(s) == HalStatus::kOk);
    REQUIRE(s.sequence_echo == seq);
  }
  CHECK(pc.stats().lost == 0);
}

TEST_CASE("UDP client: read() and write() do not allocate", "[udp]") {
  FakeBoard board;
  UdpJointsController pc(configFor(board, 200000));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  JointsState s;
  int ok = 0;
  std::size_t allocations = 0;
  {
    remedi::test::AllocationCounter counter;
    for (std::uint32_t seq = 1; seq <= 200; ++seq) {
      const JointsCommand cmd = commandFor(seq);
      pc.write(cmd);
      ok += pc.read(s) == HalStatus::kOk ? 1 : 0;
    }
    allocations = counter.count();
  }
  CHECK(ok == 200);
  CHECK(allocations == 0);
}

TEST_CASE("UDP client: datagrams from a foreign port are dropped and counted", "[udp]") {
  FakeBoard board;
  UdpJointsController pc(configFor(board, 200000));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  UdpSocket intruder;
  std::string error;
  REQUIRE(intruder.open(UdpAddress{kLoopback, 0}, error));
  JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);
  std::array<std::uint8_t, wire::kStateSize> forged{};
  for (std::uint32_t seq = 1; seq <= 50; ++seq) {
    // A perfectly valid state echoing the command about to be sent, from the wrong port.
    JointsState fake;
    fake.sequence_echo = seq;
    fake.q_s.setConstant(99.0);
    wire::encodeState(fake, 1000000 + seq, forged);
    REQUIRE(intruder.sendTo(forged, pc.localAddress()));
    REQUIRE(pc.write(commandFor(seq)) == HalStatus::kOk);
    REQUIRE(pc.read(s) == HalStatus::kOk);
    REQUIRE(s.q_s == commandFor(seq).q_sd);  // the board's, never the intruder's
  }
  CHECK(pc.stats().rejected[wire::RejectReason::kForeignPeer] == 50);
  CHECK(pc.stats().rejected.total() == 50);
  CHECK(pc.stats().accepted == 50 + board.link_starts.load());
}

TEST_CASE("UDP client: garbage of random sizes is counted and survived", "[udp]") {
  FakeBoard board;
  board.garbage_per_state = 3;
  UdpJointsController pc(configFor(board, 200000));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);
  for (std::uint32_t seq = 1; seq <= 300; ++seq) {
    REQUIRE(pc.write(commandFor(seq)) == HalStatus::kOk);
    REQUIRE(pc.read(s) == HalStatus::kOk);
    REQUIRE(s.sequence_echo == seq);
  }
  const UdpLinkStats& st = pc.stats();
  // Garbage precedes each state on the same socket, so all of it has been read.
  CHECK(st.rejected.total() == board.garbage_sent.load());
  CHECK(st.received == st.accepted + st.rejected.total());
  CHECK(st.rejected[wire::RejectReason::kWrongSize] > 0);
  CHECK(st.rejected[wire::RejectReason::kBadType] + st.rejected[wire::RejectReason::kBadCrc] +
            st.rejected[wire::RejectReason::kBadMagic] >
        0);
  CHECK(st.lost == 0);
}

TEST_CASE("UDP client: a silent board makes read() fail after the timeout", "[udp]") {
  FakeBoard board;
  UdpJointsController pc(configFor(board, 1000));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);  // the link start's answer
  std::uint32_t seq = 1;
  board.silent = true;  // before the next command goes out, so its answer is never sent
  for (int tick = 1; tick < 10; ++tick, ++seq) {
    REQUIRE(pc.write(commandFor(seq)) == HalStatus::kOk);
    REQUIRE(pc.read(s) == HalStatus::kNoNewData);
  }
  REQUIRE(pc.write(commandFor(seq++)) == HalStatus::kOk);
  CHECK(pc.read(s) == HalStatus::kError);  // the 10th silent tick
  CHECK(std::string(pc.lastError()).find("got none for 10 ticks") != std::string::npos);
  CHECK(pc.stats().timeouts == 1);
  // It stays failed, even when the board speaks again, until the next activate().
  board.silent = false;
  REQUIRE(pc.write(commandFor(seq++)) == HalStatus::kOk);
  CHECK(pc.read(s) == HalStatus::kError);
  REQUIRE(pc.activate() == HalStatus::kOk);
  CHECK(pc.read(s) == HalStatus::kOk);
}

TEST_CASE("UDP client: 1% random loss is tolerated, a burst above the timeout is not", "[udp]") {
  FakeBoard board;
  board.drop_percent = 1;
  UdpJointsController pc(configFor(board, 10000));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);
  int errors = 0, no_data = 0;
  std::uint32_t seq = 1;
  for (; seq <= 1000; ++seq) {
    REQUIRE(pc.write(commandFor(seq)) == HalStatus::kOk);
    const HalStatus r = pc.read(s);
    errors += r == HalStatus::kError ? 1 : 0;
    no_data += r == HalStatus::kNoNewData ? 1 : 0;
  }
  CHECK(errors == 0);
  CHECK(board.dropped.load() >= 5);  // the hash drops about 1%
  CHECK(board.dropped.load() <= 20);
  CHECK(no_data >= static_cast<int>(board.dropped.load()));
  CHECK(pc.stats().lost == board.dropped.load());
  CHECK(pc.stats().timeouts == 0);

  // Now a burst of 12 lost states with a 10-tick timeout.
  board.drop_percent = 0;
  board.drop_first = seq + 5;
  board.drop_last = seq + 16;
  HalStatus last = HalStatus::kOk;
  int first_error_tick = -1;
  for (int tick = 0; tick < 20 && last != HalStatus::kError; ++tick, ++seq) {
    REQUIRE(pc.write(commandFor(seq)) == HalStatus::kOk);
    last = pc.read(s);
    if (last == HalStatus::kError) first_error_tick = tick;
  }
  CHECK(last == HalStatus::kError);
  // The 10th tick of the burst; one later only if the state before the burst was late.
  CHECK(first_error_tick >= 5 + 9);
  CHECK(first_error_tick <= 5 + 10);
  CHECK(pc.stats().timeouts == 1);
}

// Lockstep (remedi run --hal without --realtime) must be exact: the state of every command,
// however late. `remedi run` used to wait 5 ms (receive_wait_us) and then carried on with
// no new data: one slow round trip and the log differed from the in-process run.
static UdpJointsControllerConfig lockstepConfigFor(const FakeBoard& board,
                                                   int lockstep_timeout_ms) {
  UdpJointsControllerConfig c = configFor(board, 0);
  c.lockstep_timeout_ms = lockstep_timeout_ms;
  return c;
}

TEST_CASE("UDP client in lockstep: an echo 30 ms late is waited for, no error", "[udp]") {
  FakeBoard board;
  board.slow_first = 3;
  board.slow_last = 4;
  board.slow_ms = 30;
  UdpJointsController pc(lockstepConfigFor(board, 2000));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);
  for (std::uint32_t seq = 1; seq <= 20; ++seq) {
    const JointsCommand cmd = commandFor(seq);
    REQUIRE(pc.write(cmd) == HalStatus::kOk);
    INFO("command " << seq);
    REQUIRE(pc.read(s) == HalStatus::kOk);
    CHECK(s.sequence_echo == seq);  // every tick the state of its own command
    CHECK(s.q_s == cmd.q_sd);
  }
  CHECK(pc.stats().no_new_data == 0);
  CHECK(pc.stats().timeouts == 0);
  CHECK(pc.stats().late == 0);
  CHECK(pc.stats().rtt.maxSeconds() >= 0.030);  // the slow ones were really slow
  CHECK(std::string(pc.lastError()).empty());
}

TEST_CASE("UDP client in lockstep: an echo that never comes breaks the lockstep, loudly", "[udp]") {
  FakeBoard board;
  board.drop_first = 5;
  board.drop_last = 5;
  UdpJointsController pc(lockstepConfigFor(board, 50));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);
  for (std::uint32_t seq = 1; seq <= 4; ++seq) {
    REQUIRE(pc.write(commandFor(seq)) == HalStatus::kOk);
    REQUIRE(pc.read(s) == HalStatus::kOk);
  }
  REQUIRE(pc.write(commandFor(5)) == HalStatus::kOk);
  CHECK(pc.read(s) == HalStatus::kError);  // not kNoNewData: the run can no longer be exact
  CHECK(std::string(pc.lastError()) ==
        "udp board 127.0.0.1:" + std::to_string(board.port()) +
            ": lockstep broken: expected the state echoing command 5 within 50 ms, got none "
            "(lockstep_timeout_ms)");
  CHECK(pc.stats().timeouts == 1);
  CHECK(s.sequence_echo == 4);  // `state` untouched
  // Latched, even though the board answers again, until the next activate().
  REQUIRE(pc.write(commandFor(6)) == HalStatus::kOk);
  CHECK(pc.read(s) == HalStatus::kError);
  REQUIRE(pc.activate() == HalStatus::kOk);
  CHECK(pc.read(s) == HalStatus::kOk);
  CHECK(std::string(pc.lastError()).empty());

  UdpJointsControllerConfig bad = lockstepConfigFor(board, -1);
  UdpJointsController invalid(bad);
  CHECK(invalid.configure() == HalStatus::kError);
  CHECK(std::string(invalid.lastError()) ==
        "udp config: lockstep_timeout_ms: expected 0..600000, got -1");
}

// ---- Version 2 sessions, the key, link supervision (issue 15) --------------------------

TEST_CASE("UDP client v2: the session id comes from the answer to its own link start",
          "[udp][session]") {
  FakeBoard board;
  SECTION("an answer with another nonce is not taken") {
    board.wrong_nonce = true;
    UdpJointsControllerConfig c = configFor(board, 0);
    c.activate_timeout_ms = 100;
    UdpJointsController pc(c);
    REQUIRE(pc.configure() == HalStatus::kOk);
    CHECK(pc.activate() == HalStatus::kError);
    CHECK(pc.stats().rejected[wire::RejectReason::kWrongSession] >= 1);
  }
  SECTION("states of another session are refused") {
    UdpJointsController pc(configFor(board, 200000));
    REQUIRE(pc.configure() == HalStatus::kOk);
    REQUIRE(pc.activate() == HalStatus::kOk);
    CHECK(pc.sessionId() == 0x5E551011u);
    JointsState s;
    REQUIRE(pc.read(s) == HalStatus::kOk);
    REQUIRE(pc.write(commandFor(1)) == HalStatus::kOk);
    REQUIRE(pc.read(s) == HalStatus::kOk);
    board.wrong_session = true;
    REQUIRE(pc.write(commandFor(2)) == HalStatus::kOk);
    CHECK(pc.read(s) == HalStatus::kNoNewData);  // waited 200 ms: the state came, refused
    CHECK(pc.stats().rejected[wire::RejectReason::kWrongSession] == 1);
    CHECK(s.sequence_echo == 1);
  }
}

TEST_CASE(
    "UDP client v2: deactivate() ends the session with a link end - activate() again "
    "ends a session still open first",
    "[udp][session]") {
  FakeBoard board;
  UdpJointsController pc(configFor(board, 200000));
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);  // a re-link without deactivate()
  REQUIRE(pc.deactivate() == HalStatus::kOk);
  for (int i = 0; i < 200 && board.link_ends.load() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  CHECK(board.link_ends == 2);
  CHECK(board.link_starts == 2);
}

TEST_CASE("UDP client: a board of version 1 is still served", "[udp]") {
  FakeBoard board;  // answers in the version of the command
  UdpJointsControllerConfig c = configFor(board, 200000);
  c.protocol_version = 1;
  UdpJointsController pc(c);
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  CHECK(pc.sessionId() == 0);
  JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);
  for (std::uint32_t seq = 1; seq <= 20; ++seq) {
    REQUIRE(pc.write(commandFor(seq)) == HalStatus::kOk);
    REQUIRE(pc.read(s) == HalStatus::kOk);
    CHECK(s.sequence_echo == seq);
  }
  c.key = LinkKey();
  UdpJointsController keyed_v1(c);
  CHECK(keyed_v1.configure() == HalStatus::kError);
  CHECK(std::string(keyed_v1.lastError()).find("version 1 has no MAC") != std::string::npos);
}

TEST_CASE("UDP client with a key: links with the same key only", "[udp][auth]") {
  LinkKey key;
  key.bytes.fill(0x42);
  FakeBoard board(&key);
  SECTION("the same key") {
    UdpJointsControllerConfig c = configFor(board, 200000);
    c.key = key;
    UdpJointsController pc(c);
    REQUIRE(pc.configure() == HalStatus::kOk);
    REQUIRE(pc.activate() == HalStatus::kOk);
    JointsState s;
    REQUIRE(pc.read(s) == HalStatus::kOk);
    for (std::uint32_t seq = 1; seq <= 20; ++seq) {
      REQUIRE(pc.write(commandFor(seq)) == HalStatus::kOk);
      REQUIRE(pc.read(s) == HalStatus::kOk);
    }
    CHECK(pc.stats().rejected.total() == 0);
  }
  SECTION("another key, or none: the board does not answer") {
    UdpJointsControllerConfig c = configFor(board, 0);
    c.activate_timeout_ms = 100;
    LinkKey other = key;
    other.bytes[0] ^= 1u;
    c.key = other;
    UdpJointsController pc(c);
    REQUIRE(pc.configure() == HalStatus::kOk);
    CHECK(pc.activate() == HalStatus::kError);
    c.key.reset();
    UdpJointsController plain(c);
    REQUIRE(plain.configure() == HalStatus::kOk);
    CHECK(plain.activate() == HalStatus::kError);
    CHECK(board.commands == 0);
  }
}

TEST_CASE("UDP client: link supervision counts the longest run of ticks without a state", "[udp]") {
  FakeBoard board;
  board.drop_first = 11;
  board.drop_last = 17;  // 7 states in a row never sent
  UdpJointsControllerConfig c = configFor(board, 20000);
  c.state_timeout_ms = 8;  // 7 missing states are tolerated, 8 would not be
  UdpJointsController pc(c);
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);
  for (std::uint32_t seq = 1; seq <= 40; ++seq) {
    REQUIRE(pc.write(commandFor(seq)) == HalStatus::kOk);
    const HalStatus h = pc.read(s);
    INFO("command " << seq);
    REQUIRE((h == HalStatus::kOk || h == HalStatus::kNoNewData));
  }
  CHECK(pc.stats().max_ticks_without_state == 7);
  CHECK(pc.stats().timeouts == 0);
  CHECK(pc.stats().max_fresh_gap_s > 0.0);
}
