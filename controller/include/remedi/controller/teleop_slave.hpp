// The PC side of teleoperation (paper sections 2 and 4), run by ArmController::step on the
// master messages that arrived this tick:
//   - the slave end of the channel: direct mode holds the newest x_m, x'_m, phi_m, pedal;
//     wave mode (Niemeyer & Slotine, per axis in M0, wave impedance b) decodes
//       x'_sd = (sqrt(2b) u_s - F_e) / (2b),  F_s = b x'_sd + F_e,  v_s = -F_e / sqrt(2b)
//     with u_s the energy-limited wave received and F_e = -f_s the force the probe exerts
//     on the patient (zero while not coupled), integrates x'_sd into x_m* and pulls it
//     slowly towards the master's delayed position (drift correction);
//   - the master-silent watchdog's input: whether a newer message arrived (`fresh`);
//   - the clutch-pedal setpoint, eqs (10)-(18) (setpoint.hpp), while the arm is in Remote
//     Examination;
//   - the PC's part of the force feedback: the reply carries f_s in M0 (wave mode: v_s)
//     and the coupled flag, and no force while not coupled. What the haptic device renders
//     from it (scale, the device's clamp) is the doctor's station's business.
// docs/teleoperation.md has the derivation, the tick order and the seam.
#pragma once

#include <cstdint>
#include <span>

#include "remedi/controller/master.hpp"
#include "remedi/controller/setpoint.hpp"
#include "remedi/controller/teleop_link.hpp"

namespace remedi {

/// The PC's end of the channel. The doctor's end must use the same mode, wave_impedance
/// and wave_hold_ticks.
struct SlaveChannelParams {
  ChannelMode mode = ChannelMode::kDirect;
  double wave_impedance = 20.0;   ///< b [N s/m]
  double drift_gain = 1.0;        ///< lambda of the drift correction [1/s]; 0 = off
  double drift_max_speed = 0.02;  ///< bound on the correction's speed [m/s]
  int wave_hold_ticks = 20;       ///< a wave is held at most this long without news [ticks]
  Matrix3d R_S0_M0 = Matrix3d::Identity();  ///< the slave's f_s goes to M0 with it
  /// Haptic device plausibility (issue 15): x_m may move between two fresh messages by at
  /// most max(hand_jump_floor, max_hand_speed x the senders' time between them); a larger
  /// step is no hand's motion but the device's encoder jumping (`haptic_jump`).
  double max_hand_speed = 2.0;     ///< [m/s]
  double hand_jump_floor = 0.005;  ///< [m]
};

/// What the slave end knows after a tick: the master as reconstructed, for eq (10).
struct SlaveEnd {
  MasterSample master;                      ///< x_m*, x'_m*, phi_m*, pedal* in M0
  Vector3d x_m_delayed = Vector3d::Zero();  ///< x_m of the newest message [m]
  bool fresh = false;                       ///< a newer master message arrived this tick
  bool received_any = false;
  std::int64_t silent_ticks = 0;  ///< ticks since the last fresh message (or the start)
  double age = 0.0;               ///< t - t_send of the newest message [s]
  /// A fresh message this tick had x_m step implausibly from the previous fresh one.
  bool master_jump = false;
  double master_step = 0.0;        ///< the largest such step this tick [m]
  double master_step_limit = 0.0;  ///< its bound [m]
};

/// The slave end's wave bookkeeping (M0) and energies [J].
struct SlaveWave {
  Vector3d u_s = Vector3d::Zero(), v_s = Vector3d::Zero(), F_s = Vector3d::Zero();
  Vector3d dx_sd = Vector3d::Zero();       ///< slave port velocity [m/s]
  Vector3d correction = Vector3d::Zero();  ///< drift correction velocity [m/s]
  double slave_port = 0.0;                 ///< sum of x'_sd . F_s dt: out of the channel
  double forward_out = 0.0;                ///< sum of |u_s|^2 / 2 dt
  double backward_sent = 0.0;              ///< sum of |v_s|^2 / 2 dt
  double correction_work = 0.0;  ///< sum of correction . F_e dt (outside the passive part)
};

class SlaveChannelEnd {
 public:
  /// Throws std::invalid_argument on bad parameters ("SlaveChannelParams: drift_gain: ...").
  SlaveChannelEnd(const SlaveChannelParams& params, double dt);

  /// One tick at t [s]: the master messages that arrived since the last tick, in arrival
  /// order (a stale one brings its wave's energy, nothing else), then the reply with f_s
  /// [N] (S0, taken to M0) and the coupled flag; while not coupled the reply carries zero
  /// force (and, in wave mode, F_e = 0). Allocation-free, never throws.
  const SlaveEnd& step(double t, std::span<const MasterMessage> arrived, const Vector3d& f_s_S0,
                       bool coupled);

  const SlaveEnd& state() const { return slave_; }
  const SlaveMessage& reply() const { return reply_; }  ///< to send back, this tick's
  const SlaveWave& wave() const { return wave_; }
  const SlaveChannelParams& params() const { return params_; }

 private:
  SlaveChannelParams params_;
  double dt_;
  MasterFrame frame_;
  SlaveEnd slave_;
  SlaveWave wave_;
  WaveReceiver rx_u_;
  SlaveMessage reply_;
  Vector3d x_star_ = Vector3d::Zero();  // the reconstructed x_m [m]
  bool x_star_valid_ = false;
  std::uint32_t newest_seq_ = 0, next_seq_ = 1;
  Vector3d last_x_m_ = Vector3d::Zero();  // x_m and t_send of the last fresh finite message
  double last_t_send_ = 0.0;
  bool have_last_x_m_ = false;
};

struct TeleopSlaveParams {
  SlaveChannelParams channel;
  SetpointParams setpoint;
};

/// The PC side's tick, for the arm: the reference while `remote`, the watchdog's inputs.
struct TeleopSlaveOutputs {
  bool remote = false;       ///< the arm follows the master: x_d, R_d are this tick's reference
  bool coupled = false;      ///< remote and the setpoint coupled (the reply's flag)
  bool fresh = false;        ///< a newer master message arrived (the master-silent watchdog)
  bool master_jump = false;  ///< the haptic device's x_m jumped this tick (SlaveEnd)
  double master_step = 0.0, master_step_limit = 0.0;  ///< [m]
};

class TeleopSlave {
 public:
  /// `R_s_zero`: the tip's orientation at q = 0 (FK), which eqs (16)-(17) need; dt the
  /// tick period [s]. Throws std::invalid_argument on bad parameters.
  TeleopSlave(const Matrix3d& R_s_zero, const TeleopSlaveParams& params, double dt);

  /// One tick at t [s], before the arm's mode runs: the master messages that arrived, and
  /// what the PC knew at the end of the last tick: the measured tip pose X_S0_P, the
  /// processed F/T force f_s [N] (S0) and whether the arm was in Remote Examination. Only
  /// there is the slave coupled (after a Failure or a HOLD the setpoint may still hold its
  /// latch, but the arm no longer follows); entering it resets the setpoint to the probe's
  /// pose (uncoupled), leaving it decouples. Allocation-free, never throws.
  const TeleopSlaveOutputs& step(double t, std::span<const MasterMessage> arrived,
                                 const Isometry3d& X_S0_P, const Vector3d& f_s_S0,
                                 bool remote_examination);

  const TeleopSlaveOutputs& outputs() const { return out_; }
  const Vector3d& x_d() const { return setpoint_.x_d(); }  ///< [m], S0
  const Matrix3d& R_d() const { return setpoint_.R_d(); }  ///< R_S0_d
  const SlaveMessage& reply() const { return channel_.reply(); }
  const Setpoint& setpoint() const { return setpoint_; }
  const SlaveChannelEnd& channel() const { return channel_; }

 private:
  SlaveChannelEnd channel_;
  Setpoint setpoint_;
  TeleopSlaveOutputs out_;
  bool was_remote_ = false;
};

}  // namespace remedi
