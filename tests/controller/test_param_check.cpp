// The one formatter of set-up messages: numbers as printf's %g writes them (6 significant
// digits, no trailing zeros), and the "Struct: field: expected X, got Y" shape.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "remedi/controller/param_check.hpp"

using namespace remedi;

TEST_CASE("Set-up messages print numbers as printf's %g does") {
  for (const double v : {0.0, -0.0, 0.35, 1e-6, 123456.0, 1234567.0, -2.5e-12, 40.0}) {
    char expected[64];
    std::snprintf(expected, sizeof expected, "%g", v);
    CHECK(paramNumber(v) == expected);
  }
  CHECK(paramNumber(std::numeric_limits<double>::infinity()) == "inf");
  CHECK(paramNumber(std::nan("")) == "nan");
}

TEST_CASE("requireParam throws one message shape, and nothing when the check holds") {
  CHECK_NOTHROW(requireParam(true, "IkParams", "dt", "> 0 s", -1.0));
  CHECK_THROWS_WITH(requireParam(false, "IkParams", "dt", "> 0 s", 0.0),
                    "IkParams: dt: expected > 0 s, got 0");
  CHECK_THROWS_AS(requireParam(false, "A", "b", "c", 1.0), std::invalid_argument);
}
