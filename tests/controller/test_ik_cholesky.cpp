// The IK's step away from singularities solves J J^T by Cholesky instead of decomposing it;
// against an oracle it does not use (Eigen's complete orthogonal decomposition of J, the
// Moore-Penrose pseudoinverse) the joint velocities are the same, the damped branch still
// takes over below the threshold, and the reported sigma_min is an upper bound of the true
// one (a JacobiSVD) that converges to it.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <random>

#include "remedi/controller/ik.hpp"
#include "support/arm_model.hpp"
#include "support/mujoco_fixture.hpp"
#include "support/random_q.hpp"

using namespace remedi;

namespace {

using test::armModel;
using test::awayFromLimits;
using test::minSingularValue;

}  // namespace

TEST_CASE("Away from singularities the IK's Cholesky step is the Moore-Penrose step") {
  IkParams p;
  p.posture_gain = p.limit_gain = 0.0;  // no null-space motion: q' = J# X'
  InverseKinematics ik(armModel(), p);
  test::RandomConfigurations random(armModel(), 77);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  KinematicsData data;
  int tested = 0;
  double worst = 0.0;
  for (int k = 0; k < 600 && tested < 200; ++k) {
    const Vector7d q = random.withinLimits();
    if (!awayFromLimits(q, 0.2)) continue;
    forwardKinematics(armModel(), q, data);
    const Matrix67d J = tipJacobian(data);
    if (minSingularValue(J) < 1.1 * p.sigma_threshold) continue;
    ik.reset(q);
    Vector6d twist;
    for (int i = 0; i < 6; ++i) twist[i] = (i < 3 ? 0.05 : 0.1) * u(rng);
    const IkStatus& s = ik.step(twist);
    REQUIRE(s.lambda == 0.0);
    REQUIRE(s.scale == 1.0);
    const Eigen::MatrixXd Jd = J;
    const Eigen::VectorXd expected = Jd.completeOrthogonalDecomposition().pseudoInverse() * twist;
    worst = std::max(worst, (ik.dq_sd() - expected).norm() / expected.norm());
    CHECK(s.sigma_min >= minSingularValue(J) * (1.0 - 1e-12));  // an upper bound
    CHECK(s.sigma_min > p.sigma_threshold);
    ++tested;
  }
  INFO(tested << " configurations, worst relative difference " << worst);
  REQUIRE(tested > 100);
  CHECK(worst < 1e-10);
}

TEST_CASE("The IK's sigma_min converges to the smallest singular value while it stays") {
  IkParams p;
  p.posture_gain = p.limit_gain = 0.0;
  InverseKinematics ik(armModel(), p);
  test::RandomConfigurations random(armModel(), 78);
  KinematicsData data;
  int tested = 0;
  for (int k = 0; k < 200 && tested < 20; ++k) {
    const Vector7d q = random.withinLimits();
    if (!awayFromLimits(q, 0.2)) continue;
    forwardKinematics(armModel(), q, data);
    const double truth = minSingularValue(tipJacobian(data));
    if (truth < 1.1 * p.sigma_threshold) continue;
    ik.reset(q);
    for (int i = 0; i < 200; ++i) ik.step(Vector6d::Zero());  // q_sd stays at q
    INFO("true sigma_min " << truth << ", reported " << ik.status().sigma_min);
    CHECK(ik.status().sigma_min == Approx(truth).epsilon(1e-6));
    ++tested;
  }
  REQUIRE(tested >= 10);
}

TEST_CASE("Below the threshold the IK damps as the eigen-decomposition says") {
  IkParams p;
  p.posture_gain = p.limit_gain = 0.0;
  InverseKinematics ik(armModel(), p);
  test::RandomConfigurations random(armModel(), 79);
  KinematicsData data;
  Eigen::SelfAdjointEigenSolver<Matrix6d> solver;
  Matrix76d pinv;
  int tested = 0;
  for (int k = 0; k < 4000 && tested < 30; ++k) {
    Vector7d q = random.withinLimits();
    q[3] = 0.02 * (k % 5);  // the elbow near straight: sigma_min small
    forwardKinematics(armModel(), q, data);
    const Matrix67d J = tipJacobian(data);
    const double truth = minSingularValue(J);
    if (truth > 0.9 * p.sigma_threshold) continue;
    ik.reset(q);
    const Vector6d twist = (Vector6d() << 0.01, -0.02, 0.01, 0.0, 0.05, 0.0).finished();
    const IkStatus& s = ik.step(twist);
    double lambda = 0.0;
    dampedPseudoInverse(J, p.sigma_threshold, p.lambda_max, solver, pinv, lambda);
    CHECK(s.sigma_min == Approx(truth).margin(1e-9));
    CHECK(s.lambda == Approx(lambda).margin(1e-15));
    CHECK(s.lambda > 0.0);
    if (s.scale == 1.0)
      CHECK((ik.dq_sd() - pinv * twist).norm() < 1e-9 * (pinv * twist).norm() + 1e-15);
    ++tested;
  }
  REQUIRE(tested >= 10);
}
