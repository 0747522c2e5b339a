// The file mechanics of a run's outputs, kept apart from what goes into them: an append-only
// file that only ever holds whole lines (log.csv), a file replaced atomically through a
// temporary file and a rename, with its room reserved up front (summary.json), and the lock
// that keeps two runs out of one output folder.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace remedi::scenarios {

/// An output could not be written (disk full, file too large, permissions): the message
/// names the file and what was lost. `remedi run` exits with status 3 on it.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file written in chunks that end at a line boundary. A write that fails part-way is cut
/// back (ftruncate) to the last whole line that got through, so the file never ends in a torn
/// line; later appends are dropped and the failure is kept for error(). Allocation-free after
/// construction.
class LineFile {
 public:
  /// Creates or truncates `path`; throws OutputError when it cannot.
  explicit LineFile(const std::string& path);
  ~LineFile();
  LineFile(const LineFile&) = delete;
  LineFile& operator=(const LineFile&) = delete;

  /// Appends `n` bytes whose last byte is '\n'. Returns the bytes kept: n, or after a
  /// failure the whole lines of them that reached the file (0 once failed).
  std::size_t append(const char* data, std::size_t n);
  bool ok() const { return error_ == 0; }
  /// errno of the failure, 0 while ok.
  int error() const { return error_; }
  /// Set when cutting the torn line off failed too: then the file ends at byte bytes()
  /// plus a partial line.
  int truncateError() const { return truncate_error_; }
  /// Bytes in the file, all of them whole lines (unless truncateError()).
  std::uint64_t bytes() const { return bytes_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::uint64_t bytes_ = 0;
  int error_ = 0;
  int truncate_error_ = 0;
};

/// A file replaced whole, never seen half-written: its text goes to `path`.tmp, which is
/// then renamed over `path`. The constructor reserves `reserve` bytes for the temporary file
/// (posix_fallocate, where the file system supports it), so that a disk that fills up during
/// the run still has room for the final text.
class AtomicFile {
 public:
  AtomicFile(const std::string& path, std::size_t reserve);
  ~AtomicFile();  ///< removes the temporary file if commit() was not reached
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Writes `text` to the temporary file and renames it to `path`. Throws OutputError naming
  /// the file and the error; `path` then keeps what it had before.
  void commit(const std::string& text);
  const std::string& path() const { return path_; }

 private:
  std::string path_, tmp_;
  int fd_ = -1;
  int open_error_ = 0;
};

/// Writes `text` to `path` through a temporary file and a rename (no reservation).
void writeFileAtomically(const std::string& path, const std::string& text);

/// An exclusive flock() on DIR/.remedi.lock for as long as it lives (the file itself stays:
/// removing a lock file races with its next user). The lock file holds the owner's pid.
class FolderLock {
 public:
  /// Throws InputError when another process holds the lock (naming its pid), OutputError
  /// when the lock file cannot be created.
  explicit FolderLock(const std::string& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

/// The files a run writes in its output folder, removed at its start (under the lock) so
/// that nothing of a previous run is left beside the new outputs.
void removeStaleRunOutputs(const std::string& dir);

/// strerror(err) as a std::string.
std::string errnoText(int err);

}  // namespace remedi::scenarios
