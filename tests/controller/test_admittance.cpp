#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "remedi/controller/admittance.hpp"
#include "support/alloc_counter.hpp"

using namespace remedi;
using Catch::Matchers::Contains;

namespace {

constexpr double kPi = std::numbers::pi;

/// Oracle: free response y(t)/y(0) of m y'' + d y' + k y = 0 from rest, for any damping,
/// from the characteristic roots s1, s2: (s2 e^{s1 t} - s1 e^{s2 t}) / (s2 - s1).
double freeResponse(double m, double d, double k, double t) {
  const double wn = std::sqrt(k / m);
  const double zeta = d / (2.0 * std::sqrt(k * m));
  if (std::abs(zeta - 1.0) < 1e-9) return (1.0 + wn * t) * std::exp(-wn * t);
  const std::complex<double> root = std::sqrt(std::complex<double>(zeta * zeta - 1.0, 0.0));
  const std::complex<double> s1 = wn * (-zeta + root), s2 = wn * (-zeta - root);
  return ((s2 * std::exp(s1 * t) - s1 * std::exp(s2 * t)) / (s2 - s1)).real();
}

/// Oracle: the second-order low-pass of eqs (4)-(5), H(jw) = 1 / (1 - w^2 M/K + j w D/K).
std::complex<double> lowPass(double m, double d, double k, double w) {
  return 1.0 / std::complex<double>(1.0 - w * w * m / k, w * d / k);
}

Matrix3d randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

Vector3d randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vector3d(n(rng), n(rng), n(rng)).normalized();
}

/// Amplitude and phase of a sampled signal at angular frequency w (least squares over
/// whole periods): returns the complex phasor c with signal ~ Im(c e^{j w t}).
std::complex<double> phasor(const std::vector<double>& t, const std::vector<double>& y, double w) {
  double ss = 0, sc = 0, cc = 0, ys = 0, yc = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    const double s = std::sin(w * t[i]), c = std::cos(w * t[i]);
    ss += s * s;
    sc += s * c;
    cc += c * c;
    ys += y[i] * s;
    yc += y[i] * c;
  }
  // y = a sin + b cos = Im((a + j b) e^{j w t}).
  const double det = ss * cc - sc * sc;
  const double a = (ys * cc - yc * sc) / det;
  const double b = (yc * ss - ys * sc) / det;
  return {a, b};
}

}  // namespace

TEST_CASE("A 5 cm step of x_d follows the analytic step response of eq (8)") {
  const AdmittanceParams p;  // the paper's M, D, K
  const double zeta = p.damping / (2.0 * std::sqrt(p.stiffness * p.mass));
  CHECK(zeta == Approx(0.704).margin(0.001));
  std::mt19937 rng(3);
  Admittance adm(p);
  const Vector3d x0(0.55, 0.1, 0.05);
  const Matrix3d R0 = randomRotation(rng);
  adm.reset(x0, R0);
  const Vector3d dir = randomUnit(rng);
  const double step = 0.05;
  const Vector3d x_d = x0 + step * dir;
  double worst = 0.0, overshoot = 0.0;
  for (int k = 1; k <= 3000; ++k) {
    adm.step(x_d, R0, Vector6d::Zero());
    const double t = k * p.dt;
    const Vector3d expected = x_d - step * freeResponse(p.mass, p.damping, p.stiffness, t) * dir;
    worst = std::max(worst, (adm.x_sd() - expected).norm());
    overshoot = std::max(overshoot, (adm.x_sd() - x0).dot(dir) - step);
  }
  INFO("worst error " << worst / step * 100.0 << " % of the step; overshoot " << overshoot * 1000.0
                      << " mm");
  CHECK(worst < 0.01 * step);
  CHECK(worst < 1e-9);  // exact discretisation: agrees to rounding
  // Independent sanity check of the oracle: overshoot of a 2nd-order system.
  CHECK(overshoot / step ==
        Approx(std::exp(-zeta * kPi / std::sqrt(1.0 - zeta * zeta))).epsilon(1e-3));
  CHECK((adm.R_sd() - R0).norm() < 1e-12);
}

TEST_CASE("A 10 degree rotation step follows the analytic response of eq (9)") {
  const AdmittanceParams p;
  std::mt19937 rng(4);
  for (int trial = 0; trial < 5; ++trial) {
    Admittance adm(p);
    const Matrix3d R0 = randomRotation(rng);
    const Vector3d x0(0.5, 0.0, 0.1);
    adm.reset(x0, R0);
    const Vector3d axis = randomUnit(rng);
    const double step = 10.0 * kPi / 180.0;
    const Matrix3d R_d = Eigen::AngleAxisd(step, axis).toRotationMatrix() * R0;
    double worst = 0.0;
    for (int k = 1; k <= 3000; ++k) {
      adm.step(x0, R_d, Vector6d::Zero());
      const double t = k * p.dt;
      const double remaining = step * freeResponse(p.inertia_o, p.damping_o, p.stiffness_o, t);
      // Remaining rotation from R_sd to R_d, about the fixed axis (Eigen's angle-axis).
      const Eigen::AngleAxisd err(R_d * adm.R_sd().transpose());
      const Vector3d err_vec = err.angle() * err.axis();
      worst = std::max(worst, (err_vec - remaining * axis).norm());
    }
    INFO("worst error " << worst / step * 100.0 << " % of the step");
    CHECK(worst < 0.01 * step);
    CHECK(worst < 1e-9);
    CHECK((adm.x_sd() - x0).norm() < 1e-12);
  }
}

TEST_CASE(
    "Static equilibrium under a constant wrench: x_sd - x_d = f/K, Log(R_sd R_d^T) = mu/K_o") {
  AdmittanceParams p;
  p.stiffness = 800.0;
  p.stiffness_o = 6.0;
  Admittance adm(p);
  const Vector3d x_d(0.5, -0.1, 0.2);
  const Matrix3d R_d = Eigen::AngleAxisd(0.3, Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  adm.reset(x_d, R_d);
  const Vector3d f(3.0, -7.0, 12.0);
  const Vector3d mu(0.2, 0.1, -0.3);
  Vector6d h;
  h << f, mu;
  for (int k = 0; k < 20000; ++k) adm.step(x_d, R_d, h);
  CHECK((adm.x_sd() - x_d - f / p.stiffness).norm() < 1e-9);
  const Eigen::AngleAxisd rot(adm.R_sd() * R_d.transpose());
  CHECK((rot.angle() * rot.axis() - mu / p.stiffness_o).norm() < 1e-9);
  CHECK(adm.twist_sd().norm() < 1e-9);

  SECTION("disabled, the wrench is ignored and x_sd returns to x_d") {
    adm.setEnabled(false);
    for (int k = 0; k < 20000; ++k) adm.step(x_d, R_d, h);
    CHECK((adm.x_sd() - x_d).norm() < 1e-9);
    CHECK((adm.R_sd() - R_d).norm() < 1e-9);
  }
}

TEST_CASE("With f_s = 0, eq (8) is the low-pass filter of eqs (4)-(5), f_c = sqrt(K/M)/(2 pi)") {
  const AdmittanceParams p;
  const double fc = std::sqrt(p.stiffness / p.mass) / (2.0 * kPi);
  const double fco = std::sqrt(p.stiffness_o / p.inertia_o) / (2.0 * kPi);
  // With the paper's D, zeta = 0.704 ~ 1/sqrt(2): f_c is also the -3 dB frequency.
  CHECK(std::abs(lowPass(p.mass, p.damping, p.stiffness, 2 * kPi * fc)) ==
        Approx(std::pow(10.0, -3.0 / 20.0)).epsilon(0.005));
  for (const double ratio : {0.25, 1.0, 2.5}) {
    const double w = 2.0 * kPi * fc * ratio;
    const double wo = 2.0 * kPi * fco * ratio;
    Admittance adm(p);
    const Vector3d x0(0.5, 0.0, 0.1);
    const Vector3d axis = Vector3d(1, -2, 0.5).normalized();
    adm.reset(x0, Matrix3d::Identity());
    std::vector<double> t, y, a;
    const double amp = 0.01, amp_o = 0.05;
    const int n = 12000;
    for (int k = 0; k < n; ++k) {
      const double tk = k * p.dt;
      const Matrix3d R_d = Eigen::AngleAxisd(amp_o * std::sin(wo * tk), axis).toRotationMatrix();
      adm.step(x0 + amp * std::sin(w * tk) * Vector3d::UnitZ(), R_d, Vector6d::Zero());
      if (tk > 4.0) {  // transients have decayed by e^-20
        t.push_back(tk + p.dt);
        y.push_back(adm.x_sd().z() - x0.z());
        const Eigen::AngleAxisd r(adm.R_sd());
        a.push_back(r.angle() * r.axis().dot(axis));
      }
    }
    // The reference is held over each tick (ZOH): on average half a tick late.
    const std::complex<double> delay = std::exp(std::complex<double>(0.0, -w * p.dt / 2));
    const std::complex<double> delay_o = std::exp(std::complex<double>(0.0, -wo * p.dt / 2));
    const std::complex<double> H = phasor(t, y, w) / amp;
    const std::complex<double> Ho = phasor(t, a, wo) / amp_o;
    const std::complex<double> H_ref = lowPass(p.mass, p.damping, p.stiffness, w) * delay;
    const std::complex<double> Ho_ref =
        lowPass(p.inertia_o, p.damping_o, p.stiffness_o, wo) * delay_o;
    INFO("f/f_c " << ratio << ": |H| " << std::abs(H) << " vs " << std::abs(H_ref) << ", phase "
                  << std::arg(H) << " vs " << std::arg(H_ref) << "; rotation |H| " << std::abs(Ho)
                  << " vs " << std::abs(Ho_ref));
    CHECK(std::abs(H - H_ref) < 1e-3 * std::abs(H_ref));
    CHECK(std::abs(Ho - Ho_ref) < 2e-3 * std::abs(Ho_ref));
  }
}

TEST_CASE("The output twist takes the previous pose exactly to the new one") {
  std::mt19937 rng(8);
  Admittance adm;
  const Matrix3d R0 = randomRotation(rng);
  adm.reset(Vector3d(0.4, 0.1, 0.2), R0);
  const Matrix3d R_d = Eigen::AngleAxisd(0.6, randomUnit(rng)).toRotationMatrix() * R0;
  Vector6d h;
  h << 2.0, -1.0, 4.0, 0.05, 0.0, -0.02;
  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    const Vector3d x_prev = adm.x_sd();
    const Matrix3d R_prev = adm.R_sd();
    const Vector3d x_d(0.4 + 0.03 * std::sin(k * 0.01), 0.1, 0.25);
    adm.step(x_d, R_d, h);
    const double dt = adm.params().dt;
    const Vector3d w = adm.twist_sd().tail<3>();
    const Matrix3d R_next =
        Eigen::AngleAxisd(w.norm() * dt, w.normalized()).toRotationMatrix() * R_prev;
    worst = std::max(worst, (x_prev + adm.twist_sd().head<3>() * dt - adm.x_sd()).norm());
    worst = std::max(worst, (R_next - adm.R_sd()).norm());
  }
  CHECK(worst < 1e-12);
}

TEST_CASE("The orientation error is the angle-axis vector, 2 vec(q_d q_sd^-1) when small") {
  std::mt19937 rng(9);
  for (int k = 0; k < 200; ++k) {
    const Matrix3d R_sd = randomRotation(rng);
    const Vector3d axis = randomUnit(rng);
    const double angle = (k % 2 == 0) ? 1e-4 * (k + 1) : 0.015 * k;  // up to ~3 rad
    const Matrix3d R_d = Eigen::AngleAxisd(angle, axis).toRotationMatrix() * R_sd;
    CHECK((orientationError(R_d, R_sd) - angle * axis).norm() < 1e-9);
    if (angle < 0.02) {
      const Eigen::Quaterniond qd(R_d), qsd(R_sd);
      Eigen::Quaterniond dq = qd * qsd.inverse();
      if (dq.w() < 0) dq.coeffs() *= -1.0;
      // They differ by angle^3 / 24 (from atan(x) ~ sin(x) at second order).
      CHECK((orientationError(R_d, R_sd) - 2.0 * dq.vec()).norm() <
            angle * angle * angle / 20.0 + 1e-15);
    }
    CHECK((rotationFromVector(angle * axis) - Eigen::AngleAxisd(angle, axis).toRotationMatrix())
              .norm() < 1e-12);
  }
}

TEST_CASE("Admittance rejects bad parameters at set-up and survives bad inputs in the tick") {
  AdmittanceParams p;
  p.mass = -1.0;
  CHECK_THROWS_WITH(Admittance(p),
                    Contains("mass") && Contains("expected > 0") && Contains("got -1"));
  p = AdmittanceParams{};
  p.damping_o = 0.0;
  CHECK_THROWS_WITH(Admittance(p), Contains("damping_o"));

  Admittance adm;
  adm.reset(Vector3d(0.5, 0, 0), Matrix3d::Identity());
  Vector6d h = Vector6d::Zero();
  h[2] = std::numeric_limits<double>::quiet_NaN();
  adm.step(Vector3d(0.5, 0, 0.01), Matrix3d::Identity(), h);
  adm.step(Vector3d(std::nan(""), 0, 0), Matrix3d::Identity(), Vector6d::Zero());
  CHECK(adm.rejectedInputs() == 2);
  CHECK(adm.x_sd().allFinite());
  CHECK(adm.R_sd().allFinite());
}

TEST_CASE("The admittance tick allocates nothing") {
  Admittance adm;
  adm.reset(Vector3d(0.5, 0, 0.1), Matrix3d::Identity());
  const Matrix3d R_d = Eigen::AngleAxisd(0.2, Vector3d::UnitY()).toRotationMatrix();
  Vector6d h;
  h << 1, 2, 3, 0.1, 0.2, 0.3;
  test::AllocationCounter counter;
  for (int k = 0; k < 500; ++k) adm.step(Vector3d(0.52, 0.0, 0.1), R_d, h);
  CHECK(counter.count() == 0);
  CHECK(adm.x_sd().allFinite());
}
