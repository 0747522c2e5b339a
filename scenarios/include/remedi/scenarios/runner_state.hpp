// The names the log's state column can hold: "JointLevel" for the joint-level bench mode
// (pc_side: joint_level), otherwise the decision maker's states exactly as
// remedi::stateName() writes them (docs/decision-maker.md).
#pragma once

#include <array>
#include <span>
#include <string_view>

#include "remedi/controller/decision_maker.hpp"
#include "remedi/scenarios/scenario.hpp"

namespace remedi::scenarios {

inline constexpr const char* kJointLevelState = "JointLevel";

/// The state names of a PC side.
inline std::span<const char* const> stateNames(PcSide side) {
  static const std::array<const char*, 1> joint_level = {kJointLevelState};
  static const std::array<const char*, kNumArmStates> arm_manager = [] {
    std::array<const char*, kNumArmStates> a{};
    for (int i = 0; i < kNumArmStates; ++i) a[i] = stateName(static_cast<ArmState>(i));
    return a;
  }();
  if (side == PcSide::kJointLevel) return joint_level;
  return arm_manager;
}

inline bool isStateName(std::string_view s, PcSide side) {
  for (const char* n : stateNames(side)) {
    if (s == n) return true;
  }
  return false;
}

}  // namespace remedi::scenarios
