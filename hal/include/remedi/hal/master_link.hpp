// The master link (docs/master-link-protocol.md): the doctor's station and the arm's PC over
// UDP, authenticated and encrypted. Every datagram is a 24-byte header (magic, version, type,
// session, sequence) in the clear and authenticated as associated data, then its payload
// sealed with XChaCha20-Poly1305-IETF (libsodium) under a key per direction derived from the
// pre-shared key with crypto_kdf; the nonce is (session, sequence, type). A receiver checks
// size, magic, version and type (malformed), the sender (foreign), the tag (auth), the
// session and a 64-bit sliding replay window (replay), then the payload's values
// (malformed), before anything reaches the teleoperation seam (controller/teleop_link.hpp).
//
// In hal/ because it is the PC's network seam, like the board link: MuJoCo-free, it reuses
// hal's UDP socket, key file and RTT histogram, and it links libsodium already. The
// endpoints (MasterLinkArm on the PC, MasterLinkStation at the doctor's) are allocation-free
// after open() and never throw.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "remedi/controller/teleop_link.hpp"
#include "remedi/hal/link_key.hpp"
#include "remedi/hal/udp_link_stats.hpp"
#include "remedi/hal/udp_socket.hpp"

namespace remedi::hal::mlink {

inline constexpr std::uint32_t kMagic = 0x4C4D4D52;  ///< the bytes 'R' 'M' 'M' 'L'
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kHeaderBytes = 24;
inline constexpr std::size_t kTagBytes = 16;      ///< crypto_aead_xchacha20poly1305_ietf_ABYTES
inline constexpr std::size_t kMaxDatagram = 512;  ///< receive buffer; every valid one is smaller

enum class Type : std::uint8_t {
  kHello = 1,    ///< station -> arm: open a session (station id in the session field)
  kWelcome = 2,  ///< arm -> station: the session id, the arm's clock
  kMaster = 3,   ///< station -> arm: the master sample (and wave u_m)
  kSlave = 4,    ///< arm -> station: f_s (and wave v_s), coupled
  kBye = 5,      ///< either way: the session ends
  kNotice = 6,   ///< arm -> station, NOT authenticated: why a hello was refused
};

/// Payload sizes [bytes] (plaintext); a sealed datagram is header + payload + tag.
inline constexpr std::size_t kHelloPayload = 16, kWelcomePayload = 24, kMasterPayload = 136,
                             kSlavePayload = 88, kByePayload = 8, kNoticePayload = 8;
/// The plaintext payload size of a datagram of type `t` (the k...Payload above).
std::size_t payloadSize(Type t);
/// The whole datagram of each type [bytes]: 56, 64, 176, 128, 48, 32.
std::size_t datagramSize(Type type);

/// Why a hello was refused (kNotice).
enum class NoticeReason : std::uint8_t {
  kNone = 0,
  kAuth = 1,  ///< the tag did not verify: another key
  kMode = 2,  ///< the station's channel mode is not the arm's
  kBusy = 3,  ///< another station holds the session
};
const char* toString(NoticeReason r);

/// The two directions' keys, derived from the pre-shared key (crypto_kdf, context
/// "RMDMLNK1", subkeys 1 = station -> arm, 2 = arm -> station).
struct Keys {
  std::array<std::uint8_t, 32> to_arm{}, to_station{};
  void derive(const LinkKey& key);
  void wipe();
  ~Keys() { wipe(); }
};

struct Header {
  Type type = Type::kMaster;
  std::uint64_t session = 0;
  std::uint64_t seq = 0;
};

/// Writes header + sealed payload into `out` (at least header + payload + tag bytes);
/// returns the datagram's size. Allocation-free.
std::size_t seal(const std::array<std::uint8_t, 32>& key, const Header& h,
                 std::span<const std::uint8_t> payload, std::span<std::uint8_t> out);

/// Parses the header of `bytes` (the datagram's real size `size`): magic, version, a known
/// type, its exact size. False = malformed.
bool parseHeader(std::span<const std::uint8_t> bytes, std::size_t size, Header& h);
/// Opens a datagram whose header parsed: the tag over header and ciphertext, under `key`.
/// On success the plaintext payload goes to `payload` (its size is datagramSize - 40).
bool open(const std::array<std::uint8_t, 32>& key, std::span<const std::uint8_t> datagram,
          std::span<std::uint8_t> payload);

/// A 64-entry sliding window over 64-bit sequence numbers (RFC 4303 §3.4.3 style): a
/// number is new when above the highest so far, or within the 64 below it and not seen.
class ReplayWindow {
 public:
  static constexpr std::uint64_t kSize = 64;
  enum class Verdict : std::uint8_t { kNew, kLate, kDuplicate, kTooOld };
  /// What `seq` would be; does not record it. seq 0 is never valid (kTooOld).
  Verdict check(std::uint64_t seq) const;
  /// Records an accepted `seq` (after check() said kNew or kLate and the tag verified).
  void accept(std::uint64_t seq);
  void reset() { *this = ReplayWindow(); }
  std::uint64_t highest() const { return highest_; }
  std::uint64_t accepted() const { return accepted_; }

 private:
  std::uint64_t highest_ = 0;
  std::uint64_t bitmap_ = 0;  // bit i: highest_ - i was accepted
  std::uint64_t accepted_ = 0;
};

/// Round-trip times over a wide-area link: 100 us bins up to 2 s, then one overflow bin.
/// Min, max and mean exact; percentiles are bin upper edges clamped to the maximum (at
/// most 100 us high). hal::RttHistogram (the board link's) ends at 100 ms.
class WideRttHistogram {
 public:
  static constexpr int kBins = 20000;  // [0, 2 s) in 100 us
  void add(std::int64_t rtt_ns);
  std::uint64_t count() const { return count_; }
  double minSeconds() const { return count_ ? 1e-9 * static_cast<double>(min_ns_) : 0.0; }
  double maxSeconds() const { return count_ ? 1e-9 * static_cast<double>(max_ns_) : 0.0; }
  /// The p-quantile, p in [0, 1] [s]; 0 when empty.
  double percentileSeconds(double p) const;

 private:
  std::array<std::uint32_t, kBins + 1> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t min_ns_ = 0, max_ns_ = 0;
};

/// Counters of one end (summary.json "master_link").
struct Rejections {
  std::uint64_t auth = 0;       ///< the tag did not verify (wrong key, a flipped bit, forged)
  std::uint64_t replay = 0;     ///< duplicate, older than the window, or of another session
  std::uint64_t malformed = 0;  ///< size, magic, version, type, or a value out of range
  std::uint64_t foreign = 0;    ///< from another address than the session's peer
  std::uint64_t total() const { return auth + replay + malformed + foreign; }
};

struct Stats {
  std::uint64_t sent = 0, send_failures = 0;
  std::uint64_t received = 0;  ///< datagrams received, valid or not
  std::uint64_t accepted = 0;  ///< authenticated, new, used (hellos and byes included)
  Rejections rejected;         ///< received = accepted + rejected.total() + ignored
  std::uint64_t ignored = 0;   ///< valid but not for this end's state (a welcome not awaited)
  std::uint64_t lost = 0;      ///< sample sequence numbers never received (per session)
  std::uint64_t late = 0;      ///< accepted out of order (below the highest so far)
  std::uint64_t sessions = 0;  ///< sessions opened
  std::uint64_t notices = 0;   ///< station: notices received; arm: notices sent
  WideRttHistogram rtt;        ///< echoed timestamps, the peer's hold time taken off
};

/// The wall clock both ends stamp with: CLOCK_MONOTONIC [ns].
std::int64_t nowNs();

/// What both ends share: socket, keys, the session, the replay window of samples, stats.
class LinkEnd {
 public:
  const Stats& stats() const { return stats_; }
  bool sessionUp() const { return session_ != 0; }
  std::uint64_t session() const { return session_; }
  UdpAddress localAddress() const { return socket_.localAddress(); }
  /// The newest RTT sample [s] (0 before the first).
  double lastRttSeconds() const { return last_rtt_s_; }
  /// Samples lost so far, the current session's gaps included.
  std::uint64_t lostSoFar() const;

 protected:
  LinkEnd() = default;
  bool openSocket(const UdpAddress& local, const LinkKey& key, std::string& error);
  bool sendSealed(const std::array<std::uint8_t, 32>& key, const Header& h,
                  std::span<const std::uint8_t> payload, const UdpAddress& to);
  /// The timestamps every sample carries (offsets 8..31 of its payload).
  void stampEcho(std::span<std::uint8_t> payload, std::int64_t now) const;
  void takeEcho(std::span<const std::uint8_t> payload, std::int64_t now);
  void newSession(std::uint64_t id);
  /// The session is over (a bye either way); its window stays for its stragglers.
  void endSession();
  /// An authentic datagram of no current session: a straggler of the one that just ended
  /// (new to its window: ignored), else a replay.
  void countStale(const Header& h);

  UdpSocket socket_;
  Keys keys_;
  Stats stats_;
  std::uint64_t session_ = 0;
  std::uint64_t ended_session_ = 0;  // the last session, ended, whose window is kept
  std::uint64_t next_seq_ = 1;       // our samples in this session
  ReplayWindow window_;              // the peer's samples in this session
  std::uint64_t lost_before_ = 0;
  UdpAddress peer_;
  std::int64_t peer_mono_ns_ = 0;      // mono_ns of the newest sample accepted from the peer
  std::int64_t peer_received_ns_ = 0;  // when we received it
  double last_rtt_s_ = 0.0;
  std::array<std::uint8_t, kMaxDatagram> rx_{};
  std::array<std::uint8_t, kMaxDatagram> tx_{};
};

struct ArmConfig {
  UdpAddress listen;
  LinkKey key;
  ChannelMode mode = ChannelMode::kDirect;
  /// A hello from another address takes the session over only after the peer has been
  /// silent this long (a restarted station has a new port) [ms].
  int takeover_silence_ms = 500;
};

/// The arm's PC's end: listens, opens a session for each authenticated hello, returns the
/// master messages accepted this tick, sends the PC's reply.
class MasterLinkArm : public LinkEnd {
 public:
  static constexpr std::size_t kMaxPerTick = 64;  ///< master messages returned per poll

  /// Binds the socket (may allocate: the error text). False with `error` otherwise.
  bool open(const ArmConfig& config, std::string& error);
  /// Drains the socket at scenario time t [s]: the master messages accepted, in arrival
  /// order, renumbered so that seq keeps growing across sessions (the slave end's
  /// freshness rule). In a new session the pedal reads up until the station has sent it up
  /// once: a station that connects with its pedal down cannot couple. Allocation-free.
  std::span<const MasterMessage> poll(double t);
  /// The reply of this tick (nothing while no session is up). Allocation-free.
  void send(const SlaveMessage& reply);
  /// Ends the session (a bye to the station).
  void close();
  bool pedalGated() const { return pedal_gate_; }

 private:
  void onHello(std::span<const std::uint8_t> bytes, const Header& h, const UdpAddress& from,
               std::int64_t now, double t);
  void sendNotice(NoticeReason reason, const UdpAddress& to, std::int64_t now);

  ArmConfig config_;
  std::array<MasterMessage, kMaxPerTick> out_{};
  std::uint32_t seq_base_ = 0, seq_top_ = 0;  // renumbering across sessions
  bool pedal_gate_ = false;
  std::int64_t last_from_peer_ns_ = 0;
  std::int64_t last_notice_ns_ = -1000000000;
  std::uint64_t station_id_ = 0;             // the current session's station
  std::uint64_t hello_seq_ = 0;              // its newest hello
  ReplayWindow hello_window_;                // its hellos: a copy is a replay, a late retry is not
  std::array<std::uint64_t, 16> old_ids_{};  // stations of ended sessions: their hellos are replays
  std::size_t old_next_ = 0;
  std::array<std::uint8_t, 64> welcome_{};  // the session's welcome, resent to a repeated hello
  std::size_t welcome_size_ = 0;
};

struct StationConfig {
  UdpAddress arm;
  UdpAddress local;  ///< port 0: ephemeral
  LinkKey key;
  ChannelMode mode = ChannelMode::kDirect;
  int hello_retry_ms = 20;
};

/// The doctor's station's end: a hello every 20 ms until the arm's welcome, then samples.
class MasterLinkStation : public LinkEnd {
 public:
  static constexpr std::size_t kMaxPerTick = 64;

  bool open(const StationConfig& config, std::string& error);
  /// Sends a hello when one is due (while no session is up). A fresh random station id per
  /// open(): a restarted station never resumes a stale session.
  void connect();
  /// Drains the socket: the arm's replies accepted, in arrival order. Allocation-free.
  std::span<const SlaveMessage> poll();
  /// This tick's sample (nothing while no session is up).
  void send(const MasterMessage& m);
  void close();
  /// From the welcome: the arm's scenario time at the instant of the welcome's receipt,
  /// half the hello's round trip added [s]; nan before.
  double armTimeAtWelcome() const { return arm_time_; }
  std::int64_t welcomeReceivedNs() const { return welcome_ns_; }
  bool ended() const { return ended_; }  ///< the arm said bye
  NoticeReason lastNotice() const { return notice_; }

 private:
  StationConfig config_;
  std::array<SlaveMessage, kMaxPerTick> out_{};
  std::uint64_t station_id_ = 0, hello_seq_ = 0;
  std::int64_t last_hello_ns_ = 0;
  double arm_time_ = 0.0;
  std::int64_t welcome_ns_ = 0;
  bool ended_ = false;
  NoticeReason notice_ = NoticeReason::kNone;
};

/// "udp://HOST:PORT" into an address; false with "WHAT: expected udp://HOST:PORT ..., got".
bool parseUdpUrl(const std::string& url, const std::string& what, UdpAddress& out,
                 std::string& error, bool allow_zero_port = false);

}  // namespace remedi::hal::mlink
