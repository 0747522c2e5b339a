// The UDP wire format between the PC and the JointsController board
// (docs/jointscontroller-protocol.md). Every datagram has a fixed size per message type,
// little-endian fields at fixed offsets and a CRC-32 trailer. Encoding and decoding are
// pure functions on byte spans: no allocation, no struct memcpy, so the layout does not
// depend on the compiler's padding or the host's byte order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "remedi/hal/joints_controller.hpp"

namespace remedi::hal::wire {

inline constexpr std::uint32_t kMagic = 0x434A4D52u;  ///< bytes "RMJC" on the wire
inline constexpr std::uint16_t kVersion = 1;

enum class MessageType : std::uint8_t {
  kCommand = 1,  ///< PC -> board, once per tick
  kState = 2,    ///< board -> PC, once per tick
};

/// Header flags (byte 7).
namespace link_flags {
/// Command: start (or restart) a session; the board enters Hold, resets its sequence filter
/// and answers with its current state. State: this state answers a link start.
inline constexpr std::uint8_t kLinkStart = 1u << 0;
inline constexpr std::uint8_t kKnown = kLinkStart;
}  // namespace link_flags

inline constexpr std::size_t kHeaderSize = 24;
inline constexpr std::size_t kCrcSize = 4;
inline constexpr std::size_t kCommandSize = 148;
inline constexpr std::size_t kStateSize = 276;
/// Larger than any valid datagram: receive buffers of this size detect oversize ones.
inline constexpr std::size_t kMaxDatagramSize = 512;

/// Field offsets [bytes from the start of the datagram].
namespace offset {
inline constexpr std::size_t kMagic = 0;      // u32
inline constexpr std::size_t kVersion = 4;    // u16
inline constexpr std::size_t kType = 6;       // u8
inline constexpr std::size_t kFlags = 7;      // u8
inline constexpr std::size_t kSequence = 8;   // u32
inline constexpr std::size_t kReserved = 12;  // u32, zero
inline constexpr std::size_t kTick = 16;      // u64
// Command.
inline constexpr std::size_t kCmdCjs = 24;       // u8
inline constexpr std::size_t kCmdFeatures = 25;  // u8
inline constexpr std::size_t kCmdReserved = 26;  // 6 bytes, zero
inline constexpr std::size_t kCmdQsd = 32;       // 7 x f64 [rad]
inline constexpr std::size_t kCmdDqff = 88;      // 7 x f64 [rad/s]
inline constexpr std::size_t kCmdCrc = 144;      // u32
// State.
inline constexpr std::size_t kStEcho = 24;        // u32
inline constexpr std::size_t kStInputs = 28;      // u32
inline constexpr std::size_t kStCjs = 32;         // u8
inline constexpr std::size_t kStFtStatus = 33;    // u8
inline constexpr std::size_t kStReserved = 34;    // u16, zero
inline constexpr std::size_t kStFtCounter = 36;   // u32
inline constexpr std::size_t kStQs = 40;          // 7 x f64 [rad]
inline constexpr std::size_t kStDqs = 96;         // 7 x f64 [rad/s]
inline constexpr std::size_t kStTaud = 152;       // 7 x f64 [N m]
inline constexpr std::size_t kStWrench = 208;     // 6 x f64 [N, N m]
inline constexpr std::size_t kStFlags = 256;      // 7 x u16
inline constexpr std::size_t kStReserved2 = 270;  // u16, zero
inline constexpr std::size_t kStCrc = 272;        // u32
}  // namespace offset
static_assert(offset::kCmdCrc + kCrcSize == kCommandSize);
static_assert(offset::kStCrc + kCrcSize == kStateSize);
static_assert(kStateSize <= kMaxDatagramSize && kCommandSize <= kMaxDatagramSize);

/// What decoding found. Every value but kOk means the datagram is dropped and counted.
enum class DecodeResult : std::uint8_t {
  kOk = 0,
  kWrongSize,   ///< shorter than a header, or not the size of its type
  kBadMagic,    ///< not our protocol
  kBadVersion,  ///< another protocol version
  kBadType,     ///< a valid message of the other type, or an unknown type
  kBadCrc,      ///< corrupted
  kBadValue,    ///< CRC fine but a field is invalid: unknown c_js, NaN/inf, reserved != 0
};
inline constexpr int kNumDecodeResults = 7;
const char* toString(DecodeResult r);

/// The header fields that are not part of JointsCommand / JointsState.
struct FrameInfo {
  std::uint32_t sequence = 0;  ///< command: JointsCommand::sequence; state: board's counter
  std::uint64_t tick = 0;      ///< command: PC tick [1 ms]; state: JointsState::board_tick
  std::uint8_t flags = 0;      ///< link_flags::
};

/// CRC-32 of IEEE 802.3 (reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF);
/// crc32("123456789") == 0xCBF43926.
std::uint32_t crc32(std::span<const std::uint8_t> bytes);

/// Writes one command datagram; returns kCommandSize. `tick` is the PC's tick counter.
std::size_t encodeCommand(const JointsCommand& command, std::uint64_t tick,
                          std::span<std::uint8_t, kCommandSize> out, std::uint8_t flags = 0);
/// Decodes a command datagram. `out` (and `info`) are written only when the result is kOk.
DecodeResult decodeCommand(std::span<const std::uint8_t> in, JointsCommand& out,
                           FrameInfo* info = nullptr);

/// Writes one state datagram; returns kStateSize. `sequence` is the board's state counter;
/// the header tick is state.board_tick.
std::size_t encodeState(const JointsState& state, std::uint32_t sequence,
                        std::span<std::uint8_t, kStateSize> out, std::uint8_t flags = 0);
/// Decodes a state datagram. `out` (and `info`) are written only when the result is kOk.
DecodeResult decodeState(std::span<const std::uint8_t> in, JointsState& out,
                         FrameInfo* info = nullptr);

}  // namespace remedi::hal::wire
