// log.csv's fast number formatter against the standard library's %.9g-equivalent
// (std::to_chars, general, 9 digits), character for character: the logs must not change by
// a byte. Random doubles over every exponent, values of a log's magnitudes, halfway cases of
// the ninth digit and their neighbours, decades' edges, integers and the special values.
#include <catch2/catch.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "remedi/scenarios/log_number.hpp"

using remedi::scenarios::formatLogNumber;

namespace {

std::string expected(double v) {
  char buf[64];
  if (std::isnan(v)) return "nan";  // the log writes every NaN so
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9);
  return std::string(buf, r.ptr);
}

std::string fast(double v) {
  char buf[64];
  char* end = formatLogNumber(buf, v);
  return std::string(buf, end);
}

// Counts mismatches and reports the first few.
struct Compare {
  std::int64_t checked = 0, wrong = 0;
  void operator()(double v) {
    ++checked;
    const std::string e = expected(v), f = fast(v);
    if (e != f) {
      if (++wrong <= 5) {
        char hex[32];
        std::uint64_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(bits));
        FAIL_CHECK("0x" << hex << ": expected " << e << ", got " << f);
      }
    }
  }
};

}  // namespace

TEST_CASE("The log's numbers are std::to_chars' (%.9g), character for character") {
  Compare check;
  std::mt19937_64 rng(20240916);

  SECTION("special values, zeros, integers and the extremes") {
    const double inf = std::numeric_limits<double>::infinity();
    for (double v : {0.0,
                     -0.0,
                     inf,
                     -inf,
                     std::numeric_limits<double>::quiet_NaN(),
                     -std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::min(),
                     std::numeric_limits<double>::max(),
                     std::numeric_limits<double>::denorm_min(),
                     -std::numeric_limits<double>::max(),
                     1.0,
                     -1.0,
                     0.5,
                     0.1,
                     1e-4,
                     1e-5,
                     0.00012345,
                     99999.9999,
                     1e9,
                     1e8,
                     123456789.0,
                     1234567890.0,
                     999999999.5,
                     999999999.4999999,
                     9.9999999949999e-5}) {
      check(v);
    }
    for (int i = -1000000; i <= 1000000; i += 7) check(static_cast<double>(i));
  }
  SECTION("random doubles over every exponent") {
    for (int i = 0; i < 1000000; ++i) {
      std::uint64_t bits = rng();
      double v;
      std::memcpy(&v, &bits, sizeof v);
      if (std::isfinite(v)) check(v);
    }
  }
  SECTION("the magnitudes of a log: 1e-9 .. 1e4, both signs") {
    std::uniform_real_distribution<double> exponent(-9.0, 4.0);
    for (int i = 0; i < 1000000; ++i) {
      const double v = std::pow(10.0, exponent(rng));
      check((rng() & 1) ? v : -v);
    }
  }
  SECTION("halfway cases of the ninth digit and their neighbours") {
    std::uniform_int_distribution<std::int64_t> digits(100000000, 999999999);
    std::uniform_int_distribution<int> decade(-12, 14);
    for (int i = 0; i < 300000; ++i) {
      const double v = (static_cast<double>(digits(rng)) + 0.5) * std::pow(10.0, decade(rng) - 8);
      check(v);
      check(std::nextafter(v, 0.0));
      check(std::nextafter(v, 2.0 * v));
      check(std::nextafter(std::nextafter(v, 0.0), 0.0));
    }
    // Exactly representable halves: integers of ten digits ending in 5, and .5 on nine.
    for (std::int64_t n = 1000000005; n < 1000000005 + 2000000; n += 10)
      check(static_cast<double>(n));
    for (std::int64_t n = 100000000; n < 100000000 + 200000; ++n)
      check(static_cast<double>(n) + 0.5);
  }
  SECTION("the edges of every decade") {
    for (int k = -320; k <= 308; ++k) {
      const double p = std::pow(10.0, k);
      double v = p;
      for (int j = 0; j < 4; ++j) {
        check(v);
        v = std::nextafter(v, 0.0);
      }
      v = p;
      for (int j = 0; j < 4; ++j) {
        v = std::nextafter(v, std::numeric_limits<double>::infinity());
        check(v);
      }
      check(9.999999995 * p);
      check(9.9999999949999 * p);
      check(-9.999999995 * p);
    }
  }
  INFO(check.checked << " numbers");
  CHECK(check.wrong == 0);
}
