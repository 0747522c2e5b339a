#include "remedi/controller/teleop_slave.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "remedi/controller/param_check.hpp"

namespace remedi {

namespace {

void check(bool ok, const char* what, const char* expected, double got) {
  requireParam(ok, "SlaveChannelParams", what, expected, got);
}

const SlaveChannelParams& checked(const SlaveChannelParams& p, double dt) {
  check(std::isfinite(p.wave_impedance) && p.wave_impedance > 0.0, "wave_impedance", "> 0 N s/m",
        p.wave_impedance);
  check(std::isfinite(p.drift_gain) && p.drift_gain >= 0.0, "drift_gain", ">= 0 1/s", p.drift_gain);
  check(std::isfinite(p.drift_max_speed) && p.drift_max_speed >= 0.0, "drift_max_speed", ">= 0 m/s",
        p.drift_max_speed);
  check(std::isfinite(p.max_hand_speed) && p.max_hand_speed > 0.0, "max_hand_speed", "> 0 m/s",
        p.max_hand_speed);
  check(std::isfinite(p.hand_jump_floor) && p.hand_jump_floor > 0.0, "hand_jump_floor", "> 0 m",
        p.hand_jump_floor);
  check(p.wave_hold_ticks >= 0, "wave_hold_ticks", ">= 0", p.wave_hold_ticks);
  const auto m = static_cast<int>(p.mode);
  check(m == 0 || m == 1, "mode", "direct or wave (0, 1)", m);
  check(std::isfinite(dt) && dt > 0.0, "dt", "> 0 s", dt);
  return p;
}

}  // namespace

SlaveChannelEnd::SlaveChannelEnd(const SlaveChannelParams& params, double dt)
    : params_(checked(params, dt)), dt_(dt), frame_(params.R_S0_M0) {}

const SlaveEnd& SlaveChannelEnd::step(double t, std::span<const MasterMessage> arrived,
                                      const Vector3d& f_s_S0, bool coupled) {
  const double dt = dt_;
  const bool wave = params_.mode == ChannelMode::kWave;
  slave_.fresh = false;
  slave_.master_jump = false;
  slave_.master_step = 0.0;
  slave_.master_step_limit = 0.0;
  for (const MasterMessage& msg : arrived) {
    const bool fresh = msg.seq > newest_seq_;  // older than one already used: stale
    if (fresh) newest_seq_ = msg.seq;
    if (wave) rx_u_.arrive(msg.u, fresh, dt);
    if (!fresh) continue;
    MasterSample& s = slave_.master;
    s.phi_m = msg.phi_m;
    s.pedal = msg.pedal;
    if (msg.x_m.allFinite()) {
      slave_.x_m_delayed = msg.x_m;
      // Plausibility of the haptic device: a step no hand makes in the senders' time
      // between the two samples (lost or delayed messages between them count).
      if (have_last_x_m_) {
        const double step = (msg.x_m - last_x_m_).norm();
        const double span = std::max(msg.t_send - last_t_send_, dt);
        const double limit = std::max(params_.hand_jump_floor, params_.max_hand_speed * span);
        if (step > limit && step > slave_.master_step) {
          slave_.master_jump = true;
          slave_.master_step = step;
          slave_.master_step_limit = limit;
        }
      }
      last_x_m_ = msg.x_m;
      last_t_send_ = msg.t_send;
      have_last_x_m_ = true;
    }
    if (!wave) {
      s.x_m = msg.x_m;
      s.dx_m = msg.dx_m;
    } else if (!x_star_valid_) {  // start where the master was (a NaN stays visible)
      s.x_m = msg.x_m;
      x_star_ = msg.x_m;
      x_star_valid_ = msg.x_m.allFinite();
    }
    slave_.fresh = true;
    slave_.received_any = true;
    slave_.age = t - msg.t_send;
  }
  slave_.silent_ticks = slave_.fresh ? 0 : slave_.silent_ticks + 1;

  const bool f_ok = f_s_S0.allFinite();
  const Vector3d f_M0 = f_ok ? frame_.toM0(f_s_S0) : Vector3d::Zero();
  reply_ = SlaveMessage{};
  reply_.seq = next_seq_++;
  reply_.t_send = t;
  reply_.f_s = coupled ? f_M0 : Vector3d::Zero();  // nothing to feel while not coupled
  reply_.coupled = coupled;
  if (wave) {
    const double b = params_.wave_impedance, r = std::sqrt(2.0 * b);
    SlaveWave& w = wave_;
    // The force the probe exerts on the patient; none while decoupled, so the
    // reconstruction follows the hand freely during clutching.
    const Vector3d F_e = coupled ? Vector3d(-f_M0) : Vector3d::Zero();
    w.u_s = rx_u_.output(dt, params_.wave_hold_ticks);
    w.dx_sd = (r * w.u_s - F_e) / (2.0 * b);
    w.F_s = b * w.dx_sd + F_e;  // matched: the damper b absorbs what would reflect
    w.v_s = -F_e / r;           // = (b x'_sd - F_s) / sqrt(2b)
    w.correction.setZero();
    if (x_star_valid_ && params_.drift_gain > 0.0) {
      w.correction = params_.drift_gain * (slave_.x_m_delayed - x_star_);
      const double n = w.correction.norm();
      if (n > params_.drift_max_speed) w.correction *= params_.drift_max_speed / n;
    }
    w.slave_port += w.dx_sd.dot(w.F_s) * dt;
    w.forward_out += 0.5 * dt * w.u_s.squaredNorm();
    w.backward_sent += 0.5 * dt * w.v_s.squaredNorm();
    w.correction_work += w.correction.dot(F_e) * dt;
    if (x_star_valid_) {  // x_m* of this tick, then integrate towards the next
      slave_.master.x_m = x_star_;
      slave_.master.dx_m = w.dx_sd + w.correction;
      x_star_ += dt * (w.dx_sd + w.correction);
    }
    reply_.v = w.v_s;
  }
  return slave_;
}

TeleopSlave::TeleopSlave(const Matrix3d& R_s_zero, const TeleopSlaveParams& params, double dt)
    : channel_(params.channel, dt), setpoint_(R_s_zero, params.setpoint) {}

const TeleopSlaveOutputs& TeleopSlave::step(double t, std::span<const MasterMessage> arrived,
                                            const Isometry3d& X_S0_P, const Vector3d& f_s_S0,
                                            bool remote_examination) {
  // docs/teleoperation.md, "One tick, in order": the reply carries the coupling of the
  // last tick, the setpoint then takes this tick's master sample.
  const bool remote = remote_examination;
  const SlaveEnd& se = channel_.step(t, arrived, f_s_S0, remote && setpoint_.coupled());
  if (remote && !was_remote_) {
    setpoint_.reset(X_S0_P.translation(), X_S0_P.linear());  // a new examination: uncoupled
  }
  if (!remote && was_remote_) setpoint_.reset();  // left it: decoupled
  was_remote_ = remote;
  if (remote) setpoint_.update(se.master, X_S0_P.translation(), X_S0_P.linear());
  out_.remote = remote;
  out_.coupled = remote && setpoint_.coupled();
  out_.fresh = se.fresh;
  out_.master_jump = se.master_jump;
  out_.master_step = se.master_step;
  out_.master_step_limit = se.master_step_limit;
  return out_;
}

}  // namespace remedi
