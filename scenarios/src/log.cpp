#include "remedi/scenarios/log.hpp"

#include "remedi/scenarios/log_number.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "remedi/scenarios/runner_state.hpp"

namespace remedi::scenarios {
namespace {

constexpr std::size_t kMaxRowBytes = 4096;  // 79 numbers of <= 16 chars, two short names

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

void LogRow::setState(ArmState s) {
  state = stateName(s);
  state_code = stateCode(s);
}

void LogRow::setJointLevelState() {
  state = kJointLevelState;
  state_code = kJointLevelStateCode;
}

void LogRow::setFault(const char* text, int code) {
  std::size_t n = 0;
  for (; text[n] != '\0' && n + 1 < fault.size(); ++n) fault[n] = text[n];
  fault[n] = '\0';
  fault_code = code;
}

void LogRow::setFault(const Fault& f) {
  fault[0] = '\0';
  if (f.active()) formatFault(f, fault.data(), fault.size());
  fault_code = faultCode(f);
}

CsvLogWriter::CsvLogWriter(const std::string& path, std::size_t buffer_bytes, bool imaging)
    : file_(path), buffer_(std::max(buffer_bytes, 2 * kMaxRowBytes)), imaging_(imaging) {
  std::string header = csvHeader();
  if (imaging_) {
    header += ",us_coupled";
    for (const char* v : kUsViews) header += std::string(",us_view_") + v;
  }
  header += "\n";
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
  if (imaging_) {
    for (int i = 0; i < kNumUsColumns; ++i) {
      *p++ = ',';
      p = appendNumber(p, end, row.v[col::kUs + i]);
    }
  }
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
