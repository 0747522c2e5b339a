#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "remedi/controller/admittance.hpp"
#include "remedi/controller/force_limit.hpp"
#include "support/alloc_counter.hpp"

using namespace remedi;
using Catch::Matchers::Contains;

namespace {

/// A frictionless flat wall (skin) with a linear spring and damper: the environment's force
/// on a probe at x, moving at v [N].
struct Wall {
  Vector3d point = Vector3d(0.5, 0.0, 0.0);  // on the surface [m]
  Vector3d normal = Vector3d::UnitZ();       // out of the wall [-]
  double stiffness = 3000.0;                 // [N/m], stiffer than the abdomen
  double damping = 5.0;                      // [N s/m]
  Vector3d force(const Vector3d& x, const Vector3d& v) const {
    const double depth = (point - x).dot(normal);
    if (depth <= 0.0) return Vector3d::Zero();
    const double f = std::max(0.0, stiffness * depth - damping * v.dot(normal));
    return f * normal;
  }
};

struct PushResult {
  double peak = 0.0;   // [N]
  double final = 0.0;  // [N]
  Vector3d x_sd_final = Vector3d::Zero();
};

/// Closed loop: cap -> admittance -> probe tracking x_sd exactly -> wall -> f_s. x_d moves
/// from 2 cm above the wall to `depth_past` beyond it along `dir` at `speed` (a step if 0).
PushResult push(const Wall& wall, const Vector3d& dir, double depth_past, double speed, bool capped,
                const ForceCapParams& cap_params = {}, double seconds = 8.0) {
  Admittance adm;
  ForceCap cap(cap_params);
  const Vector3d x0 = wall.point + 0.02 * wall.normal;
  const Vector3d x_end = wall.point + depth_past * dir;
  adm.reset(x0, Matrix3d::Identity());
  PushResult r;
  Vector3d f_s = Vector3d::Zero();
  const double dt = adm.params().dt;
  const double travel = (x_end - x0).norm();
  for (int k = 0; k < static_cast<int>(seconds / dt); ++k) {
    const double s = speed > 0.0 ? std::min(1.0, k * dt * speed / travel) : 1.0;
    const Vector3d x_ref = x0 + s * (x_end - x0);
    const Vector3d x_d =
        capped ? cap.limit(x_ref, adm.x_sd(), f_s, dir, adm.params().stiffness) : x_ref;
    Vector6d h = Vector6d::Zero();
    h.head<3>() = f_s;
    adm.step(x_d, Matrix3d::Identity(), h);
    f_s = wall.force(adm.x_sd(), adm.v_sd());
    r.peak = std::max(r.peak, f_s.norm());
  }
  r.final = f_s.norm();
  r.x_sd_final = adm.x_sd();
  return r;
}

}  // namespace

TEST_CASE("Stage 2 bounds the lead along the probe axis in free space, closed form") {
  ForceCapParams p;
  p.approach_speed = std::numeric_limits<double>::infinity();  // stage 2 alone
  ForceCap cap(p);
  const double K = 500.0;
  const Vector3d x_sd(0.5, 0.1, 0.2);
  const Vector3d axis = Vector3d(0, -1, -1).normalized();
  const Vector3d tangent = Vector3d(1, 0, 0);
  // 10 cm along the axis plus 3 cm sideways: the axial part is cut to F_cap/K = 7 cm.
  const Vector3d x_d = x_sd + 0.10 * axis + 0.03 * tangent;
  const Vector3d out = cap.limit(x_d, x_sd, Vector3d::Zero(), axis, K);
  CHECK((out - (x_sd + 35.0 / K * axis + 0.03 * tangent)).norm() < 1e-12);
  CHECK(cap.status().lead_limited);
  CHECK_FALSE(cap.status().in_contact);
  CHECK(cap.status().lead == Approx(0.10));
  // Backing away, or a small lead, is untouched.
  CHECK(cap.limit(x_sd - 0.2 * axis, x_sd, Vector3d::Zero(), axis, K) == x_sd - 0.2 * axis);
  CHECK(cap.limit(x_sd + 0.05 * axis, x_sd, Vector3d::Zero(), axis, K) == x_sd + 0.05 * axis);
  CHECK_FALSE(cap.status().lead_limited);
}

TEST_CASE("Stage 1 lets x_d advance along the push at approach_speed, freely elsewhere") {
  ForceCap cap;  // 0.1 m/s, 1 ms
  const double K = 500.0;
  const Vector3d x0(0.5, 0.0, 0.1);
  const Vector3d axis(0, 0, -1);
  cap.reset(x0);
  const Vector3d x_d = x0 + 0.05 * axis + 0.02 * Vector3d::UnitY();  // a step
  Vector3d out = x0;
  for (int k = 1; k <= 600; ++k) {
    out = cap.limit(x_d, x0, Vector3d::Zero(), axis, K);  // x_sd held: stage 2 stays idle
    const double expected = std::min(0.05, k * 0.1 * 0.001);
    CHECK((out - (x0 + expected * axis + 0.02 * Vector3d::UnitY())).norm() < 1e-12);
  }
  CHECK_FALSE(cap.status().rate_limited);  // 50 mm at 0.1 m/s: arrived after 0.5 s
  // Retraction is immediate.
  out = cap.limit(x0 - 0.1 * axis, x0, Vector3d::Zero(), axis, K);
  CHECK(out == x0 - 0.1 * axis);
}

TEST_CASE("In contact the lead is bounded along -f_s, not along the probe axis") {
  ForceCapParams p;
  p.approach_speed = std::numeric_limits<double>::infinity();
  ForceCap cap(p);
  const double K = 500.0;
  const Vector3d x_sd(0.5, 0.0, 0.0);
  const Vector3d n = Vector3d(0.2, 0.1, -1.0).normalized();  // the push, not the probe axis
  const Vector3d axis = Vector3d(0, 0, -1);
  const Vector3d x_d = x_sd + 0.2 * n + 0.01 * n.unitOrthogonal();
  const Vector3d out = cap.limit(x_d, x_sd, -20.0 * n, axis, K);
  CHECK((out - (x_sd + 0.07 * n + 0.01 * n.unitOrthogonal())).norm() < 1e-12);
  CHECK(cap.status().in_contact);
  CHECK((cap.status().push_dir_S0 - n).norm() < 1e-12);
  CHECK(cap.status().push_force == Approx(20.0));
  CHECK(cap.limit(x_d, x_sd, Vector3d::Constant(std::nan("")), axis, K) == x_sd);
}

TEST_CASE("Pushing 10 cm past the skin settles at exactly F_cap and never exceeds 40 N") {
  Wall wall;
  const Vector3d into = -wall.normal;
  SECTION("without the cap it would settle above 40 N") {
    const PushResult r = push(wall, into, 0.10, 0.05, false);
    // Equilibrium of springs in series: K (x_d - x) = k_w d, x_d - x + d = 10 cm.
    const double expected = 0.10 * 500.0 * wall.stiffness / (500.0 + wall.stiffness);
    CHECK(r.final == Approx(expected).epsilon(1e-4));
    CHECK(r.final > 40.0);
  }
  SECTION("capped, driven at 5 cm/s along the normal") {
    const PushResult r = push(wall, into, 0.10, 0.05, true);
    INFO("peak " << r.peak << " N, final " << r.final << " N");
    CHECK(r.final == Approx(35.0).epsilon(1e-4));  // equilibrium: K * allowed lead
    CHECK((wall.point - r.x_sd_final).dot(wall.normal) ==
          Approx(35.0 / wall.stiffness).epsilon(1e-4));
    CHECK(r.peak < 40.0);
  }
  SECTION("capped, a 10 cm step along an axis tilted 30 degrees from the normal, stiff skin") {
    Wall stiff = wall;
    stiff.stiffness = 5000.0;
    const Vector3d tilted =
        (Eigen::AngleAxisd(30.0 * std::numbers::pi / 180.0, Vector3d::UnitX()) * into).normalized();
    const PushResult r = push(stiff, tilted, 0.10, 0.0, true);
    // Stage 2 alone: the saturated lead loads mass + skin like a step of F_cap, which the
    // lightly damped contact (zeta = D / (2 sqrt(M k_skin)) = 0.22) overshoots.
    ForceCapParams lead_only;
    lead_only.approach_speed = std::numeric_limits<double>::infinity();
    const PushResult r2 = push(stiff, tilted, 0.10, 0.0, true, lead_only);
    INFO("peak " << r.peak << " N, final " << r.final << " N; lead bound alone: peak " << r2.peak
                 << " N");
    CHECK(r.final == Approx(35.0).epsilon(1e-3));
    CHECK(r.peak < 40.0);
    CHECK(r2.final == Approx(35.0).epsilon(1e-3));
    CHECK(r2.peak > 40.0);
  }
}

TEST_CASE("The force monitor flags |f_s| above 40 N") {
  ForceMonitor monitor;
  CHECK_FALSE(monitor.check(Vector3d(0, 0, 39.9)));
  CHECK(monitor.check(Vector3d(30.0, 0, 27.0)));  // 40.36 N in total, below 40 on each axis
  CHECK(monitor.lastMagnitude() == Approx(std::hypot(30.0, 27.0)));
  CHECK(monitor.check(Vector3d::Constant(std::numeric_limits<double>::infinity())));
  CHECK(monitor.ticksOver() == 2);
  CHECK(monitor.maxMagnitude() == Approx(std::hypot(30.0, 27.0)));
  monitor.reset();
  CHECK(monitor.ticksOver() == 0);
  CHECK_THROWS_WITH(ForceMonitor(ForceMonitorParams{-1.0}),
                    Contains("limit") && Contains("got -1"));
  ForceCapParams p;
  p.force_cap = 0.0;
  CHECK_THROWS_WITH(ForceCap(p), Contains("force_cap") && Contains("expected > 0 N"));
}

TEST_CASE("The cap and the monitor allocate nothing") {
  ForceCap cap;
  ForceMonitor monitor;
  Vector3d x_d(0.5, 0.0, -0.1), x_sd(0.5, 0.0, 0.0), sum = Vector3d::Zero();
  test::AllocationCounter counter;
  for (int k = 0; k < 500; ++k) {
    const Vector3d f(0.0, 0.0, 0.1 * k);
    sum += cap.limit(x_d, x_sd, f, -Vector3d::UnitZ(), 500.0);
    monitor.check(f);
  }
  CHECK(counter.count() == 0);
  CHECK(sum.allFinite());
}
