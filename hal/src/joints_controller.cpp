#include "remedi/hal/joints_controller.hpp"

namespace remedi::hal {

const char* toString(HalStatus s) {
  switch (s) {
    case HalStatus::kOk: return "ok";
    case HalStatus::kNoNewData: return "no-new-data";
    case HalStatus::kNotActive: return "not-active";
    case HalStatus::kError: return "error";
  }
  return "unknown";
}

bool JointsState::allEnabled() const {
  for (auto f : joint_flags) {
    if (!(f & joint_flags::kEnabled)) return false;
  }
  return true;
}

bool JointsState::anyBrakeEngaged() const {
  for (auto f : joint_flags) {
    if (f & joint_flags::kBrakeEngaged) return true;
  }
  return false;
}

bool JointsState::allHomed() const {
  for (auto f : joint_flags) {
    if (!(f & joint_flags::kHomed)) return false;
  }
  return true;
}

}  // namespace remedi::hal
