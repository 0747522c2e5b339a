// libFuzzer target for the master link's receivers (hal/src/master_link.cpp): what the arm
// (MasterLinkArm::poll) accepts from a station and what the station (MasterLinkStation::poll)
// accepts from the arm, each fed a sequence of datagrams over loopback UDP (the endpoints
// have no socket-free entry point). The key is fixed (bytes 0..31), so that the target can
// seal datagrams that reach past the tag; the session ids the endpoints draw at random are
// read back (the arm's session(), the station id of the station's hello).
//
// Invariants checked after every datagram, independently of the receivers' code:
//  - each datagram is received once and counted exactly once: accepted + rejected (auth,
//    replay, malformed, foreign) + ignored grows by exactly 1;
//  - a datagram not sealed with the key (garbage, one bit flipped in a sealed one, sealed
//    under another key) is never accepted and never reaches the output;
//  - a copy of a datagram the same end accepted before is never accepted again;
//  - the output (the master sample for the teleoperation seam, the slave reply for the
//    station) is empty unless the datagram was accepted, and then it is exactly the sealed
//    sample of the current session (values decoded here from the plaintext); the arm may
//    only lower the pedal (the gate of a new session), never raise it.
//
// Input: byte 0 bit 0 sets the arm's takeover silence to 0 ms (a stranger's hello takes the
// session over at once) instead of 500 ms. Then records [op][...]: op bits 0-1 route:
// 0 station socket -> arm, 1 stranger -> arm, 2 arm socket -> station, 3 stranger ->
// station. Bits 2-3 the kind: 0 raw bytes [len][len bytes]; 1 sealed; 2 sealed, then bit
// [u16] flipped (an index past the end: sealed under another key instead); 3 a copy of an
// earlier datagram [index]. A sealed record: [type][session selector][seq][payload bytes],
// type bits 0-2 the type (0 and 7 read as a sample), bit 3 makes the payload well formed
// (flags 0/1, reserved zero; a welcome names the station and echoes its hello's clock);
// selector bits 0-1: 0 the receiver's current session, 1 a station id (to the arm: one of 4
// fixed ids, bits 2-3; to the station: its own), 2 zero, 3 eight bytes of input; seq 255
// reads eight bytes of input. Bit 4 of op: the station calls connect() first (a hello).
#include <sodium.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "remedi/hal/master_link.hpp"
#include "remedi/hal/udp_socket.hpp"

using namespace remedi;
using namespace remedi::hal;
using namespace remedi::hal::mlink;

namespace {

[[noreturn]] void failure(const char* what) {
  std::fprintf(stderr, "fuzz_master_link: invariant broken: %s\n", what);
  std::abort();
}
void require(bool ok, const char* what) {
  if (!ok) failure(what);
}

UdpAddress loopback(std::uint16_t port) {
  UdpAddress a;
  std::string error;
  if (!resolveIpv4("127.0.0.1", port, a, error)) failure("resolve 127.0.0.1");
  return a;
}

void openLoopback(UdpSocket& s) {
  std::string error;
  if (!s.open(loopback(0), error)) failure("open a loopback socket");
}

std::uint64_t getU64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
void putU64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
double getF64(const std::uint8_t* p) {
  const std::uint64_t v = getU64(p);
  double d = 0.0;
  std::memcpy(&d, &v, 8);
  return d;
}
bool sameVec(const Vector3d& v, const std::uint8_t* p) {
  for (int i = 0; i < 3; ++i) {
    const double d = getF64(p + 8 * i);
    if (!(v[i] == d)) return false;
  }
  return true;
}

LinkKey fixedKey() {
  LinkKey k;
  for (std::size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<std::uint8_t>(i);
  return k;
}

struct Reader {
  const std::uint8_t* data;
  std::size_t size, at = 0;
  bool more() const { return at < size; }
  std::uint8_t u8() { return at < size ? data[at++] : 0; }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(u8()) << (8 * i);
    return v;
  }
};

struct Sent {
  std::vector<std::uint8_t> bytes;
  bool to_arm;
  bool authentic;
  bool accepted;
};

std::uint64_t counted(const Stats& s) {
  return s.accepted + s.rejected.total() + s.ignored;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static UdpSocket station_side, arm_side, stranger;  // raw peers of the arm and the station
  static bool opened = false;
  if (!opened) {
    openLoopback(station_side);
    openLoopback(arm_side);
    openLoopback(stranger);
    opened = true;
  }
  std::array<std::uint8_t, 2048> buf{};
  const auto drain = [&](UdpSocket& s, std::vector<std::vector<std::uint8_t>>* keep) {
    std::size_t n = 0;
    UdpAddress from;
    while (s.receiveFrom(buf, n, from) == UdpSocket::Receive::kDatagram) {
      if (keep) keep->emplace_back(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
    }
  };
  drain(station_side, nullptr);
  drain(arm_side, nullptr);
  drain(stranger, nullptr);

  Reader in{data, size};
  const LinkKey key = fixedKey();
  Keys keys;
  keys.derive(key);
  LinkKey other_key = key;
  other_key.bytes[0] ^= 0x80;
  Keys wrong;
  wrong.derive(other_key);

  auto arm = std::make_unique<MasterLinkArm>();
  auto station = std::make_unique<MasterLinkStation>();
  std::string error;
  ArmConfig ac;
  ac.listen = loopback(0);
  ac.key = key;
  ac.takeover_silence_ms = (in.u8() & 1) ? 0 : 500;
  if (!arm->open(ac, error)) failure("arm open");
  StationConfig sc;
  sc.arm = arm_side.localAddress();
  sc.local = loopback(0);
  sc.key = key;
  if (!station->open(sc, error)) failure("station open");

  std::uint64_t station_id = 0, hello_clock = 0;  // learned from the station's hellos
  const auto learnHellos = [&] {
    std::vector<std::vector<std::uint8_t>> got;
    drain(arm_side, &got);
    for (const auto& d : got) {
      Header h;
      std::array<std::uint8_t, kHelloPayload> p{};
      if (parseHeader(d, d.size(), h) && h.type == Type::kHello && mlink::open(keys.to_arm, d, p)) {
        station_id = h.session;
        hello_clock = getU64(p.data() + 8);
      }
    }
  };
  station->connect();
  learnHellos();
  require(station_id != 0, "the station's first hello");

  const std::array<std::uint64_t, 4> ids = {1, 2, 0x1234567890ABCDEFull, ~0ull};
  std::vector<Sent> history;
  int records = 0;
  while (in.more() && records++ < 256) {
    const std::uint8_t op = in.u8();
    const int route = op & 3, kind = (op >> 2) & 3;
    const bool to_arm = route < 2;
    if (op & 0x10) {
      station->connect();
      learnHellos();
    }
    std::vector<std::uint8_t> d;
    bool authentic = true;  // sealed with the key, unmodified
    const Sent* copy_of = nullptr;
    if (kind == 0) {
      const std::size_t n = in.u8();
      for (std::size_t i = 0; i < n; ++i) d.push_back(in.u8());
      authentic = false;
    } else if (kind == 3) {
      if (history.empty()) continue;
      copy_of = &history[in.u8() % history.size()];
      d = copy_of->bytes;
    } else {
      const std::uint8_t tb = in.u8();
      const int t = tb & 7;
      const Type type = static_cast<Type>(t == 0 || t == 7 ? 3 : t);
      const bool fix = (tb & 8) != 0;
      const std::uint8_t sel = in.u8();
      Header h;
      h.type = type;
      switch (sel & 3) {
        case 0:
          h.session = to_arm ? arm->session() : station->session();
          break;
        case 1:
          h.session = to_arm ? ids[(sel >> 2) & 3] : station_id;
          break;
        case 2:
          h.session = 0;
          break;
        default:
          h.session = in.u64();
      }
      const std::uint8_t sb = in.u8();
      h.seq = sb == 255 ? in.u64() : sb;
      std::array<std::uint8_t, 256> p{};
      const std::size_t plen = payloadSize(type);
      for (std::size_t i = 0; i < plen; ++i) p[i] = in.u8();
      if (fix) {
        switch (type) {
          case Type::kHello:
            p[0] &= 1;
            std::memset(p.data() + 1, 0, 7);
            break;
          case Type::kWelcome:
            putU64(p.data(), station_id);
            putU64(p.data() + 16, hello_clock);
            break;
          case Type::kMaster:
            p[128] &= 1;
            std::memset(p.data() + 129, 0, 7);
            break;
          case Type::kSlave:
            p[80] &= 1;
            std::memset(p.data() + 81, 0, 7);
            break;
          case Type::kBye:
            std::memset(p.data(), 0, 8);
            break;
          case Type::kNotice:
            break;
        }
      }
      std::array<std::uint8_t, kMaxDatagram> out{};
      const std::size_t flip = kind == 2 ? static_cast<std::size_t>(in.u8() | in.u8() << 8) : 0;
      const std::size_t total = kHeaderBytes + plen + kTagBytes;
      const bool other = kind == 2 && flip >= total * 8;
      const auto& k = other ? (to_arm ? wrong.to_arm : wrong.to_station)
                            : (to_arm ? keys.to_arm : keys.to_station);
      const std::size_t n = seal(k, h, std::span<const std::uint8_t>(p.data(), plen), out);
      require(n == total, "seal's size");
      d.assign(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
      if (kind == 2) {
        if (!other) d[flip / 8] = static_cast<std::uint8_t>(d[flip / 8] ^ (1u << (flip % 8)));
        authentic = false;
      }
    }
    // Garbage that happens to be a copy of an earlier datagram is a copy.
    if (!copy_of && kind == 0) {
      for (const Sent& s : history) {
        if (s.bytes == d) copy_of = &s;
      }
    }
    const bool was_accepted_here = copy_of && copy_of->accepted && copy_of->to_arm == to_arm;
    if (copy_of) authentic = copy_of->authentic;
    if (d.empty()) continue;  // a zero-length datagram is not one

    UdpSocket& from = route == 0   ? station_side
                      : route == 1 ? stranger
                      : route == 2 ? arm_side
                                   : stranger;
    const UdpAddress to = to_arm ? arm->localAddress() : station->localAddress();
    const Stats before = to_arm ? arm->stats() : station->stats();
    const std::uint64_t session_before = to_arm ? arm->session() : station->session();
    if (!from.sendTo(d, to)) failure("send over loopback");
    std::size_t outputs = 0;
    MasterMessage m{};
    SlaveMessage s{};
    for (int tries = 0; tries < 1000; ++tries) {  // loopback delivers at once; a margin
      if (to_arm) {
        const auto got = arm->poll(0.001 * records);
        outputs += got.size();
        if (!got.empty()) m = got.back();
        if (arm->stats().received != before.received) break;
      } else {
        const auto got = station->poll();
        outputs += got.size();
        if (!got.empty()) s = got.back();
        if (station->stats().received != before.received) break;
      }
    }
    const Stats& after = to_arm ? arm->stats() : station->stats();
    require(after.received == before.received + 1, "received once");
    require(counted(after) == counted(before) + 1, "counted exactly once");
    require(counted(after) == after.received, "received = accepted + rejected + ignored");
    const bool accepted = after.accepted == before.accepted + 1;
    if (!authentic) require(!accepted && outputs == 0, "a datagram not sealed with the key");
    if (was_accepted_here) require(!accepted && outputs == 0, "a copy accepted twice");
    require(outputs <= 1, "one datagram, at most one output");
    if (outputs == 1) {
      require(accepted, "an output from a datagram not accepted");
      Header h;
      require(parseHeader(d, d.size(), h), "an output from a malformed datagram");
      std::array<std::uint8_t, 256> p{};
      require(mlink::open(to_arm ? keys.to_arm : keys.to_station, d, p), "output, tag");
      require(h.session == session_before && h.session != 0, "an output of another session");
      if (to_arm) {
        require(h.type == Type::kMaster, "an arm's output from a non-sample");
        require(m.t_send == getF64(p.data()) && sameVec(m.x_m, p.data() + 32) &&
                    sameVec(m.dx_m, p.data() + 56) && sameVec(m.phi_m, p.data() + 80) &&
                    sameVec(m.u, p.data() + 104),
                "the arm's output is not the sealed sample");
        require(!m.pedal || p[128] == 1, "the arm raised the pedal");
      } else {
        require(h.type == Type::kSlave, "a station's output from a non-reply");
        require(s.t_send == getF64(p.data()) && sameVec(s.f_s, p.data() + 32) &&
                    sameVec(s.v, p.data() + 56) && s.coupled == (p[80] == 1) &&
                    s.seq == static_cast<std::uint32_t>(h.seq),
                "the station's output is not the sealed reply");
      }
    }
    if (history.size() < 64) history.push_back(Sent{d, to_arm, authentic, accepted});
    if (accepted) {
      for (Sent& e : history) {
        if (e.bytes == d && e.to_arm == to_arm) e.accepted = true;
      }
    }
    drain(station_side, nullptr);  // welcomes, notices
    drain(stranger, nullptr);
    learnHellos();
  }
  return 0;
}
