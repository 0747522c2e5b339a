// The board side on loopback (127.0.0.1 only): sessions, peer filtering, validation and
// sequencing of commands, states back to the peer, the watchdog rule, and an end-to-end
// exchange with UdpJointsController. Same-thread exchanges wait (bounded) for each
// datagram, so outcomes do not depend on timing.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include "remedi/hal/udp_board_endpoint.hpp"
#include "remedi/hal/udp_joints_controller.hpp"
#include "remedi/hal/wire.hpp"

using namespace remedi;
using namespace remedi::hal;
using std::chrono::microseconds;

namespace {

constexpr std::uint32_t kLoopback = 0x7F000001u;
constexpr microseconds kWait(200000);  // generous: each wait ends when the datagram arrives

// A scripted PC: a bare socket sending encoded commands.
struct FakePc {
  UdpSocket socket;
  UdpAddress board;
  std::array<std::uint8_t, wire::kCommandSize> tx{};
  std::array<std::uint8_t, wire::kMaxDatagramSize> rx{};
  std::uint64_t tick = 0;

  explicit FakePc(const UdpAddress& board_address) : board(board_address) {
    std::string error;
    REQUIRE(socket.open(UdpAddress{kLoopback, 0}, error));
  }
  void send(std::uint32_t seq, bool link = false,
            JointSpaceCommand c_js = JointSpaceCommand::kTrack) {
    JointsCommand c;
    c.sequence = seq;
    c.c_js = link ? JointSpaceCommand::kHold : c_js;
    c.q_sd.setConstant(0.25);
    wire::encodeCommand(c, ++tick, tx, link ? wire::link_flags::kLinkStart : std::uint8_t{0});
    REQUIRE(socket.sendTo(tx, board));
  }
  bool receiveState(JointsState& s, wire::FrameInfo& info) {
    if (!socket.waitReadable(kWait)) return false;
    std::size_t size = 0;
    UdpAddress from;
    if (socket.receiveFrom(rx, size, from) != UdpSocket::Receive::kDatagram) return false;
    return from == board && size <= rx.size() &&
           wire::decodeState(std::span<const std::uint8_t>(rx.data(), size), s, &info) ==
               wire::DecodeResult::kOk;
  }
};

UdpBoardEndpointConfig loopbackConfig() {
  UdpBoardEndpointConfig c;
  c.listen_host = "127.0.0.1";
  c.listen_port = 0;
  return c;
}

UdpAddress boardAddress(const UdpBoardEndpoint& board) {
  return UdpAddress{kLoopback, board.localAddress().port};
}

}  // namespace

TEST_CASE("UDP board: a session starts with a link start from the peer", "[udp][board]") {
  UdpBoardEndpoint board;
  REQUIRE(board.open(loopbackConfig()));
  FakePc pc(boardAddress(board));
  ReceivedCommand rc;
  CHECK(std::isinf(board.msSinceLastValidCommand()));

  // Without a session a command is valid but not obeyed.
  pc.send(7);
  CHECK(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
  CHECK(board.stats().rejected[wire::RejectReason::kNoSession] == 1);
  CHECK_FALSE(board.hasPeer());
  CHECK_FALSE(board.sendState(JointsState()));  // nobody to send to

  pc.send(7, true);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  CHECK(rc.link_start);
  CHECK(rc.command.c_js == JointSpaceCommand::kHold);
  CHECK(rc.pc_tick == 2);
  CHECK(board.sessionActive());
  REQUIRE(board.hasPeer());
  CHECK(board.peer() == pc.socket.localAddress());
  CHECK(board.msSinceLastValidCommand() < 1e4);

  JointsState state;
  state.sequence_echo = rc.command.sequence;
  state.board_tick = 123;
  REQUIRE(board.sendState(state, true));
  JointsState got;
  wire::FrameInfo info;
  REQUIRE(pc.receiveState(got, info));
  CHECK(got.sequence_echo == 7);
  CHECK(got.board_tick == 123);
  CHECK(info.flags == wire::link_flags::kLinkStart);

  // The session may begin at any sequence (here a smaller one than the link start's).
  pc.send(3);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  CHECK_FALSE(rc.link_start);
  CHECK(rc.command.sequence == 3);
  CHECK(rc.command.q_sd[6] == 0.25);
  REQUIRE(board.sendState(state));
  REQUIRE(pc.receiveState(got, info));
  CHECK(info.sequence == 1);  // the board's own state counter
  CHECK(info.flags == 0);
}

TEST_CASE("UDP board: duplicates, stale, lost and wrapped sequences", "[udp][board]") {
  UdpBoardEndpoint board;
  REQUIRE(board.open(loopbackConfig()));
  FakePc pc(boardAddress(board));
  ReceivedCommand rc;
  pc.send(0, true);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);

  const std::array<std::uint32_t, 9> sent{0xFFFFFFFEu, 0xFFFFFFFFu, 0xFFFFFFFFu, 0u, 0xFFFFFFFEu,
                                          1u,          4u,          3u,          5u};
  const std::array<bool, 9> accepted{true, true, false, true, false, true, true, false, true};
  for (std::size_t i = 0; i < sent.size(); ++i) {
    pc.send(sent[i]);
    INFO("datagram " << i << " sequence " << sent[i]);
    if (accepted[i]) {
      REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
      CHECK(rc.command.sequence == sent[i]);
    } else {
      // Wait for a marker so the rejected datagram has certainly been handled.
      REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
    }
  }
  CHECK(board.stats().rejected[wire::RejectReason::kDuplicate] == 1);
  CHECK(board.stats().rejected[wire::RejectReason::kStale] == 2);
  CHECK(board.stats().lost == 2);  // 2 and 3 were skipped when 4 arrived (3 came late)
  CHECK(board.stats().accepted == 7);
}

TEST_CASE("UDP board: a forward jump of the sequence beyond the window is refused",
          "[udp][board]") {
  UdpBoardEndpoint board;
  REQUIRE(board.open(loopbackConfig()));
  FakePc pc(boardAddress(board));
  ReceivedCommand rc;
  pc.send(0, true);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  pc.send(1);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  // Half the circle ahead (the largest jump serial arithmetic calls "newer"): refused, so
  // that the PC's next commands are not made stale by it.
  pc.send(1u + 0x7FFFFFFFu);
  CHECK(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
  pc.send(2);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  CHECK(rc.command.sequence == 2);
  CHECK(board.stats().rejected[wire::RejectReason::kStale] == 0);
  CHECK(board.stats().lost == 0);
}

TEST_CASE("UDP board: foreign senders, garbage and wrong types are dropped and counted",
          "[udp][board]") {
  UdpBoardEndpoint board;
  REQUIRE(board.open(loopbackConfig()));
  FakePc pc(boardAddress(board));
  FakePc intruder(boardAddress(board));
  ReceivedCommand rc;
  pc.send(10, true);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);

  // The intruder's link start and commands are foreign: the session has a peer.
  intruder.send(1, true);
  intruder.send(500);
  CHECK(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
  // Garbage of random sizes from the peer's own port, in batches that fit the socket buffer.
  std::mt19937 rng(11);
  std::array<std::uint8_t, 800> junk{};
  int garbage = 0;
  for (int batch = 0; batch < 20; ++batch) {
    for (int i = 0; i < 10; ++i, ++garbage) {
      const std::size_t size = rng() % junk.size();
      for (std::size_t k = 0; k < size; ++k) junk[k] = static_cast<std::uint8_t>(rng());
      if (i == 0 && size >= wire::kHeaderSize) {
        // A real header in front of random bytes: reaches the size and CRC checks.
        wire::encodeCommand(JointsCommand(), 0, pc.tx);
        std::copy(pc.tx.begin(), pc.tx.begin() + wire::kHeaderSize, junk.begin());
      }
      REQUIRE(pc.socket.sendTo(std::span<const std::uint8_t>(junk.data(), size), pc.board));
    }
    CHECK(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
  }
  // A valid state sent to the board is a bad type.
  std::array<std::uint8_t, wire::kStateSize> state{};
  wire::encodeState(JointsState(), 0, state);
  REQUIRE(pc.socket.sendTo(state, pc.board));
  // A command with a flipped payload bit is a bad CRC.
  JointsCommand c;
  c.sequence = 11;
  wire::encodeCommand(c, 0, pc.tx);
  pc.tx[40] ^= 0x10;
  REQUIRE(pc.socket.sendTo(pc.tx, pc.board));
  pc.send(12);  // and the next good command still gets through
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  CHECK(rc.command.sequence == 12);
  CHECK(board.peer() == pc.socket.localAddress());

  const BoardLinkStats& st = board.stats();
  CHECK(st.rejected[wire::RejectReason::kForeignPeer] == 2);
  CHECK(st.rejected[wire::RejectReason::kBadType] >= 1);
  CHECK(st.rejected[wire::RejectReason::kBadCrc] >= 1);
  CHECK(st.rejected[wire::RejectReason::kWrongSize] > 0);
  CHECK(st.rejected[wire::RejectReason::kBadMagic] > 0);
  CHECK(st.rejected.total() == 2u + static_cast<unsigned>(garbage) + 2u);
  CHECK(st.received == st.accepted + st.rejected.total());
}

TEST_CASE("UDP board: ending the session lets another PC link", "[udp][board]") {
  UdpBoardEndpoint board;
  REQUIRE(board.open(loopbackConfig()));
  FakePc first(boardAddress(board));
  FakePc second(boardAddress(board));
  ReceivedCommand rc;
  first.send(100, true);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  first.send(101);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);

  board.endSession();  // what the emulator does when its watchdog brakes
  CHECK_FALSE(board.sessionActive());
  first.send(102);
  CHECK(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
  CHECK(board.stats().rejected[wire::RejectReason::kNoSession] == 1);
  second.send(0, true);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  CHECK(board.peer() == second.socket.localAddress());
}

TEST_CASE("UDP board: a configured peer is the only one accepted", "[udp][board]") {
  FakePc other(UdpAddress{});
  UdpBoardEndpointConfig config = loopbackConfig();
  config.peer_host = "127.0.0.1";
  config.peer_port = static_cast<std::uint16_t>(
      other.socket.localAddress().port == 65535 ? 65534 : other.socket.localAddress().port + 1);
  UdpBoardEndpoint board;
  REQUIRE(board.open(config));
  other.board = boardAddress(board);
  ReceivedCommand rc;
  other.send(1, true);
  CHECK(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
  CHECK(board.stats().rejected[wire::RejectReason::kForeignPeer] == 1);

  config.peer_port = other.socket.localAddress().port;
  UdpBoardEndpoint exact;
  REQUIRE(exact.open(config));
  other.board = boardAddress(exact);
  other.send(2, true);
  CHECK(exact.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);

  config.listen_host = "no such host!";
  UdpBoardEndpoint broken;
  CHECK_FALSE(broken.open(config));
  CHECK(std::string(broken.lastError()).find("listen_host") != std::string::npos);
}

TEST_CASE("UDP board: the watchdog holds after N1 and brakes after N2", "[udp][board]") {
  const BoardWatchdog w(10.0, 100.0);
  CHECK(w.action(0.0) == WatchdogAction::kRun);
  CHECK(w.action(9.99) == WatchdogAction::kRun);
  CHECK(w.action(10.0) == WatchdogAction::kHold);
  CHECK(w.action(99.9) == WatchdogAction::kHold);
  CHECK(w.action(100.0) == WatchdogAction::kBrake);
  CHECK(w.action(std::numeric_limits<double>::infinity()) == WatchdogAction::kBrake);
  CHECK(w.action(std::nan("")) == WatchdogAction::kBrake);
  CHECK(std::string(toString(WatchdogAction::kHold)) == "hold");
  CHECK_THROWS_AS(BoardWatchdog(0.0, 10.0), std::invalid_argument);
  CHECK_THROWS_AS(BoardWatchdog(20.0, 10.0), std::invalid_argument);
  const BoardWatchdog defaults;
  CHECK(defaults.holdAfterMs() == 10.0);
  CHECK(defaults.brakeAfterMs() == 100.0);
}

TEST_CASE("UDP board and client: end-to-end exchange on loopback", "[udp][board]") {
  UdpBoardEndpoint board;
  REQUIRE(board.open(loopbackConfig()));
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> applied{0};
  // A tiny emulator: hold on link start, otherwise echo q_sd as the measured angles.
  std::thread emulator([&] {
    ReceivedCommand rc;
    JointsState s;
    std::uint64_t tick = 0;
    while (!stop) {
      if (board.poll(rc, microseconds(2000)) != UdpBoardEndpoint::Poll::kCommand) continue;
      s.sequence_echo = rc.command.sequence;
      s.board_tick = ++tick;
      s.c_js = rc.link_start ? JointSpaceCommand::kHold : rc.command.c_js;
      if (!rc.link_start) s.q_s = rc.command.q_sd;
      ++applied;
      board.sendState(s, rc.link_start);
    }
  });
  UdpJointsControllerConfig config;
  config.board_port = board.localAddress().port;
  config.local_host = "127.0.0.1";
  config.receive_wait_us = 200000;
  UdpJointsController pc(config);
  REQUIRE(pc.configure() == HalStatus::kOk);
  REQUIRE(pc.activate() == HalStatus::kOk);
  JointsState s;
  REQUIRE(pc.read(s) == HalStatus::kOk);
  CHECK(s.c_js == JointSpaceCommand::kHold);
  bool all_ok = true;
  for (std::uint32_t seq = 1; seq <= 200; ++seq) {
    JointsCommand c;
    c.sequence = seq;
    c.c_js = JointSpaceCommand::kTrack;
    c.q_sd.setConstant(1e-3 * seq);
    all_ok = all_ok && pc.write(c) == HalStatus::kOk;
    all_ok = all_ok && pc.read(s) == HalStatus::kOk && s.sequence_echo == seq && s.q_s == c.q_sd;
  }
  CHECK(all_ok);
  CHECK(pc.deactivate() == HalStatus::kOk);
  stop = true;
  emulator.join();
  CHECK(pc.stats().rtt.count() == 200);
  CHECK(pc.stats().lost == 0);
  CHECK(board.stats().lost == 0);
  CHECK(board.stats().link_starts >= 1);
  CHECK(board.stats().rejected.total() == 0);
}

// ---- Version 2 sessions and the key (issue 15) -----------------------------------------

namespace {

// A scripted PC speaking version 2: it sends what it is told (session id, nonce, MAC).
struct FakePcV2 {
  UdpSocket socket;
  UdpAddress board;
  std::array<std::uint8_t, wire::kMaxDatagramSize> tx{}, rx{};
  const LinkKey* key = nullptr;
  std::uint64_t tick = 0;
  std::uint32_t session = 0;  // learnt from the link answer

  explicit FakePcV2(const UdpAddress& board_address, const LinkKey* k = nullptr)
      : board(board_address), key(k) {
    std::string error;
    REQUIRE(socket.open(UdpAddress{kLoopback, 0}, error));
  }
  void send(std::uint32_t seq, std::uint8_t flags, std::uint32_t session_id,
            std::uint32_t nonce = 0, JointSpaceCommand c_js = JointSpaceCommand::kHold) {
    JointsCommand c;
    c.sequence = seq;
    c.c_js = c_js;
    wire::FrameHeader h;
    h.flags = flags;
    h.session = session_id;
    h.nonce = nonce;
    h.tick = ++tick;
    const std::size_t n = wire::encodeCommandFrame(c, h, tx, key);
    REQUIRE(socket.sendTo(std::span<const std::uint8_t>(tx.data(), n), board));
  }
  void link(std::uint32_t nonce) { send(0, wire::link_flags::kLinkStart, 0, nonce); }
  void command(std::uint32_t seq, std::uint8_t flags = 0) { send(seq, flags, session); }
  bool receiveState(JointsState& s, wire::FrameInfo& info) {
    if (!socket.waitReadable(kWait)) return false;
    std::size_t size = 0;
    UdpAddress from;
    if (socket.receiveFrom(rx, size, from) != UdpSocket::Receive::kDatagram) return false;
    return from == board && size <= rx.size() &&
           wire::decodeState(std::span<const std::uint8_t>(rx.data(), size), s, &info, key) ==
               wire::DecodeResult::kOk;
  }
};

LinkKey testKey(std::uint8_t fill) {
  LinkKey k;
  k.bytes.fill(fill);
  return k;
}

}  // namespace

TEST_CASE("UDP board v2: the board chooses the session id - other sessions' datagrams are refused",
          "[udp][board][session]") {
  UdpBoardEndpoint board;
  REQUIRE(board.open(loopbackConfig()));
  FakePcV2 pc(boardAddress(board));
  ReceivedCommand rc;
  pc.link(0xAB);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  REQUIRE(rc.link_start);
  const std::uint32_t first = board.sessionId();
  CHECK(first != 0);
  CHECK(board.sessionVersion() == 2);
  // The answer carries the new session id and the link start's nonce.
  REQUIRE(board.sendState(JointsState(), true));
  JointsState s;
  wire::FrameInfo info;
  REQUIRE(pc.receiveState(s, info));
  CHECK(info.session == first);
  CHECK(info.nonce == 0xAB);
  CHECK(info.flags == wire::link_flags::kLinkStart);
  pc.session = info.session;

  pc.command(1);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  pc.send(2, 0, first ^ 1u);  // a guess one bit off
  CHECK(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
  CHECK(board.stats().rejected[wire::RejectReason::kWrongSession] == 1);
  // Today's frames (no session id) in a version 2 session: refused too.
  std::array<std::uint8_t, wire::kCommandSize> v1{};
  JointsCommand c;
  c.sequence = 3;
  wire::encodeCommand(c, 0, v1);
  REQUIRE(pc.socket.sendTo(v1, pc.board));
  CHECK(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
  CHECK(board.stats().rejected[wire::RejectReason::kWrongSession] == 2);

  // The PC ends the session (its deactivate()); a new one gets a new id, and a datagram of
  // the old one, however new its sequence, is a replay.
  pc.command(4, wire::link_flags::kLinkEnd);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  CHECK(rc.link_end);
  board.endSession();
  pc.link(0xCD);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  const std::uint32_t second = board.sessionId();
  CHECK(second != 0);
  CHECK(second != first);
  pc.send(100, 0, first);
  CHECK(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
  CHECK(board.stats().rejected[wire::RejectReason::kPreviousSession] == 1);
  CHECK(board.stats().sessions_started == 2);
  CHECK(board.stats().sessions_ended == 1);
}

TEST_CASE("UDP board v2: one session at a time - a repeated link start is answered again",
          "[udp][board][session]") {
  UdpBoardEndpoint board;
  REQUIRE(board.open(loopbackConfig()));
  FakePcV2 pc(boardAddress(board));
  ReceivedCommand rc;
  pc.link(7);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  const std::uint32_t id = board.sessionId();
  // The PC did not get the answer and repeats its link start: same session, answered again.
  pc.link(7);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  CHECK(rc.link_start);
  CHECK(rc.link_repeat);
  CHECK(board.sessionId() == id);
  CHECK(board.stats().sessions_started == 1);
  // Once the session has a command, a link start (even the same one, replayed) is refused.
  pc.session = id;
  pc.command(1);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  pc.link(7);
  pc.link(8);
  CHECK(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
  CHECK(board.stats().rejected[wire::RejectReason::kSessionBusy] == 2);
  CHECK(board.sessionId() == id);
}

TEST_CASE("UDP board: an idle session gives way to a new link start only when configured",
          "[udp][board][session]") {
  UdpBoardEndpointConfig config = loopbackConfig();
  config.takeover_idle_ms = 300.0;
  UdpBoardEndpoint board;
  REQUIRE(board.open(config));
  FakePcV2 first(boardAddress(board)), second(boardAddress(board));
  ReceivedCommand rc;
  first.link(1);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  first.session = board.sessionId();
  first.command(1);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  second.link(2);  // at once: the session is in use
  CHECK(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
  CHECK(board.stats().rejected[wire::RejectReason::kForeignPeer] == 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  second.link(3);  // the first PC has been silent for 400 ms > 300 ms
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  CHECK(board.peer() == second.socket.localAddress());
  CHECK(board.stats().sessions_ended == 1);
  first.command(2);  // the old session's PC is now a stranger
  CHECK(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
  CHECK(board.stats().rejected[wire::RejectReason::kForeignPeer] == 2);
}

TEST_CASE("UDP board with a key: only datagrams with its MAC are obeyed", "[udp][board][auth]") {
  UdpBoardEndpointConfig config = loopbackConfig();
  config.key = testKey(0x5A);
  UdpBoardEndpoint board;
  REQUIRE(board.open(config));
  CHECK(board.authenticated());
  const LinkKey wrong = testKey(0x5B);
  FakePcV2 stranger(boardAddress(board), &wrong), unsigned_pc(boardAddress(board));
  ReceivedCommand rc;
  stranger.link(1);
  unsigned_pc.link(2);
  FakePc v1(boardAddress(board));
  v1.send(3, true);
  CHECK(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kNone);
  CHECK(board.stats().rejected[wire::RejectReason::kBadAuth] == 3);
  CHECK_FALSE(board.sessionActive());

  const LinkKey right = testKey(0x5A);
  FakePcV2 pc(boardAddress(board), &right);
  pc.link(4);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  REQUIRE(board.sendState(JointsState(), true));
  JointsState s;
  wire::FrameInfo info;
  REQUIRE(pc.receiveState(s, info));  // the state carries the MAC too
  CHECK((info.flags & wire::link_flags::kAuthenticated) != 0);
  pc.session = info.session;
  pc.command(1);
  REQUIRE(board.poll(rc, kWait) == UdpBoardEndpoint::Poll::kCommand);
  CHECK(rc.command.sequence == 1);
}
