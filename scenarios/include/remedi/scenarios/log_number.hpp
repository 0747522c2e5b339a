// The numbers of log.csv, formatted fast: the same characters as
// std::to_chars(first, last, v, std::chars_format::general, 9), i.e. printf's "%.9g"
// (9 significant digits, correctly rounded; fixed notation for exponents -4 .. 8, else
// d.ddddddddde+XX; trailing zeros dropped), several times faster. The nine digits come from
// one or two multiplications by exact powers of ten; where that cannot decide the rounding
// (the value is within 5e-7 of a half unit in the ninth digit, beyond 1e+/-44, subnormal,
// infinite) the standard library formats the number. NaN is "nan" whatever its sign.
#pragma once

namespace remedi::scenarios {

/// Writes v at p and returns the end: at most 16 characters, no terminator. It may write up
/// to 24 bytes from p (scratch past the returned end): leave that much room.
char* formatLogNumber(char* p, double v);

}  // namespace remedi::scenarios
