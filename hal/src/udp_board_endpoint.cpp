#include "remedi/hal/udp_board_endpoint.hpp"

#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace remedi::hal {

bool UdpBoardEndpoint::open(const UdpBoardEndpointConfig& config) {
  config_ = config;
  error_[0] = '\0';
  has_peer_ = false;
  session_ = false;
  session_id_ = previous_session_ = 0;
  link_nonce_ = 0;
  session_commands_ = 0;
  any_valid_ = false;
  command_filter_.reset();
  command_filter_.setWindow(config.sequence_window);
  stats_ = BoardLinkStats();
  std::string error;
  UdpAddress local;
  if (!resolveIpv4(config.listen_host, config.listen_port, local, error)) {
    std::snprintf(error_.data(), error_.size(), "udp board: listen_host: %s", error.c_str());
    return false;
  }
  peer_configured_ = !config.peer_host.empty();
  if (peer_configured_) {
    if (!resolveIpv4(config.peer_host, config.peer_port, configured_peer_, error)) {
      std::snprintf(error_.data(), error_.size(), "udp board: peer_host: %s", error.c_str());
      return false;
    }
  }
  if (!socket_.open(local, error)) {
    std::snprintf(error_.data(), error_.size(), "udp board: listen: %s", error.c_str());
    return false;
  }
  return true;
}

bool UdpBoardEndpoint::fromPeer(const UdpAddress& from) const {
  if (has_peer_) return from == peer_;
  if (!peer_configured_) return true;  // no peer yet: anyone may link
  return from.ipv4 == configured_peer_.ipv4 &&
         (configured_peer_.port == 0 || from.port == configured_peer_.port);
}

UdpBoardEndpoint::Poll UdpBoardEndpoint::poll(ReceivedCommand& out,
                                              std::chrono::microseconds wait) {
  if (!socket_.isOpen()) {
    std::snprintf(error_.data(), error_.size(), "udp board: poll() before a successful open()");
    return Poll::kError;
  }
  if (wait.count() > 0) socket_.waitReadable(wait);
  for (;;) {
    std::size_t size = 0;
    UdpAddress from;
    const UdpSocket::Receive r = socket_.receiveFrom(rx_, size, from);
    if (r == UdpSocket::Receive::kEmpty) return Poll::kNone;
    if (r == UdpSocket::Receive::kError) {
      std::snprintf(error_.data(), error_.size(), "udp board: receive failed: %s",
                    std::strerror(socket_.lastErrno()));
      return Poll::kError;
    }
    if (handleDatagram(size, from, out)) return Poll::kCommand;
  }
}

bool UdpBoardEndpoint::handleDatagram(std::size_t size, const UdpAddress& from,
                                      ReceivedCommand& out) {
  ++stats_.received;
  // Another host than the session's peer may only link, and only once the session has been
  // idle long enough to be taken over (config.takeover_idle_ms; never by default).
  const bool peer_ok = fromPeer(from);
  const bool idle = session_ && config_.takeover_idle_ms > 0.0 &&
                    msSinceLastValidCommand() >= config_.takeover_idle_ms;
  bool allowed_stranger = false;
  if (!peer_ok && idle) {
    allowed_stranger =
        !peer_configured_ || (from.ipv4 == configured_peer_.ipv4 &&
                              (configured_peer_.port == 0 || from.port == configured_peer_.port));
  }
  if (!peer_ok && !allowed_stranger) {
    stats_.rejected.count(wire::RejectReason::kForeignPeer);
    return false;
  }
  if (size > rx_.size()) {
    stats_.rejected.count(wire::RejectReason::kWrongSize);
    return false;
  }
  JointsCommand command;
  wire::FrameInfo info;
  const wire::DecodeResult d =
      wire::decodeCommand(std::span<const std::uint8_t>(rx_.data(), size), command, &info, key());
  if (d != wire::DecodeResult::kOk) {
    stats_.rejected.count(wire::rejectReason(d));
    return false;
  }
  const bool link_start = (info.flags & wire::link_flags::kLinkStart) != 0;
  if (!peer_ok && !link_start) {
    stats_.rejected.count(wire::RejectReason::kForeignPeer);
    return false;
  }
  bool repeat = false;
  if (link_start) {
    if (session_) {
      repeat = from == peer_ && session_commands_ == 0 && info.version == session_version_ &&
               info.nonce == link_nonce_;
      if (!repeat && !idle) {
        // One session at a time: it ends by the PC's link end, the watchdog's brake, or
        // (lockstep) by idling; a link start meanwhile is refused, however it came.
        stats_.rejected.count(wire::RejectReason::kSessionBusy);
        return false;
      }
      if (!repeat) endSession();  // idle: the new link start takes over
    }
    if (!repeat) {
      peer_ = from;
      has_peer_ = true;
      session_ = true;
      session_version_ = info.version;
      previous_session_ = session_id_;
      if (info.version == wire::kVersion2) {
        // Chosen by the board, never the last two: a datagram of an earlier session can
        // not match the new one.
        std::uint32_t id = linkRandomNonZero();
        while (id == previous_session_) id = linkRandomNonZero();
        session_id_ = id;
      } else {
        session_id_ = 0;
      }
      link_nonce_ = info.nonce;
      session_commands_ = 0;
      command_filter_.reset();
      ++stats_.sessions_started;
    }
    ++stats_.link_starts;
  } else {
    if (!session_) {
      stats_.rejected.count(wire::RejectReason::kNoSession);
      return false;
    }
    if (info.version != session_version_ ||
        (info.version == wire::kVersion2 && info.session != session_id_)) {
      const bool previous = info.version == wire::kVersion2 && previous_session_ != 0 &&
                            info.session == previous_session_;
      stats_.rejected.count(previous ? wire::RejectReason::kPreviousSession
                                     : wire::RejectReason::kWrongSession);
      return false;
    }
    if (command_filter_.accept(info.sequence, &stats_.rejected) != wire::SequenceVerdict::kAccept) {
      return false;
    }
    stats_.lost += command_filter_.lastGap();
    ++session_commands_;
  }
  ++stats_.accepted;
  last_valid_ = std::chrono::steady_clock::now();
  any_valid_ = true;
  out.command = command;
  out.pc_tick = info.tick;
  out.link_start = link_start;
  out.link_repeat = repeat;
  out.link_end = !link_start && (info.flags & wire::link_flags::kLinkEnd) != 0;
  return true;
}

bool UdpBoardEndpoint::sendState(const JointsState& state, bool answers_link_start) {
  if (!has_peer_ || !socket_.isOpen()) return false;
  std::size_t size = 0;
  if (session_version_ == wire::kVersion1) {
    size =
        wire::encodeState(state, state_sequence_++,
                          std::span<std::uint8_t, wire::kStateSize>(tx_.data(), wire::kStateSize),
                          answers_link_start ? wire::link_flags::kLinkStart : std::uint8_t{0});
  } else {
    wire::FrameHeader h;
    h.flags = answers_link_start ? wire::link_flags::kLinkStart : std::uint8_t{0};
    h.session = session_id_;
    h.nonce = answers_link_start ? link_nonce_ : 0u;
    size = wire::encodeStateFrame(state, state_sequence_++, h, tx_, key());
  }
  ++stats_.sent;
  if (socket_.sendTo(std::span<const std::uint8_t>(tx_.data(), size), peer_)) return true;
  ++stats_.send_failures;
  return false;
}

void UdpBoardEndpoint::endSession() {
  if (session_) ++stats_.sessions_ended;
  session_ = false;
  has_peer_ = false;
  command_filter_.reset();
}

double UdpBoardEndpoint::msSinceLastValidCommand(std::chrono::steady_clock::time_point now) const {
  if (!any_valid_) return std::numeric_limits<double>::infinity();
  return std::chrono::duration<double, std::milli>(now - last_valid_).count();
}

const char* toString(WatchdogAction a) {
  switch (a) {
    case WatchdogAction::kRun:
      return "run";
    case WatchdogAction::kHold:
      return "hold";
    case WatchdogAction::kBrake:
      return "brake";
  }
  return "unknown";
}

BoardWatchdog::BoardWatchdog(double hold_after_ms, double brake_after_ms)
    : hold_after_ms_(hold_after_ms), brake_after_ms_(brake_after_ms) {
  if (!(hold_after_ms > 0.0) || !(brake_after_ms >= hold_after_ms) ||
      !(brake_after_ms < std::numeric_limits<double>::infinity())) {
    throw std::invalid_argument(
        "watchdog: hold_after_ms, brake_after_ms: expected 0 < "
        "hold_after_ms <= brake_after_ms < inf, got " +
        std::to_string(hold_after_ms) + ", " + std::to_string(brake_after_ms));
  }
}

WatchdogAction BoardWatchdog::action(double ms_since_last_valid) const {
  // NaN (a caller bug) is treated as the worst case.
  if (!(ms_since_last_valid < brake_after_ms_)) return WatchdogAction::kBrake;
  if (ms_since_last_valid >= hold_after_ms_) return WatchdogAction::kHold;
  return WatchdogAction::kRun;
}

}  // namespace remedi::hal
