// The names the log's state column can hold. Until the decision maker exists (the arm
// manager issue) the PC side is the plain joint-level driver, and this is the one place
// that says so: that issue replaces the list with the decision maker's states.
#pragma once

#include <array>
#include <string_view>

namespace remedi::scenarios {

inline constexpr const char* kJointLevelState = "JointLevel";
inline constexpr std::array<const char*, 1> kStateNames = {kJointLevelState};

inline bool isStateName(std::string_view s) {
  for (const char* n : kStateNames) {
    if (s == n) return true;
  }
  return false;
}

}  // namespace remedi::scenarios
