#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "remedi/controller/ft_processing.hpp"
#include "remedi/controller/kinematics.hpp"
#include "support/alloc_counter.hpp"
#include "support/arm_model.hpp"
#include "support/mujoco_fixture.hpp"
#include "support/random_q.hpp"

using namespace remedi;
using Catch::Matchers::Contains;

constexpr double kPi = std::numbers::pi;

namespace {

using test::armModel;

// The static tests jump between random poses and tare on one sample: no inertia
// compensation (the jumps are not motions), one-sample tare.
FtParams staticParams() {
  FtParams p;
  p.inertia_compensation = false;
  p.tare_samples = 1;
  return p;
}

FtParams unfiltered() {
  FtParams p = staticParams();
  p.cutoff_hz = 0.0;
  return p;
}

Matrix3d randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

Vector3d randomVector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Vector3d(u(rng), u(rng), u(rng));
}

/// A sensor frame and tip frame placed anywhere in S0, rigidly related as on the arm.
struct Frames {
  Isometry3d X_S0_ft = Isometry3d::Identity();
  Isometry3d X_S0_P = Isometry3d::Identity();
};
Frames framesAt(const Matrix3d& R_S0_ft, const Vector3d& p_S0_ft) {
  const Isometry3d X_ft_P = armModel().X_L7_ft().inverse() * armModel().X_L7_tip();
  Frames f;
  f.X_S0_ft.linear() = R_S0_ft;
  f.X_S0_ft.translation() = p_S0_ft;
  f.X_S0_P = f.X_S0_ft * X_ft_P;
  return f;
}

/// Oracle: the raw sample from the tool's static equilibrium, with moments taken about the
/// S0 origin (not the sensor origin the code uses): the sensor's wrench on the tool plus the
/// weight plus the environment's wrench (force F at P, couple mu) add up to zero.
Vector6d rawFromEquilibrium(const Frames& f, const BodyInertia& tool, const Vector3d& F_env,
                            const Vector3d& mu_env, const Vector6d& bias) {
  const Vector3d g = armModel().gravity_S0();
  const Vector3d p_com = f.X_S0_ft * tool.com;
  const Vector3d p_P = f.X_S0_P.translation();
  const Vector3d p_O = f.X_S0_ft.translation();
  const Vector3d F_sensor = -tool.mass * g - F_env;
  const Vector3d M_sensor_about_S0 = -p_com.cross(tool.mass * g) - p_P.cross(F_env) - mu_env;
  const Vector3d M_sensor_about_O = M_sensor_about_S0 - p_O.cross(F_sensor);
  const Matrix3d Rt = f.X_S0_ft.linear().transpose();
  Vector6d raw;
  raw << Rt * F_sensor, Rt * M_sensor_about_O;
  return raw + bias;
}

FtRaw sample(const Vector6d& w, std::uint32_t counter) {
  FtRaw r;
  r.wrench_ft = w;
  r.counter = counter;
  return r;
}

}  // namespace

TEST_CASE("After tare, the tool's weight is compensated at any orientation") {
  std::mt19937 rng(11);
  const BodyInertia& tool = armModel().toolBelowFt();
  FtProcessor ft(tool, armModel().gravity_S0(), unfiltered());
  const Vector6d bias = (Vector6d() << 3.0, -2.0, 5.0, 0.2, -0.1, 0.05).finished();
  std::uint32_t counter = 0;

  const Frames f0 = framesAt(randomRotation(rng), randomVector(rng, 0.8));
  ft.update(
      sample(rawFromEquilibrium(f0, tool, Vector3d::Zero(), Vector3d::Zero(), bias), ++counter),
      f0.X_S0_ft, f0.X_S0_P);
  REQUIRE(ft.tare());
  CHECK(ft.h_s().norm() == 0.0);

  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    const Frames f = framesAt(randomRotation(rng), randomVector(rng, 0.8));
    const Vector6d raw = rawFromEquilibrium(f, tool, Vector3d::Zero(), Vector3d::Zero(), bias);
    ft.update(sample(raw, ++counter), f.X_S0_ft, f.X_S0_P);
    worst = std::max(worst, ft.h_s().norm());
  }
  INFO("worst |h_s| in free space " << worst);
  CHECK(worst < 1e-12);
  CHECK(ft.status().faults == 0);
}

TEST_CASE("A wrench on the tip comes out as h_s = (F_env, mu_env) at P in S0") {
  std::mt19937 rng(12);
  const BodyInertia& tool = armModel().toolBelowFt();
  double worst = 0.0;
  for (int k = 0; k < 300; ++k) {
    FtProcessor ft(tool, armModel().gravity_S0(), unfiltered());
    const Vector6d bias = (Vector6d() << randomVector(rng, 5.0), randomVector(rng, 0.3)).finished();
    const Frames f = framesAt(randomRotation(rng), randomVector(rng, 0.8));
    ft.update(sample(rawFromEquilibrium(f, tool, Vector3d::Zero(), Vector3d::Zero(), bias), 1),
              f.X_S0_ft, f.X_S0_P);
    REQUIRE(ft.tare());
    // Moved elsewhere, then pushed: the bias is the sensor's and travels with it.
    const Frames g = framesAt(randomRotation(rng), randomVector(rng, 0.8));
    const Vector3d F_env = randomVector(rng, 30.0);
    const Vector3d mu_env = randomVector(rng, 1.0);
    ft.update(sample(rawFromEquilibrium(g, tool, F_env, mu_env, bias), 2), g.X_S0_ft, g.X_S0_P);
    worst = std::max(worst, (ft.f_s() - F_env).norm() + (ft.mu_s() - mu_env).norm());
  }
  INFO("worst error " << worst);
  CHECK(worst < 1e-10);
}

TEST_CASE("Hand-worked signs: probe pointing down, pressed from below by 10 N") {
  // Sensor z (= probe axis x_P) points down (-z of S0). The tool hangs from the sensor, so
  // at rest the sensor pulls it up: raw f_z = -m g along z_ft. A table pushing up with
  // 10 N makes the sensor push down 10 N more: raw f_z = -m*9.81 + 10.
  const BodyInertia& tool = armModel().toolBelowFt();
  FtProcessor ft(tool, armModel().gravity_S0(), unfiltered());
  const Matrix3d R_down = Eigen::AngleAxisd(kPi, Vector3d::UnitY()).toRotationMatrix();
  const Frames f = framesAt(R_down, Vector3d(0.6, 0.2, 0.1));
  REQUIRE((f.X_S0_P.linear().col(0) - Vector3d(0, 0, -1)).norm() < 1e-12);
  Vector6d rest = Vector6d::Zero();
  rest[2] = -tool.mass * 9.81;
  ft.update(sample(rest, 1), f.X_S0_ft, f.X_S0_P);
  CHECK(ft.h_s().norm() < 1e-12);  // the model alone explains the reading: no tare needed
  Vector6d pressed = rest;
  pressed[2] += 10.0;
  ft.update(sample(pressed, 2), f.X_S0_ft, f.X_S0_P);
  CHECK(ft.f_s().isApprox(Vector3d(0, 0, 10.0), 1e-12));
  CHECK(ft.mu_s().norm() < 1e-12);  // on the probe axis: no moment about P
}

TEST_CASE_METHOD(test::MujocoTest, "MuJoCo's F/T reading is turned back into the applied wrench") {
  // Independent physics: MuJoCo's force/torque sensor on the arm held still by motor
  // torques g(q) - J^T h, with h applied at the tip through xfrc_applied.
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  const int probe = plant.id(mjOBJ_BODY, "probe");
  const BodyInertia& tool = armModel().toolBelowFt();
  FtProcessor ft(tool, armModel().gravity_S0(), unfiltered());
  const Vector6d bias = (Vector6d() << 1.5, -0.7, 2.0, 0.03, 0.02, -0.04).finished();
  test::RandomConfigurations random(armModel(), 21);
  std::mt19937 rng(22);
  std::uint32_t counter = 0;
  int used = 0;
  double worst_rest = 0.0, worst_push = 0.0;
  auto readAt = [&](const Vector7d& q, const Vector3d& F, const Vector3d& mu) {
    plant.reset(q);
    mjData* d = plant.data();
    const Vector3d p_P = plant.X_S0_P().translation();
    const Vector3d p_com(d->xipos[3 * probe], d->xipos[3 * probe + 1], d->xipos[3 * probe + 2]);
    const Vector3d torque_at_com = mu + (p_P - p_com).cross(F);
    for (int i = 0; i < 3; ++i) {
      d->xfrc_applied[6 * probe + i] = F[i];
      d->xfrc_applied[6 * probe + 3 + i] = torque_at_com[i];
    }
    Vector6d h;
    h << F, mu;
    plant.setJointTorque(plant.gravityTorque(q) - plant.tipJacobian().transpose() * h);
    mj_forward(plant.model(), d);
    const sim::FtSample s = plant.ftSample();
    Vector6d raw;
    raw << s.force_ft, s.torque_ft;
    double qacc = 0.0;
    for (int i = 0; i < plant.model()->nv; ++i) qacc = std::max(qacc, std::abs(d->qacc[i]));
    const Vector6d biased = raw + bias;  // a Vector6d, not an expression of locals
    return std::make_pair(biased, d->ncon == 0 && qacc < 1e-6);
  };
  for (int k = 0; k < 200 && used < 40; ++k) {
    const Vector7d q = random.withinLimits();
    const auto [raw_rest, ok_rest] = readAt(q, Vector3d::Zero(), Vector3d::Zero());
    if (!ok_rest) continue;  // touching the bed or patient, or not held still
    KinematicsData kin;
    forwardKinematics(armModel(), q, kin);
    ft.update(sample(raw_rest, ++counter), kin.X_S0_ft, kin.X_S0_P);
    if (used == 0) REQUIRE(ft.tare());
    worst_rest = std::max(worst_rest, ft.h_s().norm());
    const Vector3d F = randomVector(rng, 20.0);
    const Vector3d mu = randomVector(rng, 0.5);
    const auto [raw_push, ok_push] = readAt(q, F, mu);
    if (!ok_push) continue;
    ft.update(sample(raw_push, ++counter), kin.X_S0_ft, kin.X_S0_P);
    worst_push = std::max(worst_push, (ft.f_s() - F).norm() + (ft.mu_s() - mu).norm());
    ++used;
  }
  INFO("configurations used " << used << ", worst at rest " << worst_rest << ", pushed "
                              << worst_push);
  CHECK(used >= 20);
  CHECK(worst_rest < 1e-6);
  CHECK(worst_push < 1e-6);
  requireNoWarnings(plant);
}

TEST_CASE("The low-pass filter has the closed-form first-order step response") {
  FtParams p = staticParams();
  p.cutoff_hz = 20.0;
  const BodyInertia& tool = armModel().toolBelowFt();
  FtProcessor ft(tool, armModel().gravity_S0(), p);
  const Frames f = framesAt(Matrix3d::Identity(), Vector3d(0.5, 0.0, 0.2));
  std::uint32_t counter = 0;
  const Vector6d rest =
      rawFromEquilibrium(f, tool, Vector3d::Zero(), Vector3d::Zero(), Vector6d::Zero());
  ft.update(sample(rest, ++counter), f.X_S0_ft, f.X_S0_P);
  REQUIRE(ft.tare());
  const Vector3d F(0.0, 4.0, -8.0);
  const Vector6d pushed = rawFromEquilibrium(f, tool, F, Vector3d::Zero(), Vector6d::Zero());
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    ft.update(sample(pushed, ++counter), f.X_S0_ft, f.X_S0_P);
    // y_k = 1 - exp(-2 pi f_c (k+1) dt): the continuous step response, sampled.
    const double expected = 1.0 - std::exp(-2.0 * kPi * p.cutoff_hz * (k + 1) * p.dt);
    worst = std::max(worst, (ft.f_s() - expected * F).norm() / F.norm());
  }
  INFO("worst relative error " << worst);
  CHECK(worst < 1e-12);
}

TEST_CASE("Weight is removed before the filter: fast reorientation shows no false force") {
  FtParams p = staticParams();
  p.cutoff_hz = 5.0;  // a slow filter would leak a lagged weight if it came first
  const BodyInertia& tool = armModel().toolBelowFt();
  FtProcessor ft(tool, armModel().gravity_S0(), p);
  std::uint32_t counter = 0;
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * p.dt;
    const Matrix3d R =
        Eigen::AngleAxisd(3.0 * t, Vector3d(1, 1, 0).normalized()).toRotationMatrix();
    const Frames f = framesAt(R, Vector3d(0.5, 0.1, 0.2));
    ft.update(
        sample(rawFromEquilibrium(f, tool, Vector3d::Zero(), Vector3d::Zero(), Vector6d::Zero()),
               ++counter),
        f.X_S0_ft, f.X_S0_P);
    if (k == 0) REQUIRE(ft.tare());
    worst = std::max(worst, ft.f_s().norm());
  }
  INFO("worst |f_s| while turning at 3 rad/s " << worst);
  CHECK(worst < 1e-9);
}

TEST_CASE("A swapped tool is compensated with its own mass and centre of mass") {
  std::mt19937 rng(5);
  const BodyInertia& tool = armModel().toolBelowFt();
  FtProcessor ft(tool, armModel().gravity_S0(), unfiltered());
  const Vector6d bias = (Vector6d() << 1.0, 2.0, 3.0, 0.1, 0.2, 0.3).finished();
  const Frames f0 = framesAt(randomRotation(rng), Vector3d(0.4, 0.2, 0.3));
  ft.update(sample(rawFromEquilibrium(f0, tool, Vector3d::Zero(), Vector3d::Zero(), bias), 1),
            f0.X_S0_ft, f0.X_S0_P);
  REQUIRE(ft.tare());
  BodyInertia heavy;
  heavy.mass = 0.6;
  heavy.com = Vector3d(0.004, -0.003, 0.09);
  ft.setTool(heavy);
  std::uint32_t counter = 1;
  double worst = 0.0;
  for (int k = 0; k < 100; ++k) {
    const Frames f = framesAt(randomRotation(rng), randomVector(rng, 0.7));
    const Vector3d F = randomVector(rng, 10.0);
    ft.update(sample(rawFromEquilibrium(f, heavy, F, Vector3d::Zero(), bias), ++counter), f.X_S0_ft,
              f.X_S0_P);
    worst = std::max(worst, (ft.f_s() - F).norm() + ft.mu_s().norm());
  }
  CHECK(worst < 1e-10);
  CHECK_THROWS_WITH(ft.setTool(BodyInertia{-1.0, Vector3d::Zero(), Matrix3d::Zero()}),
                    Contains("mass") && Contains("got -1"));
}

TEST_CASE("Faults: NaN, saturation, frozen signal and sensor status are flagged, not thrown") {
  const BodyInertia& tool = armModel().toolBelowFt();
  FtParams p = unfiltered();
  p.frozen_ticks = 5;
  FtProcessor ft(tool, armModel().gravity_S0(), p);
  const Frames f = framesAt(Matrix3d::Identity(), Vector3d(0.5, 0.0, 0.2));
  const Vector6d rest =
      rawFromEquilibrium(f, tool, Vector3d::Zero(), Vector3d::Zero(), Vector6d::Zero());
  std::uint32_t counter = 0;
  CHECK_FALSE(ft.tare());  // nothing to tare against yet
  ft.update(sample(rest, ++counter), f.X_S0_ft, f.X_S0_P);
  REQUIRE(ft.tare());
  Vector6d pushed =
      rawFromEquilibrium(f, tool, Vector3d(0, 0, 5), Vector3d::Zero(), Vector6d::Zero());
  ft.update(sample(pushed, ++counter), f.X_S0_ft, f.X_S0_P);
  const Vector6d held = ft.h_s();
  CHECK(ft.status().faults == 0);

  SECTION("NaN holds the last output") {
    Vector6d bad = pushed;
    bad[4] = std::numeric_limits<double>::quiet_NaN();
    ft.update(sample(bad, ++counter), f.X_S0_ft, f.X_S0_P);
    CHECK((ft.status().faults & ft_fault::kNotFinite) != 0);
    CHECK_FALSE(ft.status().valid);
    CHECK(ft.h_s() == held);
    bad[4] = std::numeric_limits<double>::infinity();
    ft.update(sample(bad, ++counter), f.X_S0_ft, f.X_S0_P);
    CHECK(ft.status().not_finite_ticks == 2);
    ft.update(sample(pushed * 1.0001, ++counter), f.X_S0_ft, f.X_S0_P);
    CHECK(ft.status().valid);
    CHECK(ft.h_s().allFinite());
  }
  SECTION("saturation: a channel at its range") {
    Vector6d sat = pushed;
    sat[1] = -p.range[1];
    ft.update(sample(sat, ++counter), f.X_S0_ft, f.X_S0_P);
    CHECK((ft.status().faults & ft_fault::kSaturated) != 0);
    sat[1] = 0.0;
    sat[5] = 1.5 * p.range[5];
    ft.update(sample(sat, ++counter), f.X_S0_ft, f.X_S0_P);
    CHECK(ft.status().saturated_ticks == 2);
    ft.update(sample(pushed, ++counter), f.X_S0_ft, f.X_S0_P);
    CHECK(ft.status().faults == 0);
  }
  SECTION("frozen: the same sample, counter moving, for frozen_ticks ticks") {
    for (int k = 1; k < p.frozen_ticks; ++k) {
      ft.update(sample(pushed, ++counter), f.X_S0_ft, f.X_S0_P);
      CHECK((ft.status().faults & ft_fault::kFrozen) == 0);
    }
    ft.update(sample(pushed, ++counter), f.X_S0_ft, f.X_S0_P);
    CHECK((ft.status().faults & ft_fault::kFrozen) != 0);
    pushed[0] += 1e-6;
    ft.update(sample(pushed, ++counter), f.X_S0_ft, f.X_S0_P);
    CHECK((ft.status().faults & ft_fault::kFrozen) == 0);
    CHECK(ft.status().frozen_ticks == 1);
  }
  SECTION("frozen: the counter stops while values change") {
    for (int k = 0; k < p.frozen_ticks; ++k) {
      pushed[0] += 1e-3;
      ft.update(sample(pushed, counter), f.X_S0_ft, f.X_S0_P);
    }
    CHECK((ft.status().faults & ft_fault::kFrozen) != 0);
  }
  SECTION("the sensor's status bits") {
    FtRaw r = sample(pushed * 1.01, ++counter);
    r.status = 2;
    ft.update(r, f.X_S0_ft, f.X_S0_P);
    CHECK(ft.status().faults == ft_fault::kSensorStatus);
    CHECK(ft.status().valid);
  }
}

TEST_CASE("FtProcessor rejects bad parameters at set-up") {
  const BodyInertia& tool = armModel().toolBelowFt();
  FtParams p;
  p.cutoff_hz = 600.0;
  CHECK_THROWS_WITH(FtProcessor(tool, armModel().gravity_S0(), p),
                    Contains("cutoff_hz") && Contains("expected") && Contains("got 600"));
  p = FtParams{};
  p.frozen_ticks = 0;
  CHECK_THROWS_WITH(FtProcessor(tool, armModel().gravity_S0(), p), Contains("frozen_ticks"));
  p = FtParams{};
  p.tare_samples = 0;
  CHECK_THROWS_WITH(FtProcessor(tool, armModel().gravity_S0(), p),
                    Contains("tare_samples") && Contains("got 0"));
  p = FtParams{};
  p.brake_hold_s = -0.01;
  CHECK_THROWS_WITH(FtProcessor(tool, armModel().gravity_S0(), p),
                    Contains("brake_hold_s") && Contains("got -0.01"));
}

TEST_CASE("The F/T tick and tare allocate nothing") {
  const BodyInertia& tool = armModel().toolBelowFt();
  FtProcessor ft(tool, armModel().gravity_S0(), FtParams{});  // inertia, tare window on
  const Frames f = framesAt(Matrix3d::Identity(), Vector3d(0.5, 0.0, 0.2));
  Vector6d raw = rawFromEquilibrium(f, tool, Vector3d::Zero(), Vector3d::Zero(), Vector6d::Zero());
  FtRaw r = sample(raw, 0);
  test::AllocationCounter counter;
  for (int k = 0; k < 200; ++k) {
    r.counter = static_cast<std::uint32_t>(k);
    r.wrench_ft[2] += 1e-3;
    ft.update(r, f.X_S0_ft, f.X_S0_P);
    if (k == 10) ft.tare();
    if (k == 150) ft.brakeEngaged();
  }
  CHECK(counter.count() == 0);
  CHECK(ft.h_s().allFinite());
}

namespace {

/// Oracle for a tool in rigid motion, from closed-form kinematics of its centre of mass and
/// Euler's equation about it (not the code's transfer from O): the sensor's wrench on the
/// tool in free space, in the F/T frame, about O. a_c, omega, alpha in S0.
Vector6d rawFromMotion(const Frames& f, const BodyInertia& tool, const Vector3d& a_c,
                       const Vector3d& omega, const Vector3d& alpha, const Vector6d& bias) {
  const Vector3d g = armModel().gravity_S0();
  const Matrix3d& R = f.X_S0_ft.linear();
  const Matrix3d I_S0 = R * tool.inertia_com * R.transpose();
  const Vector3d F = tool.mass * (a_c - g);                             // m a_c = F + m g
  const Vector3d M_about_c = I_S0 * alpha + omega.cross(I_S0 * omega);  // dL_c/dt
  const Vector3d c_S0 = R * tool.com;
  const Vector3d M_about_O = M_about_c + c_S0.cross(F);
  Vector6d raw;
  raw << R.transpose() * F, R.transpose() * M_about_O;
  return raw + bias;
}

/// A tool with a large, asymmetric inertia and an offset centre of mass, so that every
/// term of the inertial wrench is well above the tolerances.
BodyInertia heavyTool() {
  BodyInertia t;
  t.mass = 0.8;
  t.com = Vector3d(0.01, -0.02, 0.09);
  t.inertia_com << 4e-3, 2e-4, -1e-4, 2e-4, 3e-3, 3e-4, -1e-4, 3e-4, 1e-3;
  return t;
}

/// The sensor frame in motion, closed form at time t: its pose, and its centre of mass's
/// acceleration, angular velocity and acceleration, all in S0.
struct MotionSample {
  Frames frames;
  Vector3d a_c, omega, alpha;
};

}  // namespace

TEST_CASE("The tool's inertial wrench is removed (closed-form Newton-Euler oracle)") {
  const BodyInertia tool = heavyTool();
  const Vector6d bias = (Vector6d() << 0.8, -0.5, 1.2, 0.02, -0.01, 0.015).finished();
  const Matrix3d R0 = Eigen::AngleAxisd(0.7, Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  const Vector3d p0(0.45, 0.12, 0.30);
  // Each motion: the frame turns by theta(t) about a fixed axis n through a fixed point Q
  // (so the centre of mass, r = p_c - Q, accelerates by theta'' n x r + theta'^2 n x (n x r))
  // while Q itself oscillates along u: x_Q = A sin(w t) u.
  struct Case {
    const char* name;
    Vector3d n, Q;
    double theta_acc, theta_rate0, A, w;
  };
  const Case cases[] = {
      {"steady turn about an axis 0.3 m away", Vector3d(0, 0, 1), Vector3d(0.15, 0.12, 0.3), 0.0,
       2.0, 0.0, 0.0},
      {"spin-up about a tilted axis through the sensor", Vector3d(1, 1, 1).normalized(), p0, 20.0,
       0.0, 0.0, 0.0},
      {"linear oscillation, 0.04 m at 2 Hz", Vector3d(0, 0, 1), p0, 0.0, 0.0, 0.04,
       2.0 * kPi * 2.0},
      {"all at once", Vector3d(0.3, -1, 0.2).normalized(), Vector3d(0.4, 0.2, 0.25), 8.0, 1.0, 0.02,
       2.0 * kPi * 2.0},
  };
  const Vector3d u = Vector3d(1, 2, -1).normalized();
  for (const Case& c : cases) {
    auto at = [&](double t) {
      const double theta = c.theta_rate0 * t + 0.5 * c.theta_acc * t * t;
      const double dtheta = c.theta_rate0 + c.theta_acc * t;
      const Matrix3d Rn = Eigen::AngleAxisd(theta, c.n).toRotationMatrix();
      const Vector3d x_Q = c.A * std::sin(c.w * t) * u;
      const Vector3d a_Q = -c.A * c.w * c.w * std::sin(c.w * t) * u;
      MotionSample m;
      m.frames = framesAt(Rn * R0, c.Q + x_Q + Rn * (p0 - c.Q));
      const Vector3d r = m.frames.X_S0_ft * tool.com - (c.Q + x_Q);
      m.a_c = a_Q + c.theta_acc * c.n.cross(r) + dtheta * dtheta * c.n.cross(c.n.cross(r));
      m.omega = dtheta * c.n;
      m.alpha = c.theta_acc * c.n;
      return m;
    };
    // accel_window 1: the estimator itself; 10 (the default): n ticks of lag, w n dt of a
    // 2 Hz motion is 12.6 %; and no compensation.
    for (const int window : {1, 10, 0}) {
      const bool compensate = window > 0;
      FtParams p = unfiltered();
      p.inertia_compensation = compensate;
      p.accel_window = std::max(window, 1);
      const double tolerance = window == 1 ? 0.03 : 0.15;
      FtProcessor ft(tool, armModel().gravity_S0(), p);
      // Tared at rest at the start pose; then the motion, sampled as a real sensor does: the
      // wrench at the instant of the pose.
      const MotionSample m0 = at(0.0);
      ft.update(sample(rawFromMotion(m0.frames, tool, Vector3d::Zero(), Vector3d::Zero(),
                                     Vector3d::Zero(), bias),
                       1),
                m0.frames.X_S0_ft, m0.frames.X_S0_P);
      REQUIRE(ft.tare());
      ft.restartMotion();  // the tare pose is not part of the motion
      double worst_f = 0.0, worst_m = 0.0, inertial_f = 0.0, inertial_m = 0.0;
      for (int k = 0; k < 300; ++k) {
        const double t = 0.1 + k * p.dt;
        const MotionSample m = at(t);
        const Vector6d raw = rawFromMotion(m.frames, tool, m.a_c, m.omega, m.alpha, bias);
        ft.update(sample(raw, static_cast<std::uint32_t>(k + 2)), m.frames.X_S0_ft,
                  m.frames.X_S0_P);
        if (k < 2 * p.accel_window) continue;  // 2 n + 1 poses make the first acceleration
        const Vector6d dyn = raw - rawFromMotion(m.frames, tool, Vector3d::Zero(), Vector3d::Zero(),
                                                 Vector3d::Zero(), bias);
        inertial_f = std::max(inertial_f, dyn.head<3>().norm());
        inertial_m = std::max(inertial_m, dyn.tail<3>().norm());
        worst_f = std::max(worst_f, ft.f_s().norm());
        worst_m = std::max(worst_m, ft.mu_s().norm());
      }
      INFO(c.name << ", accel_window " << window << ": inertial force " << inertial_f
                  << " N, moment " << inertial_m << " N m; worst |f_s| " << worst_f << " N, |mu_s| "
                  << worst_m << " N m");
      REQUIRE(inertial_f > 0.1);  // the motion is a test of something
      if (compensate) {
        // The second difference is centred n ticks back: a real sensor's simultaneous
        // sample leaves n dt x jerk (w dt = 1.3 % at 2 Hz); the moment is about P, 0.2 m away.
        CHECK(worst_f < tolerance * inertial_f);
        CHECK(worst_m < tolerance * inertial_m + 0.2 * worst_f);
      } else {
        CHECK(worst_f > 0.9 * inertial_f);  // without the compensation: all of it is an error
      }
    }
  }
}

TEST_CASE("toolWrench at rest is the weight - at constant acceleration it is m (a - g)") {
  const BodyInertia tool = heavyTool();
  FtProcessor ft(tool, armModel().gravity_S0(), FtParams{});
  const Matrix3d R = Eigen::AngleAxisd(1.1, Vector3d(0.2, 1, 0.3).normalized()).toRotationMatrix();
  CHECK((ft.toolWrench(R, FtMotion{}) - ft.toolWeightWrench(R)).norm() < 1e-15);
  // Hand-worked: sensor axes = S0 axes, the tool accelerates up at 9.81 m/s^2: the sensor
  // carries twice its weight, 2 m g along -z of S0 on... the sensor pulls it up: +z.
  FtMotion up;
  up.a_O = Vector3d(0, 0, 9.81);
  const Vector6d w = ft.toolWrench(Matrix3d::Identity(), up);
  CHECK(w.head<3>().isApprox(Vector3d(0, 0, 2.0 * tool.mass * 9.81), 1e-12));
  CHECK(w.tail<3>().isApprox(tool.com.cross(w.head<3>()), 1e-12));
}

TEST_CASE("A tare averages tare_samples samples at rest: the offset is at the noise level") {
  const BodyInertia& tool = armModel().toolBelowFt();
  const Frames f = framesAt(Matrix3d::Identity(), Vector3d(0.5, 0.0, 0.2));
  const Vector6d bias = (Vector6d() << 0.8, -0.5, 1.2, 0.02, -0.01, 0.015).finished();
  const Vector6d rest = rawFromEquilibrium(f, tool, Vector3d::Zero(), Vector3d::Zero(), bias);
  constexpr double kNoise = 0.05;  // [N] per channel, as models/plant.yaml
  // As the simulated plant right after its reset: a first sample 0.65 N off, then noise.
  auto run = [&](int tare_samples, Vector3d& bias_error) {
    FtParams p;
    p.tare_samples = tare_samples;
    FtProcessor ft(tool, armModel().gravity_S0(), p);
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, kNoise);
    Vector6d first = rest;
    first.head<3>() += Vector3d(-0.33, 0.12, -0.55);
    ft.update(sample(first, 1), f.X_S0_ft, f.X_S0_P);
    REQUIRE(ft.tare());
    for (int k = 0; k < 400; ++k) {
      Vector6d raw = rest;
      for (int i = 0; i < 6; ++i) raw[i] += (i < 3 ? kNoise : 0.001) * noise(rng);
      ft.update(sample(raw, static_cast<std::uint32_t>(k + 2)), f.X_S0_ft, f.X_S0_P);
      if (k + 2 < tare_samples) {
        CHECK(ft.status().taring);
        CHECK_FALSE(ft.status().tared);  // the first tare: nothing to use yet
      }
    }
    CHECK(ft.status().tared);
    CHECK_FALSE(ft.status().taring);
    bias_error = (ft.bias_ft() - bias).head<3>();
  };
  Vector3d one, window;
  run(1, one);
  run(100, window);
  INFO("tare offset: one sample " << one.norm() << " N, 100 samples " << window.norm() << " N");
  CHECK(one.norm() > 0.6);  // the first sample's offset stays in the bias
  // Averaging N samples: the offset/N plus the noise/sqrt(N), 4 sigma per channel.
  CHECK(window.norm() < 0.67 / 100 + 4.0 * kNoise / 10.0 * std::sqrt(3.0));
  CHECK(window.norm() < kNoise);  // below one sample's noise
}

TEST_CASE("A re-tare keeps the old bias until its window completes") {
  const BodyInertia& tool = armModel().toolBelowFt();
  const Frames f = framesAt(Matrix3d::Identity(), Vector3d(0.5, 0.0, 0.2));
  FtParams p = unfiltered();
  p.tare_samples = 10;
  FtProcessor ft(tool, armModel().gravity_S0(), p);
  const Vector6d b1 = (Vector6d() << 1.0, 0, 0, 0, 0, 0).finished();
  const Vector6d b2 = (Vector6d() << 1.3, 0, 0, 0, 0, 0).finished();
  std::uint32_t counter = 0;
  auto feed = [&](const Vector6d& b) {
    ft.update(sample(rawFromEquilibrium(f, tool, Vector3d::Zero(), Vector3d::Zero(), b), ++counter),
              f.X_S0_ft, f.X_S0_P);
  };
  feed(b1);
  REQUIRE(ft.tare());
  for (int k = 0; k < 9; ++k) feed(b1 + Vector6d::Constant(1e-9 * k));
  REQUIRE(ft.status().tared);
  CHECK((ft.bias_ft() - b1).norm() < 1e-8);
  feed(b2);  // the bias drifted by 0.3 N
  REQUIRE(ft.tare());
  for (int k = 0; k < 5; ++k) {
    feed(b2 + Vector6d::Constant(1e-9 * k));
    CHECK(ft.status().taring);
    CHECK(ft.f_s().norm() == Approx(0.3).margin(1e-6));  // still the old bias
  }
  for (int k = 0; k < 4; ++k) feed(b2 + Vector6d::Constant(1e-9 * k));
  CHECK_FALSE(ft.status().taring);
  CHECK((ft.bias_ft() - b2).norm() < 1e-8);
  CHECK(ft.f_s().norm() < 1e-8);
}

TEST_CASE("A brake engaging holds h_s for brake_hold_s and keeps the jolt out of the filter") {
  const BodyInertia& tool = armModel().toolBelowFt();
  const Frames f = framesAt(Matrix3d::Identity(), Vector3d(0.5, 0.0, 0.2));
  const Vector3d F(0.0, 2.0, -8.4);
  const Vector6d pressed = rawFromEquilibrium(f, tool, F, Vector3d::Zero(), Vector6d::Zero());
  const Vector6d rest =
      rawFromEquilibrium(f, tool, Vector3d::Zero(), Vector3d::Zero(), Vector6d::Zero());
  // The jolt: one sample of 300 N along the probe, as MuJoCo's brake shows it.
  Vector6d jolt = pressed;
  jolt[2] += 300.0;
  for (const bool told : {true, false}) {
    FtParams p;  // defaults: 30 Hz filter, 0.03 s hold
    p.tare_samples = 1;
    FtProcessor ft(tool, armModel().gravity_S0(), p);
    std::uint32_t counter = 0;
    ft.update(sample(rest, ++counter), f.X_S0_ft, f.X_S0_P);
    REQUIRE(ft.tare());
    for (int k = 0; k < 300; ++k) ft.update(sample(pressed, ++counter), f.X_S0_ft, f.X_S0_P);
    REQUIRE((ft.f_s() - F).norm() < 1e-9);
    if (told) ft.brakeEngaged();
    ft.update(sample(jolt, ++counter), f.X_S0_ft, f.X_S0_P);
    double worst = (ft.f_s() - F).norm();
    int held = ft.status().held ? 1 : 0;
    if (told) CHECK_FALSE(ft.status().valid);
    for (int k = 0; k < 100; ++k) {
      ft.update(sample(pressed, ++counter), f.X_S0_ft, f.X_S0_P);
      worst = std::max(worst, (ft.f_s() - F).norm());
      held += ft.status().held ? 1 : 0;
    }
    INFO((told ? "told" : "not told") << ": worst |f_s - F| " << worst << " N, held " << held);
    if (told) {
      CHECK(worst < 1e-9);
      CHECK(held == 30);
      CHECK(ft.status().held_ticks == 30);
      CHECK(ft.status().valid);
    } else {
      CHECK(worst > 40.0);  // the filtered jolt, as estop_in_contact showed before
      CHECK(held == 0);
    }
  }
}
