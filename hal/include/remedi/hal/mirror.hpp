// The mirror (issue 18): a JointsController decorator that forwards every call to the board
// it wraps and, every tick, sends a copy of the command the PC wrote and the state it read to
// a shadow (`remedi shadow`) as one UDP datagram. Sending never blocks the tick and never
// throws: a dead or absent shadow costs one failed non-blocking sendto(), counted. The
// datagrams' layout is docs/mirror-protocol.md (fixed size, little-endian, magic "RMSH").
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "remedi/hal/joints_controller.hpp"
#include "remedi/hal/udp_socket.hpp"

namespace remedi::hal {

namespace mirror {
inline constexpr std::uint32_t kMagic = 0x48534D52u;  ///< bytes "RMSH" on the wire
inline constexpr std::uint16_t kVersion = 1;
enum class Type : std::uint16_t { kStart = 1, kTick = 2, kEnd = 3 };
inline constexpr std::size_t kHeaderSize = 16;  ///< magic, version, type, run id
inline constexpr std::size_t kStartSize = 104;
inline constexpr std::size_t kTickSize = 408;
inline constexpr std::size_t kEndSize = 24;
inline constexpr std::size_t kMaxSize = kTickSize;
inline constexpr std::size_t kNameSize = 64;  ///< the scenario's name, NUL-padded
inline constexpr int kEndRepeats = 3;         ///< the end marker is sent this many times

/// The run's identity (the start datagram).
struct StartInfo {
  std::uint64_t run_id = 0;         ///< the same in every datagram of the run
  double dt = 0.001;                ///< tick period [s]
  std::uint64_t seed = 0;           ///< the scenario's seed
  std::uint64_t scenario_hash = 0;  ///< FNV-1a 64 of the resolved scenario.yaml
  std::array<char, kNameSize> name{};
};

/// One tick: the state the PC read at tick `tick` and the command it wrote after it.
struct TickInfo {
  std::uint64_t run_id = 0;
  std::uint64_t tick = 0;                   ///< the PC's tick number, 0 = the first write()
  double t = 0.0;                           ///< the run's time at this tick [s] (tick * dt)
  HalStatus read_status = HalStatus::kOk;   ///< what read() returned this tick
  HalStatus write_status = HalStatus::kOk;  ///< what write() returned this tick
  JointsCommand command;
  JointsState state;
};

/// The end of the run (sent kEndRepeats times).
struct EndInfo {
  std::uint64_t run_id = 0;
  std::uint64_t ticks = 0;  ///< tick datagrams the mirror tried to send
};

/// Allocation-free encoders; each returns the datagram's size.
std::size_t encode(const StartInfo& s, std::span<std::uint8_t, kMaxSize> out);
std::size_t encode(const TickInfo& t, std::span<std::uint8_t, kMaxSize> out);
std::size_t encode(const EndInfo& e, std::span<std::uint8_t, kMaxSize> out);

/// What a received datagram is. Decoding checks magic, version, type and size.
enum class Decoded : std::uint8_t { kStart, kTick, kEnd, kInvalid };
Decoded decode(std::span<const std::uint8_t> bytes, StartInfo& start, TickInfo& tick, EndInfo& end);

/// FNV-1a 64-bit hash (the scenario's identity in the start datagram).
std::uint64_t fnv1a64(std::string_view text);
}  // namespace mirror

/// The mirror's counters (summary.json "mirror").
struct MirrorStats {
  std::uint64_t sent = 0;         ///< datagrams handed to the kernel
  std::uint64_t send_errors = 0;  ///< sendto() failures (no shadow listening, buffer full)
  std::uint64_t ticks = 0;        ///< tick datagrams attempted
  int last_errno = 0;
};

class MirrorJointsController : public JointsController {
 public:
  MirrorJointsController() = default;
  /// Opens the non-blocking socket towards `shadow`. May allocate; not in the tick.
  bool open(const UdpAddress& shadow, const mirror::StartInfo& start, std::string& error);
  /// The board whose calls are forwarded; must outlive this object's use.
  void setInner(JointsController& inner) { inner_ = &inner; }
  JointsController* inner() const { return inner_; }
  const MirrorStats& stats() const { return stats_; }
  const UdpAddress& shadowAddress() const { return shadow_; }

  HalStatus configure() override;
  /// Forwards, then sends the start datagram.
  HalStatus activate() override;
  /// Sends the end marker (kEndRepeats times), then forwards.
  HalStatus deactivate() override;
  HalStatus read(JointsState& state) override;
  /// Forwards, then sends this tick's datagram (never blocks, never throws).
  HalStatus write(const JointsCommand& command) override;

 private:
  void send(std::size_t size);

  JointsController* inner_ = nullptr;
  UdpSocket socket_;
  UdpAddress shadow_;
  mirror::StartInfo start_;
  mirror::TickInfo tick_;
  MirrorStats stats_;
  bool ended_ = false;
  std::array<std::uint8_t, mirror::kMaxSize> buffer_{};
};

}  // namespace remedi::hal
