// remedi keygen --out FILE: a fresh 32-byte pre-shared key from the operating system's random
// source (libsodium's randombytes_buf: getrandom(2) on Linux), written as 64 hexadecimal
// digits and a newline, the format hal::loadLinkKey reads (the master link's --key and the
// board link's --hal-key / emulate --key). The file is created with mode 0600 and never
// overwritten unless --force. Exit 0, or 2 with a message (the file exists, cannot be made).
#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "remedi/hal/link_key.hpp"

namespace remedi::app {
namespace {

struct KeygenCliOptions {
  std::string out;
  bool force = false;
};

int keygen(const KeygenCliOptions& opt) {
  if (sodium_init() < 0) {
    std::cerr << "remedi keygen: libsodium could not be initialised (no entropy source)\n";
    return kExitInvalidInput;
  }
  std::array<std::uint8_t, hal::kLinkKeyBytes> key{};
  randombytes_buf(key.data(), key.size());
  std::array<char, 2 * hal::kLinkKeyBytes + 2> text{};
  sodium_bin2hex(text.data(), text.size(), key.data(), key.size());  // NUL-terminated
  text[2 * hal::kLinkKeyBytes] = '\n';
  sodium_memzero(key.data(), key.size());
  if (opt.force) {
    // Replace, not rewrite in place: a file with wider permissions or another owner is
    // removed first, so the new key is never readable by anyone else, not even briefly.
    if (::unlink(opt.out.c_str()) != 0 && errno != ENOENT) {
      std::cerr << "remedi keygen: --out " << opt.out
                << ": expected a file that can be replaced, got " << std::strerror(errno) << "\n";
      return kExitInvalidInput;
    }
  }
  const int fd = ::open(opt.out.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    const int e = errno;
    sodium_memzero(text.data(), text.size());
    if (e == EEXIST) {
      std::cerr << "remedi keygen: --out " << opt.out
                << ": expected a new file, got one that exists (--force replaces it)\n";
    } else {
      std::cerr << "remedi keygen: --out " << opt.out
                << ": expected a file that can be created, got " << std::strerror(e) << "\n";
    }
    return kExitInvalidInput;
  }
  ::fchmod(fd, 0600);  // whatever the umask
  const std::size_t n = 2 * hal::kLinkKeyBytes + 1;
  const ssize_t w = ::write(fd, text.data(), n);
  sodium_memzero(text.data(), text.size());
  const bool ok = w == static_cast<ssize_t>(n) && ::fsync(fd) == 0;
  const int e = errno;
  ::close(fd);
  if (!ok) {
    ::unlink(opt.out.c_str());
    std::cerr << "remedi keygen: --out " << opt.out << ": the key could not be written ("
              << std::strerror(e) << ")\n";
    return kExitIoError;
  }
  std::cerr << "remedi keygen: wrote a 32-byte key to " << opt.out << " (mode 600)\n";
  return kExitOk;
}

}  // namespace

void addKeygenCommand(CLI::App& app, const GlobalOptions& /*global*/, Runner& selected) {
  auto opt = std::make_shared<KeygenCliOptions>();
  auto* cmd = app.add_subcommand(
      "keygen", "write a fresh 32-byte pre-shared key (64 hex digits, mode 600) for --key");
  cmd->add_option("--out", opt->out, "the key file to create")->required();
  cmd->add_flag("--force", opt->force, "replace the file if it exists");
  cmd->callback([&selected, opt] { selected = [opt]() -> int { return keygen(*opt); }; });
}

}  // namespace remedi::app
