// The UDP wire format between the PC and the JointsController board
// (docs/jointscontroller-protocol.md). Every datagram has a fixed size per message type and
// version, little-endian fields at fixed offsets, a CRC-32 trailer and, with a pre-shared
// key, a MAC after it. Encoding and decoding are pure functions on byte spans: no
// allocation, no struct memcpy, so the layout does not depend on the compiler's padding or
// the host's byte order.
//
// Version 2 (what this code sends) carries the board's session id in the header and a link
// nonce after the payload; version 1 (148/276 bytes, no session) is still decoded and can
// be sent, for a board or PC whose firmware has only that.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "remedi/hal/joints_controller.hpp"
#include "remedi/hal/link_key.hpp"

namespace remedi::hal::wire {

inline constexpr std::uint32_t kMagic = 0x434A4D52u;  ///< bytes "RMJC" on the wire
inline constexpr std::uint16_t kVersion1 = 1;         ///< no session id, no MAC (148/276 bytes)
inline constexpr std::uint16_t kVersion2 = 2;         ///< session id, link nonce, optional MAC
inline constexpr std::uint16_t kVersion = kVersion2;  ///< the version this code sends

enum class MessageType : std::uint8_t {
  kCommand = 1,  ///< PC -> board, once per tick
  kState = 2,    ///< board -> PC, once per tick
};

/// Header flags (byte 7).
namespace link_flags {
/// Command: start a session; the board opens one (a new session id in version 2), enables
/// no drive, and answers with its current state. State: this state answers a link start.
inline constexpr std::uint8_t kLinkStart = 1u << 0;
/// Command (version 2): the PC ends its session with this command (its deactivate()).
inline constexpr std::uint8_t kLinkEnd = 1u << 1;
/// Version 2: a MAC of kMacSize bytes follows the CRC (the receiver has the key).
inline constexpr std::uint8_t kAuthenticated = 1u << 2;
inline constexpr std::uint8_t kKnownV1 = kLinkStart;
inline constexpr std::uint8_t kKnownV2 = kLinkStart | kLinkEnd | kAuthenticated;
}  // namespace link_flags

inline constexpr std::size_t kHeaderSize = 24;
inline constexpr std::size_t kCrcSize = 4;
inline constexpr std::size_t kMacSize = kLinkMacBytes;  ///< HMAC-SHA512-256 tag
/// Version 1 sizes (the v1 encoders below write these).
inline constexpr std::size_t kCommandSize = 148;
inline constexpr std::size_t kStateSize = 276;
/// Version 2: the v1 payload, then link nonce (u32) and reserved (u32), then the CRC; with
/// kAuthenticated the MAC after that.
inline constexpr std::size_t kCommandSizeV2 = 156;
inline constexpr std::size_t kStateSizeV2 = 284;
inline constexpr std::size_t kCommandSizeV2Auth = kCommandSizeV2 + kMacSize;  // 188
inline constexpr std::size_t kStateSizeV2Auth = kStateSizeV2 + kMacSize;      // 316
/// Larger than any valid datagram: receive buffers of this size detect oversize ones.
inline constexpr std::size_t kMaxDatagramSize = 512;

/// Field offsets [bytes from the start of the datagram].
namespace offset {
inline constexpr std::size_t kMagic = 0;      // u32
inline constexpr std::size_t kVersion = 4;    // u16
inline constexpr std::size_t kType = 6;       // u8
inline constexpr std::size_t kFlags = 7;      // u8
inline constexpr std::size_t kSequence = 8;   // u32
inline constexpr std::size_t kReserved = 12;  // v1: u32, zero
inline constexpr std::size_t kSession = 12;   // v2: u32, the board's session id
inline constexpr std::size_t kTick = 16;      // u64
// Command.
inline constexpr std::size_t kCmdCjs = 24;         // u8
inline constexpr std::size_t kCmdFeatures = 25;    // u8
inline constexpr std::size_t kCmdReserved = 26;    // 6 bytes, zero
inline constexpr std::size_t kCmdQsd = 32;         // 7 x f64 [rad]
inline constexpr std::size_t kCmdDqff = 88;        // 7 x f64 [rad/s]
inline constexpr std::size_t kCmdCrc = 144;        // v1: u32
inline constexpr std::size_t kCmdNonce = 144;      // v2: u32, the link nonce (link start)
inline constexpr std::size_t kCmdReserved2 = 148;  // v2: u32, zero
inline constexpr std::size_t kCmdCrcV2 = 152;      // v2: u32
inline constexpr std::size_t kCmdMac = 156;        // v2 authenticated: kMacSize bytes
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
inline constexpr std::size_t kStCrc = 272;        // v1: u32
inline constexpr std::size_t kStNonce = 272;      // v2: u32, the nonce of the link start answered
inline constexpr std::size_t kStReserved3 = 276;  // v2: u32, zero
inline constexpr std::size_t kStCrcV2 = 280;      // v2: u32
inline constexpr std::size_t kStMac = 284;        // v2 authenticated: kMacSize bytes
}  // namespace offset
static_assert(offset::kCmdCrc + kCrcSize == kCommandSize);
static_assert(offset::kStCrc + kCrcSize == kStateSize);
static_assert(offset::kCmdCrcV2 + kCrcSize == kCommandSizeV2);
static_assert(offset::kStCrcV2 + kCrcSize == kStateSizeV2);
static_assert(kStateSizeV2Auth <= kMaxDatagramSize && kCommandSizeV2Auth <= kMaxDatagramSize);

/// What decoding found. Every value but kOk means the datagram is dropped and counted.
enum class DecodeResult : std::uint8_t {
  kOk = 0,
  kWrongSize,   ///< shorter than a header, or not the size of its type
  kBadMagic,    ///< not our protocol
  kBadVersion,  ///< another protocol version
  kBadType,     ///< a valid message of the other type, or an unknown type
  kBadCrc,      ///< corrupted
  kBadValue,    ///< CRC fine but a field is invalid: unknown c_js, NaN/inf, reserved != 0
  kBadAuth,     ///< with a key: no MAC or a wrong one; without a key: a MAC it cannot check
};
inline constexpr int kNumDecodeResults = 8;
const char* toString(DecodeResult r);

/// The header fields that are not part of JointsCommand / JointsState.
struct FrameInfo {
  std::uint32_t sequence = 0;  ///< command: JointsCommand::sequence; state: board's counter
  std::uint64_t tick = 0;      ///< command: PC tick [1 ms]; state: JointsState::board_tick
  std::uint8_t flags = 0;      ///< link_flags::
  std::uint16_t version = kVersion1;
  std::uint32_t session = 0;  ///< v2: the board's session id (0 in a link start)
  std::uint32_t nonce = 0;    ///< v2: link start: the PC's nonce; its answer: the same
};

/// What a version 2 frame carries besides the message (encodeCommandFrame/encodeStateFrame).
struct FrameHeader {
  std::uint8_t flags = 0;     ///< link_flags:: (kAuthenticated is set from the key)
  std::uint32_t session = 0;  ///< the session id
  std::uint32_t nonce = 0;    ///< the link nonce (link starts and their answers), else 0
  std::uint64_t tick = 0;     ///< command: the PC's tick counter (states use board_tick)
};

/// CRC-32 of IEEE 802.3 (reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF);
/// crc32("123456789") == 0xCBF43926.
std::uint32_t crc32(std::span<const std::uint8_t> bytes);

/// Writes one version 1 command datagram; returns kCommandSize. `tick` is the PC's tick
/// counter; `flags` may only be kLinkStart.
std::size_t encodeCommand(const JointsCommand& command, std::uint64_t tick,
                          std::span<std::uint8_t, kCommandSize> out, std::uint8_t flags = 0);
/// Writes one version 2 command datagram (with a MAC when `key` is given) into `out`, which
/// must hold kCommandSizeV2Auth bytes; returns its size (kCommandSizeV2 or ...Auth).
std::size_t encodeCommandFrame(const JointsCommand& command, const FrameHeader& header,
                               std::span<std::uint8_t, kMaxDatagramSize> out,
                               const LinkKey* key = nullptr);
/// Decodes a command datagram of version 1 or 2. With `key`, only a version 2 datagram
/// with a valid MAC is accepted (else kBadAuth); without one, a datagram with a MAC is
/// kBadAuth. `out` (and `info`) are written only when the result is kOk.
DecodeResult decodeCommand(std::span<const std::uint8_t> in, JointsCommand& out,
                           FrameInfo* info = nullptr, const LinkKey* key = nullptr);

/// Writes one version 1 state datagram; returns kStateSize. `sequence` is the board's state
/// counter; the header tick is state.board_tick.
std::size_t encodeState(const JointsState& state, std::uint32_t sequence,
                        std::span<std::uint8_t, kStateSize> out, std::uint8_t flags = 0);
/// Writes one version 2 state datagram; returns its size (kStateSizeV2 or ...Auth).
/// header.tick is ignored (the header carries state.board_tick).
std::size_t encodeStateFrame(const JointsState& state, std::uint32_t sequence,
                             const FrameHeader& header,
                             std::span<std::uint8_t, kMaxDatagramSize> out,
                             const LinkKey* key = nullptr);
/// Decodes a state datagram of version 1 or 2 (the key as for decodeCommand()).
DecodeResult decodeState(std::span<const std::uint8_t> in, JointsState& out,
                         FrameInfo* info = nullptr, const LinkKey* key = nullptr);

}  // namespace remedi::hal::wire
