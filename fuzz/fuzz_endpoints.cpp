// libFuzzer target for both endpoint state machines of the UDP link: the board's
// UdpBoardEndpoint and the PC's UdpJointsController, each fed a sequence of datagrams over
// loopback sockets (the endpoints have no socket-free entry point). Every verdict is checked
// against a model of the protocol written out here, independently of hal/src: peer learning
// and link starts (one session at a time, repeats, busy), session ids and versions (a
// datagram of the previous session), serial-number filtering with a forward window, reject
// reasons, what poll() and read() return. Counters must add up (received = accepted +
// rejected, per reason as the model says). No key (the MAC is fuzz_wire's).
//
// Input: records [op][len lo][len hi][len bytes]; len = (lo | hi << 8) & 0x3FF, cut to what
// is left. op bits 0-1 route the datagram: 0 PC -> board, 1 stranger -> board, 2 board ->
// client, 3 stranger -> client. Bit 2: the datagram, when it has a message's size, gets a
// correct CRC first (so that the field checks and the state machines are reached). Bit 5,
// before that: a version 2 datagram gets the current session id (the board's, routes 0, 1;
// the client's, routes 2, 3; and a link answer under bit 4 the client's link nonce), which
// a blind fuzzer could not guess; with bit 6 on routes 0, 1 the board's previous session id
// instead. Bit 3: afterwards the board ends its session (routes 0,
// 1) or the client writes a command (routes 2, 3). Bit 4 on routes 2, 3: the client
// re-activates, and the datagram arrives while it waits for the answer to its link start.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <span>
#include <string>
#include <thread>

#include "remedi/hal/udp_board_endpoint.hpp"
#include "remedi/hal/udp_joints_controller.hpp"
#include "remedi/hal/udp_socket.hpp"
#include "remedi/hal/wire.hpp"
#include "remedi/hal/wire_filter.hpp"

using namespace remedi;
using namespace remedi::hal;
using namespace remedi::hal::wire;

namespace {

constexpr std::size_t kMaxChunk = 0x3FF;

[[noreturn]] void failure(const char* what) {
  std::fprintf(stderr, "fuzz_endpoints: invariant broken: %s\n", what);
  std::abort();
}
void require(bool ok, const char* what) {
  if (!ok) failure(what);
}

void openLoopback(UdpSocket& s) {
  UdpAddress local;
  std::string error;
  if (!resolveIpv4("127.0.0.1", 0, local, error) || !s.open(local, error)) {
    std::fprintf(stderr, "fuzz_endpoints: socket: %s\n", error.c_str());
    std::abort();
  }
}

void putU32(std::uint8_t* p, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

// A correct CRC over the bytes before the trailer (the CRC sits before a MAC, if any).
void reseal(std::span<std::uint8_t> bytes) {
  const std::size_t n = bytes.size();
  const std::size_t base = (n == kCommandSizeV2Auth || n == kStateSizeV2Auth) ? n - kMacSize : n;
  putU32(bytes.data() + base - kCrcSize, crc32(bytes.first(base - kCrcSize)));
}

bool resealable(std::size_t n, bool to_board) {
  return to_board ? (n == kCommandSize || n == kCommandSizeV2 || n == kCommandSizeV2Auth)
                  : (n == kStateSize || n == kStateSizeV2 || n == kStateSizeV2Auth);
}

constexpr std::uint32_t kWindow = 1000;  // both ends' default sequence window

// Serial-number filter of the model: accept iff unarmed or (s - last) mod 2^32 in
// [1, kWindow]; returns the reason when not.
struct ModelFilter {
  bool armed = false;
  std::uint32_t last = 0;
  std::optional<RejectReason> accept(std::uint32_t s, std::uint64_t& gap) {
    const std::uint32_t d = s - last;
    if (armed && d == 0) return RejectReason::kDuplicate;
    if (armed && d >= 0x80000000u) return RejectReason::kStale;
    if (armed && d > kWindow) return RejectReason::kWindow;
    gap = armed ? d - 1 : 0;
    armed = true;
    last = s;
    return std::nullopt;
  }
};

struct ModelCounts {
  std::uint64_t received = 0, accepted = 0;
  std::array<std::uint64_t, kNumRejectReasons> rejected{};
  void reject(RejectReason r) { ++rejected[static_cast<std::size_t>(r)]; }
  void compare(std::uint64_t real_received, std::uint64_t real_accepted,
               const RejectCounters& real_rejected, const char* what) const {
    require(real_received == received && real_accepted == accepted, what);
    require(real_rejected.by_reason == rejected, what);
    require(real_received == real_accepted + real_rejected.total(), what);
  }
};

// ---- The board ------------------------------------------------------------------------

struct BoardModel {
  ModelCounts n;
  std::uint64_t link_starts = 0, lost = 0, sessions_started = 0, sessions_ended = 0;
  bool session = false, has_peer = false;
  UdpAddress peer;
  std::uint16_t version = kVersion2;
  std::uint32_t session_id = 0, previous = 0, nonce = 0;
  std::uint64_t session_commands = 0;
  bool id_pending = false;  // a v2 session opened: its id is the board's random choice
  ModelFilter filter;
  std::optional<JointsCommand> delivered;  // what poll() must return next
  bool delivered_link_start = false, delivered_repeat = false, delivered_end = false;

  void datagram(std::span<const std::uint8_t> bytes, const UdpAddress& from) {
    ++n.received;
    if (has_peer && from != peer) return n.reject(RejectReason::kForeignPeer);
    if (bytes.size() > kMaxDatagramSize) return n.reject(RejectReason::kWrongSize);
    JointsCommand c;
    FrameInfo info;
    const DecodeResult d = decodeCommand(bytes, c, &info);
    if (d != DecodeResult::kOk) return n.reject(rejectReason(d));
    const bool link_start = (info.flags & link_flags::kLinkStart) != 0;
    bool repeat = false;
    if (link_start) {
      if (session) {
        repeat =
            from == peer && session_commands == 0 && info.version == version && info.nonce == nonce;
        if (!repeat) return n.reject(RejectReason::kSessionBusy);
      } else {
        peer = from;
        has_peer = session = true;
        version = info.version;
        previous = session_id;
        session_id = 0;
        id_pending = version == kVersion2;
        nonce = info.nonce;
        session_commands = 0;
        filter.armed = false;
        ++sessions_started;
      }
      ++link_starts;
    } else {
      if (!session) return n.reject(RejectReason::kNoSession);
      if (info.version != version || (version == kVersion2 && info.session != session_id)) {
        const bool prev = info.version == kVersion2 && previous != 0 && info.session == previous;
        return n.reject(prev ? RejectReason::kPreviousSession : RejectReason::kWrongSession);
      }
      std::uint64_t gap = 0;
      if (const auto r = filter.accept(info.sequence, gap)) return n.reject(*r);
      lost += gap;
      ++session_commands;
    }
    ++n.accepted;
    delivered = c;
    delivered_link_start = link_start;
    delivered_repeat = repeat;
    delivered_end = !link_start && (info.flags & link_flags::kLinkEnd) != 0;
  }
  void endSession() {
    if (session) ++sessions_ended;
    session = has_peer = false;
    filter.armed = false;
  }
};

// Polls until every datagram sent has been received and handled, checking each command.
void drainBoard(UdpBoardEndpoint& board, BoardModel& m) {
  for (int waits = 0;;) {
    const bool behind = board.stats().received < m.n.received;
    ReceivedCommand out;
    const auto wait = behind ? std::chrono::microseconds(10000) : std::chrono::microseconds(0);
    const UdpBoardEndpoint::Poll p = board.poll(out, wait);
    require(p != UdpBoardEndpoint::Poll::kError, "board: poll() failed");
    if (p == UdpBoardEndpoint::Poll::kCommand) {
      require(m.delivered.has_value(), "board: a command the model rejects");
      require(out.command.sequence == m.delivered->sequence &&
                  out.command.c_js == m.delivered->c_js &&
                  out.command.features == m.delivered->features &&
                  out.link_start == m.delivered_link_start &&
                  out.link_repeat == m.delivered_repeat && out.link_end == m.delivered_end,
              "board: delivered command differs from the datagram");
      m.delivered.reset();
      continue;
    }
    if (!behind) break;
    require(++waits < 200, "board: a datagram sent over loopback never arrived");
  }
  require(!m.delivered.has_value(), "board: a command the model accepts was not delivered");
  const BoardLinkStats& s = board.stats();
  m.n.compare(s.received, s.accepted, s.rejected, "board: counters differ from the model");
  require(s.link_starts == m.link_starts && s.lost == m.lost, "board: link starts or gaps");
  require(s.sessions_started == m.sessions_started && s.sessions_ended == m.sessions_ended,
          "board: sessions started or ended");
  require(board.sessionActive() == m.session && board.hasPeer() == m.has_peer,
          "board: session or peer state");
  require(!m.has_peer || board.peer() == m.peer, "board: wrong peer");
  if (m.id_pending) {
    // The id the board chose: never 0, never the last session's.
    m.session_id = board.sessionId();
    m.id_pending = false;
    require(m.session_id != 0 && m.session_id != m.previous, "board: session id");
  }
  require(m.sessions_started == 0 || board.sessionVersion() == m.version, "board: version");
}

// ---- The PC's client ------------------------------------------------------------------

struct ClientModel {
  ModelCounts n;
  std::uint64_t state_gaps = 0;
  ModelFilter filter;
  bool pending = false;
  JointsState newest;
  std::uint32_t nonce = 0;       // of the client's current link start
  std::uint32_t session_id = 0;  // from the accepted link answer

  // Returns true when the datagram was accepted as the answer to a link start.
  bool datagram(std::span<const std::uint8_t> bytes, bool from_board, bool linking) {
    ++n.received;
    if (!from_board) return n.reject(RejectReason::kForeignPeer), false;
    if (bytes.size() > kMaxDatagramSize) return n.reject(RejectReason::kWrongSize), false;
    JointsState s;
    FrameInfo info;
    const DecodeResult d = decodeState(bytes, s, &info);
    if (d != DecodeResult::kOk) return n.reject(rejectReason(d)), false;
    if (info.version != kVersion2) return n.reject(RejectReason::kBadVersion), false;
    const bool link_answer = (info.flags & link_flags::kLinkStart) != 0;
    if (linking) {
      if (!link_answer) return n.reject(RejectReason::kNoSession), false;
      if (info.nonce != nonce || info.session == 0) {
        return n.reject(RejectReason::kWrongSession), false;
      }
      filter.armed = false;
    } else if (info.session != session_id) {
      return n.reject(RejectReason::kWrongSession), false;
    }
    std::uint64_t gap = 0;
    if (const auto r = filter.accept(info.sequence, gap)) return n.reject(*r), false;
    if (linking) session_id = info.session;
    ++n.accepted;
    state_gaps += gap;
    newest = s;
    pending = true;
    return linking;
  }
};

struct Sockets {
  UdpSocket pc;        // the PC, as the board sees it
  UdpSocket fake;      // the board, as the client sees it
  UdpSocket stranger;  // anyone else
  Sockets() {
    openLoopback(pc);
    openLoopback(fake);
    openLoopback(stranger);
  }
};

struct Rig {
  Sockets so;
  UdpSocket& pc = so.pc;
  UdpSocket& fake = so.fake;
  UdpSocket& stranger = so.stranger;
  UdpBoardEndpoint board;
  UdpJointsController client;
  BoardModel bm;
  ClientModel cm;
  std::uint32_t next_command = 1;   // sequence of the client's next write()
  std::uint32_t answer_state = 77;  // state sequence of the fake board's link answers

  static UdpJointsControllerConfig clientConfig(std::uint16_t board_port) {
    UdpJointsControllerConfig c;
    c.board_port = board_port;
    c.local_host = "127.0.0.1";
    c.state_timeout_ms = 1000000000;  // never: the target calls read() without a clock
    c.activate_timeout_ms = 5000;
    c.link_start_retry_ms = 1000;
    return c;
  }

  Rig() : client(clientConfig(so.fake.localAddress().port)) {
    UdpBoardEndpointConfig bc;
    if (!board.open(bc)) std::abort();
    require(client.configure() == HalStatus::kOk, "client: configure() failed");
  }

  // The client's activate(), the fake board answering its link start (version 2: its nonce
  // and a session id of the fake's); `pre` (from the board, or from the stranger) arrives
  // before the answer; with `stamp`, a v2 state `pre` gets that nonce and session id first,
  // with `seal` a correct CRC.
  void activate(std::span<const std::uint8_t> pre, bool pre_from_board, bool with_pre, bool stamp,
                bool seal) {
    std::array<std::uint8_t, kMaxDatagramSize + 64> buf{};
    std::size_t size = 0;
    UdpAddress from;
    while (fake.receiveFrom(buf, size, from) == UdpSocket::Receive::kDatagram) {
    }
    const UdpAddress to = client.localAddress();
    bool answered = false;
    std::array<std::uint8_t, kMaxChunk> pre_sent{};
    std::copy(pre.begin(), pre.end(), pre_sent.begin());
    const std::span<std::uint8_t> pre_bytes(pre_sent.data(), pre.size());
    std::array<std::uint8_t, kMaxDatagramSize> answer_bytes{};
    std::size_t answer_size = 0;
    std::uint32_t nonce = 0;
    const std::uint32_t session = 0xA0000000u + answer_state;
    std::thread board_side([&] {
      for (int i = 0; i < 5000 && !answered; ++i) {
        fake.waitReadable(std::chrono::microseconds(1000));
        while (fake.receiveFrom(buf, size, from) == UdpSocket::Receive::kDatagram) {
          JointsCommand link;
          FrameInfo info;
          if (size > kMaxDatagramSize ||
              decodeCommand(std::span<const std::uint8_t>(buf.data(), size), link, &info) !=
                  DecodeResult::kOk ||
              (info.flags & link_flags::kLinkStart) == 0) {
            continue;  // e.g. the drives-off link end of the session before
          }
          nonce = info.nonce;
          if (with_pre) {
            if (stamp && pre_bytes.size() == kStateSizeV2) {
              putU32(pre_bytes.data() + offset::kSession, session);
              putU32(pre_bytes.data() + offset::kStNonce, nonce);
            }
            if (seal && resealable(pre_bytes.size(), false)) reseal(pre_bytes);
            (pre_from_board ? fake : stranger).sendTo(pre_bytes, to);
          }
          JointsState answer;
          answer.sequence_echo = link.sequence;
          FrameHeader h;
          h.flags = link_flags::kLinkStart;
          h.session = session;
          h.nonce = nonce;
          answer_size = encodeStateFrame(answer, answer_state, h, answer_bytes);
          fake.sendTo(std::span<const std::uint8_t>(answer_bytes.data(), answer_size), to);
          answered = true;
          break;
        }
      }
    });
    const std::uint64_t consumed_before = client.stats().accepted;
    const HalStatus h = client.activate();
    board_side.join();
    require(answered && h == HalStatus::kOk, "client: activate() failed");
    // The model: activate() forgets the filter and any unread state; the datagrams are
    // handled as link-answer candidates until one is accepted, the rest by the next read().
    cm.filter.armed = false;
    cm.pending = false;
    cm.nonce = nonce;
    bool got = false;
    if (with_pre) got = cm.datagram(pre_bytes, pre_from_board, true);
    answer_state += 1000;
    const std::span<const std::uint8_t> answer(answer_bytes.data(), answer_size);
    if (!got) {
      got = cm.datagram(answer, true, true);
      require(got, "model: the fake board's answer must be accepted");
      readClient(consumed_before);
    } else {
      // The answer is still queued (activate() stopped at the first accepted answer).
      readClient(consumed_before, answer);
    }
    require(client.sessionId() == cm.session_id, "client: the session id of the answer");
  }

  // read() until every datagram sent has been handled; then checks against the model.
  void readClient(std::uint64_t consumed, std::span<const std::uint8_t> queued = {}) {
    if (!queued.empty()) cm.datagram(queued, true, false);
    for (int tries = 0;; ++tries) {
      JointsState st;
      const HalStatus h = client.read(st);
      require(h == HalStatus::kOk || h == HalStatus::kNoNewData, "client: read() failed");
      const std::uint64_t accepted = client.stats().accepted;
      require((h == HalStatus::kOk) == (accepted > consumed),
              "client: read() says new data iff a state was accepted since the last one");
      const bool all_in = client.stats().received >= cm.n.received;
      if (h == HalStatus::kOk) {
        consumed = accepted;
        if (all_in) {
          require(cm.pending, "client: a new state the model did not accept");
          require(st.sequence_echo == cm.newest.sequence_echo &&
                      st.board_tick == cm.newest.board_tick && st.c_js == cm.newest.c_js,
                  "client: read() returned another state than the newest accepted one");
          cm.pending = false;
        }
      }
      if (all_in) break;
      require(tries < 2000, "client: a datagram sent over loopback never arrived");
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    require(!cm.pending, "client: an accepted state was not returned");
    const UdpLinkStats& s = client.stats();
    cm.n.compare(s.received, s.accepted, s.rejected, "client: counters differ from the model");
    require(s.state_gaps == cm.state_gaps, "client: state gaps");
    consumed_ = s.accepted;
  }

  std::uint64_t consumed_ = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Rig rig;
  rig.activate({}, true, false, false, false);
  std::array<std::uint8_t, kMaxChunk> chunk{};
  for (std::size_t i = 0; i + 3 <= size;) {
    const std::uint8_t op = data[i];
    std::size_t len = (data[i + 1] | static_cast<std::size_t>(data[i + 2]) << 8) & kMaxChunk;
    i += 3;
    len = std::min(len, size - i);
    std::copy(data + i, data + i + len, chunk.begin());
    i += len;
    const std::span<std::uint8_t> bytes(chunk.data(), len);
    const int route = op & 3;
    const bool seal = (op & 4) != 0, stamp = (op & 32) != 0;
    const bool relink = route >= 2 && (op & 16) != 0;
    if (relink) {
      // Stamped and sealed by the fake board once it knows the link nonce.
      rig.activate(bytes, route == 2, true, stamp, seal);
    } else {
      if (stamp && route < 2 && len == kCommandSizeV2) {
        // Bit 6: the previous session's id instead (a datagram of a session that ended).
        putU32(bytes.data() + offset::kSession,
               (op & 64) != 0 ? rig.bm.previous : rig.bm.session_id);
      }
      if (stamp && route >= 2 && len == kStateSizeV2) {
        putU32(bytes.data() + offset::kSession, rig.client.sessionId());
      }
      if (seal && resealable(len, route < 2)) reseal(bytes);
      if (route < 2) {
        UdpSocket& sender = route == 0 ? rig.pc : rig.stranger;
        require(sender.sendTo(bytes, rig.board.localAddress()), "send to the board");
        rig.bm.datagram(bytes, sender.localAddress());
        drainBoard(rig.board, rig.bm);
        if ((op & 8) != 0) {
          rig.board.endSession();
          rig.bm.endSession();
          drainBoard(rig.board, rig.bm);
        }
        continue;
      }
      const bool from_board = route == 2;
      require((from_board ? rig.fake : rig.stranger).sendTo(bytes, rig.client.localAddress()),
              "send to the client");
      rig.cm.datagram(bytes, from_board, false);
      rig.readClient(rig.consumed_);
    }
    if ((op & 8) != 0) {
      JointsCommand c;
      c.sequence = rig.next_command++;
      c.c_js = JointSpaceCommand::kHold;
      require(rig.client.write(c) == HalStatus::kOk, "client: write() failed");
    }
  }
  return 0;
}
