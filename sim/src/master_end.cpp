#include "remedi/sim/master_end.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "remedi/controller/param_check.hpp"
#include "remedi/sim/network.hpp"

namespace remedi::sim {

// The links' own fields (and dt) are checked by the DelayLines, as "ChannelParams: forward.loss".
const ChannelParams& checkChannelParams(const ChannelParams& p) {
  const std::string s = "ChannelParams: ";
  requireParam(std::isfinite(p.max_delay) && p.max_delay > 0.0 && p.max_delay <= 60.0,
               s + "max_delay", "in (0, 60] s", p.max_delay);
  requireParam(p.forward.latency + p.forward.jitter <= p.max_delay, s + "forward.latency + jitter",
               "<= max_delay", p.forward.latency + p.forward.jitter);
  requireParam(p.backward.latency + p.backward.jitter <= p.max_delay,
               s + "backward.latency + jitter", "<= max_delay",
               p.backward.latency + p.backward.jitter);
  requireParam(std::isfinite(p.wave_impedance) && p.wave_impedance > 0.0, s + "wave_impedance",
               "> 0 N s/m", p.wave_impedance);
  requireParam(std::isfinite(p.drift_gain) && p.drift_gain >= 0.0, s + "drift_gain", ">= 0 1/s",
               p.drift_gain);
  requireParam(std::isfinite(p.drift_max_speed) && p.drift_max_speed >= 0.0, s + "drift_max_speed",
               ">= 0 m/s", p.drift_max_speed);
  requireParam(p.wave_hold_ticks >= 0, s + "wave_hold_ticks", ">= 0", p.wave_hold_ticks);
  requireParam(p.feedback_timeout_ticks >= 0, s + "feedback_timeout_ticks", ">= 0",
               p.feedback_timeout_ticks);
  const auto m = static_cast<int>(p.mode);
  requireParam(m == 0 || m == 1, s + "mode", "direct or wave (0, 1)", m);
  return p;
}

MasterChannelEnd::MasterChannelEnd(const ChannelParams& params)
    : params_(checkChannelParams(params)) {
  // A fresh message may come as late as the jitter after the one before it.
  feedback_timeout_ = params_.feedback_timeout_ticks +
                      delayTicks(params_.backward, params_.backward.jitter, params_.dt) -
                      delayTicks(params_.backward, 0.0, params_.dt);
}

const MasterEnd& MasterChannelEnd::step(double t, std::span<const SlaveMessage> arrived,
                                        const MasterSample& m) {
  const double dt = params_.dt;
  const bool wave = params_.mode == ChannelMode::kWave;
  master_.fresh = false;
  for (const SlaveMessage& msg : arrived) {
    const bool fresh = msg.seq > newest_seq_;  // older than one already used: stale
    if (fresh) newest_seq_ = msg.seq;
    if (wave) rx_v_.arrive(msg.v, fresh, dt);
    if (!fresh) continue;
    f_back_ = msg.f_s;
    coupled_back_ = msg.coupled;
    master_.fresh = true;
    master_.received_any = true;
    master_.age = t - msg.t_send;
  }
  master_.silent_ticks = master_.fresh ? 0 : master_.silent_ticks + 1;
  // A slave that has said nothing for too long may have decoupled: unknown is not coupled.
  master_.timed_out = master_.received_any && master_.silent_ticks > feedback_timeout_;
  master_.coupled = coupled_back_ && !master_.timed_out;

  message_ = MasterMessage{};
  message_.seq = next_seq_++;
  message_.t_send = t;
  message_.x_m = m.x_m;
  message_.dx_m = m.dx_m;
  message_.phi_m = m.phi_m;
  message_.pedal = m.pedal;
  if (wave) {
    const double b = params_.wave_impedance, r = std::sqrt(2.0 * b);
    MasterWave& w = wave_;
    w.dx_m = m.dx_m.allFinite() ? m.dx_m : Vector3d::Zero();
    w.v_m = rx_v_.output(dt, params_.wave_hold_ticks);
    w.F_m = b * w.dx_m - r * w.v_m;
    w.u_m = r * w.dx_m - w.v_m;  // = (b x'_m + F_m) / sqrt(2b)
    w.master_port += w.dx_m.dot(w.F_m) * dt;
    w.forward_sent += 0.5 * dt * w.u_m.squaredNorm();
    w.backward_out += 0.5 * dt * w.v_m.squaredNorm();
    master_.f_s = -w.F_m;  // the channel pushes back on the hand with F_m
    message_.u = w.u_m;
  } else {
    master_.f_s = master_.timed_out ? Vector3d::Zero() : f_back_;
  }
  return master_;
}

}  // namespace remedi::sim
