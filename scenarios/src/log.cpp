#include "remedi/scenarios/log.hpp"

#include "remedi/scenarios/log_number.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace remedi::scenarios {
namespace {

constexpr std::size_t kMaxRowBytes = 4096;  // 79 numbers of <= 16 chars, two short names

std::array<ColumnInfo, col::kCount> makeColumns() {
  std::array<ColumnInfo, col::kCount> c{};
  // Names must outlive the program: a static table of literals.
  static const char* const kQ[] = {"q1", "q2", "q3", "q4", "q5", "q6", "q7"};
  static const char* const kQd[] = {"qd1", "qd2", "qd3", "qd4", "qd5", "qd6", "qd7"};
  static const char* const kTau[] = {"tau1", "tau2", "tau3", "tau4", "tau5", "tau6", "tau7"};
  static const char* const kTip[] = {"tip_x",  "tip_y",  "tip_z", "tip_qw",
                                     "tip_qx", "tip_qy", "tip_qz"};
  static const char* const kRef[] = {"ref_x",  "ref_y",  "ref_z", "ref_qw",
                                     "ref_qx", "ref_qy", "ref_qz"};
  static const char* const kSd[] = {"sd_x", "sd_y", "sd_z", "sd_qw", "sd_qx", "sd_qy", "sd_qz"};
  static const char* const kF[] = {"f_x", "f_y", "f_z", "m_x", "m_y", "m_z"};
  static const char* const kFc[] = {"fc_x", "fc_y", "fc_z"};
  c[col::kT] = {"t", Dimension::kTime};
  for (int i = 0; i < 7; ++i) {
    c[col::kQ + i] = {kQ[i], Dimension::kAngle};
    c[col::kQd + i] = {kQd[i], Dimension::kAngle};
    c[col::kTau + i] = {kTau[i], Dimension::kTorque};
    const Dimension pose = i < 3 ? Dimension::kLength : Dimension::kNone;
    c[col::kTip + i] = {kTip[i], pose};
    c[col::kRef + i] = {kRef[i], pose};
    c[col::kSd + i] = {kSd[i], pose};
  }
  for (int i = 0; i < 6; ++i)
    c[col::kF + i] = {kF[i], i < 3 ? Dimension::kForce : Dimension::kTorque};
  for (int i = 0; i < 3; ++i) c[col::kFc + i] = {kFc[i], Dimension::kForce};
  c[col::kIndent] = {"indent", Dimension::kLength};
  c[col::kPedal] = {"pedal", Dimension::kNone};
  c[col::kCoupled] = {"coupled", Dimension::kNone};
  c[col::kEstop] = {"estop", Dimension::kNone};
  c[col::kArmSecured] = {"arm_secured", Dimension::kNone};
  c[col::kDrives] = {"drives", Dimension::kNone};
  c[col::kBrakes] = {"brakes", Dimension::kNone};
  static const char* const kXm[] = {"xm_x", "xm_y", "xm_z"};
  static const char* const kFm[] = {"fm_x", "fm_y", "fm_z"};
  for (int i = 0; i < 3; ++i) {
    c[col::kXm + i] = {kXm[i], Dimension::kLength};
    c[col::kFm + i] = {kFm[i], Dimension::kForce};
  }
  static const char* const kXmQ[] = {"xm_qw", "xm_qx", "xm_qy", "xm_qz"};
  for (int i = 0; i < 4; ++i) c[col::kXmQ + i] = {kXmQ[i], Dimension::kNone};
  static const char* const kFtRaw[] = {"ftraw_fx", "ftraw_fy", "ftraw_fz",
                                       "ftraw_mx", "ftraw_my", "ftraw_mz"};
  for (int i = 0; i < 6; ++i)
    c[col::kFtRaw + i] = {kFtRaw[i], i < 3 ? Dimension::kForce : Dimension::kTorque};
  static const char* const kFkQd[] = {"fkqd_x", "fkqd_y", "fkqd_z"};
  for (int i = 0; i < 3; ++i) c[col::kFkQd + i] = {kFkQd[i], Dimension::kLength};
  c[col::kRccsRefused] = {"rccs_refused", Dimension::kNone};
  return c;
}

// %.9g without printf, as std::to_chars(general, 9) writes it (log_number.hpp); the row's
// room (kMaxRowBytes) covers the formatter's scratch past each number.
char* appendNumber(char* p, char* /*end*/, double v) {
  return formatLogNumber(p, v);
}

char* appendText(char* p, const char* s) {
  const std::size_t n = std::strlen(s);
  std::memcpy(p, s, n);
  return p + n;
}

}  // namespace

void LogRow::setFault(const char* text) {
  std::size_t n = 0;
  for (; text[n] != '\0' && n + 1 < fault.size(); ++n) fault[n] = text[n];
  fault[n] = '\0';
}

const std::array<ColumnInfo, col::kCount>& numericColumns() {
  static const std::array<ColumnInfo, col::kCount> columns = makeColumns();
  return columns;
}

int findNumericColumn(std::string_view name) {
  const auto& c = numericColumns();
  for (int i = 0; i < col::kCount; ++i) {
    if (name == c[i].name) return i;
  }
  return -1;
}

std::string csvHeader() {
  const auto& c = numericColumns();
  std::string h = "t,state";
  for (int i = 1; i < col::kCount; ++i) h += std::string(",") + c[i].name;
  h += ",fault";
  return h;
}

CsvLogWriter::CsvLogWriter(const std::string& path, std::size_t buffer_bytes)
    : file_(path), buffer_(std::max(buffer_bytes, 2 * kMaxRowBytes)) {
  const std::string header = csvHeader() + "\n";
  std::memcpy(buffer_.data(), header.data(), header.size());
  used_ = header.size();
}

CsvLogWriter::~CsvLogWriter() {
  flush();
}

void CsvLogWriter::write(const LogRow& row) {
  ++rows_;
  if (!file_.ok()) return;  // lost: rows() - rowsWritten() says how many
  if (buffer_.size() - used_ < kMaxRowBytes) flush();
  char* p = buffer_.data() + used_;
  char* const end = buffer_.data() + buffer_.size();
  p = appendNumber(p, end, row.v[col::kT]);
  *p++ = ',';
  p = appendText(p, row.state);
  for (int i = 1; i < col::kCount; ++i) {
    *p++ = ',';
    p = appendNumber(p, end, row.v[i]);
  }
  *p++ = ',';
  p = appendText(p, row.fault.data());
  *p++ = '\n';
  used_ = static_cast<std::size_t>(p - buffer_.data());
  ++buffered_rows_;
}

void CsvLogWriter::flush() {
  if (used_ == 0) return;
  const std::size_t kept = file_.append(buffer_.data(), used_);
  if (kept == used_) {
    rows_written_ += buffered_rows_;
  } else {
    // Whole lines that reached the file before the failure, the header among them.
    const auto lines =
        static_cast<std::uint64_t>(std::count(buffer_.data(), buffer_.data() + kept, '\n'));
    rows_written_ += header_buffered_ && lines > 0 ? lines - 1 : lines;
  }
  header_buffered_ = false;
  buffered_rows_ = 0;
  used_ = 0;
}

}  // namespace remedi::scenarios
