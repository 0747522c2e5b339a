#include <catch2/catch.hpp>

#include <cmath>

#include "remedi/controller/joint_trajectory.hpp"
#include "support/alloc_counter.hpp"

using namespace remedi;

TEST_CASE("Joint trajectories are smooth, synchronised and within the limits") {
  const Vector7d q0 = (Vector7d() << 0, 0.5, -0.2, -1.0, 0.3, 0.1, 2.0).finished();
  const Vector7d q1 = (Vector7d() << 1.2, 0.4, 0.6, -2.0, 0.3, -0.9, -1.0).finished();
  const Vector7d v_max = (Vector7d() << 0.5, 0.5, 0.5, 0.5, 1.0, 1.0, 1.0).finished();
  const Vector7d a_max = Vector7d::Constant(1.0);
  JointTrajectory traj;
  traj.plan(q0, q1, 2.0, v_max, a_max);
  Vector7d q, dq, dq_prev;
  traj.sample(2.0, q, dq);
  CHECK((q - q0).norm() < 1e-15);
  CHECK(dq.norm() < 1e-15);
  // Walk the trajectory at 1 kHz: velocities and (finite-difference) accelerations within
  // the limits, and velocity = d q / dt.
  const double dt = 0.001;
  Vector7d q_prev = q;
  dq_prev = dq;
  double worst_v = 0.0, worst_a = 0.0, worst_fd = 0.0;
  for (double t = 2.0 + dt; t <= 2.0 + traj.duration() + 0.01; t += dt) {
    traj.sample(t, q, dq);
    worst_v = std::max(worst_v, dq.cwiseQuotient(v_max).cwiseAbs().maxCoeff());
    worst_a = std::max(worst_a, ((dq - dq_prev) / dt).cwiseQuotient(a_max).cwiseAbs().maxCoeff());
    worst_fd = std::max(worst_fd, ((q - q_prev) / dt - 0.5 * (dq + dq_prev)).cwiseAbs().maxCoeff());
    q_prev = q;
    dq_prev = dq;
  }
  CHECK(worst_v <= 1.0 + 1e-9);
  CHECK(worst_a <= 1.0 + 1e-3);
  CHECK(worst_v > 0.99);  // time-scaled to the slowest joint: one limit is reached
  CHECK(worst_fd < 1e-4);
  CHECK((q - q1).norm() < 1e-12);
  CHECK(traj.done(2.0 + traj.duration()));
  // Synchronised: every joint is the same fraction of the way at mid-time.
  traj.sample(2.0 + 0.5 * traj.duration(), q, dq);
  for (int i = 0; i < kNumJoints; ++i) {
    if (q1[i] != q0[i]) CHECK((q[i] - q0[i]) / (q1[i] - q0[i]) == Approx(0.5));
  }
}

TEST_CASE("Sampling a trajectory allocates nothing") {
  JointTrajectory traj;
  traj.plan(Vector7d::Zero(), Vector7d::Ones(), 0.0, Vector7d::Ones(), Vector7d::Ones());
  Vector7d q, dq;
  test::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) traj.sample(0.001 * k, q, dq);
  CHECK(counter.count() == 0);
}

TEST_CASE("The quintic blend: its ends, its symmetry and its rate") {
  // s = 10 t^3 - 15 t^4 + 6 t^5 written out term by term, the oracle for quintic().
  auto polynomial = [](double t) {
    return 10.0 * std::pow(t, 3) - 15.0 * std::pow(t, 4) + 6.0 * std::pow(t, 5);
  };
  CHECK(quintic(0.0) == 0.0);
  CHECK(quintic(1.0) == 1.0);
  CHECK(quinticRate(0.0) == 0.0);
  CHECK(quinticRate(1.0) == 0.0);
  const double h = 1e-6;
  for (double t = 0.0; t <= 1.0; t += 0.01) {
    INFO("t = " << t);
    CHECK(quintic(t) == Approx(polynomial(t)).margin(1e-15));
    CHECK(quintic(t) + quintic(1.0 - t) == Approx(1.0).margin(1e-15));  // point symmetry
    if (t >= h && t <= 1.0 - h) {
      const double fd = (quintic(t + h) - quintic(t - h)) / (2.0 * h);
      CHECK(quinticRate(t) == Approx(fd).margin(1e-8));
    }
  }
  CHECK(quinticRate(0.5) == Approx(JointTrajectory::kPeakVelocity));
}

TEST_CASE("The trajectory follows the quintic blend") {
  // Its own evaluation order of the same polynomial (kept for byte-identical logs) stays
  // within 4e-15 of quintic(); its velocity is quinticRate() / T.
  JointTrajectory traj;
  const Vector7d q0 = Vector7d::Zero(), q1 = Vector7d::Ones();
  traj.plan(q0, q1, 0.0, Vector7d::Ones(), Vector7d::Ones());
  const double T = traj.duration();
  Vector7d q, dq;
  for (int k = 0; k <= 1000; ++k) {
    const double s = k / 1000.0;
    traj.sample(s * T, q, dq);
    INFO("s = " << s);
    CHECK(std::abs(q[0] - quintic(s)) <= 4e-15);  // measured: at most 1.8e-15
    CHECK(dq[0] == Approx(quinticRate(s) / T).margin(1e-12));
  }
}
