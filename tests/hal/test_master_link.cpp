// The master link (hal/master_link.hpp, docs/master-link-protocol.md): the AEAD round trip
// against libsodium's own decryption, every rejection reason, the replay window's edges, a
// wrong key, sessions (a restarted station never resumes a stale one; a pedal down at the
// connection does not reach the PC) — on loopback sockets, with a raw forger for datagrams
// that carry the peer's source address (root only; skipped with a warning otherwise).
// No timing: every wait polls until the datagram is there (bounded).
#include <sodium.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstring>
#include <limits>
#include <thread>
#include <vector>

#include "remedi/hal/master_link.hpp"
#include "support/alloc_counter.hpp"
#include "support/raw_udp.hpp"

using namespace remedi;
using namespace remedi::hal;
using namespace remedi::hal::mlink;

namespace {

LinkKey keyOf(std::uint8_t fill) {
  LinkKey k;
  k.bytes.fill(fill);
  return k;
}

UdpAddress loopback(std::uint16_t port = 0) {
  return UdpAddress{0x7F000001u, port};
}

// Polls `f` until it returns true (at most ~2 s).
template <class F>
bool eventually(F f) {
  for (int i = 0; i < 2000; ++i) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

struct Pair {
  MasterLinkArm arm;
  MasterLinkStation station;
  std::vector<MasterMessage> at_arm;
  std::vector<SlaveMessage> at_station;

  explicit Pair(const LinkKey& arm_key, const LinkKey& station_key,
                ChannelMode station_mode = ChannelMode::kDirect) {
    std::string error;
    ArmConfig a;
    a.listen = loopback();
    a.key = arm_key;
    REQUIRE(arm.open(a, error));
    StationConfig s;
    s.arm = loopback(arm.localAddress().port);
    s.local = loopback();
    s.key = station_key;
    s.mode = station_mode;
    REQUIRE(station.open(s, error));
  }
  // One round of both ends: the station connects or sends, the arm polls and replies.
  void round(const MasterMessage& m, double t = 0.0) {
    station.connect();
    for (const SlaveMessage& r : station.poll()) at_station.push_back(r);
    station.send(m);
    for (const MasterMessage& x : arm.poll(t)) at_arm.push_back(x);
    SlaveMessage reply;
    reply.t_send = t;
    reply.f_s = Vector3d(1, 2, 3);
    reply.coupled = true;
    arm.send(reply);
  }
  bool connect(const MasterMessage& m = {}) {
    return eventually([&] {
      round(m);
      return station.sessionUp() && arm.sessionUp();
    });
  }
};

MasterMessage sample(double x, bool pedal) {
  MasterMessage m;
  m.t_send = 0.5;
  m.x_m = Vector3d(x, -0.25, 0.125);
  m.dx_m = Vector3d(0.01, 0.02, 0.03);
  m.phi_m = Vector3d(0.1, -0.2, 0.3);
  m.u = Vector3d(4, 5, 6);
  m.pedal = pedal;
  return m;
}

std::vector<std::uint8_t> masterDatagram(const LinkKey& key, std::uint64_t session,
                                         std::uint64_t seq, double x = 0.0) {
  Keys k;
  k.derive(key);
  std::array<std::uint8_t, kMasterPayload> p{};
  std::memcpy(p.data() + 32, &x, 8);  // little-endian host (x86, arm64)
  std::vector<std::uint8_t> d(datagramSize(Type::kMaster));
  REQUIRE(seal(k.to_arm, Header{Type::kMaster, session, seq}, p, d) == d.size());
  return d;
}

}  // namespace

TEST_CASE("master link wire: sizes, and the seal opens with libsodium's own decryption") {
  CHECK(datagramSize(Type::kHello) == 56);
  CHECK(datagramSize(Type::kWelcome) == 64);
  CHECK(datagramSize(Type::kMaster) == 176);
  CHECK(datagramSize(Type::kSlave) == 128);
  CHECK(datagramSize(Type::kBye) == 48);
  CHECK(datagramSize(Type::kNotice) == 32);

  const LinkKey key = keyOf(7);
  // The oracle: the per-direction key from crypto_kdf directly, the nonce built from the
  // documented layout, libsodium's decrypt with the header as associated data.
  std::array<std::uint8_t, 32> sub{};
  REQUIRE(sodium_init() >= 0);
  crypto_kdf_derive_from_key(sub.data(), 32, 1, "RMDMLNK1", key.bytes.data());
  Keys k;
  k.derive(key);
  CHECK(k.to_arm == sub);
  CHECK(k.to_arm != k.to_station);

  std::array<std::uint8_t, kMasterPayload> plain{};
  for (std::size_t i = 0; i < plain.size(); ++i) plain[i] = static_cast<std::uint8_t>(i * 3);
  std::array<std::uint8_t, 176> d{};
  const Header h{Type::kMaster, 0x1122334455667788ull, 42};
  REQUIRE(seal(k.to_arm, h, plain, d) == 176);
  // Header bytes as the protocol document lays them out.
  CHECK(d[0] == 'R');
  CHECK(d[1] == 'M');
  CHECK(d[2] == 'M');
  CHECK(d[3] == 'L');
  CHECK(d[4] == 1);
  CHECK(d[5] == 3);
  CHECK(d[8] == 0x88);
  CHECK(d[15] == 0x11);
  CHECK(d[16] == 42);
  std::array<std::uint8_t, 24> nonce{};
  std::memcpy(nonce.data(), d.data() + 8, 16);  // session, sequence
  nonce[16] = 3;                                // type
  std::array<std::uint8_t, kMasterPayload> out{};
  unsigned long long n = 0;
  REQUIRE(crypto_aead_xchacha20poly1305_ietf_decrypt(out.data(), &n, nullptr, d.data() + 24,
                                                     176 - 24, d.data(), 24, nonce.data(),
                                                     sub.data()) == 0);
  CHECK(n == kMasterPayload);
  CHECK(out == plain);
  // The payload is encrypted: the plaintext does not appear in the datagram.
  CHECK(std::memcmp(d.data() + 24, plain.data(), plain.size()) != 0);

  std::array<std::uint8_t, kMasterPayload> back{};
  CHECK(open(k.to_arm, d, back));
  CHECK(back == plain);
  CHECK_FALSE(open(k.to_station, d, back));  // the other direction's key
  Keys wrong;
  wrong.derive(keyOf(8));
  CHECK_FALSE(open(wrong.to_arm, d, back));  // another shared key
  // Every single flipped bit, header (associated data: session, sequence, type) included,
  // is refused: by the header check or by the tag.
  int refused = 0;
  for (std::size_t byte = 0; byte < d.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      auto t = d;
      t[byte] = static_cast<std::uint8_t>(t[byte] ^ (1u << bit));
      refused += !open(k.to_arm, t, back);
    }
  }
  CHECK(refused == 176 * 8);
}

TEST_CASE("master link wire: the header check refuses truncated, oversized, garbage") {
  Keys k;
  k.derive(keyOf(1));
  std::array<std::uint8_t, kSlavePayload> p{};
  std::array<std::uint8_t, 512> d{};
  const std::size_t n = seal(k.to_station, Header{Type::kSlave, 5, 1}, p, d);
  Header h;
  CHECK(parseHeader(d, n, h));
  CHECK(h.type == Type::kSlave);
  CHECK(h.session == 5);
  CHECK(h.seq == 1);
  CHECK_FALSE(parseHeader(d, n - 1, h));  // truncated
  CHECK_FALSE(parseHeader(d, n + 1, h));  // oversized
  CHECK_FALSE(parseHeader(d, 0, h));
  CHECK_FALSE(parseHeader(d, 23, h));
  auto bad = d;
  bad[4] = 2;  // version
  CHECK_FALSE(parseHeader(bad, n, h));
  bad = d;
  bad[5] = 9;  // type
  CHECK_FALSE(parseHeader(bad, n, h));
  bad = d;
  bad[6] = 1;  // flags
  CHECK_FALSE(parseHeader(bad, n, h));
}

TEST_CASE("master link replay window: new, late, duplicate, too old, at its edges") {
  using V = ReplayWindow::Verdict;
  ReplayWindow w;
  CHECK(w.check(0) == V::kTooOld);  // 0 is never sent
  CHECK(w.check(1) == V::kNew);
  w.accept(1);
  CHECK(w.check(1) == V::kDuplicate);
  w.accept(100);
  CHECK(w.check(100) == V::kDuplicate);
  CHECK(w.check(37) == V::kLate);    // 100 - 63: the oldest the window still holds
  CHECK(w.check(36) == V::kTooOld);  // 100 - 64
  CHECK(w.check(1) == V::kTooOld);
  w.accept(37);
  CHECK(w.check(37) == V::kDuplicate);
  CHECK(w.check(99) == V::kLate);
  w.accept(101);  // slides by one: 37 is now 64 behind
  CHECK(w.check(37) == V::kTooOld);
  CHECK(w.check(38) == V::kLate);
  CHECK(w.check(100) == V::kDuplicate);
  w.accept(101 + 64);  // a jump of exactly the window: nothing of the old bitmap remains
  CHECK(w.check(101) == V::kTooOld);
  CHECK(w.check(102) == V::kLate);
  CHECK(w.check(165) == V::kDuplicate);
  CHECK(w.highest() == 165);
  CHECK(w.accepted() == 5);
}

TEST_CASE("master link endpoints: a session, samples both ways, RTT, the pedal gate") {
  Pair pair(keyOf(3), keyOf(3));
  REQUIRE(pair.connect(sample(0.25, true)));
  CHECK(pair.arm.session() == pair.station.session());
  CHECK(pair.arm.stats().sessions == 1);
  pair.at_arm.clear();
  pair.at_station.clear();
  // The station connects with its pedal down: the PC sees it up until it is released.
  REQUIRE(eventually([&] {
    pair.round(sample(0.25, true));
    return pair.at_arm.size() >= 3 && pair.at_station.size() >= 3;
  }));
  for (const MasterMessage& m : pair.at_arm) {
    CHECK_FALSE(m.pedal);
    CHECK(m.x_m == Vector3d(0.25, -0.25, 0.125));  // bit for bit
    CHECK(m.dx_m == Vector3d(0.01, 0.02, 0.03));
    CHECK(m.phi_m == Vector3d(0.1, -0.2, 0.3));
    CHECK(m.u == Vector3d(4, 5, 6));
    CHECK(m.t_send == 0.5);
  }
  for (std::size_t i = 1; i < pair.at_arm.size(); ++i) {
    CHECK(pair.at_arm[i].seq > pair.at_arm[i - 1].seq);
  }
  CHECK(pair.at_station.back().f_s == Vector3d(1, 2, 3));
  CHECK(pair.at_station.back().coupled);
  CHECK(pair.arm.pedalGated());
  pair.at_arm.clear();
  REQUIRE(eventually([&] {
    pair.round(sample(0.25, false));
    return !pair.at_arm.empty();
  }));
  CHECK_FALSE(pair.arm.pedalGated());
  pair.at_arm.clear();
  REQUIRE(eventually([&] {
    pair.round(sample(0.25, true));
    return !pair.at_arm.empty();
  }));
  CHECK(pair.at_arm.back().pedal);  // released and pressed again: it passes
  CHECK(pair.station.stats().rtt.count() > 0);
  CHECK(pair.arm.stats().rtt.count() > 0);
  CHECK(pair.arm.stats().rtt.maxSeconds() < 1.0);
  const Stats& a = pair.arm.stats();
  CHECK(a.rejected.total() == 0);
  CHECK(a.received == a.accepted + a.ignored);
}

TEST_CASE("master link endpoints: a wrong key never opens a session, and the station hears why") {
  Pair pair(keyOf(3), keyOf(4));
  REQUIRE(eventually([&] {
    pair.round(sample(0.0, false));
    return pair.station.lastNotice() != NoticeReason::kNone;
  }));
  CHECK(pair.station.lastNotice() == NoticeReason::kAuth);
  CHECK_FALSE(pair.station.sessionUp());
  CHECK_FALSE(pair.arm.sessionUp());
  CHECK(pair.arm.stats().rejected.auth > 0);
  CHECK(pair.arm.stats().accepted == 0);
  CHECK(pair.at_arm.empty());
  CHECK(pair.at_station.empty());
}

TEST_CASE("master link endpoints: a channel mode that is not the arm's is refused") {
  Pair pair(keyOf(3), keyOf(3), ChannelMode::kWave);
  REQUIRE(eventually([&] {
    pair.round(sample(0.0, false));
    return pair.station.lastNotice() != NoticeReason::kNone;
  }));
  CHECK(pair.station.lastNotice() == NoticeReason::kMode);
  CHECK_FALSE(pair.arm.sessionUp());
}

TEST_CASE("master link endpoints: every rejection reason is counted, nothing rejected arrives") {
  const LinkKey key = keyOf(9);
  Pair pair(key, key);
  REQUIRE(pair.connect());
  test::RawUdpForger forger;
  if (!forger.available()) {
    WARN("no raw sockets (needs CAP_NET_RAW): the forged-source part is skipped");
    return;
  }
  const std::uint16_t station_port = pair.station.localAddress().port;
  const std::uint16_t arm_port = pair.arm.localAddress().port;
  const std::uint64_t session = pair.arm.session();
  pair.at_arm.clear();
  // Genuine samples 1000..1002 first (x = 0.5), so that the window is far from the station's own.
  for (std::uint64_t s = 1000; s < 1003; ++s) {
    REQUIRE(forger.send(station_port, arm_port, masterDatagram(key, session, s, 0.5)));
  }
  REQUIRE(eventually([&] {
    for (const MasterMessage& m : pair.arm.poll(0.0)) pair.at_arm.push_back(m);
    return pair.at_arm.size() == 3;
  }));
  for (const MasterMessage& m : pair.at_arm) CHECK(m.x_m.x() == 0.5);
  const Stats before = pair.arm.stats();

  int sent = 0;
  auto send = [&](const std::vector<std::uint8_t>& d) {
    REQUIRE(forger.send(station_port, arm_port, d));
    ++sent;
  };
  // replay: a copy of an accepted one; one older than the window; one of another session
  send(masterDatagram(key, session, 1001, 9.0));
  send(masterDatagram(key, session, 1002 - 64, 9.0));
  send(masterDatagram(key, session + 1, 2000, 9.0));
  // auth: a flipped bit in the ciphertext, in the tag, in the sequence (associated data);
  // another key
  auto d = masterDatagram(key, session, 1100, 9.0);
  d[40] ^= 1;
  send(d);
  d = masterDatagram(key, session, 1101, 9.0);
  d.back() ^= 0x80;
  send(d);
  d = masterDatagram(key, session, 1102, 9.0);
  d[16] ^= 1;
  send(d);
  send(masterDatagram(keyOf(10), session, 1103, 9.0));
  // malformed: truncated, oversized, garbage, a state type the arm never receives
  d = masterDatagram(key, session, 1104, 9.0);
  d.pop_back();
  send(d);
  d = masterDatagram(key, session, 1105, 9.0);
  d.push_back(0);
  send(d);
  send(std::vector<std::uint8_t>(176, 0xA5));
  send(std::vector<std::uint8_t>(3, 1));
  // an authentic sample with a non-finite value: malformed after the tag
  d = masterDatagram(key, session, 1106, std::numeric_limits<double>::quiet_NaN());
  send(d);
  // foreign: a genuine datagram from another port while the session is up
  UdpSocket other;
  std::string error;
  REQUIRE(other.open(loopback(), error));
  const auto g = masterDatagram(key, session, 1107, 9.0);
  REQUIRE(other.sendTo(g, loopback(arm_port)));
  ++sent;

  std::vector<MasterMessage> arrived;
  REQUIRE(eventually([&] {
    for (const MasterMessage& m : pair.arm.poll(0.0)) arrived.push_back(m);
    return pair.arm.stats().received - before.received == static_cast<std::uint64_t>(sent);
  }));
  const Stats& a = pair.arm.stats();
  CHECK(arrived.empty());  // nothing rejected reaches the seam
  CHECK(a.accepted == before.accepted);
  CHECK(a.rejected.replay - before.rejected.replay == 3);
  CHECK(a.rejected.auth - before.rejected.auth == 4);
  CHECK(a.rejected.malformed - before.rejected.malformed == 5);
  CHECK(a.rejected.foreign - before.rejected.foreign == 1);
  CHECK(a.received == a.accepted + a.rejected.total() + a.ignored);
}

TEST_CASE("master link endpoints: a restarted station gets a new session, the old one stays dead") {
  const LinkKey key = keyOf(11);
  std::string error;
  MasterLinkArm arm;
  ArmConfig ac;
  ac.listen = loopback();
  ac.key = key;
  ac.takeover_silence_ms = 0;  // no waiting in a test: the restart is immediate
  REQUIRE(arm.open(ac, error));
  StationConfig sc;
  sc.arm = loopback(arm.localAddress().port);
  sc.local = loopback();
  sc.key = key;
  auto first = std::make_unique<MasterLinkStation>();
  REQUIRE(first->open(sc, error));
  REQUIRE(eventually([&] {
    first->connect();
    arm.poll(0.0);
    first->poll();
    return first->sessionUp();
  }));
  const std::uint64_t old_session = arm.session();
  const std::uint16_t old_port = first->localAddress().port;
  first.reset();  // killed: no bye

  MasterLinkStation second;
  REQUIRE(second.open(sc, error));
  REQUIRE(eventually([&] {
    second.connect();
    arm.poll(0.0);
    second.poll();
    return second.sessionUp();
  }));
  CHECK(arm.session() != old_session);
  CHECK(arm.session() == second.session());
  CHECK(arm.stats().sessions == 2);
  CHECK(arm.pedalGated());  // the new session's pedal must be released first, again

  test::RawUdpForger forger;
  if (!forger.available()) return;
  // A sample of the stale session, from the new station's own address: a replay, not used.
  const Stats before = arm.stats();
  REQUIRE(forger.send(second.localAddress().port, arm.localAddress().port,
                      masterDatagram(key, old_session, 5000, 1.0)));
  std::size_t got = 0;
  REQUIRE(eventually([&] {
    got += arm.poll(0.0).size();
    return arm.stats().received > before.received;
  }));
  CHECK(got == 0);
  CHECK(arm.stats().rejected.replay == before.rejected.replay + 1);
  (void)old_port;
}

TEST_CASE("master link RTT histogram: percentiles within one 100 us bin of the sorted samples") {
  WideRttHistogram h;
  std::vector<std::int64_t> v;
  std::uint64_t x = 12345;
  for (int i = 0; i < 5000; ++i) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    const auto ns = static_cast<std::int64_t>((x >> 20) % 400000000ull);  // up to 400 ms
    v.push_back(ns);
    h.add(ns);
  }
  std::sort(v.begin(), v.end());
  CHECK(h.count() == 5000);
  CHECK(h.minSeconds() == Approx(1e-9 * static_cast<double>(v.front())).epsilon(1e-12));
  CHECK(h.maxSeconds() == Approx(1e-9 * static_cast<double>(v.back())).epsilon(1e-12));
  for (double p : {0.01, 0.5, 0.9, 0.99}) {
    const double exact = 1e-9 * static_cast<double>(v[static_cast<std::size_t>(p * 5000) - 1]);
    CHECK(h.percentileSeconds(p) >= exact);
    CHECK(h.percentileSeconds(p) <= exact + 1e-4 + 1e-12);
  }
  h.add(3000000000);  // beyond 2 s: the overflow bin, max exact
  CHECK(h.maxSeconds() == Approx(3.0));
  CHECK(h.percentileSeconds(1.0) == Approx(3.0));
}

TEST_CASE("master link endpoints: a tick of either end allocates nothing") {
  Pair pair(keyOf(5), keyOf(5));
  REQUIRE(pair.connect());
  pair.at_arm.reserve(100000);
  pair.at_station.reserve(100000);
  std::size_t got = 0;
  SlaveMessage reply;
  reply.f_s = Vector3d(1, 2, 3);
  std::size_t allocations = 0;
  {
    test::AllocationCounter counter;
    for (int i = 0; i < 2000 && got < 500; ++i) {
      got += pair.station.poll().size();
      pair.station.send(sample(0.1, false));
      got += pair.arm.poll(0.0).size();
      pair.arm.send(reply);
    }
    allocations = counter.count();
  }
  CHECK(got >= 500);
  CHECK(allocations == 0);
}

TEST_CASE(
    "master link endpoints: an echo from the future or a hold time beyond the clock is no "
    "round trip (found by fuzz_master_link: a signed overflow)") {
  // The station against an arm played here by a plain socket: the welcome, then replies
  // whose echoed timestamp and hold time (offsets 16 and 24) are extreme. They come from a
  // key holder, but no value may make the receiver overflow (UBSan) or count a round trip
  // that ended before it began: only now - echo - hold >= 0 with echo <= now is one.
  const LinkKey key = keyOf(11);
  Keys k;
  k.derive(key);
  UdpSocket arm;
  std::string error;
  REQUIRE(arm.open(loopback(), error));
  MasterLinkStation station;
  StationConfig sc;
  sc.arm = loopback(arm.localAddress().port);
  sc.local = loopback();
  sc.key = key;
  REQUIRE(station.open(sc, error));
  station.connect();
  std::array<std::uint8_t, kMaxDatagram> buf{};
  std::size_t n = 0;
  UdpAddress from;
  REQUIRE(
      eventually([&] { return arm.receiveFrom(buf, n, from) == UdpSocket::Receive::kDatagram; }));
  Header hello;
  REQUIRE(parseHeader(buf, n, hello));
  std::array<std::uint8_t, kHelloPayload> hp{};
  REQUIRE(mlink::open(k.to_arm, std::span<const std::uint8_t>(buf.data(), n), hp));
  std::array<std::uint8_t, kWelcomePayload> w{};
  std::memcpy(w.data(), &hello.session, 8);      // the station id (little-endian host)
  std::memcpy(w.data() + 16, hp.data() + 8, 8);  // the hello's clock
  const std::uint64_t session = 0x5151515151515151ull;
  std::array<std::uint8_t, kMaxDatagram> out{};
  std::size_t size = seal(k.to_station, Header{Type::kWelcome, session, 1}, w, out);
  REQUIRE(arm.sendTo(std::span<const std::uint8_t>(out.data(), size), from));
  REQUIRE(eventually([&] {
    station.poll();
    return station.sessionUp();
  }));
  REQUIRE(station.stats().rtt.count() == 1);  // the welcome's
  const double welcome_rtt = station.stats().rtt.maxSeconds();
  const std::int64_t big = std::numeric_limits<std::int64_t>::max();
  const std::array<std::array<std::int64_t, 2>, 3> cases = {{
      {big, big / 2},  // an echo far in the future: now - echo - hold overflowed
      {big, 0},        // in the future, no hold
      {1, big},        // a hold longer than the clock's whole run
  }};
  std::uint64_t seq = 1;
  for (const auto& c : cases) {
    std::array<std::uint8_t, kSlavePayload> p{};
    std::memcpy(p.data() + 16, &c[0], 8);
    std::memcpy(p.data() + 24, &c[1], 8);
    size = seal(k.to_station, Header{Type::kSlave, session, seq++}, p, out);
    REQUIRE(arm.sendTo(std::span<const std::uint8_t>(out.data(), size), from));
  }
  std::size_t replies = 0;
  REQUIRE(eventually([&] {
    replies += station.poll().size();
    return replies == cases.size();
  }));
  CHECK(station.stats().accepted == 1 + cases.size());  // authentic, accepted: only no RTT
  CHECK(station.stats().rtt.count() == 1);
  CHECK(station.stats().rtt.maxSeconds() == welcome_rtt);
}
