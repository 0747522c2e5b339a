#pragma once
// The PC's command as the joints' firmware takes it: what the simulated board, the emulator
// and the shadow's firmware twin each hand to JointFirmware::control every period.

#include "remedi/controller/joint_firmware.hpp"
#include "remedi/hal/joints_controller.hpp"

namespace remedi::hal {

/// The firmware's view of one JointsCommand (the same fields, nothing derived).
inline FirmwareCommand firmwareCommand(const JointsCommand& command) {
  FirmwareCommand c;
  c.c_js = command.c_js;
  c.q_sd = command.q_sd;
  c.dq_ff = command.dq_ff;
  c.features = command.features;
  c.sequence = command.sequence;
  return c;
}

}  // namespace remedi::hal
