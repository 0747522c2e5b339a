// The shadow's observer (shadow/shadow.hpp, docs/shadow.md): its gains place the three
// poles of the estimation error at exp(-omega dt), checked on the eigenvalues of the error
// dynamics (I - L C) A computed here from the model of one joint, and the observer's step
// response to a constant disturbance torque on the simulated plant.
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>
#include <cmath>

#include "remedi/shadow/shadow.hpp"

using namespace remedi;

TEST_CASE("shadow observer gains: a triple pole at exp(-omega dt)") {
  for (double omega : {50.0, 150.0, 400.0}) {
    const double dt = 0.001;
    const auto g = shadow::observerGains(omega, dt);
    // Per unit inertia: q+ = q + dt v + dt^2 a, v+ = v + dt a, a+ = a; the gains act on
    // (e, e / dt, e / dt^2) for (q, v, a).
    Eigen::Matrix3d A;
    A << 1, dt, dt * dt, 0, 1, dt, 0, 0, 1;
    const Eigen::Vector3d L(g[0], g[1] / dt, g[2] / (dt * dt));
    const Eigen::Matrix3d F = A - L * A.row(0);
    const double z0 = std::exp(-omega * dt);
    // (z - z0)^3: the sum, the pairwise products and the product of the eigenvalues.
    const Eigen::Vector3cd ev = F.eigenvalues();
    const std::complex<double> sum = ev.sum(), prod = ev.prod(),
                               pairs = ev[0] * ev[1] + ev[1] * ev[2] + ev[0] * ev[2];
    CHECK(std::abs(sum - 3.0 * z0) < 1e-9);
    CHECK(std::abs(pairs - 3.0 * z0 * z0) < 1e-9);
    CHECK(std::abs(prod - z0 * z0 * z0) < 1e-9);
    // A constant unknown acceleration (a disturbance torque over the inertia), measured
    // through the angle only: the estimate converges to it, with the settling of a triple
    // pole (20 time constants: e^-20 times a polynomial in n).
    Eigen::Vector3d x(0.0, 0.0, 2.0), xh = Eigen::Vector3d::Zero();
    for (int n = 0; n < static_cast<int>(20.0 / (omega * dt)); ++n) {
      x = A * x;
      const Eigen::Vector3d pred = A * xh;
      xh = pred + L * (x[0] - pred[0]);
    }
    CHECK(xh[2] == Approx(2.0).epsilon(1e-3));
  }
}
