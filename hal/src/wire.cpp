#include "remedi/hal/wire.hpp"

#include <array>
#include <bit>
#include <cmath>

namespace remedi::hal::wire {
namespace {

// Explicit little-endian byte order, whatever the host's.
void putU8(std::uint8_t* p, std::uint8_t v) {
  p[0] = v;
}
void putU16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void putU32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void putU64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void putF64(std::uint8_t* p, double v) {
  putU64(p, std::bit_cast<std::uint64_t>(v));
}

std::uint16_t getU16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t getU32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
std::uint64_t getU64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
double getF64(const std::uint8_t* p) {
  return std::bit_cast<double>(getU64(p));
}

constexpr std::array<std::uint32_t, 256> makeCrcTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = makeCrcTable();

void putHeader(std::uint8_t* p, MessageType type, std::uint16_t version, std::uint8_t flags,
               std::uint32_t sequence, std::uint32_t session, std::uint64_t tick) {
  putU32(p + offset::kMagic, kMagic);
  putU16(p + offset::kVersion, version);
  putU8(p + offset::kType, static_cast<std::uint8_t>(type));
  putU8(p + offset::kFlags, flags);
  putU32(p + offset::kSequence, sequence);
  putU32(p + offset::kSession, session);  // v1: the reserved word, zero
  putU64(p + offset::kTick, tick);
}

// The frame's layout once its version and flags are known.
struct Layout {
  std::size_t crc_at = 0;  // offset of the CRC (= the bytes it covers)
  std::size_t size = 0;    // the whole datagram, MAC included
  bool mac = false;
};

// Structure, CRC and MAC checks common to both types, in the order of the protocol document.
// v1 and v2 sizes come from the type's; `base_v1`/`base_v2` are the sizes without a MAC.
DecodeResult checkFrame(std::span<const std::uint8_t> in, MessageType type, std::size_t base_v1,
                        std::size_t base_v2, const LinkKey* key, Layout& layout) {
  if (in.size() < kHeaderSize) return DecodeResult::kWrongSize;
  const std::uint8_t* p = in.data();
  if (getU32(p + offset::kMagic) != kMagic) return DecodeResult::kBadMagic;
  const std::uint16_t version = getU16(p + offset::kVersion);
  if (version != kVersion1 && version != kVersion2) return DecodeResult::kBadVersion;
  if (p[offset::kType] != static_cast<std::uint8_t>(type)) return DecodeResult::kBadType;
  const std::uint8_t flags = p[offset::kFlags];
  layout.mac = version == kVersion2 && (flags & link_flags::kAuthenticated) != 0;
  const std::size_t base = version == kVersion1 ? base_v1 : base_v2;
  layout.crc_at = base - kCrcSize;
  layout.size = base + (layout.mac ? kMacSize : 0);
  if (in.size() != layout.size) return DecodeResult::kWrongSize;
  if (crc32(in.first(layout.crc_at)) != getU32(p + layout.crc_at)) return DecodeResult::kBadCrc;
  // The MAC before any field is interpreted: with a key only an authenticated frame counts;
  // without one a MAC cannot be checked, so the frame cannot be trusted either.
  if (key == nullptr && layout.mac) return DecodeResult::kBadAuth;
  if (key != nullptr) {
    if (!layout.mac) return DecodeResult::kBadAuth;
    if (!linkMacValid(*key, in.first(base),
                      std::span<const std::uint8_t, kMacSize>(p + base, kMacSize))) {
      return DecodeResult::kBadAuth;
    }
  }
  const std::uint8_t known = version == kVersion1 ? link_flags::kKnownV1 : link_flags::kKnownV2;
  if ((flags & ~known) != 0) return DecodeResult::kBadValue;
  if (version == kVersion1 && getU32(p + offset::kReserved) != 0) return DecodeResult::kBadValue;
  return DecodeResult::kOk;
}

bool allZero(const std::uint8_t* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (p[i] != 0) return false;
  }
  return true;
}

// Reads n doubles; false if any is NaN or infinite.
template <typename Vector>
bool getFinite(const std::uint8_t* p, Vector& v) {
  bool finite = true;
  for (int i = 0; i < v.size(); ++i) {
    v[i] = getF64(p + 8 * i);
    finite = finite && std::isfinite(v[i]);
  }
  return finite;
}

template <typename Vector>
void putVector(std::uint8_t* p, const Vector& v) {
  for (int i = 0; i < v.size(); ++i) putF64(p + 8 * i, v[i]);
}

bool validCjs(std::uint8_t c) {
  return c < kNumJointSpaceCommands;
}

void fillInfo(const std::uint8_t* p, std::size_t nonce_at, FrameInfo* info) {
  if (info == nullptr) return;
  info->sequence = getU32(p + offset::kSequence);
  info->tick = getU64(p + offset::kTick);
  info->flags = p[offset::kFlags];
  info->version = getU16(p + offset::kVersion);
  info->session = info->version == kVersion2 ? getU32(p + offset::kSession) : 0;
  info->nonce = info->version == kVersion2 ? getU32(p + nonce_at) : 0;
}

// Seals a v2 frame: CRC over [0, crc_at), then the MAC over everything before it.
std::size_t sealV2(std::uint8_t* p, std::size_t crc_at, const LinkKey* key) {
  const std::size_t base = crc_at + kCrcSize;
  putU32(p + crc_at, crc32(std::span<const std::uint8_t>(p, crc_at)));
  if (key == nullptr) return base;
  linkMac(*key, std::span<const std::uint8_t>(p, base),
          std::span<std::uint8_t, kMacSize>(p + base, kMacSize));
  return base + kMacSize;
}

std::uint8_t v2Flags(std::uint8_t flags, const LinkKey* key) {
  flags = static_cast<std::uint8_t>(flags & ~link_flags::kAuthenticated);
  return key != nullptr ? static_cast<std::uint8_t>(flags | link_flags::kAuthenticated) : flags;
}

void putCommandBody(std::uint8_t* p, const JointsCommand& command) {
  putU8(p + offset::kCmdCjs, static_cast<std::uint8_t>(command.c_js));
  putU8(p + offset::kCmdFeatures, command.features);
  for (std::size_t i = 0; i < 6; ++i) p[offset::kCmdReserved + i] = 0;
  putVector(p + offset::kCmdQsd, command.q_sd);
  putVector(p + offset::kCmdDqff, command.dq_ff);
}

void putStateBody(std::uint8_t* p, const JointsState& state) {
  putU32(p + offset::kStEcho, state.sequence_echo);
  putU32(p + offset::kStInputs, state.digital_inputs);
  putU8(p + offset::kStCjs, static_cast<std::uint8_t>(state.c_js));
  putU8(p + offset::kStFtStatus, state.ft.status);
  putU16(p + offset::kStReserved, 0);
  putU32(p + offset::kStFtCounter, state.ft.counter);
  putVector(p + offset::kStQs, state.q_s);
  putVector(p + offset::kStDqs, state.dq_s);
  putVector(p + offset::kStTaud, state.tau_d);
  putVector(p + offset::kStWrench, state.ft.wrench_ft);
  for (std::size_t j = 0; j < state.joint_flags.size(); ++j) {
    putU16(p + offset::kStFlags + 2 * j, state.joint_flags[j]);
  }
  putU16(p + offset::kStReserved2, 0);
}

}  // namespace

const char* toString(DecodeResult r) {
  switch (r) {
    case DecodeResult::kOk:
      return "ok";
    case DecodeResult::kWrongSize:
      return "wrong-size";
    case DecodeResult::kBadMagic:
      return "bad-magic";
    case DecodeResult::kBadVersion:
      return "bad-version";
    case DecodeResult::kBadType:
      return "bad-type";
    case DecodeResult::kBadCrc:
      return "bad-crc";
    case DecodeResult::kBadValue:
      return "bad-value";
    case DecodeResult::kBadAuth:
      return "bad-auth";
  }
  return "unknown";
}

std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::uint8_t b : bytes) c = kCrcTable[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::size_t encodeCommand(const JointsCommand& command, std::uint64_t tick,
                          std::span<std::uint8_t, kCommandSize> out, std::uint8_t flags) {
  std::uint8_t* p = out.data();
  putHeader(p, MessageType::kCommand, kVersion1, flags, command.sequence, 0, tick);
  putCommandBody(p, command);
  putU32(p + offset::kCmdCrc, crc32(out.first(offset::kCmdCrc)));
  return kCommandSize;
}

std::size_t encodeCommandFrame(const JointsCommand& command, const FrameHeader& header,
                               std::span<std::uint8_t, kMaxDatagramSize> out, const LinkKey* key) {
  std::uint8_t* p = out.data();
  putHeader(p, MessageType::kCommand, kVersion2, v2Flags(header.flags, key), command.sequence,
            header.session, header.tick);
  putCommandBody(p, command);
  putU32(p + offset::kCmdNonce, header.nonce);
  putU32(p + offset::kCmdReserved2, 0);
  return sealV2(p, offset::kCmdCrcV2, key);
}

DecodeResult decodeCommand(std::span<const std::uint8_t> in, JointsCommand& out, FrameInfo* info,
                           const LinkKey* key) {
  Layout layout;
  const DecodeResult frame =
      checkFrame(in, MessageType::kCommand, kCommandSize, kCommandSizeV2, key, layout);
  if (frame != DecodeResult::kOk) return frame;
  const std::uint8_t* p = in.data();
  const bool v2 = getU16(p + offset::kVersion) == kVersion2;
  constexpr std::uint8_t kKnownFeatures =
      features::kGravityCompensation | features::kFrictionCompensation | features::kClearFaults;
  JointsCommand c;
  c.sequence = getU32(p + offset::kSequence);
  const std::uint8_t cjs = p[offset::kCmdCjs];
  c.features = p[offset::kCmdFeatures];
  bool valid =
      validCjs(cjs) && (c.features & ~kKnownFeatures) == 0 && allZero(p + offset::kCmdReserved, 6);
  if (v2) valid = valid && getU32(p + offset::kCmdReserved2) == 0;
  valid = getFinite(p + offset::kCmdQsd, c.q_sd) && valid;
  valid = getFinite(p + offset::kCmdDqff, c.dq_ff) && valid;
  if (!valid) return DecodeResult::kBadValue;
  c.c_js = static_cast<JointSpaceCommand>(cjs);
  out = c;
  fillInfo(p, offset::kCmdNonce, info);
  return DecodeResult::kOk;
}

std::size_t encodeState(const JointsState& state, std::uint32_t sequence,
                        std::span<std::uint8_t, kStateSize> out, std::uint8_t flags) {
  std::uint8_t* p = out.data();
  putHeader(p, MessageType::kState, kVersion1, flags, sequence, 0, state.board_tick);
  putStateBody(p, state);
  putU32(p + offset::kStCrc, crc32(out.first(offset::kStCrc)));
  return kStateSize;
}

std::size_t encodeStateFrame(const JointsState& state, std::uint32_t sequence,
                             const FrameHeader& header,
                             std::span<std::uint8_t, kMaxDatagramSize> out, const LinkKey* key) {
  std::uint8_t* p = out.data();
  putHeader(p, MessageType::kState, kVersion2, v2Flags(header.flags, key), sequence, header.session,
            state.board_tick);
  putStateBody(p, state);
  putU32(p + offset::kStNonce, header.nonce);
  putU32(p + offset::kStReserved3, 0);
  return sealV2(p, offset::kStCrcV2, key);
}

DecodeResult decodeState(std::span<const std::uint8_t> in, JointsState& out, FrameInfo* info,
                         const LinkKey* key) {
  Layout layout;
  const DecodeResult frame =
      checkFrame(in, MessageType::kState, kStateSize, kStateSizeV2, key, layout);
  if (frame != DecodeResult::kOk) return frame;
  const std::uint8_t* p = in.data();
  const bool v2 = getU16(p + offset::kVersion) == kVersion2;
  JointsState s;
  s.sequence_echo = getU32(p + offset::kStEcho);
  s.board_tick = getU64(p + offset::kTick);
  s.digital_inputs = getU32(p + offset::kStInputs);
  const std::uint8_t cjs = p[offset::kStCjs];
  s.ft.status = p[offset::kStFtStatus];
  s.ft.counter = getU32(p + offset::kStFtCounter);
  bool valid = validCjs(cjs) && getU16(p + offset::kStReserved) == 0 &&
               getU16(p + offset::kStReserved2) == 0;
  if (v2) valid = valid && getU32(p + offset::kStReserved3) == 0;
  valid = getFinite(p + offset::kStQs, s.q_s) && valid;
  valid = getFinite(p + offset::kStDqs, s.dq_s) && valid;
  valid = getFinite(p + offset::kStTaud, s.tau_d) && valid;
  valid = getFinite(p + offset::kStWrench, s.ft.wrench_ft) && valid;
  if (!valid) return DecodeResult::kBadValue;
  for (std::size_t j = 0; j < s.joint_flags.size(); ++j) {
    s.joint_flags[j] = getU16(p + offset::kStFlags + 2 * j);
  }
  s.c_js = static_cast<JointSpaceCommand>(cjs);
  out = s;
  fillInfo(p, offset::kStNonce, info);
  return DecodeResult::kOk;
}

}  // namespace remedi::hal::wire
