// The PC side of teleoperation (controller/teleop_slave.hpp) fed with hand-made master
// messages, as a network would deliver them. The oracles are independent of the code: the
// position setpoint of eq (10) in closed form, the wave-variable relations of the matched
// slave end (Niemeyer & Slotine) and their integral, the hold and energy bounds as stated,
// the frame rotation of f_s, and, through ArmController::step, the monitoring's
// master-silent timeout as its parameter defines it.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "remedi/controller/arm_controller.hpp"
#include "remedi/controller/kinematics.hpp"
#include "remedi/controller/teleop_slave.hpp"
#include "remedi/scenarios/arm_params_yaml.hpp"
#include "support/alloc_counter.hpp"
#include "support/mujoco_fixture.hpp"  // projectPath

using namespace remedi;
using Catch::Matchers::Contains;

namespace {

constexpr double kDt = 0.001;
constexpr double kPi = std::numbers::pi;

Matrix3d Rz(double a) {
  return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix();
}

Isometry3d pose(const Vector3d& x, const Matrix3d& R) {
  Isometry3d X = Isometry3d::Identity();
  X.translation() = x;
  X.linear() = R;
  return X;
}

/// The master message of tick k: seq k + 1, sent at k dt.
MasterMessage message(int k, const Vector3d& x_m, bool pedal) {
  MasterMessage m;
  m.seq = static_cast<std::uint32_t>(k + 1);
  m.t_send = k * kDt;
  m.x_m = x_m;
  m.pedal = pedal;
  return m;
}

}  // namespace

TEST_CASE("Eq (10) through the PC side: x_d = x_sl + s R_S0_M0 (x_m - x_ml), f_s back in M0") {
  const Matrix3d R = Rz(kPi / 2);  // the doctor's desk turned by 90 deg
  TeleopSlaveParams p;
  p.channel.R_S0_M0 = R;
  p.setpoint.R_S0_M0 = R;
  p.setpoint.motion_scale = 0.5;
  const Matrix3d R_s0 = Eigen::AngleAxisd(kPi, Vector3d::UnitX()).toRotationMatrix();
  TeleopSlave pc(R_s0, p, kDt);
  const Isometry3d X = pose(Vector3d(0.5, -0.1, 0.3), R_s0 * Rz(0.2));
  const Vector3d f_S0(1.0, 2.0, -3.0);
  const Vector3d x0(0.01, 0.02, 0.03), v(0.05, -0.02, 0.01);  // the dummy [m], [m/s] in M0
  const int k_press = 10;
  for (int k = 0; k < 200; ++k) {
    const Vector3d x_m = x0 + v * (k * kDt);
    const MasterMessage msg = message(k, x_m, k >= k_press);
    const TeleopSlaveOutputs& o = pc.step(k * kDt, {&msg, 1}, X, f_S0, true);
    INFO("tick " << k);
    REQUIRE(o.fresh);
    REQUIRE(o.remote);
    REQUIRE(o.coupled == (k >= k_press));
    // The reply carries the coupling of the tick before: the force only once coupled.
    const SlaveMessage& r = pc.reply();
    CHECK(r.seq == static_cast<std::uint32_t>(k + 1));
    CHECK(r.t_send == k * kDt);
    CHECK(r.coupled == (k > k_press));
    if (k > k_press) {
      CHECK((r.f_s - R.transpose() * f_S0).norm() < 1e-15);
    } else {
      CHECK(r.f_s == Vector3d::Zero());
    }
    // Held at the probe's pose until the press (x_sl = the held reference), then eq (10);
    // the dummy does not turn, so the incremental R_d stays R_sl.
    const Vector3d x_ml = x0 + v * (k_press * kDt);
    const Vector3d expected =
        k < k_press ? X.translation() : Vector3d(X.translation() + 0.5 * R * (x_m - x_ml));
    CHECK((pc.x_d() - expected).norm() < 1e-15);
    CHECK((pc.R_d() - X.linear()).cwiseAbs().maxCoeff() < 1e-15);
  }
}

TEST_CASE("Only a newer message is used - a stale or missing one counts as silence") {
  TeleopSlave pc(Matrix3d::Identity(), TeleopSlaveParams{}, kDt);
  const Isometry3d X = pose(Vector3d(0.4, 0.0, 0.2), Matrix3d::Identity());
  const MasterMessage newer = message(9, Vector3d(0.1, 0, 0), false);
  const MasterMessage older = message(4, Vector3d(0.9, 0, 0), false);
  const MasterMessage both[2] = {newer, older};  // reordered: the older one arrives last
  pc.step(0.0, both, X, Vector3d::Zero(), false);
  CHECK(pc.outputs().fresh);
  CHECK(pc.channel().state().master.x_m == newer.x_m);
  CHECK(pc.channel().state().age == Approx(-9 * kDt));
  pc.step(kDt, {&older, 1}, X, Vector3d::Zero(), false);
  CHECK_FALSE(pc.outputs().fresh);
  CHECK(pc.channel().state().master.x_m == newer.x_m);
  for (int k = 2; k < 7; ++k) pc.step(k * kDt, {}, X, Vector3d::Zero(), false);
  CHECK(pc.channel().state().silent_ticks == 6);
  CHECK_FALSE(pc.outputs().fresh);
}

TEST_CASE("Remote Examination gates the coupling - a pedal held on entry must be pressed again") {
  TeleopSlave pc(Matrix3d::Identity(), TeleopSlaveParams{}, kDt);
  const Isometry3d X = pose(Vector3d(0.4, 0.1, 0.2), Matrix3d::Identity());
  const Vector3d f(0.0, 0.0, 5.0);
  int k = 0;
  auto tick = [&](bool pedal, bool remote) {
    const MasterMessage m = message(k, Vector3d::Zero(), pedal);
    const TeleopSlaveOutputs& o = pc.step(k * kDt, {&m, 1}, X, f, remote);
    ++k;
    return o.coupled;
  };
  for (int i = 0; i < 5; ++i) CHECK_FALSE(tick(i >= 2, false));  // not remote: never
  CHECK(pc.reply().f_s == Vector3d::Zero());
  for (int i = 0; i < 5; ++i) CHECK_FALSE(tick(true, true));  // held down on entry: refused
  CHECK((pc.x_d() - X.translation()).norm() == 0.0);
  CHECK_FALSE(tick(false, true));
  CHECK(tick(true, true));  // released and pressed: coupled
  CHECK_FALSE(pc.reply().coupled);
  CHECK(tick(true, true));
  CHECK(pc.reply().coupled);
  CHECK(pc.reply().f_s == f);
  CHECK_FALSE(tick(true, false));   // left Remote Examination (a Failure): decoupled...
  CHECK_FALSE(pc.reply().coupled);  // ...and the reply says so at once
  CHECK(pc.reply().f_s == Vector3d::Zero());
  CHECK_FALSE(pc.setpoint().coupled());
}

TEST_CASE("Wave mode: the matched slave end's relations and x_m* in closed form") {
  // Per axis, with F_e = -R^T f_s the force on the patient (M0) while coupled:
  //   x'_sd = (sqrt(2b) u_s - F_e) / (2b),  v_s = -F_e / sqrt(2b),
  // and x_m*(k) = x_m(first message) + dt sum_{j<k} x'_sd(j) with the drift correction off.
  SlaveChannelParams p;
  p.mode = ChannelMode::kWave;
  p.wave_impedance = 30.0;
  p.drift_gain = 0.0;
  p.R_S0_M0 = Rz(0.3);
  SlaveChannelEnd end(p, kDt);
  const double b = p.wave_impedance, r = std::sqrt(2.0 * b);
  const Vector3d x_first(0.1, 0.2, 0.3);
  Vector3d x_star = x_first;
  double worst_v = 0.0, worst_dx = 0.0, worst_x = 0.0;
  for (int k = 0; k < 500; ++k) {
    MasterMessage m = message(k, x_first + Vector3d(0.001 * k, 0, 0), true);
    m.u = Vector3d(std::sin(0.01 * k), 0.5 * std::cos(0.02 * k), 0.3);
    const Vector3d f_S0(2.0 * std::sin(0.005 * k), 1.0, -4.0);
    const bool coupled = k % 100 < 70;
    const SlaveEnd& se = end.step(k * kDt, {&m, 1}, f_S0, coupled);
    const Vector3d F_e = coupled ? Vector3d(-p.R_S0_M0.transpose() * f_S0) : Vector3d::Zero();
    const Vector3d dx_sd = (r * m.u - F_e) / (2.0 * b);
    worst_x = std::max(worst_x, (se.master.x_m - x_star).norm());
    worst_dx = std::max(worst_dx, (se.master.dx_m - dx_sd).norm());
    worst_v = std::max(worst_v, (end.reply().v - (-F_e / r)).norm());
    CHECK(end.reply().f_s == (coupled ? Vector3d(-F_e) : Vector3d::Zero()));
    x_star += kDt * dx_sd;
  }
  // The budget holds each wave's own energy; rounding may trim a wave by an ulp or two.
  CHECK(worst_dx < 1e-12);
  CHECK(worst_x < 1e-12);
  CHECK(worst_v < 1e-15);
}

TEST_CASE("Wave mode: a wave is held at most wave_hold_ticks, with no more energy than came") {
  SlaveChannelParams p;
  p.mode = ChannelMode::kWave;
  p.wave_hold_ticks = 3;
  p.drift_gain = 0.0;
  const double r = std::sqrt(2.0 * p.wave_impedance);
  {
    // One fresh wave, then stale ones full of energy: the fresh one is output on its own
    // tick and wave_hold_ticks more, then nothing.
    SlaveChannelEnd end(p, kDt);
    MasterMessage fresh = message(10, Vector3d::Zero(), false);
    fresh.u = Vector3d(0.2, 0.0, 0.0);
    end.step(0.0, {&fresh, 1}, Vector3d::Zero(), false);
    for (int k = 1; k < 8; ++k) {
      MasterMessage stale = message(k, Vector3d::Zero(), false);
      stale.u = Vector3d(5.0, 0.0, 0.0);
      end.step(k * kDt, {&stale, 1}, Vector3d::Zero(), false);
      INFO("tick " << k);
      CHECK(end.wave().u_s.x() == (k <= 3 ? Approx(0.2).epsilon(1e-12) : Approx(0.0)));
      CHECK(end.wave().dx_sd.x() == Approx(r * end.wave().u_s.x() / (2.0 * p.wave_impedance)));
    }
  }
  {
    // A big wave, then silence: its energy is spent on its own tick, the hold gets none.
    SlaveChannelEnd end(p, kDt);
    MasterMessage m = message(0, Vector3d::Zero(), false);
    m.u = Vector3d(0.0, -1.5, 0.0);
    double arrived = 0.5 * kDt * m.u.squaredNorm();
    end.step(0.0, {&m, 1}, Vector3d::Zero(), false);
    CHECK(end.wave().u_s.y() == Approx(-1.5).epsilon(1e-12));
    for (int k = 1; k < 6; ++k) {
      end.step(k * kDt, {}, Vector3d::Zero(), false);
      CHECK(std::abs(end.wave().u_s.y()) < 1e-6);
    }
    CHECK(end.wave().forward_out <= arrived * (1.0 + 1e-15));
    // Reordered arrivals: whatever their order, what leaves is at most what came.
    SlaveChannelEnd mixed(p, kDt);
    arrived = 0.0;
    const int order[] = {3, 1, 2, 7, 5, 4, 6, 9, 8, 12, 10, 11};
    for (int k = 0; k < 12; ++k) {
      MasterMessage w = message(order[k], Vector3d::Zero(), false);
      w.u = Vector3d(0.1 * order[k], -0.05 * order[k], 0.02);
      arrived += 0.5 * kDt * w.u.squaredNorm();
      mixed.step(k * kDt, {&w, 1}, Vector3d::Zero(), false);
      REQUIRE(mixed.wave().forward_out <= arrived * (1.0 + 1e-15));
    }
  }
}

TEST_CASE("The PC side rejects bad parameters and allocates nothing in its tick") {
  SlaveChannelParams bad;
  bad.wave_impedance = 0.0;
  CHECK_THROWS_WITH(SlaveChannelEnd(bad, kDt),
                    Contains("SlaveChannelParams: wave_impedance: expected > 0 N s/m, got 0"));
  bad = SlaveChannelParams{};
  bad.drift_gain = -1.0;
  CHECK_THROWS_WITH(SlaveChannelEnd(bad, kDt), Contains("SlaveChannelParams: drift_gain"));
  CHECK_THROWS_WITH(SlaveChannelEnd(SlaveChannelParams{}, 0.0),
                    Contains("SlaveChannelParams: dt: expected > 0 s, got 0"));
  TeleopSlaveParams p;
  p.setpoint.motion_scale = 0.0;
  CHECK_THROWS_WITH(TeleopSlave(Matrix3d::Identity(), p, kDt), Contains("SetpointParams"));

  for (const ChannelMode mode : {ChannelMode::kDirect, ChannelMode::kWave}) {
    TeleopSlaveParams q;
    q.channel.mode = mode;
    TeleopSlave pc(Matrix3d::Identity(), q, kDt);
    const Isometry3d X = pose(Vector3d(0.4, 0.0, 0.2), Matrix3d::Identity());
    MasterMessage two[2];
    Vector3d sum = Vector3d::Zero();
    test::AllocationCounter counter;
    for (int k = 0; k < 2000; ++k) {
      two[0] = message(k, Vector3d(1e-5 * k, 0, 0), k > 100);
      two[0].u = Vector3d(0.01, 0.0, 0.0);
      two[1] = two[0];  // a duplicate: stale
      const std::size_t n = k % 3 == 0 ? 0 : (k % 3 == 1 ? 1 : 2);
      pc.step(k * kDt, {two, n}, X, Vector3d(0, 0, 3), k > 50);
      sum += pc.x_d() + pc.reply().f_s + pc.reply().v;
    }
    CHECK(counter.count() == 0);
    CHECK(sum.allFinite());
  }
}

TEST_CASE(
    "ArmController::step takes the master messages: the reference, the reply, and "
    "master_silent after master_timeout_ticks") {
  const RobotModel model = RobotModel::fromUrdfFile(test::projectPath("models/remedi_arm.urdf"));
  ArmControllerParams params;
  params.arm = scenarios::loadArmParams(test::projectPath("models/arm_params.yaml"));
  params.ik.q_posture = params.arm.q_init;
  ArmController arm(model, params);
  TeleopSlaveParams tp;
  tp.setpoint.motion_scale = 1.0;
  arm.enableTeleoperation(tp);
  REQUIRE(arm.teleop() != nullptr);

  ArmFeedback fb;
  fb.fresh = true;
  fb.q_s = params.arm.q_init;
  for (auto& f : fb.joint_flags) f = joint_flags::kHomed;
  arm.startIn(ArmState::kRemoteExamination, fb);
  KinematicsData kin;
  forwardKinematics(model, fb.q_s, kin);
  const Vector3d x_probe = kin.X_S0_P.translation();

  const Vector3d x0(0.0, 0.0, 0.0), v(0.02, 0.0, -0.01);  // the dummy [m], [m/s]
  const int k_press = 20, k_silent = 200;
  const int timeout = params.monitoring.master_timeout_ticks;
  int k_fault = -1;
  for (int k = 0; k < k_silent + timeout + 50; ++k) {
    const double t = k * kDt;
    ++fb.ft.counter;  // a live sensor: new samples with a little noise
    fb.ft.wrench_ft[2] = 1e-3 * std::sin(0.7 * k);
    const MasterMessage m = message(k, x0 + v * (std::min(k, k_silent) * kDt), k >= k_press);
    const std::size_t n = k < k_silent ? 1 : 0;  // then the master falls silent
    const ArmOutputs& out = arm.step(t, fb, {&m, n});
    fb.q_s = out.q_sd;  // an ideal arm: where it was told to be
    if (k_fault < 0 && out.fault.active()) {
      k_fault = k;
      CHECK(out.fault.code == FaultCode::kMasterSilent);
    }
    if (k >= 1 && k < k_silent) {  // the state is Remote Examination from tick 0's step on
      INFO("tick " << k);
      REQUIRE(out.state == ArmState::kRemoteExamination);
      const Vector3d x_ml = x0 + v * (k_press * kDt);
      const Vector3d expected =
          k < k_press ? x_probe : Vector3d(x_probe + (x0 + v * (k * kDt) - x_ml));
      REQUIRE((out.x_d - expected).norm() < 1e-12);
      REQUIRE(arm.teleop()->reply().coupled == (k > k_press));
    }
  }
  // Silent from tick k_silent on, coupled: the count passes the timeout on the
  // (timeout + 1)-th silent tick.
  CHECK(k_fault == k_silent + timeout);
}

TEST_CASE(
    "Haptic plausibility: x_m may step by max(hand_jump_floor, max_hand_speed x the senders' "
    "time), a larger step is master_jump") {
  SlaveChannelParams p;  // 2 m/s, 5 mm
  SlaveChannelEnd ch(p, kDt);
  const Vector3d f = Vector3d::Zero();
  Vector3d x(0.1, 0.0, 0.0);
  int k = 0;
  auto send = [&](const Vector3d& x_m, int ticks_later = 1) {
    k += ticks_later;
    const MasterMessage m = message(k, x_m, true);
    return ch.step(k * kDt, {&m, 1}, f, true);
  };
  CHECK_FALSE(send(x).master_jump);  // the first sample: nothing to compare with
  // A hand at 1.9 m/s steps 1.9 mm per ms, within the 5 mm floor: never a jump.
  for (int i = 0; i < 50; ++i) {
    x.x() += 0.0019;
    REQUIRE_FALSE(send(x).master_jump);
  }
  // 4.9 mm in one tick: within the floor; 5.1 mm: beyond it (2 m/s x 1 ms = 2 mm < 5 mm).
  x.y() += 0.0049;
  CHECK_FALSE(send(x).master_jump);
  x.y() += 0.0051;
  const SlaveEnd& s = send(x);
  CHECK(s.master_jump);
  CHECK(s.master_step == Approx(0.0051).epsilon(1e-9));
  CHECK(s.master_step_limit == Approx(0.005).epsilon(1e-12));
  CHECK_FALSE(send(x).master_jump);  // the device stays where it jumped: no new step
  // After 10 lost messages (the senders' clocks 11 ms apart) a hand may have moved
  // 2 m/s x 11 ms = 22 mm: 21 mm is a hand, 23 mm a jump.
  x.z() += 0.021;
  CHECK_FALSE(send(x, 11).master_jump);
  x.z() += 0.023;
  const SlaveEnd& late = send(x, 11);
  CHECK(late.master_jump);
  CHECK(late.master_step_limit == Approx(0.022).epsilon(1e-9));
  // A stale message (older sequence) is not compared: only fresh samples count.
  MasterMessage stale = message(k - 5, Vector3d(5.0, 5.0, 5.0), true);
  CHECK_FALSE(ch.step((k + 1) * kDt, {&stale, 1}, f, true).master_jump);
  CHECK_FALSE(send(x).master_jump);

  SlaveChannelParams bad;
  bad.max_hand_speed = 0.0;
  CHECK_THROWS_WITH(SlaveChannelEnd(bad, kDt),
                    Contains("SlaveChannelParams: max_hand_speed: expected > 0 m/s, got 0"));
  bad = SlaveChannelParams{};
  bad.hand_jump_floor = -1.0;
  CHECK_THROWS_WITH(SlaveChannelEnd(bad, kDt), Contains("SlaveChannelParams: hand_jump_floor"));
}

TEST_CASE(
    "ArmController::step: a jump of the master's x_m in Remote Examination is haptic_jump, "
    "Failure with drives off in that tick, x_sd not moved towards the jump") {
  const RobotModel model = RobotModel::fromUrdfFile(test::projectPath("models/remedi_arm.urdf"));
  ArmControllerParams params;
  params.arm = scenarios::loadArmParams(test::projectPath("models/arm_params.yaml"));
  params.ik.q_posture = params.arm.q_init;
  ArmController arm(model, params);
  TeleopSlaveParams tp;
  tp.setpoint.motion_scale = 1.0;
  arm.enableTeleoperation(tp);

  ArmFeedback fb;
  fb.fresh = true;
  fb.q_s = params.arm.q_init;
  for (auto& f : fb.joint_flags) f = joint_flags::kHomed;
  arm.startIn(ArmState::kRemoteExamination, fb);
  const Vector3d v(0.02, 0.0, 0.0);  // the hand [m/s]
  const int k_press = 20, k_jump = 200;
  const Vector3d jump(0.04, 0.0, 0.0);
  for (int k = 0; k < k_jump + 20; ++k) {
    ++fb.ft.counter;
    fb.ft.wrench_ft[2] = 1e-3 * std::sin(0.7 * k);
    const Vector3d x_m = v * (k * kDt) + (k >= k_jump ? jump : Vector3d::Zero());
    const MasterMessage m = message(k, x_m, k >= k_press);
    const ArmOutputs& out = arm.step(k * kDt, fb, {&m, 1});
    INFO("tick " << k);
    if (k < k_jump) {
      REQUIRE_FALSE(out.fault.active());
      REQUIRE(out.state == ArmState::kRemoteExamination);
      fb.q_s = out.q_sd;
      continue;
    }
    // From the tick the jumped sample arrives: the fault, Failure, drives off, and the
    // command follows the measured arm (nothing driven towards the jumped x_m).
    REQUIRE(out.fault.code == FaultCode::kHapticJump);
    CHECK(out.fault.value == Approx((jump + v * kDt).norm()).epsilon(1e-9));
    CHECK(out.fault.limit == Approx(tp.channel.hand_jump_floor));
    REQUIRE(out.state == ArmState::kFailure);
    REQUIRE(out.c_js == JointSpaceCommand::kDrivesOff);
    REQUIRE((out.q_sd - fb.q_s).norm() == 0.0);
  }
}
