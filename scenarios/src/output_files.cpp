#include "remedi/scenarios/output_files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios {
namespace {

// The outputs of a run in its folder (runner.hpp), and the temporary files of AtomicFile.
const char* const kRunOutputs[] = {"log.csv", "summary.json", "summary.json.tmp", "scenario.yaml",
                                   "scenario.yaml.tmp"};

// Writes all of [data, data + n) at the file's offset; the bytes written, with `err` set
// when it stopped short.
std::size_t writeAll(int fd, const char* data, std::size_t n, int& err) {
  std::size_t done = 0;
  err = 0;
  while (done < n) {
    const ssize_t w = ::write(fd, data + done, n - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    if (w == 0) {
      err = EIO;
      break;
    }
    done += static_cast<std::size_t>(w);
  }
  return done;
}

}  // namespace

std::string errnoText(int err) {
  return std::string(std::strerror(err));
}

LineFile::LineFile(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw OutputError(path + ": expected a writable file, got " + errnoText(errno));
  }
}

LineFile::~LineFile() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t LineFile::append(const char* data, std::size_t n) {
  if (error_ != 0 || n == 0) return 0;
  int err = 0;
  const std::size_t done = writeAll(fd_, data, n, err);
  if (err == 0) {
    bytes_ += n;
    return n;
  }
  // Keep the whole lines that got through, cut the torn one off.
  std::size_t keep = done;
  while (keep > 0 && data[keep - 1] != '\n') --keep;
  error_ = err;
  if (::ftruncate(fd_, static_cast<off_t>(bytes_ + keep)) != 0) {
    truncate_error_ = errno;
  }
  bytes_ += keep;
  return keep;
}

AtomicFile::AtomicFile(const std::string& path, std::size_t reserve)
    : path_(path), tmp_(path + ".tmp") {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    open_error_ = errno;
    return;
  }
  // Best effort: file systems without fallocate (or a disk already full) get no reservation.
  if (reserve > 0) (void)::posix_fallocate(fd_, 0, static_cast<off_t>(reserve));
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(tmp_.c_str());
  }
}

void AtomicFile::commit(const std::string& text) {
  if (fd_ < 0) {
    throw OutputError(path_ + ": expected to write it through " + tmp_ + ", got " +
                      errnoText(open_error_ ? open_error_ : EBADF) + " (not written)");
  }
  int err = 0;
  if (::lseek(fd_, 0, SEEK_SET) != 0) err = errno;
  if (err == 0) writeAll(fd_, text.data(), text.size(), err);
  if (err == 0 && ::ftruncate(fd_, static_cast<off_t>(text.size())) != 0) err = errno;
  if (err == 0 && ::fsync(fd_) != 0 && errno != EINVAL) err = errno;
  if (err == 0) {
    ::close(fd_);
    fd_ = -1;
    if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
      err = errno;
      ::unlink(tmp_.c_str());
    }
  }
  if (err != 0) {
    throw OutputError(path_ + ": expected to write " + std::to_string(text.size()) +
                      " bytes, got " + errnoText(err) + " (not written)");
  }
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  AtomicFile(path, 0).commit(text);
}

FolderLock::FolderLock(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / ".remedi.lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw OutputError(path + ": expected to create the output folder's lock file, got " +
                      errnoText(errno));
  }
  while (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EINTR) continue;
    const int err = errno;
    char owner[32] = "";
    const ssize_t n = ::pread(fd_, owner, sizeof owner - 1, 0);
    owner[n > 0 ? n : 0] = '\0';
    owner[std::strcspn(owner, "\n")] = '\0';
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      throw InputError(
          "--out " + dir +
          ": expected an output folder no other run is writing, found it locked by " +
          (owner[0] ? "process " + std::string(owner) : std::string("another process")) + " (" +
          path + "); wait for that run or choose another --out");
    }
    throw OutputError(path + ": expected to lock the output folder, got " + errnoText(err));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) (void)!::pwrite(fd_, pid.data(), pid.size(), 0);
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

void removeStaleRunOutputs(const std::string& dir) {
  for (const char* name : kRunOutputs) {
    const std::filesystem::path p = std::filesystem::path(dir) / name;
    if (::unlink(p.c_str()) != 0 && errno != ENOENT) {
      throw OutputError(p.string() + ": expected to remove the previous run's file, got " +
                        errnoText(errno));
    }
  }
}

}  // namespace remedi::scenarios
