// log.csv: one row per logged tick, SI units, base frame S0 (the columns: log_columns.hpp).
// Writing a row formats numbers into a preallocated buffer: no allocation, no std::string.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "remedi/controller/decision_maker.hpp"
#include "remedi/controller/monitoring.hpp"
#include "remedi/scenarios/imaging_columns.hpp"
#include "remedi/scenarios/log_columns.hpp"
#include "remedi/scenarios/output_files.hpp"

namespace remedi::scenarios {

inline constexpr std::size_t kFaultTextSize = 32;  ///< "following_error:j7" and the like

/// One tick's values. The state points at a string literal (the decision maker's names; the
/// writer takes the same pointer for the same text); the fault is copied into a fixed buffer
/// (it is formatted by the PC side), so a row stays valid when copied. Beside their text, the
/// state and the fault carry their codes (stateCode(), faultCode()), which the expectations
/// compare: no string comparison per tick.
struct LogRow {
  /// col:: values; then the imaging columns (col::kUs, written only with imaging on)
  std::array<double, col::kCount + kNumUsColumns> v{};
  const char* state = "";
  std::array<char, kFaultTextSize> fault{};  ///< NUL-terminated, "" when there is none
  int state_code = kNoStateCode;
  int fault_code = kNoFaultCode;
  /// The decision maker's state: stateName(s) and its code.
  void setState(ArmState s);
  /// The joint-level bench mode's state (kJointLevelState).
  void setJointLevelState();
  /// Copies `text`, formatFault() of the fault whose faultCode() is `code` (truncated to
  /// fit). Allocation-free.
  void setFault(const char* text, int code);
  /// Formats `f` (formatFault) and sets its code. Allocation-free.
  void setFault(const Fault& f);
};

/// Where CsvLogWriter formats its rows.
enum class LogThread {
  kCaller,  ///< in write(), on the tick's thread
  kWriter,  ///< on a writer thread of its own: write() copies the raw row into a ring
  kAuto,    ///< kWriter when the process may run on two CPUs or more, else kCaller
};

/// Buffered writer of log.csv. Numbers are printed like printf's %.9g (std::to_chars,
/// locale-free), so the same run gives the same bytes. The buffer only ever holds whole
/// rows and goes to the file through a LineFile (output_files.hpp): a failed write (disk
/// full) leaves the file ending at its last whole row, and the rows after it are counted as
/// lost instead of written.
///
/// With LogThread::kWriter the formatting and the file writes run on a second thread: write()
/// copies the raw row into a preallocated ring (no allocation, no system call while the
/// writer keeps up; when the ring is full it waits, so no row is ever dropped) and the
/// writer formats with the same code, so the file's bytes are those of kCaller. flush() (and
/// the destructor) wait until every row given is formatted and written. ok(), error(),
/// truncateError() and rowsWritten() describe the file as of the last flush().
class CsvLogWriter {
 public:
  /// Opens `path` and writes the header; throws OutputError when it cannot open it.
  /// With `imaging`, every row also gets the imaging columns after `fault` (imaging_columns.hpp).
  explicit CsvLogWriter(const std::string& path, std::size_t buffer_bytes = std::size_t{1} << 20,
                        LogThread thread = LogThread::kCaller, bool imaging = false);
  ~CsvLogWriter();  ///< flushes (every row given), stops the writer thread, closes
  CsvLogWriter(const CsvLogWriter&) = delete;
  CsvLogWriter& operator=(const CsvLogWriter&) = delete;

  /// Appends a row. Allocation-free; an I/O error is remembered for ok().
  void write(const LogRow& row);
  /// Writes out the buffer (also done when it fills and on destruction); with a writer
  /// thread, first waits until it has formatted every row given.
  void flush();
  /// Whether rows are formatted on a writer thread (LogThread::kAuto resolved).
  bool threaded() const { return writer_.joinable(); }
  bool ok() const { return file_.ok(); }
  /// Rows given to write().
  std::uint64_t rows() const { return rows_; }
  /// Whole rows in the file after the last flush (the header not counted).
  std::uint64_t rowsWritten() const { return rows_written_; }
  /// The file's error: errno of the failed write (0 while ok), and of the failed cut back
  /// to the last whole row (then the file ends in a partial row).
  int error() const { return file_.error(); }
  int truncateError() const { return file_.truncateError(); }

 private:
  void format(const LogRow& row);  // into buffer_ (flushing it first when it is nearly full)
  void writerLoop();
  void drain();  // with a writer thread: waits until it has formatted every row given
  void flushBuffer();

  LineFile file_;
  std::vector<char> buffer_;
  // The writer thread's ring: rows [tail_, head_) are waiting; head_ is the caller's,
  // tail_ the writer's. wake_ changes whenever the caller wakes a sleeping writer.
  std::vector<LogRow> ring_;
  std::atomic<std::uint64_t> head_{0}, tail_{0};
  std::atomic<std::uint32_t> wake_{0};
  std::atomic<bool> writer_sleeping_{false}, caller_waiting_{false}, stop_{false};
  std::thread writer_;
  std::size_t used_ = 0;
  std::uint64_t rows_ = 0;
  std::uint64_t buffered_rows_ = 0;
  std::uint64_t rows_written_ = 0;
  bool header_buffered_ = true;
  bool imaging_ = false;
  // Per numeric column, the last value's bits and text: many columns hold their value for
  // many rows (flags, held imaging columns, NaN blocks), and a repeat is a copy. Every entry
  // starts as 0.0's text, so that a hit needs no check beside the bits.
  struct CachedNumber {
    char text[16] = {'0'};  // formatLogNumber() writes at most 16 characters
    std::uint64_t bits = 0;
    std::uint32_t length = 1;
  };
  std::array<CachedNumber, col::kCount + kNumUsColumns> cached_{};
  const char* state_ = nullptr;  // the last row's state, its length and text
  std::size_t state_length_ = 0;
  std::array<char, 48> state_text_{};
  char* appendColumn(char* p, int column, double v);
  // Columns [first, end), each with its comma; v points at column `first`.
  char* appendColumns(char* p, const double* v, int first, int end);
};

}  // namespace remedi::scenarios
