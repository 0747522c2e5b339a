#include "remedi/hal/udp_link_stats.hpp"

#include <algorithm>
#include <cmath>

namespace remedi::hal {
namespace {

constexpr std::int64_t kFineWidthNs = 1000;      // 1 us
constexpr std::int64_t kCoarseWidthNs = 100000;  // 100 us
constexpr std::int64_t kFineEndNs = RttHistogram::kFineBins * kFineWidthNs;
constexpr std::int64_t kCoarseEndNs = kFineEndNs + RttHistogram::kCoarseBins * kCoarseWidthNs;

// Upper edge of bin i [ns]; the overflow bin has none (the maximum stands in).
std::int64_t upperEdgeNs(int i) {
  if (i < RttHistogram::kFineBins) return (i + 1) * kFineWidthNs;
  return kFineEndNs + (i - RttHistogram::kFineBins + 1) * kCoarseWidthNs;
}

}  // namespace

void RttHistogram::add(std::int64_t rtt_ns) {
  rtt_ns = std::max<std::int64_t>(rtt_ns, 0);
  int i = 0;
  if (rtt_ns < kFineEndNs) {
    i = static_cast<int>(rtt_ns / kFineWidthNs);
  } else if (rtt_ns < kCoarseEndNs) {
    i = kFineBins + static_cast<int>((rtt_ns - kFineEndNs) / kCoarseWidthNs);
  } else {
    i = kNumBins - 1;
  }
  ++bins_[static_cast<std::size_t>(i)];
  min_ns_ = count_ == 0 ? rtt_ns : std::min(min_ns_, rtt_ns);
  max_ns_ = count_ == 0 ? rtt_ns : std::max(max_ns_, rtt_ns);
  sum_ns_ += static_cast<double>(rtt_ns);
  ++count_;
}

double RttHistogram::minSeconds() const {
  return static_cast<double>(min_ns_) * 1e-9;
}
double RttHistogram::maxSeconds() const {
  return static_cast<double>(max_ns_) * 1e-9;
}
double RttHistogram::meanSeconds() const {
  return count_ == 0 ? 0.0 : sum_ns_ / static_cast<double>(count_) * 1e-9;
}

double RttHistogram::percentileSeconds(double p) const {
  if (count_ == 0) return 0.0;
  p = std::clamp(p, 0.0, 1.0);
  // The smallest bin whose cumulative count reaches ceil(p * count) (at least 1).
  const auto rank = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(count_))));
  std::uint64_t cumulative = 0;
  for (int i = 0; i < kNumBins; ++i) {
    cumulative += bins_[static_cast<std::size_t>(i)];
    if (cumulative >= rank) {
      if (i == kNumBins - 1) return maxSeconds();
      return static_cast<double>(std::min(upperEdgeNs(i), max_ns_)) * 1e-9;
    }
  }
  return maxSeconds();
}

}  // namespace remedi::hal
