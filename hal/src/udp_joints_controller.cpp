#include "remedi/hal/udp_joints_controller.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <utility>

namespace remedi::hal {
namespace {

bool transientSendError(int e) {
  // A full socket buffer or an ICMP error of an earlier datagram: counted like a loss.
  return e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS || e == ENOMEM || e == ECONNREFUSED ||
         e == EINTR;
}

}  // namespace

UdpJointsController::UdpJointsController(UdpJointsControllerConfig config)
    : config_(std::move(config)) {}

std::int64_t UdpJointsController::nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void UdpJointsController::setError(const char* format, ...) {
  va_list args;
  va_start(args, format);
  std::vsnprintf(error_.data(), error_.size(), format, args);
  va_end(args);
}

HalStatus UdpJointsController::configure() {
  active_ = false;
  configured_ = false;
  error_[0] = '\0';
  socket_.close();
  const auto invalid = [this](const char* field, const char* expected, long got) {
    setError("udp config: %s: expected %s, got %ld", field, expected, got);
    return HalStatus::kError;
  };
  if (config_.board_port == 0) return invalid("board_port", "1..65535", 0);
  if (config_.state_timeout_ms < 1)
    return invalid("state_timeout_ms", ">= 1", config_.state_timeout_ms);
  if (config_.receive_wait_us < 0 || config_.receive_wait_us > 1000000) {
    return invalid("receive_wait_us", "0..1000000", config_.receive_wait_us);
  }
  if (config_.lockstep_timeout_ms < 0 || config_.lockstep_timeout_ms > 600000) {
    return invalid("lockstep_timeout_ms", "0..600000", config_.lockstep_timeout_ms);
  }
  if (config_.activate_timeout_ms < 1) {
    return invalid("activate_timeout_ms", ">= 1", config_.activate_timeout_ms);
  }
  if (config_.link_start_retry_ms < 1) {
    return invalid("link_start_retry_ms", ">= 1", config_.link_start_retry_ms);
  }
  if (config_.protocol_version != wire::kVersion1 && config_.protocol_version != wire::kVersion2) {
    return invalid("protocol_version", "1 or 2", config_.protocol_version);
  }
  if (config_.protocol_version == wire::kVersion1 && config_.key) {
    setError("udp config: key: expected protocol_version 2 (version 1 has no MAC), got 1");
    return HalStatus::kError;
  }
  if (config_.sequence_window < 1) {
    return invalid("sequence_window", ">= 1", static_cast<long>(config_.sequence_window));
  }
  state_filter_.setWindow(config_.sequence_window);
  std::string error;
  if (!resolveIpv4(config_.board_host, config_.board_port, board_, error)) {
    setError("udp config: board_host: %s", error.c_str());
    return HalStatus::kError;
  }
  if (board_.ipv4 == 0) {
    setError("udp config: board_host: expected the board's address, got '%s' (any)",
             config_.board_host.c_str());
    return HalStatus::kError;
  }
  UdpAddress local;
  if (!resolveIpv4(config_.local_host, config_.local_port, local, error)) {
    setError("udp config: local_host: %s", error.c_str());
    return HalStatus::kError;
  }
  if (!socket_.open(local, error)) {
    setError("udp config: local_port: %s", error.c_str());
    return HalStatus::kError;
  }
  std::snprintf(board_name_.data(), board_name_.size(), "%s", toString(board_).c_str());
  configured_ = true;
  return HalStatus::kOk;
}

bool UdpJointsController::sendCommand(const JointsCommand& command, std::uint8_t flags) {
  std::size_t size = 0;
  if (config_.protocol_version == wire::kVersion1) {
    size = wire::encodeCommand(
        command, tick_, std::span<std::uint8_t, wire::kCommandSize>(tx_.data(), wire::kCommandSize),
        static_cast<std::uint8_t>(flags & wire::link_flags::kKnownV1));
  } else {
    wire::FrameHeader h;
    h.flags = flags;
    h.session = (flags & wire::link_flags::kLinkStart) != 0 ? 0u : session_id_;
    h.nonce = (flags & wire::link_flags::kLinkStart) != 0 ? link_nonce_ : 0u;
    h.tick = tick_;
    size = wire::encodeCommandFrame(command, h, tx_, key());
  }
  ++stats_.sent;
  if (socket_.sendTo(std::span<const std::uint8_t>(tx_.data(), size), board_)) return true;
  ++stats_.send_failures;
  if (transientSendError(socket_.lastErrno())) return true;
  setError("udp board %s: send failed: %s", board_name_.data(), std::strerror(socket_.lastErrno()));
  return false;
}

HalStatus UdpJointsController::activate() {
  if (!configured_) {
    setError("udp: activate() before a successful configure()");
    return HalStatus::kError;
  }
  // A session still open is ended first: one link start per session, and the board
  // refuses a link start while one is open.
  if (active_ && deactivate() != HalStatus::kOk) return HalStatus::kError;
  error_[0] = '\0';
  // Whatever is queued predates this session.
  std::size_t size = 0;
  UdpAddress from;
  while (socket_.receiveFrom(rx_, size, from) == UdpSocket::Receive::kDatagram) {
    ++stats_.received;
    stats_.rejected.count(wire::RejectReason::kNoSession);
  }
  active_ = false;
  timed_out_ = false;
  pending_ = false;
  echo_armed_ = false;
  sent_in_session_ = false;
  echo_of_last_sent_ = false;
  ticks_without_state_ = 0;
  last_fresh_ns_ = 0;
  session_id_ = 0;
  link_nonce_ = config_.protocol_version == wire::kVersion2 ? linkRandomNonZero() : 0u;
  state_filter_.reset();
  for (auto& r : sent_) r.pending = false;

  // The link start carries the last sequence sent, which the board echoes back: from the
  // PC's view that is the last command the board applied.
  JointsCommand link;
  link.sequence = last_sent_;
  link.c_js = JointSpaceCommand::kHold;
  const std::int64_t deadline = nowNs() + std::int64_t{config_.activate_timeout_ms} * 1000000;
  const std::int64_t retry = std::int64_t{config_.link_start_retry_ms} * 1000000;
  std::int64_t next_send = nowNs();
  for (std::int64_t now = next_send; now < deadline; now = nowNs()) {
    if (now >= next_send) {
      if (!sendCommand(link, wire::link_flags::kLinkStart)) return HalStatus::kError;
      next_send = now + retry;
    }
    socket_.waitReadable(std::chrono::microseconds((std::min(next_send, deadline) - now) / 1000));
    const Drain d = drain(true);
    if (d == Drain::kError) return HalStatus::kError;
    if (d == Drain::kNewState) {
      active_ = true;
      return HalStatus::kOk;
    }
  }
  setError("udp board %s: expected a state answering the link start within %d ms, got none",
           board_name_.data(), config_.activate_timeout_ms);
  return HalStatus::kError;
}

HalStatus UdpJointsController::deactivate() {
  if (!active_) return HalStatus::kOk;
  active_ = false;
  pending_ = false;
  JointsCommand off;
  off.sequence = last_sent_ + 1u;
  off.c_js = JointSpaceCommand::kDrivesOff;
  last_sent_ = off.sequence;
  ++tick_;
  return sendCommand(off, wire::link_flags::kLinkEnd) ? HalStatus::kOk : HalStatus::kError;
}

HalStatus UdpJointsController::write(const JointsCommand& command) {
  if (!active_) return HalStatus::kNotActive;
  const std::int64_t now = nowNs();
  if (!sendCommand(command, 0)) return HalStatus::kError;
  SentRecord& r = sent_[command.sequence % kSentRing];
  r = SentRecord{command.sequence, now, true};
  last_sent_ = command.sequence;
  sent_in_session_ = true;
  echo_of_last_sent_ = false;
  ++tick_;
  return HalStatus::kOk;
}

HalStatus UdpJointsController::read(JointsState& state) {
  if (!active_) return HalStatus::kNotActive;
  if (timed_out_) return HalStatus::kError;
  if (drain(false) == Drain::kError) return HalStatus::kError;
  const bool awaiting = sent_in_session_ && !echo_of_last_sent_;
  if (config_.lockstep_timeout_ms > 0 && awaiting) {
    // Lockstep exists to be exact: the state of the last command, however long it takes.
    if (!waitForEcho(nowNs() + std::int64_t{config_.lockstep_timeout_ms} * 1000000)) {
      return HalStatus::kError;
    }
    if (!echo_of_last_sent_) {
      timed_out_ = true;
      ++stats_.timeouts;
      setError(
          "udp board %s: lockstep broken: expected the state echoing command %u within %d ms, "
          "got none (lockstep_timeout_ms)",
          board_name_.data(), last_sent_, config_.lockstep_timeout_ms);
      return HalStatus::kError;
    }
  } else if (config_.receive_wait_us > 0 && awaiting) {
    if (!waitForEcho(nowNs() + std::int64_t{config_.receive_wait_us} * 1000)) {
      return HalStatus::kError;
    }
  }
  if (pending_) {
    state = newest_;
    pending_ = false;
    ticks_without_state_ = 0;
    const std::int64_t now = nowNs();
    if (last_fresh_ns_ != 0) {
      stats_.max_fresh_gap_s =
          std::max(stats_.max_fresh_gap_s, static_cast<double>(now - last_fresh_ns_) * 1e-9);
    }
    last_fresh_ns_ = now;
    return HalStatus::kOk;
  }
  ++stats_.no_new_data;
  ++ticks_without_state_;
  stats_.max_ticks_without_state =
      std::max(stats_.max_ticks_without_state, static_cast<std::uint64_t>(ticks_without_state_));
  if (ticks_without_state_ >= config_.state_timeout_ms) {
    timed_out_ = true;
    ++stats_.timeouts;
    setError(
        "udp board %s: expected a valid state every tick, got none for %d ticks "
        "(state_timeout_ms)",
        board_name_.data(), ticks_without_state_);
    return HalStatus::kError;
  }
  return HalStatus::kNoNewData;
}

bool UdpJointsController::waitForEcho(std::int64_t deadline_ns) {
  for (std::int64_t now = nowNs(); !echo_of_last_sent_ && now < deadline_ns; now = nowNs()) {
    socket_.waitReadable(std::chrono::microseconds((deadline_ns - now + 999) / 1000));
    if (drain(false) == Drain::kError) return false;
  }
  return true;
}

UdpJointsController::Drain UdpJointsController::drain(bool linking) {
  bool got = false;
  for (;;) {
    std::size_t size = 0;
    UdpAddress from;
    const UdpSocket::Receive r = socket_.receiveFrom(rx_, size, from);
    if (r == UdpSocket::Receive::kEmpty) break;
    if (r == UdpSocket::Receive::kError) {
      setError("udp board %s: receive failed: %s", board_name_.data(),
               std::strerror(socket_.lastErrno()));
      return Drain::kError;
    }
    handleDatagram(size, from, linking, got);
    if (linking && got) break;  // the answer to the link start is all activate() needs
  }
  return got ? Drain::kNewState : Drain::kNothing;
}

void UdpJointsController::handleDatagram(std::size_t size, const UdpAddress& from, bool linking,
                                         bool& got) {
  ++stats_.received;
  if (from != board_) {
    stats_.rejected.count(wire::RejectReason::kForeignPeer);
    return;
  }
  if (size > rx_.size()) {
    stats_.rejected.count(wire::RejectReason::kWrongSize);
    return;
  }
  wire::FrameInfo info;
  const wire::DecodeResult d =
      wire::decodeState(std::span<const std::uint8_t>(rx_.data(), size), scratch_, &info, key());
  if (d != wire::DecodeResult::kOk) {
    stats_.rejected.count(wire::rejectReason(d));
    return;
  }
  if (info.version != config_.protocol_version) {
    stats_.rejected.count(wire::RejectReason::kBadVersion);
    return;
  }
  const bool v2 = info.version == wire::kVersion2;
  const bool link_answer = (info.flags & wire::link_flags::kLinkStart) != 0;
  if (linking) {
    if (!link_answer) {
      stats_.rejected.count(wire::RejectReason::kNoSession);
      return;
    }
    // Version 2: the answer to this activate()'s link start (its nonce), and a session.
    if (v2 && (info.nonce != link_nonce_ || info.session == 0)) {
      stats_.rejected.count(wire::RejectReason::kWrongSession);
      return;
    }
    state_filter_.reset();
  } else if (v2 && info.session != session_id_) {
    stats_.rejected.count(wire::RejectReason::kWrongSession);
    return;
  }
  if (state_filter_.accept(info.sequence, &stats_.rejected) != wire::SequenceVerdict::kAccept) {
    return;
  }
  if (linking) session_id_ = info.session;
  ++stats_.accepted;
  stats_.state_gaps += state_filter_.lastGap();

  const std::uint32_t echo = scratch_.sequence_echo;
  SentRecord& r = sent_[echo % kSentRing];
  const bool echoes_sent = r.pending && r.sequence == echo;
  if (echoes_sent) {
    // First state echoing this command: its round trip, and late if a newer one went out.
    stats_.rtt.add(nowNs() - r.sent_ns);
    r.pending = false;
    if (echo != last_sent_) ++stats_.late;
  }
  if (!link_answer) {
    if (echo_armed_) {
      const std::int32_t step = wire::serialDistance(echo, last_echo_);
      if (step > 1) stats_.lost += static_cast<std::uint64_t>(step - 1);
      last_echo_ = echo;
    } else if (echoes_sent) {
      echo_armed_ = true;
      last_echo_ = echo;
    }
  }
  if (sent_in_session_ && echo == last_sent_) echo_of_last_sent_ = true;
  newest_ = scratch_;
  pending_ = true;
  got = true;
}

}  // namespace remedi::hal
