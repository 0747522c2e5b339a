// The real JointsController behind the seam: the PC side of the UDP protocol
// (docs/jointscontroller-protocol.md). One exchange per 1 ms tick: write() sends one
// command datagram, read() drains the socket and keeps the newest valid state. The socket
// is non-blocking; read() may wait a bounded time (ppoll) for the state echoing the last
// command, which lockstep runs against the emulator need. Allocation-free in read()/write().
// Version 2 (the default): activate() sends a random link nonce and takes the session id
// from the board's answer to it; states of another session (or without the key's MAC)
// are refused.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "remedi/hal/joints_controller.hpp"
#include "remedi/hal/udp_link_stats.hpp"
#include "remedi/hal/udp_socket.hpp"
#include "remedi/hal/wire.hpp"
#include "remedi/hal/wire_filter.hpp"

namespace remedi::hal {

struct UdpJointsControllerConfig {
  std::string board_host = "127.0.0.1";  ///< the board's address (IPv4 or a name)
  std::uint16_t board_port = 0;          ///< the board's UDP port
  std::string local_host;                ///< address to bind; "" = any
  std::uint16_t local_port = 0;          ///< port to bind; 0 = ephemeral
  /// Link supervision: read() returns kError once this many consecutive read() calls
  /// (1 ms ticks) found no valid new state [ticks = ms]; then it stays kError until
  /// activate(). The board's watchdog holds the arm after its N1 without commands and
  /// brakes after N2 (docs/jointscontroller-protocol.md §9 says why a bound below N2 is safe).
  int state_timeout_ms = 10;
  /// In read(): wait up to this long for the state echoing the last command sent [us];
  /// when it does not come, read() returns what arrived (kNoNewData if nothing). 0 = purely
  /// non-blocking (real time). Ignored in lockstep (lockstep_timeout_ms > 0).
  int receive_wait_us = 0;
  /// Lockstep against `remedi emulate --lockstep`: read() waits as long as the board needs
  /// for the state echoing the last command sent, but at most this long [ms]; when it has
  /// not come by then the lockstep is broken: read() returns kError, latched until
  /// activate(), and lastError() says so. 0 = not lockstep.
  int lockstep_timeout_ms = 0;
  /// activate(): how long to wait for the board's answer to the link start [ms].
  int activate_timeout_ms = 1000;
  /// activate(): the link start is repeated at this period until answered [ms].
  int link_start_retry_ms = 20;
  /// 2 (sessions, optional MAC) or 1 (a board whose firmware has only version 1: no
  /// session id, no key).
  int protocol_version = 2;
  /// The pre-shared key (version 2): every command carries a MAC; only states with a
  /// valid one are accepted.
  std::optional<LinkKey> key;
  /// Largest forward jump of the state sequence accepted [states].
  std::uint32_t sequence_window = 1000;
};

class UdpJointsController : public JointsController {
 public:
  explicit UdpJointsController(UdpJointsControllerConfig config);

  /// Validates the config, resolves the board's address, opens and binds the socket.
  /// On failure returns kError and lastError() says why.
  HalStatus configure() override;
  /// Sends a link start (c_js = Hold) and waits for the board's answering state, which the
  /// first read() then returns. kError (lastError()) when the board does not answer.
  HalStatus activate() override;
  /// Sends one drives-off command (sequence = last + 1) that ends the session (version 2:
  /// flagged link end); the board's watchdog covers a loss.
  HalStatus deactivate() override;
  HalStatus read(JointsState& state) override;
  HalStatus write(const JointsCommand& command) override;

  /// Why the last call returned kError ("" when it did not).
  std::string_view lastError() const { return std::string_view(error_.data()); }
  const UdpLinkStats& stats() const { return stats_; }
  void resetStats() { stats_ = UdpLinkStats(); }
  /// The bound local address (valid after configure()).
  UdpAddress localAddress() const { return socket_.localAddress(); }
  UdpAddress boardAddress() const { return board_; }
  const UdpJointsControllerConfig& config() const { return config_; }
  /// The session id the board gave this session (version 2; 0 before activate()).
  std::uint32_t sessionId() const { return session_id_; }

 private:
  // One sent command, for the round-trip time of the state that echoes it.
  struct SentRecord {
    std::uint32_t sequence = 0;
    std::int64_t sent_ns = 0;  // steady clock [ns]
    bool pending = false;
  };
  static constexpr std::size_t kSentRing = 256;  // power of two

  enum class Drain : std::uint8_t { kNothing, kNewState, kError };
  // Receives every pending datagram; accepted states go to newest_. `linking`: only the
  // answer to a link start is accepted.
  Drain drain(bool linking);
  void handleDatagram(std::size_t size, const UdpAddress& from, bool linking, bool& got);
  bool sendCommand(const JointsCommand& command, std::uint8_t flags);
  const LinkKey* key() const { return config_.key ? &*config_.key : nullptr; }
  void setError(const char* format, ...) __attribute__((format(printf, 2, 3)));
  static std::int64_t nowNs();

  UdpJointsControllerConfig config_;
  UdpSocket socket_;
  UdpAddress board_;
  UdpLinkStats stats_;
  wire::SequenceFilter state_filter_;
  std::array<SentRecord, kSentRing> sent_{};
  std::array<std::uint8_t, wire::kMaxDatagramSize> rx_{};
  std::array<std::uint8_t, wire::kMaxDatagramSize> tx_{};
  std::array<char, 256> error_{};
  std::array<char, 32> board_name_{};  // "A.B.C.D:PORT" for messages
  JointsState newest_;
  JointsState scratch_;             // decode target, copied to newest_ once accepted
  std::uint64_t tick_ = 0;          // commands sent since configure() [1 ms ticks]
  std::uint32_t last_sent_ = 0;     // sequence of the last command sent
  std::uint32_t last_echo_ = 0;     // sequence_echo of the last accepted state
  bool echo_armed_ = false;         // a state echoing a command of this session arrived
  bool sent_in_session_ = false;    // write() was called since activate()
  bool echo_of_last_sent_ = false;  // the state echoing last_sent_ has arrived
  bool pending_ = false;            // newest_ not yet returned by read()
  int ticks_without_state_ = 0;     // consecutive read() calls without a new state
  std::uint32_t session_id_ = 0;    // v2: from the board's answer to the link start
  std::uint32_t link_nonce_ = 0;    // v2: this activate()'s nonce
  std::int64_t last_fresh_ns_ = 0;  // steady clock of the last read() with a new state
  // Waits (ppoll) until the state echoing last_sent_ is in or `deadline_ns` passes; false
  // on a receive error.
  bool waitForEcho(std::int64_t deadline_ns);
  bool configured_ = false, active_ = false, timed_out_ = false;
};

}  // namespace remedi::hal
