// Reads a run's log.csv (docs/scenarios.md) one row at a time: a 61 s run is 48 MB, an
// hour-long one gigabytes, so the report streams it instead of holding it. Columns are
// found by name; numbers are parsed once per row, the text columns (state, fault) are kept
// as text.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace remedi::report {

class RunLogReader {
 public:
  /// Opens `path` and reads its header. Throws std::runtime_error naming the file.
  explicit RunLogReader(const std::string& path);

  const std::vector<std::string>& columns() const { return names_; }
  /// The index of a column, -1 when the log has none of that name.
  int column(std::string_view name) const;
  /// Reads the next row; false at the end of the file. Throws on a malformed row
  /// ("log.csv:LINE: expected N fields, got M").
  bool next();
  /// Row number (1 = the first row after the header).
  std::int64_t row() const { return row_; }
  /// The value of numeric column `c` in the current row (nan for -1 and text columns).
  double value(int c) const { return c < 0 ? kNan : values_[static_cast<std::size_t>(c)]; }
  /// The text of column `c` in the current row ("" for -1).
  std::string_view text(int c) const;
  /// t [s] and t in whole ms.
  double t() const { return value(t_col_); }
  std::int64_t tMs() const { return t_ms_; }

  static constexpr double kNan = __builtin_nan("");

 private:
  std::string path_;
  std::ifstream in_;
  std::vector<std::string> names_;
  std::vector<bool> is_text_;
  std::string line_;
  std::vector<std::size_t> starts_, ends_;
  std::vector<double> values_;
  std::int64_t row_ = 0;
  int t_col_ = -1;
  std::int64_t t_ms_ = 0;
};

}  // namespace remedi::report
