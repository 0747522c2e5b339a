#include "remedi/scenarios/log_number.hpp"

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace remedi::scenarios {
namespace {

// 10^0 .. 10^22: every one exact in a double.
constexpr int kExactPowers = 22;
constexpr std::array<double, kExactPowers + 1> makePowers() {
  std::array<double, kExactPowers + 1> p{};
  p[0] = 1.0;
  for (int i = 1; i <= kExactPowers; ++i) p[i] = p[i - 1] * 10.0;
  return p;
}
constexpr std::array<double, kExactPowers + 1> kPowers = makePowers();

// 10^n for n in [kMinTen, kMaxTen], near enough to choose the decimal exponent of |v| before
// scaling (the scaled value's range check still decides): most numbers scale once.
constexpr int kMinTen = -2 * kExactPowers, kMaxTen = 2 * kExactPowers;
constexpr std::array<double, kMaxTen - kMinTen + 1> makeTens() {
  std::array<double, kMaxTen - kMinTen + 1> t{};
  for (int n = kMinTen; n <= kMaxTen; ++n) {
    const int m = n < 0 ? -n : n;
    const double p = m <= kExactPowers ? kPowers[static_cast<std::size_t>(m)]
                                       : kPowers[kExactPowers] *
                                             kPowers[static_cast<std::size_t>(m - kExactPowers)];
    t[static_cast<std::size_t>(n - kMinTen)] = n < 0 ? 1.0 / p : p;
  }
  return t;
}
constexpr std::array<double, kMaxTen - kMinTen + 1> kTens = makeTens();

// The scaled value s = |v| 10^k (nine digits before the point) comes from at most two
// correctly rounded operations on exact powers of ten: its relative error is below 2^-52,
// i.e. below 2.3e-7 for s < 1e9. Where its fraction is nearer one half than this window, the
// product cannot tell which way the ninth digit rounds: the standard library decides.
constexpr double kTieWindow = 5e-7;

char* fallback(char* p, double v) {
  return std::to_chars(p, p + 32, v, std::chars_format::general, 9).ptr;
}

// a 10^k by one or two exact powers; false beyond them (|k| > 44).
bool scaled(double a, int k, double& s) {
  if (k >= 0) {
    if (k <= kExactPowers) {
      s = a * kPowers[static_cast<std::size_t>(k)];
    } else if (k <= 2 * kExactPowers) {
      s = (a * kPowers[kExactPowers]) * kPowers[static_cast<std::size_t>(k - kExactPowers)];
    } else {
      return false;
    }
  } else {
    if (-k <= kExactPowers) {
      s = a / kPowers[static_cast<std::size_t>(-k)];
    } else if (-k <= 2 * kExactPowers) {
      s = (a / kPowers[kExactPowers]) / kPowers[static_cast<std::size_t>(-k - kExactPowers)];
    } else {
      return false;
    }
  }
  return true;
}

}  // namespace

namespace detail {

// Every double; formatLogNumber() (log_number.hpp) sends here those outside its inline range.
char* formatLogNumberRest(char* p, double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  const int biased = static_cast<int>((bits >> 52) & 0x7ffu);
  if (biased == 0x7ff) {  // NaN or infinity
    if ((bits & ((std::uint64_t{1} << 52) - 1)) != 0) {
      std::memcpy(p, "nan", 3);
      return p + 3;
    }
    return fallback(p, v);
  }
  if (biased == 0) {  // zero or subnormal
    if ((bits << 1) == 0) {
      if (bits >> 63) *p++ = '-';
      *p++ = '0';
      return p;
    }
    return fallback(p, v);
  }
  const double a = std::abs(v);
  // The decimal exponent: floor(log10 2^e) from the binary exponent e (78913 / 2^18 is
  // log10 2 to 6 digits), then put right by the scaled value.
  int e10 = ((biased - 1023) * 78913) >> 18;
  if (e10 + 1 >= kMinTen && e10 + 1 <= kMaxTen &&
      a >= kTens[static_cast<std::size_t>(e10 + 1 - kMinTen)]) {
    ++e10;
  }
  double s = 0.0;
  if (!scaled(a, 8 - e10, s)) return fallback(p, v);
  if (s < 1e8) {
    --e10;
    if (!scaled(a, 8 - e10, s)) return fallback(p, v);
  } else if (s >= 1e9) {
    ++e10;
    if (!scaled(a, 8 - e10, s)) return fallback(p, v);
  }
  if (s < 1e8 || s >= 1e9) return fallback(p, v);
  auto digits = static_cast<std::uint32_t>(s);              // floor: s is positive
  const double fraction = s - static_cast<double>(digits);  // exact
  if (std::abs(fraction - 0.5) < kTieWindow) return fallback(p, v);
  if (fraction > 0.5) ++digits;
  if (digits == 1000000000u) {  // 999999999.5 and up: one more decade
    digits = 100000000u;
    ++e10;
  }
  return putDigits(p, (bits >> 63) != 0, digits, e10);
}

}  // namespace detail

}  // namespace remedi::scenarios
