// Set-up checks of parameter structs, shared by the controller's units: one message shape,
// "Struct: field: expected X, got Y", with numbers printed as a person would type them.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace remedi {

/// Throws std::invalid_argument("<owner>: <field>: expected <expected>, got <got>") unless ok.
inline void requireParam(bool ok, const char* owner, const char* field, const char* expected,
                         double got) {
  if (ok) return;
  std::ostringstream s;
  s << owner << ": " << field << ": expected " << expected << ", got " << got;
  throw std::invalid_argument(s.str());
}

}  // namespace remedi
