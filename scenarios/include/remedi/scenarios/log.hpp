// log.csv: one row per logged tick, SI units, base frame S0 (the columns: log_columns.hpp).
// Writing a row formats numbers into a preallocated buffer: no allocation, no std::string.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "remedi/controller/decision_maker.hpp"
#include "remedi/controller/monitoring.hpp"
#include "remedi/scenarios/imaging_columns.hpp"
#include "remedi/scenarios/log_columns.hpp"
#include "remedi/scenarios/output_files.hpp"

namespace remedi::scenarios {

inline constexpr std::size_t kFaultTextSize = 32;  ///< "following_error:j7" and the like

/// One tick's values. The state points at a string literal (the decision maker's names); the
/// fault is copied into a fixed buffer (it is formatted by the PC side), so a row stays
/// valid when copied. Beside their text, the state and the fault carry their codes
/// (stateCode(), faultCode()), which the expectations compare: no string comparison per tick.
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

/// Buffered writer of log.csv. Numbers are printed like printf's %.9g (std::to_chars,
/// locale-free), so the same run gives the same bytes. The buffer only ever holds whole
/// rows and goes to the file through a LineFile (output_files.hpp): a failed write (disk
/// full) leaves the file ending at its last whole row, and the rows after it are counted as
/// lost instead of written.
class CsvLogWriter {
 public:
  /// Opens `path` and writes the header; throws OutputError when it cannot open it.
  /// With `imaging`, every row also gets the imaging columns after `fault` (imaging_columns.hpp).
  explicit CsvLogWriter(const std::string& path, std::size_t buffer_bytes = std::size_t{1} << 20,
                        bool imaging = false);
  ~CsvLogWriter();  ///< flushes and closes
  CsvLogWriter(const CsvLogWriter&) = delete;
  CsvLogWriter& operator=(const CsvLogWriter&) = delete;

  /// Appends a row. Allocation-free; an I/O error is remembered for ok().
  void write(const LogRow& row);
  /// Writes out the buffer (also done when it fills and on destruction).
  void flush();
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
  LineFile file_;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
  std::uint64_t rows_ = 0;
  std::uint64_t buffered_rows_ = 0;
  std::uint64_t rows_written_ = 0;
  bool header_buffered_ = true;
  bool imaging_ = false;
};

}  // namespace remedi::scenarios
