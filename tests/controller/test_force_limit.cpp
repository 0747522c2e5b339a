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
  // 10 cm along the axis plus 3 cm sideways: in free space the axial part is cut to F_cap/K,
  // the sideways part is left alone (stage 1 bounds its speed).
  const double L = cap.params().force_cap / K;
  const Vector3d x_d = x_sd + 0.10 * axis + 0.03 * tangent;
  const Vector3d out = cap.limit(x_d, x_sd, Vector3d::Zero(), axis, K);
  CHECK((out - (x_sd + L * axis + 0.03 * tangent)).norm() < 1e-12);
  CHECK(cap.status().lead_limited);
  CHECK_FALSE(cap.status().in_contact);
  CHECK(cap.status().lead == Approx(0.10));
  // Backing away, or a small lead, is untouched.
  CHECK(cap.limit(x_sd - 0.2 * axis, x_sd, Vector3d::Zero(), axis, K) == x_sd - 0.2 * axis);
  CHECK(cap.limit(x_sd + 0.5 * L * axis, x_sd, Vector3d::Zero(), axis, K) == x_sd + 0.5 * L * axis);
  CHECK_FALSE(cap.status().lead_limited);
}

TEST_CASE("Stage 1 lets x_d move at approach_speed in every direction but straight back") {
  ForceCap cap;  // 0.1 m/s, 1 ms
  const double K = 500.0;
  const Vector3d x0(0.5, 0.0, 0.1);
  const Vector3d axis(0, 0, -1);
  cap.reset(x0);
  // A step 3 cm along the axis and 4 cm sideways: 5 cm, a ramp of 0.1 mm per tick along the
  // step's own direction (a sideways step reaches tilted skin as fast as an axial one).
  const Vector3d step = 0.03 * axis + 0.04 * Vector3d::UnitY();
  Vector3d out = x0;
  for (int k = 1; k <= 600; ++k) {
    out = cap.limit(x0 + step, x0, Vector3d::Zero(), axis, K);  // x_sd held: stage 2 idle
    const double s = std::min(1.0, k * 0.1 * 0.001 / 0.05);
    CHECK((out - (x0 + s * step)).norm() < 1e-12);
  }
  CHECK_FALSE(cap.status().rate_limited);  // 50 mm at 0.1 m/s: arrived after 0.5 s
  // Straight back along -n is immediate; its sideways part is not.
  const Vector3d back = out - 0.1 * axis + 0.01 * Vector3d::UnitX();
  const Vector3d out2 = cap.limit(back, x0, Vector3d::Zero(), axis, K);
  CHECK((out2 - (out - 0.1 * axis + 0.0001 * Vector3d::UnitX())).norm() < 1e-12);
  CHECK(cap.status().rate_limited);
}

TEST_CASE("In contact the lead is bounded along -f_s, not along the probe axis") {
  ForceCapParams p;
  p.approach_speed = std::numeric_limits<double>::infinity();
  ForceCap cap(p);
  const double K = 500.0;
  const double L = p.force_cap / K;
  const Vector3d x_sd(0.5, 0.0, 0.0);
  const Vector3d n = Vector3d(0.2, 0.1, -1.0).normalized();  // the push, not the probe axis
  const Vector3d axis = Vector3d(0, 0, -1);
  const Vector3d x_d = x_sd + 0.2 * n + 0.01 * n.unitOrthogonal();
  const Vector3d out = cap.limit(x_d, x_sd, -20.0 * n, axis, K);
  // The push takes the whole budget: nothing is left for the sideways centimetre.
  CHECK((out - (x_sd + L * n)).norm() < 1e-12);
  CHECK(cap.status().in_contact);
  CHECK((cap.status().push_dir_S0 - n).norm() < 1e-12);
  CHECK(cap.status().push_force == Approx(20.0));
  CHECK(cap.limit(x_d, x_sd, Vector3d::Constant(std::nan("")), axis, K) == x_sd);
}

TEST_CASE("In contact the whole lead is bounded, the push first (issue 12)") {
  ForceCapParams p;
  p.approach_speed = std::numeric_limits<double>::infinity();  // stage 2 alone
  ForceCap cap(p);
  const double K = 500.0;
  const double L = p.force_cap / K;
  const Vector3d x_sd(0.55, 0.2, 0.0);
  const Vector3d axis(0, 0, -1);
  // On the slope of curved skin the push is tilted 30 deg from the vertical; the doctor's x_d
  // is 25 cm straight down. Bounding only the part along n left 25 cm x sin 30 = 12.5 cm of
  // sideways lead, 62 N of spring force along the skin: the probe slid down the flank.
  const double tilt = 30.0 * std::numbers::pi / 180.0;
  const Vector3d n(std::sin(tilt), 0.0, -std::cos(tilt));
  const Vector3d x_d = x_sd + 0.25 * axis;
  const Vector3d out = cap.limit(x_d, x_sd, -15.0 * n, axis, K);
  INFO("lead " << (out - x_sd).transpose() << ", allowed " << L);
  CHECK((out - x_sd).norm() <= L * (1.0 + 1e-12));
  CHECK((out - (x_sd + L * n)).norm() < 1e-12);  // at the cap the spring pushes along n alone
  // Below the cap the push leaves the rest of the budget to the sideways part: a lead of
  // L/2 along n and L along the skin becomes L/2 along n and sqrt(3)/2 L along the skin.
  const Vector3d t = n.unitOrthogonal();
  const Vector3d out2 = cap.limit(x_sd + 0.5 * L * n + L * t, x_sd, -15.0 * n, axis, K);
  CHECK((out2 - (x_sd + 0.5 * L * n + std::sqrt(0.75) * L * t)).norm() < 1e-12);
  CHECK((out2 - x_sd).norm() == Approx(L));
  // A small lead in any direction is untouched, and so is backing off.
  const Vector3d small = x_sd + 0.3 * L * n + 0.3 * L * t;
  CHECK(cap.limit(small, x_sd, -15.0 * n, axis, K) == small);
  const Vector3d back = x_sd - 0.5 * n;
  CHECK(cap.limit(back, x_sd, -15.0 * n, axis, K) == back);
}

TEST_CASE("The lead is bounded from the measured tip as well as from x_sd") {
  ForceCapParams p;
  p.approach_speed = std::numeric_limits<double>::infinity();
  ForceCap cap(p);
  const double K = 500.0;
  const double L = p.force_cap / K;
  const Vector3d n(0, 0, -1);
  const Vector3d x_sd(0.5, 0.0, 0.0);
  const Vector3d x_s = x_sd - 0.02 * n;  // the arm is caught 2 cm short of x_sd
  const Vector3d out = cap.limit(x_sd + 0.3 * n, x_sd, x_s, -10.0 * n, n, K);
  CHECK((out - (x_s + L * n)).norm() < 1e-12);
  // A non-finite x_s is the other overload: x_sd alone.
  const Vector3d out2 =
      cap.limit(x_sd + 0.3 * n, x_sd, Vector3d::Constant(std::nan("")), -10.0 * n, n, K);
  CHECK((out2 - (x_sd + L * n)).norm() < 1e-12);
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
    const double F_cap = ForceCapParams{}.force_cap;
    CHECK(r.final == Approx(F_cap).epsilon(1e-4));  // equilibrium: K * allowed lead
    CHECK((wall.point - r.x_sd_final).dot(wall.normal) ==
          Approx(F_cap / wall.stiffness).epsilon(1e-4));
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
    const double F_cap = ForceCapParams{}.force_cap;
    CHECK(r.final == Approx(F_cap).epsilon(1e-3));
    CHECK(r.peak < F_cap + 1.0);
    CHECK(r2.final == Approx(F_cap).epsilon(1e-3));
    CHECK(r2.peak > 1.3 * F_cap);
  }
}

namespace {

/// Curved skin: a sphere of radius 0.17 m (the abdomen's half width) with the Hunt-Crossley
/// law of models/patient.yaml's abdomen (F = k d^1.5 + lambda d^1.5 d', k = 5443,
/// lambda = 2500) and gel friction mu = 0.1 regularised below 1 cm/s, as in the plant.
struct Sphere {
  Vector3d centre = Vector3d(0.62, 0.2, -0.17);
  double radius = 0.17;
  double k = 5443.0, lambda = 2500.0, mu = 0.1, slip = 0.01;
  Vector3d force(const Vector3d& x, const Vector3d& v) const {
    const Vector3d r = x - centre;
    const double depth = radius - r.norm();
    if (depth <= 0.0) return Vector3d::Zero();
    const Vector3d normal = r.normalized();  // out of the skin
    const double d15 = std::pow(depth, 1.5);
    const double fn = std::max(0.0, k * d15 + lambda * d15 * (-v.dot(normal)));
    const Vector3d v_t = v - v.dot(normal) * normal;
    return fn * normal - mu * fn * v_t / std::max(v_t.norm(), slip);
  }
};

}  // namespace

TEST_CASE("On curved skin a deep reference presses at F_cap where the probe is, no slide") {
  // The probe 2 cm above the skin, 3 cm to the side of the top (the skin there is tilted
  // 10 deg), x_d ramped at 0.25 m/s to 25 cm straight down. Before issue 12 the sideways
  // part of the lead, 25 cm x sin 10 deg ~ 4 cm (22 N against 3.5 N of friction), drove the
  // probe down the flank.
  const Sphere skin;
  Admittance adm;
  ForceCap cap;
  const double F_cap = cap.params().force_cap;
  const Vector3d top = skin.centre + skin.radius * Vector3d::UnitZ();
  const Vector3d x0 = top + Vector3d(-0.03, 0.0, 0.02);
  const Vector3d axis(0, 0, -1);
  adm.reset(x0, Matrix3d::Identity());
  Vector3d f_s = Vector3d::Zero();
  const double dt = adm.params().dt;
  double peak = 0.0;
  Vector3d first_contact = Vector3d::Constant(std::nan(""));
  for (int k = 0; k < 8000; ++k) {
    const double s = std::min(1.0, k * dt * 0.25 / 0.25);
    const Vector3d x_d = x0 + s * 0.25 * axis;
    const Vector3d x_lim = cap.limit(x_d, adm.x_sd(), f_s, axis, adm.params().stiffness);
    Vector6d h = Vector6d::Zero();
    h.head<3>() = f_s;
    adm.step(x_lim, Matrix3d::Identity(), h);
    f_s = skin.force(adm.x_sd(), adm.v_sd());
    if (!first_contact.allFinite() && f_s.norm() > 0.0) first_contact = adm.x_sd();
    peak = std::max(peak, f_s.norm());
    CHECK((x_lim - adm.x_sd()).norm() < F_cap / adm.params().stiffness + 0.002);
  }
  REQUIRE(first_contact.allFinite());
  // Where the probe is along the skin: the direction from the centre.
  const Vector3d u0 = (first_contact - skin.centre).normalized();
  const Vector3d u1 = (adm.x_sd() - skin.centre).normalized();
  const double slide = skin.radius * std::acos(std::min(1.0, u0.dot(u1)));
  INFO("peak " << peak << " N, final " << f_s.norm() << " N, slide " << slide * 1e3 << " mm");
  CHECK(slide < 0.02);  // 11 mm while the push builds up (below the cap); 424 mm before
  CHECK(f_s.norm() == Approx(F_cap).epsilon(0.01));
  CHECK(peak < F_cap + 1.0);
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
