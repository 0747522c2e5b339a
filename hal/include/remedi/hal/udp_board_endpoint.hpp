// The board's side of the UDP protocol (docs/jointscontroller-protocol.md), for the
// emulator of the JointsController board: receives and validates commands, keeps to one
// peer, filters sequence numbers, and sends encoded states back. Plus the board-side
// watchdog rule. No MuJoCo here: the emulator combines this with the simulated board.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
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
};

/// One valid command as the board received it.
struct ReceivedCommand {
  JointsCommand command;
  std::uint64_t pc_tick = 0;  ///< the PC's tick counter from the header [1 ms]
  bool link_start = false;    ///< enter Hold at the measured position, answer at once
};

/// What the endpoint counted since open().
struct BoardLinkStats {
  std::uint64_t received = 0;     ///< datagrams received, valid or not
  std::uint64_t accepted = 0;     ///< valid commands delivered (link starts included)
  std::uint64_t link_starts = 0;  ///< of which link starts
  std::uint64_t lost = 0;         ///< gaps in the command sequence
  wire::RejectCounters rejected;  ///< dropped datagrams by reason
  std::uint64_t sent = 0;         ///< states sent
  std::uint64_t send_failures = 0;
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

  /// Ends the session (the watchdog braked): the next command must be a link start, and a
  /// learned peer is forgotten so that a restarted PC can link again.
  void endSession();
  bool sessionActive() const { return session_; }
  bool hasPeer() const { return has_peer_; }
  UdpAddress peer() const { return peer_; }

  /// Time since the last valid command [ms]; +infinity before the first one.
  double msSinceLastValidCommand(
      std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now()) const;

  const BoardLinkStats& stats() const { return stats_; }
  std::string_view lastError() const { return std::string_view(error_.data()); }

 private:
  bool handleDatagram(std::size_t size, const UdpAddress& from, ReceivedCommand& out);
  bool fromPeer(const UdpAddress& from) const;

  UdpBoardEndpointConfig config_;
  UdpSocket socket_;
  UdpAddress configured_peer_;
  bool peer_configured_ = false;
  UdpAddress peer_;
  bool has_peer_ = false;
  bool session_ = false;
  wire::SequenceFilter command_filter_;
  std::uint32_t state_sequence_ = 0;  // of the next state sent
  std::array<std::uint8_t, wire::kMaxDatagramSize> rx_{};
  std::array<std::uint8_t, wire::kStateSize> tx_{};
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
