// The board's side of the UDP protocol (docs/jointscontroller-protocol.md), for the
// emulator of the JointsController board: receives and validates commands (MAC with a
// key), keeps to one peer and one session (a random session id chosen here at each link
// start, carried by every datagram of version 2), filters sequence numbers within a
// forward window, and sends encoded states back. Plus the board-side watchdog rule. No
// MuJoCo here: the emulator combines this with the simulated board.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "remedi/hal/joints_controller.hpp"
#include "remedi/hal/udp_socket.hpp"
#include "remedi/hal/wire.hpp"
#include "remedi/hal/wire_filter.hpp"

namespace remedi::hal {

struct UdpBoardEndpointConfig {
  std::string listen_host = "127.0.0.1";  ///< address to bind ("" = any)
  std::uint16_t listen_port = 0;          ///< port to bind; 0 = ephemeral
  /// The only PC accepted. Empty: the sender of the first valid link start becomes the
  /// peer, until endSession().
  std::string peer_host;
  std::uint16_t peer_port = 0;  ///< with peer_host; 0 = any port of that host
  /// The pre-shared key: only version 2 datagrams with a valid MAC are accepted, and every
  /// state carries one. None: no MAC (version 1 PCs are served too).
  std::optional<LinkKey> key;
  /// Largest forward jump of the command sequence accepted within a session [commands].
  std::uint32_t sequence_window = 1000;
  /// An open session silent this long gives way to a new link start (ended, counted);
  /// 0 = never (the watchdog's brake ends a session instead). For lockstep, where no
  /// watchdog runs [ms].
  double takeover_idle_ms = 0.0;
};

/// One valid command as the board received it.
struct ReceivedCommand {
  JointsCommand command;
  std::uint64_t pc_tick = 0;  ///< the PC's tick counter from the header [1 ms]
  bool link_start = false;    ///< a session begins: answer at once, enable nothing
  bool link_repeat = false;   ///< a repeated link start of the open session: answer again
  bool link_end = false;      ///< the PC's last command of the session: apply, answer, end
};

/// What the endpoint counted since open().
struct BoardLinkStats {
  std::uint64_t received = 0;     ///< datagrams received, valid or not
  std::uint64_t accepted = 0;     ///< valid commands delivered (link starts included)
  std::uint64_t link_starts = 0;  ///< of which link starts (repeats included)
  std::uint64_t lost = 0;         ///< gaps in the command sequence
  wire::RejectCounters rejected;  ///< dropped datagrams by reason
  std::uint64_t sent = 0;         ///< states sent
  std::uint64_t send_failures = 0;
  std::uint64_t sessions_started = 0;
  std::uint64_t sessions_ended = 0;  ///< by endSession() or a takeover of an idle session
};

class UdpBoardEndpoint {
 public:
  enum class Poll : std::uint8_t { kCommand, kNone, kError };

  UdpBoardEndpoint() = default;

  /// Resolves and binds. False with lastError() on failure.
  bool open(const UdpBoardEndpointConfig& config);
  UdpAddress localAddress() const { return socket_.localAddress(); }

  /// Handles pending datagrams in arrival order until one valid command is found (kCommand,
  /// in `out`) or none is left (kNone). Waits up to `wait` for the first datagram.
  /// Invalid, foreign, stale and duplicate datagrams are dropped and counted. Commands
  /// other than link starts are accepted only inside a session. Allocation-free.
  Poll poll(ReceivedCommand& out, std::chrono::microseconds wait = std::chrono::microseconds(0));

  /// Sends `state` to the peer with the next state sequence number; `answers_link_start`
  /// marks the answer to a link start. False when there is no peer or the send failed.
  bool sendState(const JointsState& state, bool answers_link_start = false);

  /// Ends the session (the watchdog braked, or the PC's link end was answered): the next
  /// command must be a link start, and a learned peer is forgotten so that a restarted PC
  /// can link again. Datagrams of the ended session are refused from then on.
  void endSession();
  bool sessionActive() const { return session_; }
  bool hasPeer() const { return has_peer_; }
  UdpAddress peer() const { return peer_; }
  /// The open (or last) session's id (0 in a version 1 session).
  std::uint32_t sessionId() const { return session_id_; }
  /// The open (or last) session's protocol version.
  std::uint16_t sessionVersion() const { return session_version_; }
  bool authenticated() const { return config_.key.has_value(); }

  /// Time since the last valid command [ms]; +infinity before the first one.
  double msSinceLastValidCommand(
      std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now()) const;

  const BoardLinkStats& stats() const { return stats_; }
  std::string_view lastError() const { return std::string_view(error_.data()); }

 private:
  bool handleDatagram(std::size_t size, const UdpAddress& from, ReceivedCommand& out);
  bool fromPeer(const UdpAddress& from) const;
  // A link start: opens a session, repeats the open one's answer, or is refused (busy).
  bool handleLinkStart(const UdpAddress& from, const wire::FrameInfo& info);
  const LinkKey* key() const { return config_.key ? &*config_.key : nullptr; }

  UdpBoardEndpointConfig config_;
  UdpSocket socket_;
  UdpAddress configured_peer_;
  bool peer_configured_ = false;
  UdpAddress peer_;
  bool has_peer_ = false;
  bool session_ = false;
  std::uint32_t session_id_ = 0;        // v2: chosen here at each link start
  std::uint32_t previous_session_ = 0;  // the one before (its datagrams are replays)
  std::uint16_t session_version_ = wire::kVersion2;
  std::uint32_t link_nonce_ = 0;        // the PC's nonce of the session's link start
  std::uint64_t session_commands_ = 0;  // ordinary commands accepted in this session
  wire::SequenceFilter command_filter_;
  std::uint32_t state_sequence_ = 0;  // of the next state sent
  std::array<std::uint8_t, wire::kMaxDatagramSize> rx_{};
  std::array<std::uint8_t, wire::kMaxDatagramSize> tx_{};
  std::chrono::steady_clock::time_point last_valid_{};
  bool any_valid_ = false;
  BoardLinkStats stats_;
  std::array<char, 256> error_{};
};

/// What the board does about a silent PC.
enum class WatchdogAction : std::uint8_t {
  kRun,    ///< commands are fresh: apply the last one
  kHold,   ///< silent for hold_after_ms: Track/Homing -> Hold here; Relax -> drives off
  kBrake,  ///< silent for brake_after_ms: drives off, brakes on, endSession()
};
const char* toString(WatchdogAction a);

/// The board-side watchdog rule (N1 = hold_after_ms, N2 = brake_after_ms).
class BoardWatchdog {
 public:
  static constexpr double kDefaultHoldAfterMs = 10.0;
  static constexpr double kDefaultBrakeAfterMs = 100.0;
  /// Throws std::invalid_argument unless 0 < hold_after_ms <= brake_after_ms.
  explicit BoardWatchdog(double hold_after_ms = kDefaultHoldAfterMs,
                         double brake_after_ms = kDefaultBrakeAfterMs);
  /// The action for a PC that has been silent for `ms_since_last_valid` [ms].
  WatchdogAction action(double ms_since_last_valid) const;
  double holdAfterMs() const { return hold_after_ms_; }
  double brakeAfterMs() const { return brake_after_ms_; }

 private:
  double hold_after_ms_;
  double brake_after_ms_;
};

}  // namespace remedi::hal
