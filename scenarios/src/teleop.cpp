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
  const SetpointStatus& st = teleop.setpoint().status();
  couplings = st.couplings;
  refusals = st.refusals;
  last_sync_error_deg = st.sync_error * 180.0 / std::numbers::pi;
  const MasterSpec& spec = teleop.spec();
  force_overshoot_N = spec.regulate_force ? window_force_max_N - spec.regulation.target_force : 0.0;
  feedback_saturated_ticks = teleop.feedback().saturatedTicks();
  forward = teleop.channel().forwardStats();
  backward = teleop.channel().backwardStats();
}

TeleopDriver::TeleopDriver(const MasterSpec& spec, const Matrix3d& R_s_zero)
    : spec_(spec),
      channel_(spec.channel),
      setpoint_(R_s_zero, spec.setpoint),
      feedback_(spec.feedback) {
  hand_ = std::make_unique<ScriptedHand>(spec.keyframes, HandInterpolation::kQuintic);
  if (spec.regulate_force) {
    regulated_ = std::make_unique<ForceRegulatingHand>(*hand_, spec.regulation);
  }
}

const TeleopTick& TeleopDriver::step(double t, const Isometry3d& X_S0_P, const Vector3d& f_s_S0,
                                     bool remote_examination, ArmController& arm) {
  // docs/teleoperation.md, "One tick, in order".
  channel_.setLinkDown(t < outage_until_);
  const MasterSample& m =
      regulated_ ? regulated_->step(t, feedback_.force()) : hand_->step(t, feedback_.force());
  const MasterEnd& me = channel_.masterStep(t, m);
  feedback_.update(me.f_s, me.coupled);
  // The slave is coupled only in Remote Examination: after a Failure, a HOLD or any other
  // exit the setpoint may still hold its latch, but the arm no longer follows the master, and
  // the flag that goes back with f_s tells the device to render nothing.
  const bool slave_coupled = remote_examination && setpoint_.coupled();
  const SlaveEnd& se = channel_.slaveStep(t, f_s_S0, slave_coupled);
  if (remote_examination && !was_remote_) {
    setpoint_.reset(X_S0_P.translation(), X_S0_P.linear());  // a new examination: uncoupled
  }
  if (!remote_examination && was_remote_) setpoint_.reset();  // left it: decoupled
  was_remote_ = remote_examination;
  if (remote_examination) {
    setpoint_.update(se.master, X_S0_P.translation(), X_S0_P.linear());
    arm.setReference(setpoint_.x_d(), setpoint_.R_d());
  }
  arm.setMasterStatus(remote_examination && setpoint_.coupled(), se.fresh);
  tick_.pedal = m.pedal;
  tick_.coupled = remote_examination && setpoint_.coupled();
  tick_.f_feedback_M0 = feedback_.force();
  tick_.x_m = m.x_m;
  tick_.phi_m = m.phi_m;
  tick_.master_fresh = se.fresh;
  return tick_;
}

}  // namespace remedi::scenarios
