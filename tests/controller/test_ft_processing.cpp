#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "remedi/controller/ft_processing.hpp"
#include "remedi/controller/kinematics.hpp"
#include "support/alloc_counter.hpp"
#include "support/mujoco_fixture.hpp"
#include "support/random_q.hpp"

using namespace remedi;
using Catch::Matchers::Contains;

constexpr double kPi = std::numbers::pi;

namespace {

const RobotModel& armModel() {
  static const RobotModel model =
      RobotModel::fromUrdfFile(test::projectPath("models/remedi_arm.urdf"));
  return model;
}

FtParams unfiltered() {
  FtParams p;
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
  FtParams p;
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
  FtParams p;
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
}

TEST_CASE("The F/T tick and tare allocate nothing") {
  const BodyInertia& tool = armModel().toolBelowFt();
  FtProcessor ft(tool, armModel().gravity_S0(), FtParams{});
  const Frames f = framesAt(Matrix3d::Identity(), Vector3d(0.5, 0.0, 0.2));
  Vector6d raw = rawFromEquilibrium(f, tool, Vector3d::Zero(), Vector3d::Zero(), Vector6d::Zero());
  FtRaw r = sample(raw, 0);
  test::AllocationCounter counter;
  for (int k = 0; k < 200; ++k) {
    r.counter = static_cast<std::uint32_t>(k);
    r.wrench_ft[2] += 1e-3;
    ft.update(r, f.X_S0_ft, f.X_S0_P);
    if (k == 10) ft.tare();
  }
  CHECK(counter.count() == 0);
  CHECK(ft.h_s().allFinite());
}
