#include "remedi/hal/link_key.hpp"

#include <sodium.h>
#include <sys/stat.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace remedi::hal {
namespace {

static_assert(crypto_auth_KEYBYTES == kLinkKeyBytes);
static_assert(crypto_auth_BYTES == kLinkMacBytes);

void initSodium() {
  // Thread-safe and idempotent; it only fails when no entropy source can be opened, and
  // then nothing here is safe to use.
  static const int ok = sodium_init();
  if (ok < 0) {
    std::fprintf(stderr, "remedi: libsodium could not be initialised (no entropy source)\n");
    std::abort();
  }
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

bool loadLinkKey(const std::string& path, LinkKey& key, std::string& error) {
  initSodium();
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    error = path + ": expected a readable key file, got none";
    return false;
  }
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%03o", static_cast<unsigned>(st.st_mode & 0777));
    error = path + ": expected a key file only its owner can read (chmod 600), got mode " + mode;
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  std::size_t begin = 0, end = text.size();
  while (begin < end && std::isspace(static_cast<unsigned char>(text[begin]))) ++begin;
  while (end > begin && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
  const std::size_t digits = end - begin;
  bool hex = digits == 2 * kLinkKeyBytes;
  for (std::size_t i = begin; hex && i < end; ++i) hex = hexValue(text[i]) >= 0;
  if (!hex) {
    error = path + ": expected " + std::to_string(2 * kLinkKeyBytes) +
            " hexadecimal digits (a 32-byte key, e.g. from `head -c 32 /dev/urandom | xxd -p "
            "-c 64`), got " +
            std::to_string(digits) + " characters" +
            (digits == 2 * kLinkKeyBytes ? " (not all hex)" : "");
    sodium_memzero(text.data(), text.size());
    return false;
  }
  for (std::size_t i = 0; i < kLinkKeyBytes; ++i) {
    key.bytes[i] = static_cast<std::uint8_t>(hexValue(text[begin + 2 * i]) << 4 |
                                             hexValue(text[begin + 2 * i + 1]));
  }
  sodium_memzero(text.data(), text.size());
  return true;
}

void linkMac(const LinkKey& key, std::span<const std::uint8_t> message,
             std::span<std::uint8_t, kLinkMacBytes> tag) {
  initSodium();
  crypto_auth(tag.data(), message.data(), message.size(), key.bytes.data());
}

bool linkMacValid(const LinkKey& key, std::span<const std::uint8_t> message,
                  std::span<const std::uint8_t, kLinkMacBytes> tag) {
  initSodium();
  return crypto_auth_verify(tag.data(), message.data(), message.size(), key.bytes.data()) == 0;
}

std::uint32_t linkRandomNonZero() {
  initSodium();
  for (;;) {
    const std::uint32_t v = randombytes_random();
    if (v != 0) return v;
  }
}

}  // namespace remedi::hal
