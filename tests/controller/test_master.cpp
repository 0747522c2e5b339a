#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "remedi/controller/master.hpp"
#include "support/alloc_counter.hpp"

using namespace remedi;
using Catch::Matchers::Contains;

namespace {

constexpr double kPi = std::numbers::pi;

Matrix3d axisAngle(double a, const Vector3d& axis) {
  return Eigen::AngleAxisd(a, axis.normalized()).toRotationMatrix();
}

double maxAbs(const Matrix3d& A) {
  return A.cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("Eq (11): R = Rz(phi_z) Ry(phi_y) Rx(phi_x), X applied first") {
  const Vector3d phi(0.3, -0.7, 2.1);
  const Matrix3d expected = axisAngle(phi.z(), Vector3d::UnitZ()) *
                            axisAngle(phi.y(), Vector3d::UnitY()) *
                            axisAngle(phi.x(), Vector3d::UnitX());
  CHECK(maxAbs(rotationFromEuler(phi) - expected) < 1e-15);
  // A turn about X alone turns the frame about its own first axis, which stays put.
  const Matrix3d R = rotationFromEuler(Vector3d(1.0, 0.0, 0.0));
  CHECK((R.col(0) - Vector3d::UnitX()).norm() < 1e-15);
}

TEST_CASE("Euler extraction inverts eq (11) away from the singularity") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-kPi, kPi), uy(-kPi / 2 + 1e-6, kPi / 2 - 1e-6);
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const Vector3d phi(ux(rng), uy(rng), ux(rng));
    const Vector3d back = eulerFromRotation(rotationFromEuler(phi));
    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(wrapAngle(back[k] - phi[k])));
  }
  // Within 1e-6 rad of the pole the conditioning costs digits: 1e-16 / 1e-6.
  CHECK(worst < 1e-9);
}

TEST_CASE("Euler extraction at phi_y = +-90 deg: phi_z from the hint, R reproduced exactly") {
  for (double sy : {1.0, -1.0}) {
    for (double phi_x : {-2.0, 0.0, 0.4, 3.0}) {
      for (double phi_z : {-1.0, 0.0, 2.5}) {
        const Matrix3d R = rotationFromEuler(Vector3d(phi_x, sy * kPi / 2, phi_z));
        for (double hint : {0.0, 1.2, phi_z}) {
          const Vector3d e = eulerFromRotation(R, hint);
          CHECK(e.y() == Approx(sy * kPi / 2).margin(1e-12));
          CHECK(e.z() == Approx(wrapAngle(hint)).margin(1e-15));
          CHECK(maxAbs(rotationFromEuler(e) - R) < 1e-12);
          if (hint == phi_z) CHECK(std::abs(wrapAngle(e.x() - phi_x)) < 1e-12);
        }
      }
    }
  }
  // Just off the pole the regular branch is taken and still reproduces R.
  const Matrix3d R = rotationFromEuler(Vector3d(0.5, kPi / 2 - 1e-8, 0.2));
  CHECK(maxAbs(rotationFromEuler(eulerFromRotation(R)) - R) < 1e-12);
}

TEST_CASE("wrapAngle and rotationAngle") {
  CHECK(wrapAngle(kPi) == Approx(kPi));
  CHECK(wrapAngle(-kPi) == Approx(kPi));
  CHECK(wrapAngle(3 * kPi / 2) == Approx(-kPi / 2));
  CHECK(wrapAngle(-7.0) == Approx(-7.0 + 2 * kPi));
  CHECK(rotationAngle(Matrix3d::Identity()) == 0.0);
  CHECK(rotationAngle(axisAngle(0.3, Vector3d(1, 2, 3))) == Approx(0.3).epsilon(1e-14));
  CHECK(rotationAngle(axisAngle(kPi - 1e-9, Vector3d(1, -1, 0))) == Approx(kPi - 1e-9));
  CHECK(rotationAngle(axisAngle(kPi, Vector3d(0, 0, 1))) == Approx(kPi));
}

TEST_CASE("MasterFrame: identity by default, yaw exact, general rotations consistent") {
  const MasterFrame id;
  const Vector3d phi(3.5, 0.2, -4.0);  // unwrapped, as the encoders count
  CHECK(id.eulerToS0(phi) == phi);
  CHECK(id.toS0(Vector3d(1, 2, 3)) == Vector3d(1, 2, 3));

  const MasterFrame yaw(axisAngle(0.5, Vector3d::UnitZ()));
  CHECK(yaw.aboutZ());
  const Vector3d e = yaw.eulerToS0(phi);
  CHECK(e.x() == phi.x());
  CHECK(e.z() == Approx(phi.z() + 0.5));
  CHECK(maxAbs(rotationFromEuler(e) - yaw.rotationToS0(phi)) < 1e-14);

  const MasterFrame tilted(axisAngle(0.4, Vector3d(1, 1, 0)));
  CHECK_FALSE(tilted.aboutZ());
  CHECK(maxAbs(rotationFromEuler(tilted.eulerToS0(phi)) - tilted.rotationToS0(phi)) < 1e-12);
  const Vector3d v(0.1, -0.2, 0.3);
  CHECK((tilted.toM0(tilted.toS0(v)) - v).norm() < 1e-15);

  Matrix3d bad = Matrix3d::Identity();
  bad(0, 0) = 2.0;
  CHECK_THROWS_WITH(MasterFrame(bad), Contains("MasterFrame: R_S0_M0: expected a rotation"));
  CHECK_THROWS_AS(MasterFrame(-Matrix3d::Identity()), std::invalid_argument);
}

TEST_CASE("The Euler functions and the frame allocate nothing") {
  const MasterFrame frame(axisAngle(0.3, Vector3d(0, 1, 1)));
  Vector3d sum = Vector3d::Zero();
  test::AllocationCounter counter;
  for (int n = 0; n < 4000; ++n) {
    const Vector3d phi(0.5e-3 * n, 0.1, -0.1);
    sum += eulerFromRotation(rotationFromEuler(phi)) + frame.eulerToS0(phi);
  }
  CHECK(counter.count() == 0);
  CHECK(sum.allFinite());
}
