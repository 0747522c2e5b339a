#include "remedi/scenarios/teleop.hpp"

#include <numbers>

#include "remedi/scenarios/scenario.hpp"

namespace remedi::scenarios {
void TeleopMetrics::accumulate(double t, const MasterSpec& spec, const TeleopDriver& teleop,
                               const Vector3d& tip_S0, const Vector3d& fc_S0) {
  const TeleopTick& tk = teleop.tick();
  if (tk.coupled) coupled_s += kTickSeconds;
  const double f = fc_S0.allFinite() ? fc_S0.norm() : 0.0;
  contact_force_max_N = std::max(contact_force_max_N, f);
  if (t < from || t > until) return;
  const Vector3d n = spec.regulate_force ? spec.regulation.push_dir_M0 : Vector3d(0, 0, -1);
  const int h = t < 0.5 * (from + until) ? 0 : 1;
  window_force_max_N = std::max(window_force_max_N, f);
  force_min_N[h] = std::min(force_min_N[h], f);
  force_max_N[h] = std::max(force_max_N[h], f);
  const double s = tip_S0.dot(n), m = tk.x_m.dot(n);
  slave_min_m[h] = std::min(slave_min_m[h], s);
  slave_max_m[h] = std::max(slave_max_m[h], s);
  master_min_m[h] = std::min(master_min_m[h], m);
  master_max_m[h] = std::max(master_max_m[h], m);
}

void TeleopMetrics::finish(const TeleopDriver& teleop) {
  if (const Setpoint* sp = teleop.setpoint()) {
    const SetpointStatus& st = sp->status();
    couplings = st.couplings;
    refusals = st.refusals;
    last_sync_error_deg = st.sync_error * 180.0 / std::numbers::pi;
  }
  const MasterSpec& spec = teleop.spec();
  force_overshoot_N = spec.regulate_force ? window_force_max_N - spec.regulation.target_force : 0.0;
  feedback_saturated_ticks = teleop.feedback().saturatedTicks();
  forward = teleop.network().forwardStats();
  backward = teleop.network().backwardStats();
}

TeleopDriver::TeleopDriver(const MasterSpec& spec) : TeleopDriver(spec, nullptr) {}

TeleopDriver::TeleopDriver(const MasterSpec& spec, hal::mlink::MasterLinkArm* remote)
    : spec_(spec), network_(spec.channel), feedback_(spec.feedback), remote_(remote) {
  hand_ = std::make_unique<sim::ScriptedHand>(spec.keyframes, sim::HandInterpolation::kQuintic);
  if (spec.regulate_force) {
    regulated_ = std::make_unique<sim::ForceRegulatingHand>(*hand_, spec.regulation);
  }
}

std::span<const MasterMessage> TeleopDriver::toArm(double t) {
  if (remote_) {  // the doctor's station over the network: what the link accepted
    const std::span<const MasterMessage> arrived = remote_->poll(t);
    if (t < outage_until_) return {};  // a `link` event: every message lost
    for (const MasterMessage& m : arrived) {
      if (m.seq < newest_seq_) continue;
      newest_seq_ = m.seq;
      tick_.pedal = m.pedal;
      tick_.x_m = m.x_m;
      tick_.phi_m = m.phi_m;
    }
    return arrived;
  }
  // docs/teleoperation.md, "One tick, in order".
  network_.setLinkDown(t < outage_until_);
  const MasterSample& hand =
      regulated_ ? regulated_->step(t, feedback_.force()) : hand_->step(t, feedback_.force());
  // The device reports where its encoders say the dummy is: the hand, plus a haptic_jump.
  const MasterSample* reported = &hand;
  if (haptic_jumped_) {
    device_ = hand;
    device_.x_m += haptic_offset_;
    reported = &device_;
  }
  const MasterSample& m = *reported;
  const sim::MasterEnd& me = network_.masterStep(t, m);
  feedback_.update(me.f_s, me.coupled);
  tick_.pedal = m.pedal;
  tick_.f_feedback_M0 = feedback_.force();
  tick_.x_m = m.x_m;
  tick_.phi_m = m.phi_m;
  return network_.toSlave(t);
}

const TeleopTick& TeleopDriver::fromArm(double t, const TeleopSlave& pc) {
  pc_ = &pc;
  if (remote_) {
    if (t >= outage_until_) remote_->send(pc.reply());
    tick_.f_feedback_M0 = pc.reply().f_s;
  } else {
    network_.fromSlave(t, pc.reply());
  }
  tick_.coupled = pc.outputs().coupled;
  tick_.master_fresh = pc.outputs().fresh;
  return tick_;
}

const ArmOutputs& TeleopDriver::step(double t, const ArmFeedback& fb, ArmController& arm) {
  arrived_ = toArm(t);
  const ArmOutputs& out = arm.step(t, fb, arrived_);
  if (const TeleopSlave* pc = arm.teleop()) fromArm(t, *pc);
  const bool silent = out.fault.code == FaultCode::kMasterSilent;
  if (silent && !master_silent_) ++watchdog_trips_;
  master_silent_ = silent;
  return out;
}

}  // namespace remedi::scenarios
