#include "remedi/controller/channel.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "remedi/controller/param_check.hpp"

namespace remedi {

namespace {

void check(bool ok, const std::string& what, const char* expected, double got) {
  if (!ok)
    throw std::invalid_argument(what + ": expected " + expected + ", got " + paramNumber(got));
}

// Ticks on the grid for a delay of d ticks: the first tick at or after the arrival (the
// tolerance absorbs the rounding of latency / dt, e.g. 0.1 / 0.001 = 100.00000000000001).
std::int64_t ceilTicks(double d) {
  return static_cast<std::int64_t>(std::ceil(d - 1e-9));
}

}  // namespace

template <class Message>
DelayLine<Message>::DelayLine(const LinkProfile& profile, double dt, const char* name,
                              int sends_per_tick)
    : profile_(profile), dt_(dt), rng_(profile.seed) {
  const std::string n(name);
  check(std::isfinite(dt) && dt > 0.0, n + ".dt", "> 0 s", dt);
  check(std::isfinite(profile.latency) && profile.latency >= 0.0, n + ".latency", ">= 0 s",
        profile.latency);
  check(std::isfinite(profile.jitter) && profile.jitter >= 0.0, n + ".jitter", ">= 0 s",
        profile.jitter);
  check(profile.loss >= 0.0 && profile.loss <= 1.0, n + ".loss", "in [0, 1]", profile.loss);
  check(sends_per_tick >= 1, n + ".sends_per_tick", ">= 1", sends_per_tick);
  // At most one message per send for each tick of the longest delay, plus the tick itself.
  const auto most = static_cast<std::size_t>(delayTicks(profile.jitter) + 2);
  ring_.resize(most * static_cast<std::size_t>(sends_per_tick));
}

template <class Message>
std::int64_t DelayLine<Message>::delayTicks(double j) const {
  return ceilTicks((profile_.latency + j) / dt_);
}

template class DelayLine<MasterMessage>;
template class DelayLine<SlaveMessage>;

const char* toString(ChannelMode m) {
  return m == ChannelMode::kWave ? "wave" : "direct";
}

namespace {

const ChannelParams& checked(const ChannelParams& p) {
  const std::string s = "ChannelParams: ";
  check(std::isfinite(p.max_delay) && p.max_delay > 0.0 && p.max_delay <= 60.0, s + "max_delay",
        "in (0, 60] s", p.max_delay);
  check(p.forward.latency + p.forward.jitter <= p.max_delay, s + "forward.latency + jitter",
        "<= max_delay", p.forward.latency + p.forward.jitter);
  check(p.backward.latency + p.backward.jitter <= p.max_delay, s + "backward.latency + jitter",
        "<= max_delay", p.backward.latency + p.backward.jitter);
  check(std::isfinite(p.wave_impedance) && p.wave_impedance > 0.0, s + "wave_impedance",
        "> 0 N s/m", p.wave_impedance);
  check(std::isfinite(p.drift_gain) && p.drift_gain >= 0.0, s + "drift_gain", ">= 0 1/s",
        p.drift_gain);
  check(std::isfinite(p.drift_max_speed) && p.drift_max_speed >= 0.0, s + "drift_max_speed",
        ">= 0 m/s", p.drift_max_speed);
  check(p.wave_hold_ticks >= 0, s + "wave_hold_ticks", ">= 0", p.wave_hold_ticks);
  check(p.feedback_timeout_ticks >= 0, s + "feedback_timeout_ticks", ">= 0",
        p.feedback_timeout_ticks);
  const auto m = static_cast<int>(p.mode);
  check(m == 0 || m == 1, s + "mode", "direct or wave (0, 1)", m);
  return p;
}

}  // namespace

Channel::Channel(const ChannelParams& params)
    : params_(checked(params)),
      frame_(params.R_S0_M0),
      forward_(params.forward, params.dt, "ChannelParams: forward"),
      backward_(params.backward, params.dt, "ChannelParams: backward") {
  // A fresh message may come as late as the jitter after the one before it.
  feedback_timeout_ = params_.feedback_timeout_ticks +
                      backward_.delayTicks(params_.backward.jitter) - backward_.delayTicks(0.0);
}

std::int64_t Channel::tickOf(double t) const {
  return std::llround(t / params_.dt);
}

void Channel::WaveReceiver::arrive(const Vector3d& w, bool fresh, double dt) {
  budget += 0.5 * dt * w.cwiseAbs2();  // every arrival brings its energy, fresh or not
  if (fresh) {
    held = w;
    age = 0;
  }
}

Vector3d Channel::WaveReceiver::output(double dt, int hold_ticks) {
  if (age > hold_ticks) held.setZero();  // no news for too long: no wave at all
  ++age;
  Vector3d out = held;
  for (int i = 0; i < 3; ++i) {
    const double e = 0.5 * dt * held[i] * held[i];
    if (e <= budget[i]) {
      budget[i] -= e;
    } else {  // not enough energy arrived for a full hold: scale down to what did
      out[i] = held[i] * std::sqrt(budget[i] / e);
      budget[i] = 0.0;
    }
  }
  return out;
}

const MasterEnd& Channel::masterStep(double t, const MasterSample& m) {
  const std::int64_t tick = tickOf(t);
  const double dt = params_.dt;
  const bool wave = params_.mode == ChannelMode::kWave;
  master_.fresh = false;
  backward_.deliver(tick, [&](const SlaveMessage& msg, bool fresh, std::int64_t) {
    if (wave) rx_v_.arrive(msg.v, fresh, dt);
    if (!fresh) return;
    f_back_ = msg.f_s;
    coupled_back_ = msg.coupled;
    master_.fresh = true;
    master_.received_any = true;
    master_.age = t - msg.t_send;
  });
  master_.silent_ticks = master_.fresh ? 0 : master_.silent_ticks + 1;
  // A slave that has said nothing for too long may have decoupled: unknown is not coupled.
  master_.timed_out = master_.received_any && master_.silent_ticks > feedback_timeout_;
  master_.coupled = coupled_back_ && !master_.timed_out;

  MasterMessage out;
  out.x_m = m.x_m;
  out.dx_m = m.dx_m;
  out.phi_m = m.phi_m;
  out.pedal = m.pedal;
  if (wave) {
    const double b = params_.wave_impedance, r = std::sqrt(2.0 * b);
    WaveState& w = wave_;
    w.dx_m = m.dx_m.allFinite() ? m.dx_m : Vector3d::Zero();
    w.v_m = rx_v_.output(dt, params_.wave_hold_ticks);
    w.F_m = b * w.dx_m - r * w.v_m;
    w.u_m = r * w.dx_m - w.v_m;  // = (b x'_m + F_m) / sqrt(2b)
    w.master_port += w.dx_m.dot(w.F_m) * dt;
    w.forward_sent += 0.5 * dt * w.u_m.squaredNorm();
    w.backward_out += 0.5 * dt * w.v_m.squaredNorm();
    master_.f_s = -w.F_m;  // the channel pushes back on the hand with F_m
    out.u = w.u_m;
  } else {
    master_.f_s = master_.timed_out ? Vector3d::Zero() : f_back_;
  }
  forward_.send(out, tick, t);
  return master_;
}

const SlaveEnd& Channel::slaveStep(double t, const Vector3d& f_s_S0, bool coupled) {
  const std::int64_t tick = tickOf(t);
  const double dt = params_.dt;
  const bool wave = params_.mode == ChannelMode::kWave;
  slave_.fresh = false;
  forward_.deliver(tick, [&](const MasterMessage& msg, bool fresh, std::int64_t) {
    if (wave) rx_u_.arrive(msg.u, fresh, dt);
    if (!fresh) return;
    MasterSample& s = slave_.master;
    s.phi_m = msg.phi_m;
    s.pedal = msg.pedal;
    if (msg.x_m.allFinite()) slave_.x_m_delayed = msg.x_m;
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
  });
  slave_.silent_ticks = slave_.fresh ? 0 : slave_.silent_ticks + 1;

  const bool f_ok = f_s_S0.allFinite();
  const Vector3d f_M0 = f_ok ? frame_.toM0(f_s_S0) : Vector3d::Zero();
  SlaveMessage out;
  out.f_s = coupled ? f_M0 : Vector3d::Zero();  // nothing to feel while not coupled
  out.coupled = coupled;
  if (wave) {
    const double b = params_.wave_impedance, r = std::sqrt(2.0 * b);
    WaveState& w = wave_;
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
    out.v = w.v_s;
  }
  backward_.send(out, tick, t);
  return slave_;
}

}  // namespace remedi
