// M4 down-sampling for the report's plots: checked against a brute-force oracle that
// recomputes each bucket's first, last, minimum and maximum sample from the raw signal.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "remedi/report/downsample.hpp"

namespace {

using remedi::report::downsampleM4;
using remedi::report::M4Downsampler;
using remedi::report::Sample;

struct Signal {
  std::vector<std::int64_t> t;
  std::vector<double> y;
};

// The bucket of a time, written from the header's definition (not from the code).
int bucketOf(std::int64_t t, std::int64_t t0, std::int64_t t1, int buckets) {
  if (t < t0) return 0;
  const std::int64_t b = (t - t0) * buckets / (t1 - t0 + 1);  // exact: whole numbers
  return static_cast<int>(std::min<std::int64_t>(b, buckets - 1));
}

bool same(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

// A kept point that is a sample of the input at the same time (the input may repeat times).
bool isInputSample(const Signal& s, const Sample& p) {
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (s.t[i] == p.t_ms && same(s.y[i], p.y)) return true;
  }
  return false;
}

// Per bucket from the raw samples: first, last, min, max of the finite values; whether a
// gap starts in it (a non-finite sample after a finite one, or the signal's first sample).
struct BucketTruth {
  bool any = false, gap = false;
  Sample first, last, min, max;
};
std::map<int, BucketTruth> oracle(const Signal& s, std::int64_t t0, std::int64_t t1, int n) {
  std::map<int, BucketTruth> truth;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    BucketTruth& b = truth[bucketOf(s.t[i], t0, t1, n)];
    const double y = s.y[i];
    if (!std::isfinite(y)) {
      if (i == 0 || std::isfinite(s.y[i - 1])) b.gap = true;
      continue;
    }
    const Sample p{s.t[i], y};
    if (!b.any) b.first = b.min = b.max = p;
    b.any = true;
    b.last = p;
    if (y < b.min.y) b.min = p;
    if (y > b.max.y) b.max = p;
  }
  return truth;
}

bool contains(const std::vector<Sample>& out, const Sample& p) {
  for (const Sample& q : out) {
    if (q.t_ms == p.t_ms && same(q.y, p.y)) return true;
  }
  return false;
}

void checkAgainstOracle(const Signal& s, std::int64_t t0, std::int64_t t1, int n) {
  const std::vector<Sample> out = downsampleM4(s.t, s.y, t0, t1, n);
  // Every kept point is a logged sample, in time order.
  for (std::size_t i = 0; i < out.size(); ++i) {
    INFO("kept point " << i << " at " << out[i].t_ms << " ms");
    REQUIRE(isInputSample(s, out[i]));
    if (i > 0) REQUIRE(out[i].t_ms >= out[i - 1].t_ms);
  }
  // Each bucket keeps its first, last, minimum and maximum, and shows its gap.
  std::map<int, int> per_bucket;
  for (const Sample& p : out) ++per_bucket[bucketOf(p.t_ms, t0, t1, n)];
  for (const auto& [b, truth] : oracle(s, t0, t1, n)) {
    INFO("bucket " << b);
    if (truth.any) {
      CHECK(contains(out, truth.first));
      CHECK(contains(out, truth.last));
      CHECK(contains(out, truth.min));
      CHECK(contains(out, truth.max));
    }
    if (truth.gap) {
      bool has_nan = false;
      for (const Sample& p : out) {
        has_nan = has_nan || (bucketOf(p.t_ms, t0, t1, n) == b && std::isnan(p.y));
      }
      CHECK(has_nan);
    }
    CHECK(per_bucket[b] <= M4Downsampler::kMaxPerBucket);
  }
}

}  // namespace

TEST_CASE("M4 keeps the first and last and minimum and maximum sample of every bucket") {
  std::mt19937 rng(20);
  std::normal_distribution<double> noise(0.0, 1.0);
  Signal s;
  for (std::int64_t t = 0; t <= 5000; ++t) {
    s.t.push_back(t);
    s.y.push_back(std::sin(static_cast<double>(t) * 0.01) + 0.3 * noise(rng));
  }
  for (int buckets : {1, 7, 100, 997, 5001, 20000}) {
    INFO(buckets << " buckets");
    checkAgainstOracle(s, 0, 5000, buckets);
  }
}

TEST_CASE("M4 keeps a one-sample spike among 61001 samples at its time and height") {
  Signal s;
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::int64_t> at(1, 60999);
  const std::int64_t spike = at(rng);
  for (std::int64_t t = 0; t <= 61000; ++t) {
    s.t.push_back(t);
    s.y.push_back(t == spike ? 39.5 : 10.0 + 0.01 * std::sin(static_cast<double>(t) * 0.003));
  }
  const auto out = downsampleM4(s.t, s.y, 0, 61000, 1000);
  double top = -1.0;
  std::int64_t top_t = -1;
  for (const Sample& p : out) {
    if (p.y > top) {
      top = p.y;
      top_t = p.t_ms;
    }
  }
  CHECK(top == 39.5);
  CHECK(top_t == spike);
  CHECK(out.size() <= 4 * 1000);  // M4: four points a bucket at most without gaps
  CHECK(out.size() >= 2 * 1000);
}

TEST_CASE("M4 shows gaps (nan) as gaps and keeps the samples around them") {
  Signal s;
  for (std::int64_t t = 0; t <= 3000; ++t) {
    s.t.push_back(t);
    const bool gap = (t >= 500 && t < 1200) || (t >= 2000 && t < 2003) || t == 2500;
    s.y.push_back(gap ? std::nan("") : static_cast<double>(t % 97));
  }
  for (int buckets : {3, 10, 64, 3001}) {
    INFO(buckets << " buckets");
    checkAgainstOracle(s, 0, 3000, buckets);
  }
  // A signal that begins as a gap (x_d before Remote Examination) begins with one.
  Signal late;
  for (std::int64_t t = 0; t < 100; ++t) {
    late.t.push_back(t);
    late.y.push_back(t < 40 ? std::nan("") : 1.0);
  }
  const auto out = downsampleM4(late.t, late.y, 0, 99, 5);
  REQUIRE(!out.empty());
  CHECK(std::isnan(out.front().y));
  CHECK(out.front().t_ms == 0);
  checkAgainstOracle(late, 0, 99, 5);
}

TEST_CASE("M4 on a decimated log with repeated times and times past the span") {
  Signal s;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (std::int64_t k = 0; k < 400; ++k) {
    const std::int64_t t = 10 * k;  // decimate 10
    s.t.push_back(t);
    s.y.push_back(u(rng));
    if (k % 50 == 0) {  // the same time twice
      s.t.push_back(t);
      s.y.push_back(u(rng));
    }
  }
  checkAgainstOracle(s, 0, 3000, 37);  // the last 99 samples lie past t1: the last bucket
  checkAgainstOracle(s, 0, 3990, 400);
}

TEST_CASE("M4 rejects an empty span or no buckets") {
  CHECK_THROWS(M4Downsampler(0, 100, 0));
  CHECK_THROWS(M4Downsampler(100, 0, 10));
  CHECK_THROWS(downsampleM4({0, 1}, {1.0}, 0, 1, 1));
}
