#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "remedi/controller/admittance.hpp"
#include "remedi/controller/force_limit.hpp"
#include "remedi/controller/ft_processing.hpp"
#include "remedi/controller/ik.hpp"
#include "support/alloc_counter.hpp"
#include "support/arm_model.hpp"
#include "support/mujoco_fixture.hpp"
#include "support/random_q.hpp"

using namespace remedi;
using Catch::Matchers::Contains;

namespace {

using test::armModel;
using test::awayFromLimits;
using test::minSingularValue;

/// models/arm_params.yaml q_init_deg, in rad.
Vector7d qInit() {
  Vector7d q;
  q << -16.0, 19.0, 11.0, -52.0, 4.0, -57.0, -98.0;
  return q * std::numbers::pi / 180.0;
}

Vector6d randomTwist(std::mt19937& rng, double v, double w) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vector6d t;
  t << v * u(rng), v * u(rng), v * u(rng), w * u(rng), w * u(rng), w * u(rng);
  return t;
}

}  // namespace

TEST_CASE("The damped pseudoinverse is Moore-Penrose above the threshold, DLS below") {
  test::RandomConfigurations random(armModel(), 31);
  KinematicsData data;
  Eigen::SelfAdjointEigenSolver<Matrix6d> solver;
  Matrix76d pinv;
  int exact = 0, damped = 0;
  for (int k = 0; k < 400; ++k) {
    Vector7d q = random.withinLimits();
    if (k % 4 == 0) q[3] = 0.02 * (k % 7 - 3) * 0.1;  // near the stretched-elbow singularity
    forwardKinematics(armModel(), q, data);
    const Matrix67d J = tipJacobian(data);
    double lambda = 0.0;
    const double sigma = dampedPseudoInverse(J, 0.05, 0.05, solver, pinv, lambda);
    CHECK(sigma == Approx(minSingularValue(J)).margin(1e-9));
    const Eigen::MatrixXd Jd = J;
    if (sigma >= 0.05) {
      ++exact;
      CHECK(lambda == 0.0);
      const Eigen::MatrixXd mp = Jd.completeOrthogonalDecomposition().pseudoInverse();
      CHECK((pinv - mp).norm() < 1e-9 * mp.norm());
    } else {
      ++damped;
      const double expected = 0.05 * std::sqrt(1.0 - std::pow(sigma / 0.05, 2));
      CHECK(lambda == Approx(expected).margin(1e-12));
      const Eigen::MatrixXd A =
          Jd * Jd.transpose() + lambda * lambda * Eigen::MatrixXd::Identity(6, 6);
      const Eigen::MatrixXd dls = Jd.transpose() * A.inverse();
      CHECK((pinv - dls).norm() < 1e-8 * dls.norm());
    }
  }
  INFO(exact << " exact, " << damped << " damped");
  CHECK(exact > 100);
  CHECK(damped > 10);
}

TEST_CASE("The joint-limit gradient equals finite differences of its cost") {
  test::RandomConfigurations random(armModel(), 32);
  auto cost = [](const Vector7d& q) {
    double h = 0.0;
    for (int i = 0; i < kNumJoints; ++i) {
      const double l = armModel().limits()[i].lower, u = armModel().limits()[i].upper;
      h += (u - l) * (u - l) / (4.0 * (u - q[i]) * (q[i] - l));
    }
    return h;
  };
  for (int k = 0; k < 100; ++k) {
    const Vector7d q = random.withinLimits();
    if (!awayFromLimits(q, 0.05)) continue;
    const Vector7d g = jointLimitGradient(armModel(), q);
    for (int i = 0; i < kNumJoints; ++i) {
      Vector7d qp = q, qm = q;
      qp[i] += 1e-6;
      qm[i] -= 1e-6;
      CHECK(g[i] == Approx((cost(qp) - cost(qm)) / 2e-6).epsilon(1e-5).margin(1e-6));
    }
  }
  Vector7d mid;
  for (int i = 0; i < kNumJoints; ++i)
    mid[i] = 0.5 * (armModel().limits()[i].lower + armModel().limits()[i].upper);
  CHECK(jointLimitGradient(armModel(), mid).norm() < 1e-12);
}

TEST_CASE("Away from singularities the tip moves with the commanded twist") {
  IkParams p;
  p.q_posture = qInit();  // null-space motion active: it must not leak into the tip
  InverseKinematics ik(armModel(), p);
  test::RandomConfigurations random(armModel(), 33);
  std::mt19937 rng(34);
  KinematicsData data;
  int tested = 0;
  double worst = 0.0, worst_fd = 0.0;
  for (int k = 0; k < 400 && tested < 150; ++k) {
    const Vector7d q = random.withinLimits();
    if (!awayFromLimits(q, 0.2)) continue;
    forwardKinematics(armModel(), q, data);
    const Matrix67d J = tipJacobian(data);
    if (minSingularValue(J) < 1.2 * p.sigma_threshold) continue;
    ik.reset(q);
    const Vector6d twist = randomTwist(rng, 0.05, 0.1);
    const IkStatus& s = ik.step(twist);
    REQUIRE(s.scale == 1.0);
    REQUIRE(s.clamped_joints == 0);
    REQUIRE(s.lambda == 0.0);
    worst = std::max(worst, (J * ik.dq_sd() - twist).norm());
    // And the FK of the integrated q_sd moved by twist * dt, to first order.
    const Isometry3d& X1 = ik.data().X_S0_P;
    Vector6d moved;
    moved << X1.translation() - data.X_S0_P.translation(),
        orientationError(X1.linear(), data.X_S0_P.linear());
    worst_fd = std::max(worst_fd, (moved / p.dt - twist).norm());
    CHECK((ik.dq_sd() - (ik.q_sd() - q) / p.dt).norm() < 1e-9);
    ++tested;
  }
  INFO(tested << " configurations; |J q' - X'| worst " << worst << ", FK " << worst_fd);
  CHECK(tested > 100);
  CHECK(worst < 1e-9);
  CHECK(worst_fd < 1e-3);
}

TEST_CASE("Null-space motion moves the elbow by centimetres while the tip stays within 0.1 mm") {
  IkParams p;
  p.q_posture = qInit();
  p.q_posture[2] += 0.8;  // a posture with the upper arm rolled: reachable only in null space
  InverseKinematics ik(armModel(), p);
  ik.reset(qInit());
  const Isometry3d X0 = ik.data().X_S0_P;
  const Vector3d elbow0 = ik.data().X_S0_L[3].translation();
  double drift = 0.0, turn = 0.0, elbow_moved = 0.0;
  for (int k = 0; k < 3000; ++k) {  // 3 s with FK in the loop (closed-loop IK on the pose)
    const IkStatus& s = ik.step(Vector6d::Zero(), X0.translation(), X0.linear());
    REQUIRE(s.max_velocity_ratio <= 1.0 + 1e-9);
    KinematicsData check;
    forwardKinematics(armModel(), ik.q_sd(), check);
    drift = std::max(drift, (check.X_S0_P.translation() - X0.translation()).norm());
    turn = std::max(turn, orientationError(X0.linear(), check.X_S0_P.linear()).norm());
    elbow_moved = (check.X_S0_L[3].translation() - elbow0).norm();
  }
  // Open loop (no pose feedback): Euler integration of the curved self-motion drifts.
  InverseKinematics open(armModel(), p);
  open.reset(qInit());
  double drift_open = 0.0;
  for (int k = 0; k < 3000; ++k) {
    open.step(Vector6d::Zero());
    drift_open = std::max(drift_open, (open.data().X_S0_P.translation() - X0.translation()).norm());
  }
  INFO("elbow moved " << elbow_moved * 1000 << " mm; tip drift " << drift * 1000 << " mm, " << turn
                      << " rad; open-loop drift " << drift_open * 1000 << " mm");
  CHECK(elbow_moved > 0.03);
  CHECK(drift < 1e-4);
  CHECK(turn < 1e-3);
  CHECK(drift_open < 1e-3);
}

TEST_CASE("Stretching the arm through the elbow singularity keeps joint velocities in limits") {
  // Out along the shoulder-to-tip line at 0.2 m/s, beyond reach (q4 -> 0, the stretched
  // elbow), for 3 s, then back for 2 s.
  for (const bool secondary : {false, true}) {
    IkParams p;
    p.q_posture = qInit();
    if (!secondary) p.posture_gain = p.limit_gain = 0.0;
    InverseKinematics ik(armModel(), p);
    ik.reset(qInit());
    const Vector3d shoulder = ik.data().p_S0_J[1];  // joints 2 and 3 meet at the shoulder
    const Vector3d out = (ik.data().X_S0_P.translation() - shoulder).normalized();
    double worst_ratio = 0.0, min_sigma = 1e9, max_lambda = 0.0, min_scale = 1.0;
    double min_abs_q4 = 1e9;
    bool finite = true, within = true;
    for (int k = 0; k < 5000; ++k) {
      Vector6d twist = Vector6d::Zero();
      twist.head<3>() = (k < 3000 ? 0.2 : -0.2) * out;
      const IkStatus& s = ik.step(twist);
      finite = finite && ik.q_sd().allFinite() && ik.dq_sd().allFinite();
      for (int i = 0; i < kNumJoints; ++i) {
        within =
            within && std::abs(ik.dq_sd()[i]) <= armModel().limits()[i].velocity * (1.0 + 1e-9);
      }
      worst_ratio = std::max(worst_ratio, s.max_velocity_ratio);
      min_sigma = std::min(min_sigma, s.sigma_min);
      max_lambda = std::max(max_lambda, s.lambda);
      min_scale = std::min(min_scale, s.scale);
      min_abs_q4 = std::min(min_abs_q4, std::abs(ik.q_sd()[3]));
    }
    INFO("secondary objective " << secondary << ": max |q'_i|/limit_i " << worst_ratio
                                << ", min sigma " << min_sigma << ", max lambda " << max_lambda
                                << ", min scale " << min_scale << ", min |q4| " << min_abs_q4
                                << ", final sigma " << ik.status().sigma_min);
    CHECK(finite);
    CHECK(within);
    CHECK(worst_ratio <= 1.0 + 1e-9);
    CHECK(min_sigma < 0.5 * p.sigma_threshold);  // the path went deep into the damped region
    CHECK(max_lambda > 0.0);
    if (!secondary) CHECK(min_abs_q4 < 0.05);          // the elbow did straighten
    CHECK(ik.status().sigma_min > p.sigma_threshold);  // and came back out
  }
}

TEST_CASE("Velocity scaling is uniform: q'_sd keeps its direction, the tip twist too") {
  IkParams p;
  p.posture_gain = 0.0;
  p.limit_gain = 0.0;  // no secondary objective: the unscaled answer is J# X'
  InverseKinematics ik(armModel(), p);
  ik.reset(qInit());
  std::mt19937 rng(35);
  for (int k = 0; k < 20; ++k) {
    ik.reset(qInit());
    const Matrix67d J = ik.jacobian();
    const Vector6d twist = randomTwist(rng, 3.0, 6.0);  // far too fast for the joints
    const IkStatus& s = ik.step(twist);
    const Eigen::MatrixXd Jd = J;
    const Vector7d unscaled = Jd.completeOrthogonalDecomposition().pseudoInverse() * twist;
    double ratio = 0.0;
    for (int i = 0; i < kNumJoints; ++i)
      ratio = std::max(ratio, std::abs(unscaled[i]) / armModel().limits()[i].velocity);
    REQUIRE(ratio > 1.0);
    CHECK(s.scale == Approx(1.0 / ratio).epsilon(1e-9));
    CHECK((ik.dq_sd() - unscaled / ratio).norm() < 1e-9 * unscaled.norm());
    CHECK(s.max_velocity_ratio == Approx(1.0).epsilon(1e-9));
    CHECK((J * ik.dq_sd() - twist / ratio).norm() < 1e-9 * twist.norm());
  }
}

TEST_CASE("Position limits clamp q_sd as the last stage") {
  IkParams p;
  p.posture_gain = 0.0;
  p.limit_gain = 0.0;
  InverseKinematics ik(armModel(), p);
  Vector7d q = qInit();
  q[3] = armModel().limits()[3].upper;  // elbow at its stop
  ik.reset(q);
  Vector7d push = Vector7d::Zero();
  push[3] = 1.0;
  const Vector6d twist = ik.jacobian() * push;  // a tip motion only joint 4 past its stop gives
  for (int k = 0; k < 50; ++k) ik.step(twist);
  CHECK(armModel().firstJointOutsideLimits(ik.q_sd()) == -1);
  CHECK((ik.status().clamped_joints & (1u << 3)) != 0);
}

TEST_CASE("The IK reports its residual: FK of its output against the target") {
  // Oracle: forwardKinematics of the returned q_sd, evaluated here on its own data, against
  // the target the step was given (Log(R_t R^T) as the rotation angle via the trace).
  const auto oracle = [](const Vector7d& q, const Vector3d& x_t, const Matrix3d& R_t) {
    KinematicsData kd;
    forwardKinematics(armModel(), q, kd);
    const double c =
        std::clamp(((R_t * kd.X_S0_P.linear().transpose()).trace() - 1.0) / 2.0, -1.0, 1.0);
    return std::pair<double, double>{(x_t - kd.X_S0_P.translation()).norm(), std::acos(c)};
  };
  IkParams p;
  p.q_posture = qInit();
  InverseKinematics ik(armModel(), p);

  SECTION("a reachable target: the residual is tiny and equals the oracle") {
    ik.reset(qInit());
    const Isometry3d X0 = ik.data().X_S0_P;
    const Vector3d v(0.02, -0.01, 0.015);  // [m/s]
    double worst = 0.0;
    for (int k = 1; k <= 500; ++k) {
      const Vector3d x_t = X0.translation() + v * (k * p.dt);
      Vector6d twist = Vector6d::Zero();
      twist.head<3>() = v;
      const IkStatus& s = ik.step(twist, x_t, X0.linear());
      const auto [e_p, e_o] = oracle(ik.q_sd(), x_t, X0.linear());
      CHECK(s.residual_position == Approx(e_p).margin(1e-12));
      CHECK(s.residual_orientation == Approx(e_o).margin(1e-7));
      worst = std::max(worst, s.residual_position);
    }
    CHECK(worst < 1e-5);
  }

  SECTION("a target out of reach: the residual grows to what the joints cannot give") {
    // The target runs away from the shoulder at 0.2 m/s for 4 s: 0.8 m further than the
    // tip, beyond any stretch of the arm, and turns 2 rad about S0's z while doing so.
    ik.reset(qInit());
    const Vector3d shoulder = ik.data().p_S0_J[1];
    const Isometry3d X0 = ik.data().X_S0_P;
    const Vector3d out = (X0.translation() - shoulder).normalized();
    const double w = 0.5;  // [rad/s]
    Vector3d x_t = X0.translation();
    Matrix3d R_t = X0.linear();
    for (int k = 1; k <= 4000; ++k) {
      x_t = X0.translation() + 0.2 * out * (k * p.dt);
      R_t = Eigen::AngleAxisd(w * k * p.dt, Vector3d::UnitZ()).toRotationMatrix() * X0.linear();
      Vector6d twist;
      twist << 0.2 * out, 0.0, 0.0, w;
      ik.step(twist, x_t, R_t);
    }
    const IkStatus& s = ik.status();
    const auto [e_p, e_o] = oracle(ik.q_sd(), x_t, R_t);
    INFO("residual " << s.residual_position << " m, " << s.residual_orientation << " rad");
    CHECK(e_p > 0.3);  // the arm really is out of reach
    CHECK(s.residual_position == Approx(e_p).epsilon(1e-9));
    CHECK(s.residual_orientation == Approx(e_o).margin(1e-7));
  }

  SECTION("without a target (hand lead) and with a non-finite one the residual is 0") {
    ik.reset(qInit());
    Vector6d twist = Vector6d::Zero();
    twist[0] = 0.05;
    CHECK(ik.step(twist).residual_position == 0.0);
    Vector3d bad = ik.data().X_S0_P.translation();
    bad[1] = std::nan("");
    const IkStatus& s = ik.step(twist, bad, ik.data().X_S0_P.linear());
    CHECK(s.input_rejected);
    CHECK(s.residual_position == 0.0);
    CHECK(s.residual_orientation == 0.0);
  }
}

TEST_CASE("IK rejects bad parameters at set-up and bad twists in the tick") {
  IkParams p;
  p.dt = 0.0;
  CHECK_THROWS_WITH(InverseKinematics(armModel(), p), Contains("dt") && Contains("got 0"));
  p = IkParams{};
  p.velocity_fraction = 1.5;
  CHECK_THROWS_WITH(InverseKinematics(armModel(), p), Contains("velocity_fraction"));
  InverseKinematics ik(armModel(), IkParams{});
  ik.reset(qInit());
  Vector6d bad = Vector6d::Zero();
  bad[0] = std::nan("");
  CHECK(ik.step(bad).input_rejected);
  CHECK(ik.q_sd().allFinite());
}

TEST_CASE("Admittance, IK and FK in the loop of Fig. 5 follow the analytic step response") {
  // x_sd is taken from FK(q_sd), as the paper does: the admittance integrates from it and
  // the IK integrates the admittance's twist, with the admittance's pose as CLIK target.
  const AdmittanceParams ap;
  Admittance adm(ap);
  IkParams p;
  p.q_posture = qInit();
  InverseKinematics ik(armModel(), p);
  ik.reset(qInit());
  const Isometry3d X0 = ik.data().X_S0_P;
  adm.reset(X0.translation(), X0.linear());
  // 5 cm across the probe axis, as in admittance_step.yaml.
  const Vector3d dir = X0.linear().col(0).unitOrthogonal();
  const double step = 0.05;
  const Vector3d x_d = X0.translation() + step * dir;
  const double wn = std::sqrt(ap.stiffness / ap.mass);
  const double zeta = ap.damping / (2.0 * std::sqrt(ap.stiffness * ap.mass));
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  double worst = 0.0, worst_turn = 0.0, min_scale = 1.0, gap = 0.0;
  for (int k = 1; k <= 3000; ++k) {
    adm.setPose(ik.data().X_S0_P.translation(), ik.data().X_S0_P.linear());
    adm.step(x_d, X0.linear(), Vector6d::Zero());
    const IkStatus& st = ik.step(adm.twist_sd(), adm.x_sd(), adm.R_sd());
    min_scale = std::min(min_scale, st.scale);
    gap = std::max(gap, (ik.data().X_S0_P.translation() - adm.x_sd()).norm());
    const double t = k * ap.dt;
    const double remaining =
        std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta * wn / wd * std::sin(wd * t));
    const Vector3d expected = x_d - step * remaining * dir;
    worst = std::max(worst, (ik.data().X_S0_P.translation() - expected).norm());
    worst_turn =
        std::max(worst_turn, orientationError(X0.linear(), ik.data().X_S0_P.linear()).norm());
  }
  INFO("FK(q_sd) vs analytic: worst " << worst / step * 100.0 << " % of the step, " << worst_turn
                                      << " rad of rotation; min velocity scale " << min_scale
                                      << ", max |FK - admittance| " << gap);
  CHECK(worst < 0.01 * step);
  CHECK(worst_turn < 1e-4);
}

TEST_CASE("The whole task-space tick (F/T, cap, admittance, IK) allocates nothing") {
  FtProcessor ft(armModel().toolBelowFt(), armModel().gravity_S0());
  ForceCap cap;
  ForceMonitor monitor;
  Admittance adm;
  IkParams p;
  p.q_posture = qInit();
  InverseKinematics ik(armModel(), p);
  ik.reset(qInit());
  adm.reset(ik.data().X_S0_P.translation(), ik.data().X_S0_P.linear());
  const Vector3d x_d = ik.data().X_S0_P.translation() + Vector3d(0.0, 0.0, -0.03);
  const Matrix3d R_d = ik.data().X_S0_P.linear();
  FtRaw raw;
  raw.wrench_ft = ft.toolWeightWrench(ik.data().X_S0_ft.linear());
  test::AllocationCounter counter;
  for (int k = 0; k < 300; ++k) {
    raw.counter = static_cast<std::uint32_t>(k);
    raw.wrench_ft[0] += 1e-4;
    const KinematicsData& kin = ik.data();  // stands in for FK(q_s)
    ft.update(raw, kin.X_S0_ft, kin.X_S0_P);
    if (k == 0) ft.tare();
    const Vector3d x_lim =
        cap.limit(x_d, adm.x_sd(), ft.f_s(), kin.X_S0_P.linear().col(0), adm.params().stiffness);
    adm.setPose(kin.X_S0_P.translation(), kin.X_S0_P.linear());
    adm.step(x_lim, R_d, ft.h_s());
    ik.step(adm.twist_sd(), adm.x_sd(), adm.R_sd());
    monitor.check(ft.f_s());
  }
  CHECK(counter.count() == 0);
  CHECK(ik.q_sd().allFinite());
}

TEST_CASE("The IK tick allocates nothing") {
  IkParams p;
  p.q_posture = qInit();
  InverseKinematics ik(armModel(), p);
  ik.reset(qInit());
  const Isometry3d X0 = ik.data().X_S0_P;
  Vector6d twist = Vector6d::Zero();
  twist[2] = 0.02;
  test::AllocationCounter counter;
  for (int k = 0; k < 300; ++k) {
    ik.step(twist);
    ik.step(twist, X0.translation(), X0.linear());
  }
  CHECK(counter.count() == 0);
  CHECK(ik.q_sd().allFinite());
}
