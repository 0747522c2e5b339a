// Llt6 replaces Eigen::LLT<Matrix6d>::compute() in the IK: the oracle is Eigen's LLT itself,
// bit for bit (factor, info, solve), on the matrices the IK meets (J J^T and J J^T - t^2 I at
// random configurations, near singularities included), random positive definite, rank-
// deficient, indefinite and non-finite ones, and matrices with signed zeros. The J J^T that
// the IK factors (timesTranspose) against Eigen's product the same way.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "remedi/controller/ik.hpp"
#include "remedi/controller/kinematics.hpp"
#include "remedi/controller/llt6.hpp"
#include "support/arm_model.hpp"
#include "support/random_q.hpp"

using namespace remedi;

namespace {

bool sameBits(const Matrix6d& a, const Matrix6d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 36) == 0;
}
bool sameBits(const Vector6d& a, const Vector6d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 6) == 0;
}

// One matrix through both; counts the factorisations that succeeded.
struct Compare {
  Eigen::LLT<Matrix6d> eigen;
  Llt6 mine;
  int same = 0, different = 0, succeeded = 0, failed = 0;
  void operator()(const Matrix6d& A, const Vector6d& b) {
    eigen.compute(A);
    mine.factor(A);
    bool ok = eigen.info() == mine.info() && sameBits(eigen.matrixLLT(), mine.matrixLLT());
    if (ok && eigen.info() == Eigen::Success) {
      ok = sameBits(Vector6d(eigen.solve(b)), Vector6d(mine.solve(b)));
      ++succeeded;
    } else if (ok) {
      ++failed;
    }
    ++(ok ? same : different);
  }
};

}  // namespace

TEST_CASE("Llt6 factors J J^T and its shift as Eigen's LLT does, bit for bit") {
  test::RandomConfigurations random(test::armModel(), 31);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  KinematicsData data;
  Compare c;
  for (int k = 0; k < 3000; ++k) {
    Vector7d q = random.withinLimits();
    if (k % 3 == 0) q[3] = 1e-3 * u(rng);  // the elbow stretched: near the singularity
    if (k % 5 == 0) q[5] = 1e-3 * u(rng);  // the wrist
    forwardKinematics(test::armModel(), q, data);
    const Matrix67d J = tipJacobian(data);
    const Matrix6d JJt = J * J.transpose();
    const Vector6d b = Vector6d::NullaryExpr([&] { return u(rng); });
    c(JJt, b);
    for (double t : {0.05, 0.1, 0.3}) c(JJt - t * t * Matrix6d::Identity(), b);
  }
  CHECK(c.different == 0);
  CHECK(c.succeeded > 1000);
  CHECK(c.failed > 1000);  // the shifted matrices near singularities: not positive definite
}

TEST_CASE("Llt6 on random, rank-deficient, indefinite and non-finite matrices is Eigen's LLT") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-8, 8);
  Compare c;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 20000; ++k) {
    Eigen::Matrix<double, 6, 7> B = Eigen::Matrix<double, 6, 7>::NullaryExpr(
        [&] { return std::ldexp(u(rng), exponent(rng) / 4); });
    const int kind = k % 6;
    if (kind == 1) B.col(k % 7).setZero(), B.row(k % 6).setZero();  // exact zeros, rank 5
    Matrix6d A = B * B.transpose();
    if (kind == 2) A -= 0.5 * A.diagonal().mean() * Matrix6d::Identity();          // indefinite
    if (kind == 3) A = 0.5 * (A + Matrix6d::NullaryExpr([&] { return u(rng); }));  // asymmetric
    if (kind == 4) A(k % 6, (k / 6) % 6) = (k % 2) ? nan : -0.0;
    if (kind == 5) A(k % 6, (k / 6) % 6) = -0.0, A((k / 6) % 6, k % 6) = -0.0;
    c(A, Vector6d::NullaryExpr([&] { return u(rng); }));
  }
  CHECK(c.different == 0);
  CHECK(c.succeeded > 5000);
  CHECK(c.failed > 1000);

  // The last column's update is a dot product in Eigen (no leading 0 + ...): with -0 in the
  // last row only the sign of L(5,4)'s zero tells the two forms apart.
  Matrix6d A = 0.5 * Matrix6d::Ones() + Matrix6d::Identity();
  A.row(5).head<5>().setConstant(-0.0);
  A.col(5).head<5>().setConstant(-0.0);
  Compare zeros;
  zeros(A, Vector6d::Ones());
  CHECK(zeros.different == 0);
  CHECK(zeros.succeeded == 1);
}

TEST_CASE("timesTranspose is Eigen's J * J^T, bit for bit") {
  // The IK's J J^T from the packets of its lower triangle, mirrored: against Eigen's product
  // at random configurations' Jacobians and random matrices over many magnitudes, some with
  // signed zeros.
  test::RandomConfigurations random(test::armModel(), 5);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-30, 30);
  KinematicsData data;
  int different = 0;
  for (int k = 0; k < 20000; ++k) {
    Matrix67d J;
    if (k % 2 == 0) {
      forwardKinematics(test::armModel(), random.withinLimits(), data);
      J = tipJacobian(data);
    } else {
      J = Matrix67d::NullaryExpr([&] { return std::ldexp(u(rng), exponent(rng)); });
      if (k % 6 == 1) J.col(k % 7).setConstant(-0.0);
      if (k % 6 == 3) J.row(k % 6).setZero();
    }
    const Matrix6d expected = J * J.transpose();
    if (!sameBits(timesTranspose(J), expected)) ++different;
  }
  CHECK(different == 0);
}
