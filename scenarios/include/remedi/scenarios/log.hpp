// log.csv: one row per logged tick, SI units, base frame S0. The columns are fixed here, in
// file order, so that the runner, the expectations and docs/scenarios.md agree on them.
// Writing a row formats numbers into a preallocated buffer: no allocation, no std::string.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "remedi/scenarios/output_files.hpp"
#include "remedi/scenarios/scenario_reader.hpp"

namespace remedi::scenarios {

/// Indices of the numeric columns of a LogRow. In the file, `state` follows `t` and
/// `fault` comes last; every other column is numeric, in this order.
namespace col {
inline constexpr int kT = 0;        ///< time [s]
inline constexpr int kQ = 1;        ///< q1..q7 measured joint angles [rad]
inline constexpr int kQd = 8;       ///< qd1..qd7 q_sd sent to the board [rad]
inline constexpr int kTau = 15;     ///< tau1..tau7 demanded joint torque [N m]
inline constexpr int kTip = 22;     ///< tip_x, _y, _z [m], tip_qw, _qx, _qy, _qz (FK of q)
inline constexpr int kRef = 29;     ///< ref_x .. ref_qz: reference x_d, R_d
inline constexpr int kSd = 36;      ///< sd_x .. sd_qz: x_sd, R_sd after admittance
inline constexpr int kF = 43;       ///< f_x, f_y, f_z [N], m_x, m_y, m_z [N m]
inline constexpr int kFc = 49;      ///< fc_x, fc_y, fc_z: true contact force [N]
inline constexpr int kIndent = 52;  ///< tissue indentation [m]
inline constexpr int kPedal = 53;   ///< flags, 0 or 1 (nan until their issue lands)
inline constexpr int kCoupled = 54;
inline constexpr int kEstop = 55;
inline constexpr int kArmSecured = 56;
inline constexpr int kDrives = 57;
inline constexpr int kBrakes = 58;
inline constexpr int kXm = 59;           ///< xm_x, _y, _z: the dummy probe's position x_m [m], M0
inline constexpr int kFm = 62;           ///< fm_x, _y, _z: force f_s* rendered on the dummy [N], M0
inline constexpr int kXmQ = 65;          ///< xm_qw, _qx, _qy, _qz: the dummy's orientation R_M0_m
inline constexpr int kFtRaw = 69;        ///< ftraw_fx .. ftraw_mz: the F/T sample as read [N, N m]
inline constexpr int kFkQd = 75;         ///< fkqd_x, _y, _z: the tip at q_sd, FK(q_sd) [m], S0
inline constexpr int kRccsRefused = 78;  ///< RCCS commands refused so far (row 28) [-]
inline constexpr int kCount = 79;
}  // namespace col

struct ColumnInfo {
  const char* name;
  Dimension dim;
};
/// The numeric columns, indexed by col::.
const std::array<ColumnInfo, col::kCount>& numericColumns();
/// Index of a numeric column by name, -1 when there is none.
int findNumericColumn(std::string_view name);
/// The header line of log.csv, without the newline.
std::string csvHeader();

inline constexpr std::size_t kFaultTextSize = 32;  ///< "following_error:j7" and the like

/// One tick's values. The state points at a string literal (the decision maker's names); the
/// fault is copied into a fixed buffer (it is formatted by the PC side), so a row stays
/// valid when copied.
struct LogRow {
  std::array<double, col::kCount> v{};
  const char* state = "";
  std::array<char, kFaultTextSize> fault{};  ///< NUL-terminated, "" when there is none
  /// Copies `text` (truncated to fit). Allocation-free.
  void setFault(const char* text);
};

/// Buffered writer of log.csv. Numbers are printed like printf's %.9g (std::to_chars,
/// locale-free), so the same run gives the same bytes. The buffer only ever holds whole
/// rows and goes to the file through a LineFile (output_files.hpp): a failed write (disk
/// full) leaves the file ending at its last whole row, and the rows after it are counted as
/// lost instead of written.
class CsvLogWriter {
 public:
  /// Opens `path` and writes the header; throws OutputError when it cannot open it.
  explicit CsvLogWriter(const std::string& path, std::size_t buffer_bytes = std::size_t{1} << 20);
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
};

}  // namespace remedi::scenarios
