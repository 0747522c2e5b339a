#include "remedi/report/downsample.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace remedi::report {

M4Downsampler::M4Downsampler(std::int64_t t0_ms, std::int64_t t1_ms, int buckets)
    : t0_(t0_ms), span_(t1_ms - t0_ms + 1), buckets_(buckets) {
  if (buckets < 1 || t1_ms < t0_ms) {
    throw std::invalid_argument("M4Downsampler: expected buckets >= 1 and t1 >= t0");
  }
}

int M4Downsampler::bucketOf(std::int64_t t_ms) const {
  if (t_ms <= t0_) return 0;
  const std::int64_t b = (t_ms - t0_) * buckets_ / span_;
  return static_cast<int>(std::min<std::int64_t>(b, buckets_ - 1));
}

void M4Downsampler::add(std::int64_t t_ms, double y) {
  const int b = bucketOf(t_ms);
  if (b != bucket_) {
    flush();
    bucket_ = b;
  }
  const std::int64_t seq = count_++;
  const bool finite = std::isfinite(y);
  if (!finite) {
    // The first gap of the bucket: right after a finite sample, or the very first sample.
    if (!gap_.set && (prev_finite_ || !seen_any_)) {
      gap_ = {true, seq, {t_ms, std::nan("")}};
    }
  } else {
    const Candidate c{true, seq, {t_ms, y}};
    if (!first_.set) first_ = c;
    last_ = c;
    if (!min_.set || y < min_.s.y) min_ = c;
    if (!max_.set || y > max_.s.y) max_ = c;
    if (!prev_finite_ && seen_any_ && gap_.set && !resume_.set) resume_ = c;
  }
  prev_finite_ = finite;
  seen_any_ = true;
}

void M4Downsampler::flush() {
  std::array<Candidate, kMaxPerBucket> c{first_, last_, min_, max_, gap_, resume_};
  std::sort(c.begin(), c.end(), [](const Candidate& a, const Candidate& b) {
    if (a.set != b.set) return a.set;  // unset ones last
    return a.seq < b.seq;
  });
  std::int64_t last_seq = -1;
  for (const Candidate& k : c) {
    if (!k.set) break;
    if (k.seq == last_seq) continue;  // the same sample chosen twice (first = min ...)
    out_.push_back(k.s);
    last_seq = k.seq;
  }
  first_ = last_ = min_ = max_ = gap_ = resume_ = Candidate{};
}

const std::vector<Sample>& M4Downsampler::points() {
  flush();
  return out_;
}

std::vector<Sample> downsampleM4(const std::vector<std::int64_t>& t_ms,
                                 const std::vector<double>& y, std::int64_t t0_ms,
                                 std::int64_t t1_ms, int buckets) {
  if (t_ms.size() != y.size()) {
    throw std::invalid_argument("downsampleM4: expected as many times as values");
  }
  M4Downsampler d(t0_ms, t1_ms, buckets);
  for (std::size_t i = 0; i < t_ms.size(); ++i) d.add(t_ms[i], y[i]);
  return d.points();
}

}  // namespace remedi::report
