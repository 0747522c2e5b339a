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
  any_valid_ = false;
  command_filter_.reset();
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
  if (!fromPeer(from)) {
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
      wire::decodeCommand(std::span<const std::uint8_t>(rx_.data(), size), command, &info);
  if (d != wire::DecodeResult::kOk) {
    stats_.rejected.count(wire::rejectReason(d));
    return false;
  }
  const bool link_start = (info.flags & wire::link_flags::kLinkStart) != 0;
  if (link_start) {
    // A link start is exempt from the sequence filter and disarms it: the PC may begin its
    // session at any sequence number.
    peer_ = from;
    has_peer_ = true;
    session_ = true;
    command_filter_.reset();
    ++stats_.link_starts;
  } else {
    if (!session_) {
      stats_.rejected.count(wire::RejectReason::kNoSession);
      return false;
    }
    if (command_filter_.accept(info.sequence, &stats_.rejected) != wire::SequenceVerdict::kAccept) {
      return false;
    }
    stats_.lost += command_filter_.lastGap();
  }
  ++stats_.accepted;
  last_valid_ = std::chrono::steady_clock::now();
  any_valid_ = true;
  out.command = command;
  out.pc_tick = info.tick;
  out.link_start = link_start;
  return true;
}

bool UdpBoardEndpoint::sendState(const JointsState& state, bool answers_link_start) {
  if (!has_peer_ || !socket_.isOpen()) return false;
  wire::encodeState(state, state_sequence_++, tx_,
                    answers_link_start ? wire::link_flags::kLinkStart : std::uint8_t{0});
  ++stats_.sent;
  if (socket_.sendTo(tx_, peer_)) return true;
  ++stats_.send_failures;
  return false;
}

void UdpBoardEndpoint::endSession() {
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
