#include "remedi/hal/master_link.hpp"

#include <sodium.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace remedi::hal::mlink {
namespace {

static_assert(crypto_aead_xchacha20poly1305_ietf_ABYTES == kTagBytes);
static_assert(crypto_aead_xchacha20poly1305_ietf_NPUBBYTES == 24);
static_assert(crypto_aead_xchacha20poly1305_ietf_KEYBYTES == 32);
static_assert(crypto_kdf_KEYBYTES == kLinkKeyBytes);
static_assert(crypto_kdf_CONTEXTBYTES == 8);

constexpr char kKdfContext[9] = "RMDMLNK1";
constexpr int kMaxDrainPerPoll = 256;  // datagrams read per tick at most (a flood waits)

void putU64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint64_t getU64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
void putU32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t getU32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
void putF64(std::uint8_t* p, double d) {
  std::uint64_t v = 0;
  std::memcpy(&v, &d, 8);
  putU64(p, v);
}
double getF64(const std::uint8_t* p) {
  const std::uint64_t v = getU64(p);
  double d = 0.0;
  std::memcpy(&d, &v, 8);
  return d;
}
void putVec(std::uint8_t* p, const Vector3d& v) {
  for (int i = 0; i < 3; ++i) putF64(p + 8 * i, v[i]);
}
bool getVec(const std::uint8_t* p, Vector3d& v) {
  for (int i = 0; i < 3; ++i) v[i] = getF64(p + 8 * i);
  return v.allFinite();
}
bool zeros(const std::uint8_t* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (p[i] != 0) return false;
  }
  return true;
}

void nonceOf(const Header& h, std::uint8_t* nonce) {
  std::memset(nonce, 0, crypto_aead_xchacha20poly1305_ietf_NPUBBYTES);
  putU64(nonce, h.session);
  putU64(nonce + 8, h.seq);
  nonce[16] = static_cast<std::uint8_t>(h.type);
}

void initSodium() {
  static const int ok = sodium_init();
  (void)ok;  // hal::loadLinkKey aborts when libsodium cannot start; a key was loaded first
}

std::uint64_t randomNonZero64() {
  initSodium();
  std::uint64_t v = 0;
  while (v == 0) randombytes_buf(&v, sizeof v);
  return v;
}

// The values of a sample's payload are checked after its tag: finite numbers, flags 0 or 1,
// reserved bytes zero (one encoding per message).
bool decodeMaster(const std::uint8_t* p, MasterMessage& m) {
  m.t_send = getF64(p);
  if (!std::isfinite(m.t_send)) return false;
  if (!getVec(p + 32, m.x_m) || !getVec(p + 56, m.dx_m) || !getVec(p + 80, m.phi_m) ||
      !getVec(p + 104, m.u)) {
    return false;
  }
  if (p[128] > 1 || !zeros(p + 129, 7)) return false;
  m.pedal = p[128] == 1;
  return true;
}

bool decodeSlave(const std::uint8_t* p, SlaveMessage& s) {
  s.t_send = getF64(p);
  if (!std::isfinite(s.t_send)) return false;
  if (!getVec(p + 32, s.f_s) || !getVec(p + 56, s.v)) return false;
  if (p[80] > 1 || !zeros(p + 81, 7)) return false;
  s.coupled = p[80] == 1;
  return true;
}

}  // namespace

std::size_t payloadSize(Type t) {
  switch (t) {
    case Type::kHello:
      return kHelloPayload;
    case Type::kWelcome:
      return kWelcomePayload;
    case Type::kMaster:
      return kMasterPayload;
    case Type::kSlave:
      return kSlavePayload;
    case Type::kBye:
      return kByePayload;
    case Type::kNotice:
      return kNoticePayload;
  }
  return 0;
}

std::size_t datagramSize(Type type) {
  const std::size_t p = payloadSize(type);
  if (p == 0) return 0;
  return type == Type::kNotice ? kHeaderBytes + p : kHeaderBytes + p + kTagBytes;
}

const char* toString(NoticeReason r) {
  switch (r) {
    case NoticeReason::kNone:
      return "none";
    case NoticeReason::kAuth:
      return "authentication failed: the station's key is not the arm's";
    case NoticeReason::kMode:
      return "the station's channel mode is not the arm's";
    case NoticeReason::kBusy:
      return "another station holds the session";
  }
  return "unknown";
}

void Keys::derive(const LinkKey& key) {
  initSodium();
  crypto_kdf_derive_from_key(to_arm.data(), to_arm.size(), 1, kKdfContext, key.bytes.data());
  crypto_kdf_derive_from_key(to_station.data(), to_station.size(), 2, kKdfContext,
                             key.bytes.data());
}

void Keys::wipe() {
  sodium_memzero(to_arm.data(), to_arm.size());
  sodium_memzero(to_station.data(), to_station.size());
}

std::size_t seal(const std::array<std::uint8_t, 32>& key, const Header& h,
                 std::span<const std::uint8_t> payload, std::span<std::uint8_t> out) {
  const std::size_t n = kHeaderBytes + payload.size() + kTagBytes;
  if (out.size() < n) return 0;
  std::uint8_t* o = out.data();
  putU32(o, kMagic);
  o[4] = kVersion;
  o[5] = static_cast<std::uint8_t>(h.type);
  o[6] = 0;
  o[7] = 0;
  putU64(o + 8, h.session);
  putU64(o + 16, h.seq);
  std::uint8_t nonce[crypto_aead_xchacha20poly1305_ietf_NPUBBYTES];
  nonceOf(h, nonce);
  unsigned long long clen = 0;
  crypto_aead_xchacha20poly1305_ietf_encrypt(o + kHeaderBytes, &clen, payload.data(),
                                             payload.size(), o, kHeaderBytes, nullptr, nonce,
                                             key.data());
  return n;
}

bool parseHeader(std::span<const std::uint8_t> bytes, std::size_t size, Header& h) {
  if (size < kHeaderBytes || size > bytes.size()) return false;
  const std::uint8_t* p = bytes.data();
  if (getU32(p) != kMagic || p[4] != kVersion || p[6] != 0 || p[7] != 0) return false;
  if (p[5] < 1 || p[5] > 6) return false;
  h.type = static_cast<Type>(p[5]);
  if (size != datagramSize(h.type)) return false;
  h.session = getU64(p + 8);
  h.seq = getU64(p + 16);
  return true;
}

bool open(const std::array<std::uint8_t, 32>& key, std::span<const std::uint8_t> datagram,
          std::span<std::uint8_t> payload) {
  Header h;
  if (!parseHeader(datagram, datagram.size(), h) || h.type == Type::kNotice) return false;
  const std::size_t plen = payloadSize(h.type);
  if (payload.size() < plen) return false;
  std::uint8_t nonce[crypto_aead_xchacha20poly1305_ietf_NPUBBYTES];
  nonceOf(h, nonce);
  unsigned long long mlen = 0;
  return crypto_aead_xchacha20poly1305_ietf_decrypt(payload.data(), &mlen, nullptr,
                                                    datagram.data() + kHeaderBytes,
                                                    datagram.size() - kHeaderBytes, datagram.data(),
                                                    kHeaderBytes, nonce, key.data()) == 0 &&
         mlen == plen;
}

void WideRttHistogram::add(std::int64_t rtt_ns) {
  if (rtt_ns < 0) rtt_ns = 0;
  const std::int64_t bin = rtt_ns / 100000;
  ++bins_[static_cast<std::size_t>(bin < kBins ? bin : kBins)];
  if (count_ == 0 || rtt_ns < min_ns_) min_ns_ = rtt_ns;
  if (count_ == 0 || rtt_ns > max_ns_) max_ns_ = rtt_ns;
  ++count_;
}

double WideRttHistogram::percentileSeconds(double p) const {
  if (count_ == 0) return 0.0;
  const double want = std::clamp(p, 0.0, 1.0) * static_cast<double>(count_);
  std::uint64_t seen = 0;
  for (int i = 0; i <= kBins; ++i) {
    seen += bins_[static_cast<std::size_t>(i)];
    if (static_cast<double>(seen) >= want && seen > 0) {
      const double edge = i < kBins ? 1e-4 * (i + 1) : maxSeconds();
      return std::min(edge, maxSeconds());
    }
  }
  return maxSeconds();
}

ReplayWindow::Verdict ReplayWindow::check(std::uint64_t seq) const {
  if (seq == 0) return Verdict::kTooOld;
  if (seq > highest_) return Verdict::kNew;
  const std::uint64_t back = highest_ - seq;
  if (back >= kSize) return Verdict::kTooOld;
  return (bitmap_ >> back) & 1u ? Verdict::kDuplicate : Verdict::kLate;
}

void ReplayWindow::accept(std::uint64_t seq) {
  ++accepted_;
  if (seq > highest_) {
    const std::uint64_t shift = seq - highest_;
    bitmap_ = shift >= kSize ? 0 : bitmap_ << shift;
    bitmap_ |= 1u;
    highest_ = seq;
  } else {
    bitmap_ |= std::uint64_t{1} << (highest_ - seq);
  }
}

std::int64_t nowNs() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

std::uint64_t LinkEnd::lostSoFar() const {
  return lost_before_ + (window_.highest() - window_.accepted());
}

bool LinkEnd::openSocket(const UdpAddress& local, const LinkKey& key, std::string& error) {
  keys_.derive(key);
  if (!socket_.open(local, error)) return false;
  socket_.setReceiveBuffer(4 << 20);  // a burst (a flood, a stall) waits for the next tick
  return true;
}

bool LinkEnd::sendSealed(const std::array<std::uint8_t, 32>& key, const Header& h,
                         std::span<const std::uint8_t> payload, const UdpAddress& to) {
  const std::size_t n = seal(key, h, payload, tx_);
  const bool ok = socket_.sendTo(std::span<const std::uint8_t>(tx_.data(), n), to);
  ++stats_.sent;
  if (!ok) ++stats_.send_failures;
  return ok;
}

void LinkEnd::stampEcho(std::span<std::uint8_t> payload, std::int64_t now) const {
  putU64(payload.data() + 8, static_cast<std::uint64_t>(now));
  putU64(payload.data() + 16, static_cast<std::uint64_t>(peer_mono_ns_));
  putU64(payload.data() + 24,
         peer_mono_ns_ != 0 ? static_cast<std::uint64_t>(now - peer_received_ns_) : 0u);
}

void LinkEnd::takeEcho(std::span<const std::uint8_t> payload, std::int64_t now) {
  const auto mono = static_cast<std::int64_t>(getU64(payload.data() + 8));
  const auto echo = static_cast<std::int64_t>(getU64(payload.data() + 16));
  const auto hold = static_cast<std::int64_t>(getU64(payload.data() + 24));
  // In this order, so that no peer's value can overflow the subtraction: an echo from the
  // future or a hold longer than the time since the echo is no round trip.
  if (echo > 0 && echo <= now && hold >= 0 && hold <= now - echo) {
    stats_.rtt.add(now - echo - hold);
    last_rtt_s_ = 1e-9 * static_cast<double>(now - echo - hold);
  }
  if (mono > peer_mono_ns_) {
    peer_mono_ns_ = mono;
    peer_received_ns_ = now;
  }
}

void LinkEnd::endSession() {
  // The window stays until the next session: a datagram of this session still in flight
  // is a straggler (ignored, and no longer lost), a copy of one already received a replay.
  ended_session_ = session_;
  session_ = 0;
}

void LinkEnd::countStale(const Header& h) {
  const ReplayWindow::Verdict v = window_.check(h.seq);
  if (h.session != 0 && h.session == ended_session_ &&
      (v == ReplayWindow::Verdict::kNew || v == ReplayWindow::Verdict::kLate)) {
    window_.accept(h.seq);
    ++stats_.ignored;
  } else {
    ++stats_.rejected.replay;
  }
}

void LinkEnd::newSession(std::uint64_t id) {
  lost_before_ += window_.highest() - window_.accepted();
  window_.reset();
  ended_session_ = 0;
  session_ = id;
  next_seq_ = 1;
  peer_mono_ns_ = 0;
  peer_received_ns_ = 0;
  ++stats_.sessions;
}

// ---- the arm's PC ----

bool MasterLinkArm::open(const ArmConfig& config, std::string& error) {
  config_ = config;
  return openSocket(config.listen, config.key, error);
}

void MasterLinkArm::sendNotice(NoticeReason reason, const UdpAddress& to, std::int64_t now) {
  // Unauthenticated (the sender may not have our key): only a hint for its operator,
  // smaller than what provoked it and at most 10 a second, so it cannot amplify a flood.
  if (now - last_notice_ns_ < 100000000) return;
  last_notice_ns_ = now;
  std::uint8_t* o = tx_.data();
  std::memset(o, 0, datagramSize(Type::kNotice));
  putU32(o, kMagic);
  o[4] = kVersion;
  o[5] = static_cast<std::uint8_t>(Type::kNotice);
  o[kHeaderBytes] = static_cast<std::uint8_t>(reason);
  socket_.sendTo(std::span<const std::uint8_t>(o, datagramSize(Type::kNotice)), to);
  ++stats_.notices;
}

void MasterLinkArm::onHello(std::span<const std::uint8_t> bytes, const Header& h,
                            const UdpAddress& from, std::int64_t now, double t) {
  std::array<std::uint8_t, kHelloPayload> p{};
  if (!mlink::open(keys_.to_arm, bytes, p)) {
    ++stats_.rejected.auth;
    sendNotice(NoticeReason::kAuth, from, now);
    return;
  }
  if (h.session == 0 || p[0] > 1 || !zeros(p.data() + 1, 7)) {
    ++stats_.rejected.malformed;
    return;
  }
  const std::uint64_t station = h.session;
  for (std::uint64_t old : old_ids_) {
    if (old == station) {  // a hello of a station whose session has ended
      ++stats_.rejected.replay;
      return;
    }
  }
  if (sessionUp() && station == station_id_) {
    const ReplayWindow::Verdict v = hello_window_.check(h.seq);
    if (!(from == peer_) || v == ReplayWindow::Verdict::kDuplicate ||
        v == ReplayWindow::Verdict::kTooOld) {
      ++stats_.rejected.replay;
      return;
    }
    hello_window_.accept(h.seq);
    if (v == ReplayWindow::Verdict::kLate) {  // an older retry overtaken in the network
      ++stats_.ignored;
      return;
    }
    hello_seq_ = h.seq;  // its welcome was lost: the same one again
    ++stats_.accepted;
    last_from_peer_ns_ = now;
    socket_.sendTo(std::span<const std::uint8_t>(welcome_.data(), welcome_size_), peer_);
    ++stats_.sent;
    return;
  }
  if (static_cast<ChannelMode>(p[0]) != config_.mode) {
    ++stats_.ignored;
    sendNotice(NoticeReason::kMode, from, now);
    return;
  }
  // A new station (or this one restarted): a new session; the old one is over for good.
  ++stats_.accepted;
  if (station_id_ != 0) {
    old_ids_[old_next_] = station_id_;
    old_next_ = (old_next_ + 1) % old_ids_.size();
  }
  newSession(randomNonZero64());
  station_id_ = station;
  hello_seq_ = h.seq;
  hello_window_.reset();
  hello_window_.accept(h.seq);
  peer_ = from;
  last_from_peer_ns_ = now;
  pedal_gate_ = true;
  seq_base_ = seq_top_;
  std::array<std::uint8_t, kWelcomePayload> w{};
  putU64(w.data(), station);
  putF64(w.data() + 8, t);
  putU64(w.data() + 16, getU64(p.data() + 8));  // the hello's clock, for the station's RTT
  welcome_size_ = seal(keys_.to_station, Header{Type::kWelcome, session_, 1}, w, welcome_);
  socket_.sendTo(std::span<const std::uint8_t>(welcome_.data(), welcome_size_), peer_);
  ++stats_.sent;
}

std::span<const MasterMessage> MasterLinkArm::poll(double t) {
  std::size_t n = 0;
  for (int i = 0; i < kMaxDrainPerPoll && n < out_.size(); ++i) {
    std::size_t size = 0;
    UdpAddress from;
    if (socket_.receiveFrom(rx_, size, from) != UdpSocket::Receive::kDatagram) break;
    const std::int64_t now = nowNs();
    ++stats_.received;
    Header h;
    if (!parseHeader(rx_, size, h) ||
        (h.type != Type::kHello && h.type != Type::kMaster && h.type != Type::kBye)) {
      ++stats_.rejected.malformed;
      continue;
    }
    const std::span<const std::uint8_t> bytes(rx_.data(), size);
    if (sessionUp() && !(from == peer_)) {
      const bool takeover = h.type == Type::kHello &&
                            now - last_from_peer_ns_ >=
                                static_cast<std::int64_t>(config_.takeover_silence_ms) * 1000000;
      if (!takeover) {
        ++stats_.rejected.foreign;
        continue;
      }
    }
    if (h.type == Type::kHello) {
      onHello(bytes, h, from, now, t);
      continue;
    }
    std::array<std::uint8_t, kMasterPayload> p{};
    if (!mlink::open(keys_.to_arm, bytes, p)) {
      ++stats_.rejected.auth;
      continue;
    }
    if (!sessionUp() || h.session != session_) {  // authentic, of a session that is over
      countStale(h);
      continue;
    }
    const ReplayWindow::Verdict v = window_.check(h.seq);
    if (v == ReplayWindow::Verdict::kDuplicate || v == ReplayWindow::Verdict::kTooOld) {
      ++stats_.rejected.replay;
      continue;
    }
    if (h.type == Type::kBye) {
      if (!zeros(p.data(), kByePayload)) {
        ++stats_.rejected.malformed;
        continue;
      }
      window_.accept(h.seq);
      ++stats_.accepted;
      old_ids_[old_next_] = station_id_;
      old_next_ = (old_next_ + 1) % old_ids_.size();
      endSession();
      continue;
    }
    MasterMessage& m = out_[n];
    if (!decodeMaster(p.data(), m)) {
      ++stats_.rejected.malformed;
      continue;
    }
    window_.accept(h.seq);
    ++stats_.accepted;
    if (v == ReplayWindow::Verdict::kLate) ++stats_.late;
    last_from_peer_ns_ = now;
    takeEcho(p, now);
    if (pedal_gate_) {  // a station that connects with its pedal down must release it first
      if (!m.pedal) pedal_gate_ = false;
      m.pedal = false;
    }
    const auto seq = static_cast<std::uint32_t>(seq_base_ + static_cast<std::uint32_t>(h.seq));
    m.seq = seq;
    if (seq > seq_top_) seq_top_ = seq;
    ++n;
  }
  return {out_.data(), n};
}

void MasterLinkArm::send(const SlaveMessage& reply) {
  if (!sessionUp()) return;
  const std::int64_t now = nowNs();
  std::array<std::uint8_t, kSlavePayload> p{};
  putF64(p.data(), reply.t_send);
  stampEcho(p, now);
  putVec(p.data() + 32, reply.f_s);
  putVec(p.data() + 56, reply.v);
  p[80] = reply.coupled ? 1 : 0;
  sendSealed(keys_.to_station, Header{Type::kSlave, session_, next_seq_++}, p, peer_);
}

void MasterLinkArm::close() {
  if (!sessionUp()) return;
  const std::array<std::uint8_t, kByePayload> p{};
  sendSealed(keys_.to_station, Header{Type::kBye, session_, next_seq_++}, p, peer_);
  old_ids_[old_next_] = station_id_;
  old_next_ = (old_next_ + 1) % old_ids_.size();
  endSession();
}

// ---- the doctor's station ----

bool MasterLinkStation::open(const StationConfig& config, std::string& error) {
  config_ = config;
  station_id_ = randomNonZero64();
  return openSocket(config.local, config.key, error);
}

void MasterLinkStation::connect() {
  if (sessionUp() || ended_) return;
  const std::int64_t now = nowNs();
  if (hello_seq_ > 0 &&
      now - last_hello_ns_ < static_cast<std::int64_t>(config_.hello_retry_ms) * 1000000) {
    return;
  }
  last_hello_ns_ = now;
  std::array<std::uint8_t, kHelloPayload> p{};
  p[0] = static_cast<std::uint8_t>(config_.mode);
  putU64(p.data() + 8, static_cast<std::uint64_t>(now));
  sendSealed(keys_.to_arm, Header{Type::kHello, station_id_, ++hello_seq_}, p, config_.arm);
}

std::span<const SlaveMessage> MasterLinkStation::poll() {
  std::size_t n = 0;
  for (int i = 0; i < kMaxDrainPerPoll && n < out_.size(); ++i) {
    std::size_t size = 0;
    UdpAddress from;
    if (socket_.receiveFrom(rx_, size, from) != UdpSocket::Receive::kDatagram) break;
    const std::int64_t now = nowNs();
    ++stats_.received;
    Header h;
    if (!parseHeader(rx_, size, h) || h.type == Type::kHello || h.type == Type::kMaster) {
      ++stats_.rejected.malformed;
      continue;
    }
    if (!(from == config_.arm)) {
      ++stats_.rejected.foreign;
      continue;
    }
    if (h.type == Type::kNotice) {
      const std::uint8_t* q = rx_.data() + kHeaderBytes;
      if (h.session != 0 || h.seq != 0 || q[0] < 1 || q[0] > 3 || !zeros(q + 1, 7)) {
        ++stats_.rejected.malformed;
        continue;
      }
      ++stats_.notices;
      ++stats_.ignored;  // not authenticated: reported, never acted on
      notice_ = static_cast<NoticeReason>(q[0]);
      continue;
    }
    const std::span<const std::uint8_t> bytes(rx_.data(), size);
    std::array<std::uint8_t, kSlavePayload> p{};
    if (!mlink::open(keys_.to_station, bytes, p)) {
      ++stats_.rejected.auth;
      continue;
    }
    if (h.type == Type::kWelcome) {
      if (sessionUp() && h.session == session_ && getU64(p.data()) == station_id_) {
        ++stats_.ignored;  // the same welcome again: the arm answered a repeated hello
        continue;
      }
      if (getU64(p.data()) != station_id_ || sessionUp() || ended_ || h.seq != 1 ||
          h.session == 0) {
        ++stats_.rejected.replay;  // another station's, a repeat, or after the end
        continue;
      }
      const double t_arm = getF64(p.data() + 8);
      const auto echo = static_cast<std::int64_t>(getU64(p.data() + 16));
      if (!std::isfinite(t_arm) || echo <= 0 || echo > now) {
        ++stats_.rejected.malformed;
        continue;
      }
      ++stats_.accepted;
      newSession(h.session);
      stats_.rtt.add(now - echo);
      last_rtt_s_ = 1e-9 * static_cast<double>(now - echo);
      arm_time_ = t_arm + 0.5 * last_rtt_s_;
      welcome_ns_ = now;
      continue;
    }
    if (!sessionUp() || h.session != session_) {
      countStale(h);
      continue;
    }
    const ReplayWindow::Verdict v = window_.check(h.seq);
    if (v == ReplayWindow::Verdict::kDuplicate || v == ReplayWindow::Verdict::kTooOld) {
      ++stats_.rejected.replay;
      continue;
    }
    if (h.type == Type::kBye) {
      window_.accept(h.seq);
      ++stats_.accepted;
      endSession();
      ended_ = true;
      continue;
    }
    SlaveMessage& s = out_[n];
    if (!decodeSlave(p.data(), s)) {
      ++stats_.rejected.malformed;
      continue;
    }
    window_.accept(h.seq);
    ++stats_.accepted;
    if (v == ReplayWindow::Verdict::kLate) ++stats_.late;
    takeEcho(p, now);
    s.seq = static_cast<std::uint32_t>(h.seq);
    ++n;
  }
  return {out_.data(), n};
}

void MasterLinkStation::send(const MasterMessage& m) {
  if (!sessionUp()) return;
  const std::int64_t now = nowNs();
  std::array<std::uint8_t, kMasterPayload> p{};
  putF64(p.data(), m.t_send);
  stampEcho(p, now);
  putVec(p.data() + 32, m.x_m);
  putVec(p.data() + 56, m.dx_m);
  putVec(p.data() + 80, m.phi_m);
  putVec(p.data() + 104, m.u);
  p[128] = m.pedal ? 1 : 0;
  sendSealed(keys_.to_arm, Header{Type::kMaster, session_, next_seq_++}, p, config_.arm);
}

void MasterLinkStation::close() {
  if (!sessionUp()) return;
  const std::array<std::uint8_t, kByePayload> p{};
  sendSealed(keys_.to_arm, Header{Type::kBye, session_, next_seq_++}, p, config_.arm);
  endSession();
}

bool parseUdpUrl(const std::string& url, const std::string& what, UdpAddress& out,
                 std::string& error, bool allow_zero_port) {
  const std::string scheme = "udp://";
  if (url.rfind(scheme, 0) != 0) {
    error = what + ": expected udp://HOST:PORT, got '" + url + "'";
    return false;
  }
  std::string host;
  std::uint16_t port = 0;
  if (!parseHostPort(std::string_view(url).substr(scheme.size()), what + " " + url, host, port,
                     error, allow_zero_port)) {
    return false;
  }
  if (!resolveIpv4(host, port, out, error)) {
    error = what + ": " + error;
    return false;
  }
  return true;
}

}  // namespace remedi::hal::mlink
