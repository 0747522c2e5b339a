// The board link's optional pre-shared key (docs/jointscontroller-protocol.md §5): a
// 32-byte secret shared by the PC and the board, loaded from a file; every datagram then
// carries an HMAC-SHA512-256 tag (libsodium's crypto_auth) over all its bytes before the
// tag, session id and sequence included. Also the link's random numbers (session ids,
// link nonces), from libsodium's randombytes. Nothing here allocates after loading.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace remedi::hal {

inline constexpr std::size_t kLinkKeyBytes = 32;  ///< crypto_auth_KEYBYTES
inline constexpr std::size_t kLinkMacBytes = 32;  ///< crypto_auth_BYTES

struct LinkKey {
  std::array<std::uint8_t, kLinkKeyBytes> bytes{};
};

/// Reads a key file: 64 hexadecimal digits (upper or lower case; whitespace before and after
/// is ignored). False with `error` = "FILE: expected ..., got ..." otherwise. The file should
/// be readable by its owner only; a key readable by others is refused.
bool loadLinkKey(const std::string& path, LinkKey& key, std::string& error);

/// The tag of `message` under `key`.
void linkMac(const LinkKey& key, std::span<const std::uint8_t> message,
             std::span<std::uint8_t, kLinkMacBytes> tag);
/// Whether `tag` is the tag of `message` under `key` (constant time).
bool linkMacValid(const LinkKey& key, std::span<const std::uint8_t> message,
                  std::span<const std::uint8_t, kLinkMacBytes> tag);

/// A uniformly random 32-bit number that is not 0 (session ids, link nonces).
std::uint32_t linkRandomNonZero();

}  // namespace remedi::hal
