#include "remedi/sweep/stats.hpp"

#include <algorithm>
#include <cmath>

namespace remedi::sweep {

Interval wilsonInterval(std::size_t k, std::size_t n, double z) {
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double center = (p + z2 / (2.0 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  return {std::max(0.0, center - half), std::min(1.0, center + half)};
}

Distribution5 describeValues(std::vector<double> values) {
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
      values.end());
  Distribution5 d;
  d.n = values.size();
  if (values.empty()) return d;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  d.min = values.front();
  d.max = values.back();
  d.median = n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  // Nearest rank ceil(0.95 n), 1-based; computed in integers (95 n / 100 rounded up).
  const std::size_t rank = std::max<std::size_t>(1, (95 * n + 99) / 100);
  d.p95 = values[rank - 1];
  return d;
}

}  // namespace remedi::sweep
