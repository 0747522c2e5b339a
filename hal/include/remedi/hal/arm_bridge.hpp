// The two conversions at the seam: the board's JointsState becomes the controller's
// ArmFeedback, and the controller's ArmOutputs become the JointsCommand. Kept here because
// hal/ is the only folder that knows both sides' types.
#pragma once

#include "remedi/controller/arm_controller.hpp"
#include "remedi/hal/joints_controller.hpp"

namespace remedi::hal {

/// `status` is what read() returned this tick: only kOk makes the feedback fresh.
inline void toArmFeedback(const JointsState& s, HalStatus status, ArmFeedback& fb) {
  fb.fresh = status == HalStatus::kOk;
  fb.link_error = status == HalStatus::kError;
  fb.board_tick = s.board_tick;
  fb.q_s = s.q_s;
  fb.dq_s = s.dq_s;
  fb.joint_flags = s.joint_flags;
  fb.digital_inputs = s.digital_inputs;
  fb.ft.wrench_ft = s.ft.wrench_ft;
  fb.ft.counter = s.ft.counter;
  fb.ft.status = s.ft.status;
}

inline void toJointsCommand(const ArmOutputs& out, std::uint32_t sequence, JointsCommand& cmd) {
  cmd.sequence = sequence;
  cmd.c_js = out.c_js;
  cmd.q_sd = out.q_sd;
  cmd.dq_ff = out.dq_ff;
  cmd.features = out.features;
}

}  // namespace remedi::hal
