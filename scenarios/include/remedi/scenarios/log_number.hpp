// The numbers of log.csv, formatted fast: the same characters as
// std::to_chars(first, last, v, std::chars_format::general, 9), i.e. printf's "%.9g"
// (9 significant digits, correctly rounded; fixed notation for exponents -4 .. 8, else
// d.ddddddddde+XX; trailing zeros dropped), several times faster. The nine digits come from
// one or two multiplications by exact powers of ten; where that cannot decide the rounding
// (the value is within 5e-7 of a half unit in the ninth digit, beyond 1e+/-44, subnormal,
// infinite) the standard library formats the number. NaN is "nan" whatever its sign.
//
// Inline here: the common case of a log (|v| in [2^-13, 2^27), about 1.2e-4 .. 1.3e8: one
// binary exponent, one table row, one multiplication, fixed notation), so that the writer's
// loop runs it without a call; every other number goes to detail::formatLogNumberRest().
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace remedi::scenarios {

/// Writes v at p and returns the end: at most 16 characters, no terminator. It may write up
/// to 24 bytes from p (scratch past the returned end): leave that much room.
inline char* formatLogNumber(char* p, double v);

namespace detail {

static_assert(std::endian::native == std::endian::little, "the digit words are little-endian");

/// formatLogNumber() for the numbers its inline part does not take (any double).
char* formatLogNumberRest(char* p, double v);

/// The eight digits of n < 10^8 as one little-endian word, byte i the digit i + 1 from the
/// left, as 0 .. 9 (not characters yet): split in registers (SWAR), 10^4 | 10^4, then
/// 100 | 100 in each half, then 10 | 10 in each quarter, every quotient by a multiplication
/// and a shift exact on its range (x / 100 = x * 10486 >> 20 for x < 10^4, y / 10 =
/// y * 103 >> 10 for y < 100; the tests check every digit string of the log's numbers).
inline std::uint64_t eightDigits(std::uint64_t hi, std::uint64_t lo) {
  const std::uint64_t x = hi | (lo << 32);  // two 4-digit numbers in 32-bit lanes
  const std::uint64_t h = ((x * 10486u) >> 20) & 0x0000007f0000007fu;
  const std::uint64_t y = h | ((x - h * 100u) << 16);  // four 2-digit numbers, 16-bit lanes
  const std::uint64_t t = ((y * 103u) >> 10) & 0x000f000f000f000fu;
  return t | ((y - t * 10u) << 8);  // eight digits, 8-bit lanes
}

inline void storeWord(char* p, std::uint64_t w) {
  std::memcpy(p, &w, sizeof w);
}

/// The nine digits `digits` (10^8 <= digits < 10^9) as the first digit's character and the
/// other eight's word, and the number of those eight up to the last that is not 0.
struct NineDigits {
  char lead;
  std::uint64_t word;
  int last;
};
inline NineDigits nineDigits(std::uint32_t digits) {
  const std::uint32_t first = digits / 100000000u, q = digits / 10000u;
  const std::uint32_t lo = digits - q * 10000u, hi = q - first * 10000u;
  const std::uint64_t d = eightDigits(hi, lo);
  // The last significant digit (trailing zeros dropped): the highest nonzero byte of d.
  const int last = d == 0 ? 0 : (63 - std::countl_zero(d)) / 8 + 1;
  return {static_cast<char>('0' + first), d | 0x3030303030303030u, last};
}

/// Writes the nine digits `digits` (10^8 <= digits < 10^9) with the decimal exponent
/// -4 <= e10 <= 8 of their first in fixed notation, as %.9g does (the sign first when
/// `negative`); returns the end. Fixed-size stores: a few bytes past the end get written.
inline char* putFixed(char* p, bool negative, std::uint32_t digits, int e10) {
  const NineDigits n = nineDigits(digits);
  *p = '-';
  p += negative ? 1 : 0;
  if (e10 >= 0) {  // like %f with 8 - e10 decimals
    p[0] = n.lead;
    storeWord(p + 1, n.word);
    if (n.last > e10) {  // then e10 <= 7
      p[e10 + 1] = '.';
      storeWord(p + e10 + 2, n.word >> (8 * e10));
      return p + n.last + 2;
    }
    return p + e10 + 1;
  }
  storeWord(p, 0x3030303030302e30u);  // "0.000000": "0." and -e10 - 1 zeros
  p += 1 - e10;
  p[0] = n.lead;
  storeWord(p + 1, n.word);
  return p + n.last + 1;
}

/// putFixed() for any decimal exponent: d.ddddddddde+XX (at least two exponent digits)
/// outside -4 .. 8.
inline char* putDigits(char* p, bool negative, std::uint32_t digits, int e10) {
  if (e10 >= -4 && e10 < 9) return putFixed(p, negative, digits, e10);
  const NineDigits n = nineDigits(digits);
  if (negative) *p++ = '-';
  p[0] = n.lead;
  p[1] = '.';
  storeWord(p + 2, n.word);
  p += n.last > 0 ? n.last + 2 : 1;
  *p++ = 'e';
  *p++ = e10 < 0 ? '-' : '+';
  const int x = e10 < 0 ? -e10 : e10;
  if (x >= 100) *p++ = static_cast<char>('0' + x / 100);
  p[0] = static_cast<char>('0' + x % 100 / 10);
  p[1] = static_cast<char>('0' + x % 10);
  return p + 2;
}

// The inline part's binary exponents e2 (2^e2 <= |v| < 2^(e2 + 1)) and, per e2, the decimal
// exponent e10 = floor(log10 2^e2) and the exact powers 10^(8 - e10), 10^(7 - e10).
inline constexpr int kInlineMinE2 = -13, kInlineMaxE2 = 26;
struct InlineDecade {
  double scale;       // 10^(8 - e10): |v| scale has nine digits before the point, or ten
  double scale_next;  // 10^(7 - e10): for the ten
  int e10;
};
constexpr std::array<InlineDecade, kInlineMaxE2 - kInlineMinE2 + 1> makeInlineDecades() {
  std::array<InlineDecade, kInlineMaxE2 - kInlineMinE2 + 1> t{};
  for (int e2 = kInlineMinE2; e2 <= kInlineMaxE2; ++e2) {
    // e10: the largest n with 10^n <= 2^e2, compared exactly: 10^n 2^-e2 <= 1 with both
    // sides scaled to integers.
    double two = 1.0;  // 2^|e2|, exact
    for (int i = 0; i < (e2 < 0 ? -e2 : e2); ++i) two *= 2.0;
    int e10 = -5;
    for (int n = -5; n <= 9; ++n) {
      double ten = 1.0;  // 10^|n|, exact
      for (int i = 0; i < (n < 0 ? -n : n); ++i) ten *= 10.0;
      // 10^n <= 2^e2  <=>  (n, e2 >= 0) ten <= two; (n < 0, e2 >= 0) always;
      // (n >= 0, e2 < 0) never; (both < 0) two <= ten.
      const bool le = n >= 0 ? (e2 >= 0 && ten <= two) : (e2 >= 0 || two <= ten);
      if (le) e10 = n;
    }
    double scale = 1.0, next = 1.0;
    for (int i = 0; i < 8 - e10; ++i) scale *= 10.0;
    for (int i = 0; i < 7 - e10; ++i) next *= 10.0;
    t[static_cast<std::size_t>(e2 - kInlineMinE2)] = {scale, next, e10};
  }
  return t;
}
inline constexpr std::array<InlineDecade, kInlineMaxE2 - kInlineMinE2 + 1> kInlineDecades =
    makeInlineDecades();

}  // namespace detail

inline char* formatLogNumber(char* p, double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  const int e2 = static_cast<int>((bits >> 52) & 0x7ffu) - 1023;
  if (static_cast<unsigned>(e2 - detail::kInlineMinE2) >
      static_cast<unsigned>(detail::kInlineMaxE2 - detail::kInlineMinE2))
    return detail::formatLogNumberRest(p, v);
  // 10^e10 <= 2^e2 <= |v| < 2^(e2 + 1) < 10^(e10 + 2): s = |v| 10^(8 - e10) is in [10^8,
  // 2 10^9) (one correctly rounded product of an exact power: relative error below 2^-53,
  // monotonic, so s >= 10^8), or with one decade more in [10^8, 10^9) but for rounding.
  const detail::InlineDecade& d =
      detail::kInlineDecades[static_cast<std::size_t>(e2 - detail::kInlineMinE2)];
  double a;
  const std::uint64_t abs_bits = bits & ~(std::uint64_t{1} << 63);
  std::memcpy(&a, &abs_bits, sizeof a);
  double s = a * d.scale;
  int e10 = d.e10;
  if (s >= 1e9) {
    s = a * d.scale_next;
    ++e10;
    if (s < 1e8) return detail::formatLogNumberRest(p, v);  // rounded below the decade
  }
  // s < 10^9: its error is below 10^9 2^-53 < 1.2e-7, so where the fraction is not within
  // 5e-7 of one half, s rounds to the nine digits the exact value rounds to. Rounded half
  // up by truncating t = s + 0.5, which is exact (or, where s is within 0.5 below a power of
  // two, off by less than 1.2e-7 and truncated the same); g, the fraction's distance from
  // one half, is off the digits' path (a branch, not a wait: it is almost never taken).
  const double t = s + 0.5;
  auto digits = static_cast<std::uint32_t>(t);
  const double g = t - static_cast<double>(digits) - 0.5;
  if (!(std::abs(g) < 0.5 - 5e-7)) return detail::formatLogNumberRest(p, v);
  if (digits == 1000000000u) {  // 999999999.5 and up: one more decade (e10 <= 8 still)
    digits = 100000000u;
    ++e10;
  }
  return detail::putFixed(p, (bits >> 63) != 0, digits, e10);
}

}  // namespace remedi::scenarios
