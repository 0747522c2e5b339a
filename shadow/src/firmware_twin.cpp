#include "remedi/shadow/firmware_twin.hpp"

#include <cmath>
#include <utility>

#include "remedi/hal/firmware_command.hpp"

namespace remedi::shadow {

FirmwareTwin::FirmwareTwin(std::shared_ptr<const RobotModel> model, const FirmwareParams& params)
    : model_(std::move(model)), firmware_(*model_, params) {
  for (int j = 0; j < kNumJoints; ++j) {
    const auto J = static_cast<std::size_t>(j);
    cpr_[J] = params.joints[J].counts_per_rad;
    torque_limit_[J] = params.joints[J].torque_limit;
  }
}

void FirmwareTwin::sampleOf(const hal::JointsState& s) {
  // The board's angle is (counts - offset) / counts_per_rad: the twin's counts are that
  // integer (exactly recovered by rounding), its offsets zero; so its angles are the board's,
  // bit for bit, and so is its count-difference velocity.
  sample_.home_switches = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    const auto J = static_cast<std::size_t>(j);
    sample_.encoder_counts[J] = std::llround(s.q_s[j] * cpr_[J]);
    sample_.edge_counts[J] = 0;
    if (s.joint_flags[J] & joint_flags::kHomeSwitch) {
      sample_.home_switches |= static_cast<std::uint16_t>(1u << j);
    }
  }
  sample_.emergency_stop = s.input(digital_inputs::kEmergencyButton);
}

TwinStatus FirmwareTwin::step(const hal::JointsState& s0, const hal::JointsCommand& command,
                              const hal::JointsState& s1, Vector7d& predicted) {
  // The board says which command its demand comes from (its echo) and in which mode it ran
  // it: anything else (a command lost or applied twice on a link) is not this period's.
  if (s1.sequence_echo != command.sequence || s1.c_js != command.c_js) {
    synced_ = false;
    return TwinStatus::kNotSynced;
  }
  const FirmwareCommand c = hal::firmwareCommand(command);
  sampleOf(s0);
  if (!synced_) {
    // Hold keeps the angles of the moment the board entered it, which only a twin that saw
    // the transition knows: synchronise on a tracking period only.
    if (command.c_js != JointSpaceCommand::kTrack) return TwinStatus::kNotSynced;
    firmware_.setHomed(sample_, s0.q_s);
    firmware_.syncLoopState(s0.dq_s, Vector7d::Zero());
    firmware_.control(c, out_);
    if (firmware_.commandFaulted()) return TwinStatus::kNotSynced;
    // The integral after this period's update, back-solved from the measured demand (all
    // other terms are the measured state's and the command's): exact when unsaturated.
    Vector7d integral = firmware_.velocityIntegral();
    for (int j = 0; j < kNumJoints; ++j) {
      const double lim = torque_limit_[static_cast<std::size_t>(j)];
      if (!(std::abs(out_.tau_d[j]) < lim && std::abs(s1.tau_d[j]) < lim)) {
        return TwinStatus::kNotSynced;
      }
      integral[j] += s1.tau_d[j] - out_.tau_d[j];
    }
    firmware_.syncLoopState(s0.dq_s, integral);
    synced_ = true;
    syncs_ += 1;
    predicted = s1.tau_d;
    return TwinStatus::kSynced;
  }
  firmware_.sense(sample_);
  firmware_.control(c, out_);
  if (firmware_.commandFaulted()) {
    // The twin refused a command the board applied (it reports no fault): the limits'
    // history (the last reference) is not the board's; start over.
    synced_ = false;
    return TwinStatus::kNotSynced;
  }
  predicted = out_.tau_d;
  return TwinStatus::kCompared;
}

}  // namespace remedi::shadow
