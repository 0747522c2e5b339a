// The board link's key file (hal/link_key.hpp): 64 hex digits, readable by its owner only;
// every other file is refused with a message that says what was expected.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "remedi/hal/link_key.hpp"

namespace fs = std::filesystem;
using namespace remedi::hal;

namespace {

fs::path keyFile(const std::string& name, const std::string& text,
                 fs::perms perms = fs::perms::owner_read | fs::perms::owner_write) {
  const fs::path dir =
      fs::temp_directory_path() / ("remedi_link_key_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  {
    std::ofstream out(p, std::ios::trunc);
    out << text;
  }
  fs::permissions(p, perms);
  return p;
}

}  // namespace

TEST_CASE("Key file: 64 hex digits make the 32 key bytes", "[auth]") {
  std::string hex;
  for (int i = 0; i < 32; ++i) {
    const char* digits = "0123456789abcdef";
    hex += digits[(i * 7) >> 4 & 15];
    hex += digits[(i * 7) & 15];
  }
  LinkKey key;
  std::string error;
  REQUIRE(loadLinkKey(keyFile("good.key", "  " + hex + "\n").string(), key, error));
  for (int i = 0; i < 32; ++i) CHECK(key.bytes[static_cast<std::size_t>(i)] == ((i * 7) & 0xFF));
  // Upper case is the same key.
  std::string upper = hex;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  LinkKey same;
  REQUIRE(loadLinkKey(keyFile("upper.key", upper).string(), same, error));
  CHECK(same.bytes == key.bytes);
}

TEST_CASE("Key file: what is not a key is refused, saying why", "[auth]") {
  LinkKey key;
  std::string error;
  CHECK_FALSE(loadLinkKey(keyFile("short.key", std::string(62, 'a')).string(), key, error));
  CHECK(error.find("expected 64 hexadecimal digits") != std::string::npos);
  CHECK(error.find("got 62 characters") != std::string::npos);
  CHECK_FALSE(loadLinkKey(keyFile("nothex.key", std::string(63, 'a') + "g").string(), key, error));
  CHECK(error.find("not all hex") != std::string::npos);
  CHECK_FALSE(loadLinkKey("/nonexistent/remedi.key", key, error));
  CHECK(error.find("expected a readable key file") != std::string::npos);
  // A secret others can read is refused (as ssh refuses such a private key).
  const fs::path open = keyFile("open.key", std::string(64, 'a'),
                                fs::perms::owner_read | fs::perms::owner_write |
                                    fs::perms::group_read | fs::perms::others_read);
  CHECK_FALSE(loadLinkKey(open.string(), key, error));
  CHECK(error.find("chmod 600") != std::string::npos);
  CHECK(error.find("644") != std::string::npos);
}

TEST_CASE("Link random numbers are never 0 and differ", "[auth]") {
  std::uint32_t last = 0;
  int repeats = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::uint32_t v = linkRandomNonZero();
    CHECK(v != 0);
    repeats += v == last;
    last = v;
  }
  CHECK(repeats == 0);
}
