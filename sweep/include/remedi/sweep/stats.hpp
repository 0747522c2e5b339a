// The statistics of a sweep's cells (docs/sweeps.md): a pass rate's Wilson score interval,
// and the order statistics of a metric.
#pragma once

#include <cstddef>
#include <vector>

namespace remedi::sweep {

struct Interval {
  double lo = 0.0, hi = 0.0;
};

/// Wilson's score interval for k successes in n trials at z (1.959964: 95 %); n > 0.
Interval wilsonInterval(std::size_t k, std::size_t n, double z = 1.959963984540054);

struct Distribution5 {
  std::size_t n = 0;
  double min = 0, median = 0, p95 = 0, max = 0;
};

/// min, median (the mean of the two middle values when n is even), p95 (nearest rank: the
/// smallest value with at least 95 % of the values at or below it, x_(ceil(0.95 n))), max of
/// the finite values; n counts them (0: the others are meaningless).
Distribution5 describeValues(std::vector<double> values);

}  // namespace remedi::sweep
