#include "remedi/report/run_log.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace remedi::report {

RunLogReader::RunLogReader(const std::string& path) : path_(path), in_(path) {
  if (!in_) throw std::runtime_error(path + ": expected a run's log.csv, got no readable file");
  if (!std::getline(in_, line_) || line_.empty()) {
    throw std::runtime_error(path + ":1: expected the header row of a log, got an empty file");
  }
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line_.find(',', start);
    names_.push_back(line_.substr(start, comma == std::string::npos ? comma : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  t_col_ = column("t");
  if (t_col_ != 0) {
    throw std::runtime_error(path + ":1: expected a header beginning with t, got '" +
                             line_.substr(0, 40) + "'");
  }
  is_text_.assign(names_.size(), false);
  for (const char* name : {"state", "fault"}) {
    const int c = column(name);
    if (c >= 0) is_text_[static_cast<std::size_t>(c)] = true;
  }
  starts_.resize(names_.size());
  ends_.resize(names_.size());
  values_.assign(names_.size(), kNan);
}

int RunLogReader::column(std::string_view name) const {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

bool RunLogReader::next() {
  if (!std::getline(in_, line_)) return false;
  ++row_;
  std::size_t field = 0, start = 0;
  const std::size_t n = line_.size();
  for (std::size_t i = 0; i <= n; ++i) {
    if (i == n || line_[i] == ',') {
      if (field < starts_.size()) {
        starts_[field] = start;
        ends_[field] = i;
      }
      ++field;
      start = i + 1;
    }
  }
  if (field != names_.size()) {
    throw std::runtime_error(path_ + ":" + std::to_string(row_ + 1) + ": expected " +
                             std::to_string(names_.size()) + " fields, got " +
                             std::to_string(field));
  }
  for (std::size_t c = 0; c < names_.size(); ++c) {
    if (is_text_[c]) {
      values_[c] = kNan;
      continue;
    }
    const char* b = line_.data() + starts_[c];
    const char* e = line_.data() + ends_[c];
    double v = kNan;
    const auto r = std::from_chars(b, e, v);
    values_[c] = (r.ec == std::errc() && r.ptr == e) ? v : kNan;
  }
  const double t = values_[static_cast<std::size_t>(t_col_)];
  if (!std::isfinite(t)) {
    throw std::runtime_error(path_ + ":" + std::to_string(row_ + 1) +
                             ": t: expected a time in s, got '" + std::string(text(t_col_)) + "'");
  }
  t_ms_ = std::llround(t * 1000.0);
  return true;
}

std::string_view RunLogReader::text(int c) const {
  if (c < 0) return {};
  const auto i = static_cast<std::size_t>(c);
  return std::string_view(line_).substr(starts_[i], ends_[i] - starts_[i]);
}

}  // namespace remedi::report
