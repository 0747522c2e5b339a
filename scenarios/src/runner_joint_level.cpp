#include "remedi/scenarios/runner_joint_level.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "remedi/controller/joint_trajectory.hpp"

namespace remedi::scenarios {

void JointLevelDriver::Segment::eval(std::int64_t k, double& q, double& dq) const {
  // Elapsed time from tick counts, not by accumulation: exact and repeatable.
  const double t = static_cast<double>(k - k0) * kTickSeconds;
  switch (kind) {
    case Kind::kHold:
      q = q0;
      dq = 0.0;
      return;
    case Kind::kMove: {
      // Quintic: rest to rest, zero acceleration at both ends.
      const double tau = std::clamp(t / duration, 0.0, 1.0);
      const double s = quintic(tau);
      const double ds = quinticRate(tau) / duration;
      q = q0 + (q1 - q0) * s;
      dq = (tau > 0.0 && tau < 1.0) ? (q1 - q0) * ds : 0.0;
      return;
    }
    case Kind::kSine: {
      const double arg = omega * t + phase;
      q = q0 + amplitude * std::sin(arg);
      dq = amplitude * omega * std::cos(arg);
      return;
    }
  }
}

double JointLevelDriver::current(int joint, std::int64_t k) const {
  double q = 0.0, dq = 0.0;
  seg_[joint].eval(k, q, dq);
  return q;
}

void JointLevelDriver::start(const Scenario& sc) {
  features_ = features::kDefault;
  mode_ = sc.initial == InitialCondition::kQInitHomedEnabled ? JointSpaceCommand::kTrack
                                                             : JointSpaceCommand::kDrivesOff;
  for (int j = 0; j < kNumJoints; ++j) seg_[j] = Segment{Segment::Kind::kHold, 0, sc.q0[j]};
}

void JointLevelDriver::apply(const JointHoldEvent& e, std::int64_t k) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (e.joints & (1u << j)) seg_[j] = Segment{Segment::Kind::kHold, k, current(j, k)};
  }
}

void JointLevelDriver::apply(const JointMoveEvent& e, std::int64_t k) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (!(e.joints & (1u << j))) continue;
    Segment s{Segment::Kind::kMove, k, current(j, k)};
    s.q1 = e.relative ? s.q0 + e.q[j] : e.q[j];
    s.duration = e.duration_s;
    seg_[j] = s;
  }
}

void JointLevelDriver::apply(const JointSineEvent& e, std::int64_t k) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (!(e.joints & (1u << j))) continue;
    Segment s{Segment::Kind::kSine, k, e.around_current ? current(j, k) : e.center[j]};
    s.amplitude = e.amplitude[j];
    s.omega = 2.0 * std::numbers::pi * e.frequency_hz[j];
    s.phase = e.phase[j];
    seg_[j] = s;
  }
}

void JointLevelDriver::apply(const JointCommandEvent& e, std::int64_t k,
                             const hal::JointsState& state) {
  const bool was_tracking = tracking();
  mode_ = e.mode;
  // Entering Track from a mode without a reference: start from where the arm is, so the
  // switch is bumpless.
  if (tracking() && !was_tracking) {
    for (int j = 0; j < kNumJoints; ++j) seg_[j] = Segment{Segment::Kind::kHold, k, state.q_s[j]};
  }
}

void JointLevelDriver::apply(const FeaturesEvent& e) {
  auto set = [this](std::int8_t flag, std::uint8_t bit) {
    if (flag > 0) features_ = static_cast<std::uint8_t>(features_ | bit);
    if (flag == 0) features_ = static_cast<std::uint8_t>(features_ & ~bit);
  };
  set(e.friction_compensation, features::kFrictionCompensation);
  set(e.gravity_compensation, features::kGravityCompensation);
}

void JointLevelDriver::command(std::int64_t k, const hal::JointsState& state,
                               hal::JointsCommand& cmd) {
  cmd.c_js = mode_;
  cmd.features = features_;
  if (!tracking()) {
    // No reference: the board ignores q_sd; send where the arm is.
    cmd.q_sd = state.q_s;
    cmd.dq_ff.setZero();
    return;
  }
  for (int j = 0; j < kNumJoints; ++j) seg_[j].eval(k, cmd.q_sd[j], cmd.dq_ff[j]);
}

}  // namespace remedi::scenarios
