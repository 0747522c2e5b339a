#include "remedi/scenarios/log.hpp"

#include "remedi/scenarios/log_number.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "remedi/hal/realtime.hpp"
#include "remedi/scenarios/runner_state.hpp"

namespace remedi::scenarios {
namespace {

constexpr std::size_t kMaxRowBytes = 4096;  // 101 numbers of <= 16 chars, two short names
// The writer thread's ring: 4096 rows (about 2.7 MB, 4 s of a run at 1 kHz), and the caller
// wakes a sleeping writer once 256 rows wait (every ~0.25 s of simulated time: one futex
// call, not one per row). flush() and the destructor wake it whatever is waiting.
constexpr std::size_t kRingRows = 4096;
constexpr std::uint64_t kWakeRows = 256;

// Numbers: %.9g without printf, as std::to_chars(general, 9) writes it (log_number.hpp); the
// row's room (kMaxRowBytes) covers the formatter's scratch past each number and the cached
// texts' fixed-size copies (CsvLogWriter::appendColumn).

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

CsvLogWriter::CsvLogWriter(const std::string& path, std::size_t buffer_bytes, LogThread thread,
                           bool imaging)
    : file_(path), buffer_(std::max(buffer_bytes, 2 * kMaxRowBytes)), imaging_(imaging) {
  std::string header = csvHeader();
  if (imaging_) {
    header += ",us_coupled";
    for (const char* v : kUsViews) header += std::string(",us_view_") + v;
  }
  header += "\n";
  std::memcpy(buffer_.data(), header.data(), header.size());
  used_ = header.size();
  if (thread == LogThread::kWriter || (thread == LogThread::kAuto && hal::usableCpus() >= 2)) {
    ring_.resize(kRingRows);
    writer_ = std::thread([this] { writerLoop(); });
  }
}

CsvLogWriter::~CsvLogWriter() {
  if (writer_.joinable()) {
    drain();
    stop_.store(true);
    wake_.fetch_add(1);
    wake_.notify_one();
    writer_.join();
  }
  flush();
}

void CsvLogWriter::write(const LogRow& row) {
  ++rows_;
  if (!writer_.joinable()) {
    format(row);
    return;
  }
  const std::uint64_t h = head_.load(std::memory_order_relaxed);
  std::uint64_t t = tail_.load(std::memory_order_acquire);
  while (h - t == ring_.size()) {  // full: wait for the writer, never drop a row
    caller_waiting_.store(true);
    t = tail_.load();
    if (h - t == ring_.size()) tail_.wait(t);
    caller_waiting_.store(false, std::memory_order_relaxed);
    t = tail_.load(std::memory_order_acquire);
  }
  ring_[h % ring_.size()] = row;
  head_.store(h + 1);
  if (h + 1 - t >= kWakeRows && writer_sleeping_.load()) {
    wake_.fetch_add(1);
    wake_.notify_one();
  }
}

void CsvLogWriter::writerLoop() {
  std::uint64_t t = tail_.load(std::memory_order_relaxed);
  for (;;) {
    const std::uint64_t h = head_.load(std::memory_order_acquire);
    if (t == h) {
      if (stop_.load()) return;
      // Sleep until the caller wakes us; the checks after announcing it see any row (or
      // stop) the caller published before it looked at writer_sleeping_.
      writer_sleeping_.store(true);
      const std::uint32_t w = wake_.load();
      if (head_.load() == t && !stop_.load()) wake_.wait(w);
      writer_sleeping_.store(false, std::memory_order_relaxed);
      continue;
    }
    for (; t != h; ++t) {
      format(ring_[t % ring_.size()]);
      tail_.store(t + 1);
      if (caller_waiting_.load()) tail_.notify_one();
    }
  }
}

void CsvLogWriter::drain() {
  const std::uint64_t h = head_.load(std::memory_order_relaxed);
  wake_.fetch_add(1);
  wake_.notify_one();
  for (std::uint64_t t = tail_.load(); t != h; t = tail_.load()) {
    caller_waiting_.store(true);
    t = tail_.load();
    if (t != h) tail_.wait(t);
    caller_waiting_.store(false, std::memory_order_relaxed);
  }
  // The writer has formatted every row and touches buffer_ and file_ again only for rows
  // given after this (tail_'s release/acquire orders its writes before ours).
}

char* CsvLogWriter::appendColumn(char* p, int column, double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  CachedNumber& c = cached_[static_cast<std::size_t>(column)];
  if (c.bits == bits) {                     // the same double: the same text
    std::memcpy(p, c.text, sizeof c.text);  // a fixed size: two moves, not a call
    return p + c.length;
  }
  char* const end = formatLogNumber(p, v);  // at most 16 characters: all of it fits
  std::memcpy(c.text, p, sizeof c.text);
  c.length = static_cast<std::uint32_t>(end - p);
  c.bits = bits;
  return end;
}

char* CsvLogWriter::appendColumns(char* p, const double* v, int first, int end) {
  for (int i = first; i < end; ++i) {
    *p++ = ',';
    p = appendColumn(p, i, v[i - first]);
  }
  return p;
}

void CsvLogWriter::format(const LogRow& row) {
  if (!file_.ok()) return;  // lost: rows() - rowsWritten() says how many
  if (buffer_.size() - used_ < kMaxRowBytes) flushBuffer();
  char* p = buffer_.data() + used_;
  p = formatLogNumber(p, row.v[col::kT]);  // t changes every row
  *p++ = ',';
  if (row.state != state_) {  // a string literal (LogRow): the same pointer, the same text
    state_ = row.state;
    state_length_ = std::strlen(row.state);
    std::memcpy(state_text_.data(), row.state, std::min(state_length_, state_text_.size()));
  }
  if (state_length_ <= state_text_.size()) {
    std::memcpy(p, state_text_.data(), state_text_.size());  // a fixed size: no call
  } else {
    std::memcpy(p, row.state, state_length_);
  }
  p += state_length_;
  p = appendColumns(p, row.v.data() + 1, 1, col::kCount);
  *p++ = ',';
  if (row.fault[0] != '\0') p = appendText(p, row.fault.data());
  if (imaging_) p = appendColumns(p, row.v.data() + col::kUs, col::kUs, col::kUs + kNumUsColumns);
  *p++ = '\n';
  used_ = static_cast<std::size_t>(p - buffer_.data());
  ++buffered_rows_;
}

void CsvLogWriter::flush() {
  if (writer_.joinable()) drain();
  flushBuffer();
}

void CsvLogWriter::flushBuffer() {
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
