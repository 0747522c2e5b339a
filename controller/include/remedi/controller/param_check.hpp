// Set-up checks of parameter structs, shared by the controller's units: one message shape,
// "Struct: field: expected X, got Y", with numbers printed as a person would type them.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace remedi {

/// A number in a set-up message as a person would type it ("got 0", not "0.000000"): the
/// stream's default format, 6 significant digits ("0.35", "1e-06", "inf", "nan").
inline std::string paramNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// Throws std::invalid_argument("<owner>: <field>: expected <expected>, got <got>") unless ok.
inline void requireParam(bool ok, const char* owner, const char* field, const char* expected,
                         double got) {
  if (ok) return;
  throw std::invalid_argument(std::string(owner) + ": " + field + ": expected " + expected +
                              ", got " + paramNumber(got));
}

/// Throws std::invalid_argument("<what>: expected <expected>, got <got>") unless ok; `what`
/// already names the struct and the field ("ChannelParams: forward.loss").
inline void requireParam(bool ok, const std::string& what, const char* expected, double got) {
  if (ok) return;
  throw std::invalid_argument(what + ": expected " + expected + ", got " + paramNumber(got));
}

}  // namespace remedi
