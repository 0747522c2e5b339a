// The simulated doctor's hands (sim/doctor_hand.hpp): the scripted hand against its
// interpolant in closed form and finite differences, the force-regulating hand against the
// closed-loop response on a spring.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "remedi/sim/doctor_hand.hpp"
#include "support/alloc_counter.hpp"

using namespace remedi;
using namespace remedi::sim;
using Catch::Matchers::Contains;

namespace {

constexpr double kPi = std::numbers::pi;

}  // namespace

TEST_CASE("Scripted hand: keyframes exact, quintic rest to rest, a 180 deg X turn") {
  std::vector<HandKeyframe> k(3);
  k[0] = {1.0, Vector3d(0.1, 0.0, 0.0), Vector3d::Zero(), false};
  k[1] = {2.0, Vector3d(0.1, 0.0, 0.0), Vector3d::Zero(), true};  // pedal down at t = 2
  k[2] = {4.0, Vector3d(0.2, 0.1, -0.05), Vector3d(kPi, 0.0, 0.0), true};
  ScriptedHand hand(k);
  CHECK(hand.duration() == 3.0);

  // Before the first keyframe the hand rests there, pedal up.
  MasterSample m = hand.sample(0.0);
  CHECK(m.x_m == k[0].x_m);
  CHECK_FALSE(m.pedal);
  CHECK(m.dx_m.norm() == 0.0);
  CHECK_FALSE(hand.sample(1.999).pedal);
  CHECK(hand.sample(2.0).pedal);

  // Mid-segment: h(1/2) = 1/2, h'(1/2) = 30/16; the angle is interpolated, not the rotation.
  m = hand.sample(3.0);
  CHECK((m.x_m - 0.5 * (k[1].x_m + k[2].x_m)).norm() < 1e-15);
  CHECK((m.dx_m - 30.0 / 16.0 / 2.0 * (k[2].x_m - k[1].x_m)).norm() < 1e-15);
  CHECK(m.phi_m.x() == Approx(kPi / 2));
  // Rest at the keyframes, and the velocity is the position's derivative.
  CHECK(hand.sample(2.0).dx_m.norm() < 1e-15);
  CHECK(hand.sample(4.0 - 1e-12).dx_m.norm() < 1e-9);
  const double h = 1e-6;
  for (double t : {2.3, 3.1, 3.9}) {
    const Vector3d num = (hand.sample(t + h).x_m - hand.sample(t - h).x_m) / (2 * h);
    CHECK((num - hand.sample(t).dx_m).norm() < 1e-8);
  }
  // The end: the dummy turned 180 deg about its own X axis.
  m = hand.sample(10.0);
  CHECK(m.phi_m == k[2].phi_m);
  CHECK(m.pedal);
  const Matrix3d turn =
      rotationFromEuler(hand.sample(2.0).phi_m).transpose() * rotationFromEuler(m.phi_m);
  CHECK(rotationAngle(turn) == Approx(kPi));
  CHECK(std::abs(std::abs(Eigen::AngleAxisd(turn).axis().x()) - 1.0) < 1e-12);

  ScriptedHand linear(k, HandInterpolation::kLinear);
  CHECK((linear.sample(3.0).dx_m - (k[2].x_m - k[1].x_m) / 2.0).norm() < 1e-15);
}

TEST_CASE("Scripted hand rejects bad keyframes at set-up") {
  CHECK_THROWS_WITH(ScriptedHand(std::vector<HandKeyframe>{}),
                    Contains("ScriptedHand: keyframes: expected at least 1"));
  std::vector<HandKeyframe> k(2);
  k[0].t = 1.5;
  k[1].t = 1.0;
  CHECK_THROWS_WITH(ScriptedHand(k), Contains("keyframes[1].t: expected > 1.5 s, got 1"));
  k[1].t = 2.0;
  k[1].x_m.x() = std::nan("");
  CHECK_THROWS_WITH(ScriptedHand(k), Contains("keyframes[1].x_m: expected finite m"));
}

TEST_CASE("Force-regulating hand: the I-only closed loop on a spring, closed form") {
  // Touching a spring k at delta = 0: F_{n+1} = F_n + k ki dt (F_t - F_n), so
  // F_n = F_t (1 - (1 - a)^n) with a = k ki dt (the device renders last tick's force).
  ForceRegulatingHandParams p;
  p.kp = 0.0;
  p.ki = 0.004;
  p.target_force = 6.0;
  p.push_dir_M0 = Vector3d(0.0, 0.0, -1.0);
  const double k_env = 500.0;
  ForceRegulatingHand hand(ScriptedHand({HandKeyframe{}}), p);
  const double a = k_env * p.ki * p.dt;
  Vector3d f = Vector3d::Zero();  // on the dummy, M0: the spring pushes back along +z
  double worst = 0.0;
  for (int n = 0; n < 5000; ++n) {
    const MasterSample& m = hand.step(n * p.dt, f);
    const double F_expected = p.target_force * (1.0 - std::pow(1.0 - a, n));
    worst = std::max(worst, std::abs(hand.pushForce() - F_expected));
    f = Vector3d(0.0, 0.0, k_env * std::max(0.0, -m.x_m.z()));
  }
  CHECK(worst < 1e-12);
  CHECK(hand.pushForce() == Approx(p.target_force).epsilon(1e-3));
  CHECK(hand.offset() == Approx(p.target_force / k_env).epsilon(1e-3));
}

TEST_CASE("Force-regulating hand: the motor lag is a first-order step response") {
  // P only, no force felt: the PI demands kp F_t at once; with the lag tau, delta after n
  // ticks is kp F_t (1 - exp(-n dt / tau)), and the dummy's velocity is delta's difference.
  ForceRegulatingHandParams p;
  p.kp = 1e-3;
  p.ki = 0.0;
  p.target_force = 6.0;
  p.motor_lag = 0.1;
  ForceRegulatingHand hand(ScriptedHand({HandKeyframe{}}), p);
  const double demand = p.kp * p.target_force;
  double worst = 0.0, worst_v = 0.0, prev = 0.0;
  for (int n = 1; n <= 1000; ++n) {
    const MasterSample& m = hand.step((n - 1) * p.dt, Vector3d::Zero());
    worst = std::max(worst, std::abs(hand.offset() - demand * (1.0 - std::exp(-n * p.dt / 0.1))));
    worst_v = std::max(worst_v, std::abs(-m.dx_m.z() - (hand.offset() - prev) / p.dt));
    prev = hand.offset();
  }
  CHECK(worst < 1e-12);
  CHECK(worst_v < 1e-9);
  // Without the lag the same demand is a step: the whole offset in the first tick.
  p.motor_lag = 0.0;
  ForceRegulatingHand step(ScriptedHand({HandKeyframe{}}), p);
  step.step(0.0, Vector3d::Zero());
  CHECK(step.offset() == Approx(demand).epsilon(1e-12));
  p.motor_lag = -1.0;
  CHECK_THROWS_WITH(ForceRegulatingHand(ScriptedHand({HandKeyframe{}}), p),
                    Catch::Matchers::Contains("motor_lag"));
}

TEST_CASE("Force-regulating hand: PI settles, clamps, does not wind up, holds outside") {
  ForceRegulatingHandParams p;  // defaults: kp 2e-4 m/N, ki 4e-3 m/(N s)
  p.start_time = 0.5;
  p.stop_time = 6.0;
  p.max_offset = 0.03;
  std::vector<HandKeyframe> k(1);
  k[0].x_m = Vector3d(0.0, 0.0, 0.01);  // 1 cm above a 430 N/m contact at z = 0
  ForceRegulatingHand hand(ScriptedHand(k), p);
  Vector3d f = Vector3d::Zero();
  double peak = 0.0;
  for (int n = 0; n < 6000; ++n) {
    const MasterSample& m = hand.step(n * p.dt, f);
    if (n < 500) CHECK(hand.offset() == 0.0);
    f = Vector3d(0.0, 0.0, 430.0 * std::max(0.0, -m.x_m.z()));
    peak = std::max(peak, f.z());
  }
  CHECK(hand.pushForce() == Approx(p.target_force).epsilon(1e-3));
  CHECK(peak < 1.1 * p.target_force);

  // A target out of reach: the offset stops at max_offset and the integral stops too, so
  // once the target is lowered the hand backs off at once.
  ForceRegulatingHandParams q = p;
  q.start_time = 0.0;
  q.target_force = 100.0;
  q.stop_time = 1e9;
  ForceRegulatingHand greedy(ScriptedHand(k), q);
  for (int n = 0; n < 20000; ++n) greedy.step(n * q.dt, Vector3d(0.0, 0.0, 1.0));
  CHECK(greedy.offset() == q.max_offset);
  const MasterSample m = greedy.step(20.0, Vector3d(0.0, 0.0, 1e4));
  CHECK(greedy.offset() < q.max_offset);
  CHECK(m.dx_m.z() > 0.0);  // backing off, along +z

  ForceRegulatingHandParams bad;
  bad.push_dir_M0 = Vector3d(0, 0, 2);
  CHECK_THROWS_WITH(ForceRegulatingHand(ScriptedHand(k), bad),
                    Contains("ForceRegulatingHandParams: push_dir_M0: expected a unit vector"));
  bad = ForceRegulatingHandParams{};
  bad.stop_time = -1.0;
  CHECK_THROWS_WITH(ForceRegulatingHand(ScriptedHand(k), bad),
                    Contains("stop_time: expected >= start_time = 0 s, got -1"));
}

TEST_CASE("The hands allocate nothing") {
  std::vector<HandKeyframe> k(4);
  for (int i = 0; i < 4; ++i) {
    k[i].t = i;
    k[i].x_m = Vector3d(0.01 * i, 0, 0);
    k[i].phi_m = Vector3d(0.5 * i, 0.1, -0.1);
    k[i].pedal = i % 2 == 1;
  }
  ScriptedHand hand(k);
  ForceRegulatingHand regulating(hand);
  Vector3d sum = Vector3d::Zero();
  test::AllocationCounter counter;
  for (int n = 0; n < 4000; ++n) {
    const double t = n * 0.001;
    const MasterSample& a = hand.step(t, Vector3d::Zero());
    const MasterSample& b = regulating.step(t, Vector3d(0, 0, 1));
    sum += a.x_m + b.x_m + a.phi_m + b.phi_m;
  }
  CHECK(counter.count() == 0);
  CHECK(sum.allFinite());
}
