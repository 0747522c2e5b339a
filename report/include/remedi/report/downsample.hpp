// Down-sampling a logged signal for display without losing its peaks: M4 (Jugel et al.,
// "M4: A Visualization-Oriented Time Series Data Aggregation", VLDB 2014). The time axis
// is cut into buckets of equal width (one per a pixel column or two of the plot); of the
// samples in each bucket only the first, the last, the minimum and the maximum are kept,
// which is enough to draw the same line as all of them at that resolution. Every kept
// point is a logged sample at its own time: a 1 ms spike survives, nothing is averaged.
// Gaps (nan, inf) are kept as one gap per bucket: the first non-finite sample after a
// finite one, and the first finite sample after it.
#pragma once

#include <cstdint>
#include <vector>

namespace remedi::report {

/// One kept sample: its time [ms] and value (nan marks a gap).
struct Sample {
  std::int64_t t_ms = 0;
  double y = 0.0;
};

/// Streaming M4 over [t0_ms, t1_ms]: bucket b holds the samples with
/// floor((t - t0) * buckets / (t1 - t0 + 1)) == b (times outside the span go to the end
/// buckets). Feed the samples in non-decreasing time order, then take points().
class M4Downsampler {
 public:
  M4Downsampler(std::int64_t t0_ms, std::int64_t t1_ms, int buckets);

  void add(std::int64_t t_ms, double y);
  /// The kept samples in time order, at most kMaxPerBucket per bucket (ends the last bucket).
  const std::vector<Sample>& points();
  /// Samples fed so far.
  std::int64_t count() const { return count_; }

  static constexpr int kMaxPerBucket = 6;  ///< first, last, min, max, gap, resume

 private:
  struct Candidate {
    bool set = false;
    std::int64_t seq = 0;  ///< position in the input: ties in time keep input order
    Sample s;
  };
  void flush();
  int bucketOf(std::int64_t t_ms) const;

  std::int64_t t0_ = 0, span_ = 1;
  int buckets_ = 1;
  int bucket_ = -1;
  std::int64_t count_ = 0;
  bool prev_finite_ = false;  ///< the previous sample (any bucket) was finite
  bool seen_any_ = false;
  Candidate first_, last_, min_, max_, gap_, resume_;
  std::vector<Sample> out_;
};

/// The whole-array form: the kept samples of (t_ms[i], y[i]).
std::vector<Sample> downsampleM4(const std::vector<std::int64_t>& t_ms,
                                 const std::vector<double>& y, std::int64_t t0_ms,
                                 std::int64_t t1_ms, int buckets);

}  // namespace remedi::report
