#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "remedi/controller/kinematics.hpp"
#include "remedi/controller/setpoint.hpp"
#include "remedi/sim/doctor_hand.hpp"  // the scripted hand as a test input
#include "support/alloc_counter.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;
using Catch::Matchers::Contains;
using sim::HandKeyframe;
using sim::ScriptedHand;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kDt = 0.001;

Matrix3d Rx(double a) {
  return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix();
}

// R_s(0) of this arm: at q = 0 the probe points along +x of S0 (checked against FK below).
const Matrix3d kRs0 = Rx(kPi);

/// The real probe's orientation for Euler angles phi of R_s R_s(0)^T.
Matrix3d probe(const Vector3d& phi) {
  return rotationFromEuler(phi) * kRs0;
}

/// Keyframes: rest at phi0 until the press at 0.5 s, hold, then turn by `turn` about the
/// dummy's own X axis (phi_x += turn) and translate by dx between 1.0 and 3.0 s.
ScriptedHand turnScript(const Vector3d& phi0, double turn, const Vector3d& dx = Vector3d::Zero()) {
  const Vector3d x0(0.02, -0.01, 0.03);
  std::vector<HandKeyframe> k = {{0.0, x0, phi0, false},
                                 {0.5, x0, phi0, true},
                                 {1.0, x0, phi0, true},
                                 {3.0, x0 + dx, phi0 + Vector3d(turn, 0.0, 0.0), true}};
  return ScriptedHand(k);
}

struct Run {
  Matrix3d R_coupled = Matrix3d::Identity();  // R_d just after the coupling
  Matrix3d R_end = Matrix3d::Identity();
  Vector3d x_coupled = Vector3d::Zero(), x_end = Vector3d::Zero();
  double worst_x_axes = 0.0;  // max angle between R_d e1 and R_m e1 while coupled [rad]
  bool ever_coupled = false;
};

/// The ideal slave: the probe is always at the reference (x_s = x_d, R_s = R_d).
Run drive(Setpoint& sp, const ScriptedHand& hand, const Vector3d& x0, const Matrix3d& R0,
          double seconds = 3.5) {
  sp.reset(x0, R0);
  Run r;
  for (int k = 0; k <= static_cast<int>(seconds / kDt); ++k) {
    const MasterSample m = hand.sample(k * kDt);
    const SetpointStatus& s = sp.update(m, sp.x_d(), sp.R_d());
    if (s.coupled_now) {
      r.R_coupled = sp.R_d();
      r.x_coupled = sp.x_d();
    }
    if (s.coupled) {
      r.ever_coupled = true;
      const Vector3d a = sp.R_d().col(0), b = rotationFromEuler(m.phi_m).col(0);
      r.worst_x_axes = std::max(r.worst_x_axes, std::atan2(a.cross(b).norm(), a.dot(b)));
    }
  }
  r.R_end = sp.R_d();
  r.x_end = sp.x_d();
  return r;
}

struct Turn {
  double angle = 0.0;           // [rad]
  double from_own_x = 0.0;      // angle between the turn's axis and the probe's X [rad]
  double signed_about_x = 0.0;  // the turn's component about the probe's own X [rad]
};

/// The probe's turn from R0 to R1, in its own frame (R0^T R1).
Turn turnOf(const Matrix3d& R0, const Matrix3d& R1) {
  const Eigen::AngleAxisd aa(R0.transpose() * R1);
  Turn t;
  t.angle = rotationAngle(R0.transpose() * R1);
  t.from_own_x = std::acos(std::min(1.0, std::abs(aa.axis().x())));
  t.signed_about_x = aa.angle() * aa.axis().x();
  return t;
}

}  // namespace

TEST_CASE("R_s(0), the tip's orientation at q = 0, is Rx(pi): the probe along +x of S0") {
  const RobotModel model = RobotModel::fromUrdfFile(test::projectPath("models/remedi_arm.urdf"));
  KinematicsData data;
  forwardKinematics(model, Vector7d::Zero(), data);
  CHECK((data.X_S0_P.linear() - kRs0).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("Fig. 11a, incremental: 90 deg misaligned, a 180 deg dummy turn about its X") {
  // The real probe points down (its X along -z); the dummy's X is horizontal along +x.
  const Matrix3d R0 = probe(Vector3d(0.0, kPi / 2, 0.0));
  Setpoint sp(kRs0);
  const Run r = drive(sp, turnScript(Vector3d::Zero(), kPi), Vector3d(0.4, 0.2, 0.1), R0);
  REQUIRE(r.ever_coupled);
  CHECK(sp.status().couplings == 1);
  CHECK(rotationAngle(r.R_coupled * R0.transpose()) < 1e-12);  // no jump at the press
  const Turn t = turnOf(r.R_coupled, r.R_end);
  // The probe turns 180 deg about S0's x, the dummy's axis: 90 deg from its own X.
  CHECK(t.angle == Approx(kPi).margin(1e-9));
  CHECK(t.from_own_x == Approx(kPi / 2).margin(1e-6));
  CHECK(t.from_own_x >= 60 * kDeg);
}

TEST_CASE("Fig. 11c, mixed: Y and Z synchronised, X not - the probe turns about its own X") {
  const Vector3d phi_s(1.0, 0.4, 0.3);
  const Vector3d phi_m(-0.8, 0.4 + 2 * kDeg, 0.3 - 2 * kDeg);  // 2 deg off in Y and Z
  SetpointParams p;
  p.method = OrientationMethod::kMixed;
  Setpoint sp(kRs0, p);
  const Run r =
      drive(sp, turnScript(phi_m, kPi, Vector3d(0.05, 0, 0)), Vector3d::Zero(), probe(phi_s));
  REQUIRE(r.ever_coupled);
  const SetpointStatus& s = sp.status();
  CHECK(s.euler_error.x() == Approx(-2 * kDeg).margin(1e-12));  // phi_sy - phi_my
  CHECK(s.euler_error.y() == Approx(2 * kDeg).margin(1e-12));   // phi_sz - phi_mz
  CHECK(s.sync_error < 3 * kDeg);
  CHECK(s.coupling_jump == Approx(s.sync_error).margin(1e-9));  // best-fit phi_sxl
  const Turn t = turnOf(r.R_coupled, r.R_end);
  CHECK(t.angle == Approx(kPi).margin(1e-9));
  CHECK(t.from_own_x < 1e-6);
  CHECK(r.worst_x_axes < 1e-12);  // at every instant the X axes agree (Fig. 11c)
}

TEST_CASE("Mixed at the pole: the probe pointing straight down, phi_y = 90 deg") {
  SetpointParams p;
  p.method = OrientationMethod::kMixed;
  // Pointing down, the Euler Z angle is not defined: a 30 deg Z offset is only a twist.
  Setpoint sp(kRs0, p);
  const Run r = drive(sp, turnScript(Vector3d(-0.5, kPi / 2, -0.9), kPi), Vector3d::Zero(),
                      probe(Vector3d(1.0, kPi / 2, -0.9 + 30 * kDeg)));
  REQUIRE(r.ever_coupled);
  CHECK(sp.status().sync_error < 1e-9);
  CHECK(sp.status().coupling_jump < 1e-9);
  const Turn t = turnOf(r.R_coupled, r.R_end);
  CHECK(t.angle == Approx(kPi).margin(1e-9));
  CHECK(t.from_own_x < 1e-6);
  // 2 deg from the pole the paper's Euler form reports a 30 deg Z error, but the X axes
  // are only 30 deg * cos(88 deg) apart: the geometric test is the one that means something.
  Setpoint near(kRs0, p);
  drive(near, turnScript(Vector3d(-0.5, 88 * kDeg, -0.9), kPi), Vector3d::Zero(),
        probe(Vector3d(1.0, 88 * kDeg, -0.9 + 30 * kDeg)));
  CHECK(near.status().euler_error.y() == Approx(30 * kDeg).margin(1e-9));
  CHECK(near.status().sync_error ==
        Approx(std::asin(std::sin(15 * kDeg) * std::cos(88 * kDeg)) * 2.0).margin(1e-9));
  CHECK(near.coupled());
}

TEST_CASE("Mixed: refused when the X axes differ by more than the tolerance") {
  SetpointParams p;
  p.method = OrientationMethod::kMixed;
  const Vector3d phi_s(0.2, 0.3, 0.1);
  const Vector3d phi_m(0.9, 0.3 + 8 * kDeg, 0.1);
  const Matrix3d R0 = probe(phi_s);
  const Vector3d x0(0.4, 0.2, 0.1);
  Setpoint sp(kRs0, p);
  const Run r = drive(sp, turnScript(phi_m, kPi, Vector3d(0.05, 0, 0)), x0, R0);
  CHECK_FALSE(r.ever_coupled);
  CHECK(sp.status().refusal == CouplingRefusal::kNotSynchronised);
  CHECK(std::string(toString(sp.status().refusal)) == "not_synchronised");
  CHECK(sp.status().refusals == 1);
  CHECK(sp.status().sync_error == Approx(8 * kDeg).margin(1e-9));
  CHECK(sp.x_d() == x0);  // the arm does not move
  CHECK(sp.R_d() == R0);

  p.sync_tolerance = 10 * kDeg;  // configurable
  Setpoint tolerant(kRs0, p);
  CHECK(drive(tolerant, turnScript(phi_m, kPi), x0, R0).ever_coupled);
}

TEST_CASE("Eq (18): the twin follows the dummy - the printed sign turns the probe against it") {
  const Vector3d phi_s(1.0, 0.4, 0.3), phi_m(-0.8, 0.4, 0.3);
  const double turn = kPi / 2;  // 90 deg, where the two signs differ (at 180 deg they meet)
  for (bool printed : {false, true}) {
    SetpointParams p;
    p.method = OrientationMethod::kMixed;
    p.eq18_as_printed = printed;
    Setpoint sp(kRs0, p);
    const Run r = drive(sp, turnScript(phi_m, turn), Vector3d::Zero(), probe(phi_s));
    REQUIRE(r.ever_coupled);
    const Turn t = turnOf(r.R_coupled, r.R_end);
    CHECK(t.from_own_x < 1e-6);
    CHECK(t.signed_about_x == Approx(printed ? -turn : turn).margin(1e-9));
  }
}

TEST_CASE("Fig. 11b, direct aligned: couples and the probe turns about its own X") {
  const Vector3d phi_s(0.7, -0.3, 1.2);
  const Vector3d phi_m = phi_s + Vector3d(1, -1, 1) * kDeg;  // within 5 deg on every axis
  SetpointParams p;
  p.method = OrientationMethod::kDirect;
  Setpoint sp(kRs0, p);
  const Run r =
      drive(sp, turnScript(phi_m, kPi, Vector3d(0, 0.03, 0)), Vector3d::Zero(), probe(phi_s));
  REQUIRE(r.ever_coupled);
  CHECK(sp.status().sync_error < 5 * kDeg);
  CHECK(sp.status().coupling_jump == Approx(sp.status().sync_error).margin(1e-9));
  CHECK((r.R_coupled - rotationFromEuler(phi_m) * kRs0).cwiseAbs().maxCoeff() < 1e-12);
  const Turn t = turnOf(r.R_coupled, r.R_end);
  CHECK(t.angle == Approx(kPi).margin(1e-9));
  CHECK(t.from_own_x < 1e-6);
}

TEST_CASE("Fig. 11, direct misaligned: never coupled, the reference does not move") {
  SetpointParams p;
  p.method = OrientationMethod::kDirect;
  const Matrix3d R0 = probe(Vector3d(0.0, kPi / 2, 0.0));  // pointing down
  const Vector3d x0(0.4, 0.2, 0.1);
  Setpoint sp(kRs0, p);
  // The dummy is horizontal: 90 deg away. The pedal is pressed and the dummy moves.
  const Run r = drive(sp, turnScript(Vector3d::Zero(), kPi, Vector3d(0.1, 0.1, 0)), x0, R0);
  CHECK_FALSE(r.ever_coupled);
  CHECK(sp.status().couplings == 0);
  CHECK(sp.status().refusals == 1);
  CHECK(sp.status().refusal == CouplingRefusal::kNotSynchronised);
  CHECK(sp.status().sync_error == Approx(kPi / 2).margin(1e-9));
  CHECK(sp.x_d() == x0);
  CHECK(sp.R_d() == R0);
}

TEST_CASE("Eq (10): the displacement equals the master's times the scale, in S0") {
  for (double scale : {1.0, 0.5}) {
    SetpointParams p;
    p.motion_scale = scale;
    p.R_S0_M0 = Eigen::AngleAxisd(kPi / 2, Vector3d::UnitZ()).toRotationMatrix();
    Setpoint sp(kRs0, p);
    std::vector<HandKeyframe> k = {{0.0, Vector3d(0.01, 0.02, 0.03), Vector3d::Zero(), false},
                                   {0.5, Vector3d(0.01, 0.02, 0.03), Vector3d::Zero(), true},
                                   {1.5, Vector3d(0.11, -0.03, 0.0), Vector3d(0.2, 0, 0), true},
                                   {2.5, Vector3d(0.0, 0.05, 0.08), Vector3d(0.3, 0, 0), true}};
    const ScriptedHand hand(k);
    const Vector3d x0(0.4, 0.2, 0.1);
    sp.reset(x0, probe(Vector3d::Zero()));
    double worst = 0.0;
    for (int n = 0; n <= 3000; ++n) {
      const MasterSample m = hand.sample(n * kDt);
      sp.update(m, sp.x_d(), sp.R_d());
      if (!sp.coupled()) continue;
      const Vector3d expected = x0 + scale * p.R_S0_M0 * (m.x_m - k[0].x_m);
      worst = std::max(worst, (sp.x_d() - expected).norm());
    }
    CHECK(worst < 1e-15);
    CHECK((sp.x_d() - x0).norm() == Approx(scale * (k[3].x_m - k[0].x_m).norm()));
  }
}

TEST_CASE("Clutching: release, move the master, press again: x_d and R_d never jump") {
  const Vector3d a(0.0, 0.0, 0.0);
  std::vector<HandKeyframe> k = {
      {0.0, a, Vector3d::Zero(), false},
      {0.5, a, Vector3d::Zero(), true},                                // couple
      {1.5, a + Vector3d(0.05, 0, 0), Vector3d(0.3, 0, 0), true},      // +5 cm, +0.3 rad
      {2.0, a + Vector3d(0.05, 0, 0), Vector3d(0.3, 0, 0), false},     // release
      {3.0, a - Vector3d(0.05, 0, 0), Vector3d(-0.5, 0.2, 0), false},  // back 10 cm
      {3.5, a - Vector3d(0.05, 0, 0), Vector3d(-0.5, 0.2, 0), true},   // couple again
      {4.5, a - Vector3d(0.03, 0, 0), Vector3d(-0.3, 0.2, 0), true}};  // +2 cm, +0.2 rad
  const ScriptedHand hand(k);
  Setpoint sp(kRs0);
  const Vector3d x0(0.4, 0.2, 0.1);
  const Matrix3d R0 = probe(Vector3d(0.0, kPi / 2, 0.0));
  sp.reset(x0, R0);
  double worst_step = 0.0, worst_turn = 0.0;
  Vector3d x_prev = x0;
  Matrix3d R_prev = R0;
  for (int n = 0; n <= 5000; ++n) {
    const double t = n * kDt;
    // The probe sits 2 cm short of the reference (as if pushed back by the patient): the
    // latch takes the held reference, so re-coupling keeps the push.
    sp.update(hand.sample(t), sp.x_d() - Vector3d(0, 0, 0.02), sp.R_d());
    if (t > 2.0 && t < 3.5) CHECK_FALSE(sp.coupled());
    worst_step = std::max(worst_step, (sp.x_d() - x_prev).norm());
    worst_turn = std::max(worst_turn, rotationAngle(sp.R_d() * R_prev.transpose()));
    x_prev = sp.x_d();
    R_prev = sp.R_d();
  }
  CHECK(sp.status().couplings == 2);
  // The largest per-tick step is the hand's own: 5 cm over 1 s peaks at 1.875 x 0.05 mm.
  CHECK(worst_step < 1.875 * 0.05e-3 + 1e-9);
  CHECK(worst_turn < 1.875 * 0.3e-3 + 1e-9);
  CHECK((sp.x_d() - (x0 + Vector3d(0.07, 0, 0))).norm() < 1e-12);
  // Incremental: first 0.3 rad about the dummy's X (x of S0), then 0.2 rad about the
  // dummy's X as it was at the second press, Ry(0.2) e1: dR = R_m R_ml^T each time.
  const Matrix3d Ry02 = Eigen::AngleAxisd(0.2, Vector3d::UnitY()).toRotationMatrix();
  const Matrix3d expected = Ry02 * Rx(0.2) * Ry02.transpose() * Rx(0.3) * R0;
  CHECK(rotationAngle(sp.R_d() * expected.transpose()) < 1e-9);
}

TEST_CASE("A pedal already down at reset must be released first - bad inputs are held") {
  Setpoint sp(kRs0);
  MasterSample m;
  m.pedal = true;
  const Vector3d x0(0.4, 0.2, 0.1);
  const Matrix3d R0 = probe(Vector3d::Zero());
  sp.reset(x0, R0);
  for (int n = 0; n < 10; ++n) sp.update(m, x0, R0);
  CHECK_FALSE(sp.coupled());
  m.pedal = false;
  sp.update(m, x0, R0);
  m.pedal = true;
  sp.update(m, x0, R0);
  CHECK(sp.coupled());

  // Non-finite master data: held and counted; a press with it is refused.
  sp.reset();
  m.pedal = false;
  sp.update(m, x0, R0);  // no reference held: takes the measured pose
  CHECK(sp.x_d() == x0);
  m.pedal = true;
  m.x_m.x() = std::nan("");
  sp.update(m, x0, R0);
  CHECK_FALSE(sp.coupled());
  CHECK(sp.status().refusal == CouplingRefusal::kInvalidInput);
  CHECK(sp.status().rejected_inputs == 1);
  CHECK(sp.x_d() == x0);
}

TEST_CASE("Setpoint rejects bad parameters at set-up") {
  SetpointParams p;
  p.motion_scale = 0.0;
  CHECK_THROWS_WITH(Setpoint(kRs0, p),
                    Contains("SetpointParams: motion_scale: expected > 0, got 0"));
  p = SetpointParams{};
  p.sync_tolerance = -1.0;
  CHECK_THROWS_WITH(Setpoint(kRs0, p), Contains("SetpointParams: sync_tolerance: expected in (0"));
  CHECK_THROWS_WITH(Setpoint(2.0 * kRs0), Contains("Setpoint: R_s_zero: expected a rotation"));
}

TEST_CASE("The setpoint allocates nothing") {
  std::vector<HandKeyframe> k = {{0.0, Vector3d::Zero(), Vector3d::Zero(), false},
                                 {0.1, Vector3d::Zero(), Vector3d::Zero(), true},
                                 {0.5, Vector3d(0.1, 0, 0), Vector3d(1, 0.1, 0.2), true},
                                 {0.6, Vector3d(0.1, 0, 0), Vector3d(1, 0.1, 0.2), false}};
  const ScriptedHand hand(k);
  Vector3d sum = Vector3d::Zero();
  for (auto method :
       {OrientationMethod::kIncremental, OrientationMethod::kDirect, OrientationMethod::kMixed}) {
    SetpointParams p;
    p.method = method;
    p.sync_tolerance = kPi;
    Setpoint sp(kRs0, p);
    sp.reset(Vector3d::Zero(), kRs0);
    test::AllocationCounter counter;
    for (int n = 0; n < 1000; ++n) {
      sp.update(hand.sample(n * kDt), sp.x_d(), sp.R_d());
      sum += sp.x_d() + sp.R_d().col(0);
    }
    CHECK(counter.count() == 0);
    CHECK(sp.status().couplings == 1);
  }
  CHECK(sum.allFinite());
}

TEST_CASE("Mixed: eq (17) kept between ticks is this tick's eq (17), bit for bit") {
  // Setpoint keeps eq (17)'s product while the three angles keep their bits. The oracle is
  // the equation itself, evaluated here for every sample: samples that repeat (kept), that
  // change one angle at a time (phi_mz, phi_my, and phi_mx, which moves phi_sx alone), and
  // that come back to an earlier value (a stale product would show there).
  SetpointParams p;
  p.method = OrientationMethod::kMixed;
  Setpoint sp(kRs0, p);
  const Vector3d phi_s(1.0, 0.4, 0.3), phi0(-0.8, 0.4, 0.3);
  const Vector3d x0(0.02, -0.01, 0.03);
  sp.reset(Vector3d::Zero(), probe(phi_s));
  MasterSample m;
  m.x_m = x0;
  m.phi_m = phi0;
  m.pedal = false;
  sp.update(m, sp.x_d(), sp.R_d());
  m.pedal = true;
  sp.update(m, sp.x_d(), sp.R_d());
  REQUIRE(sp.coupled());
  auto Raxis = [](double a, const Vector3d& axis) {
    return Matrix3d(Eigen::AngleAxisd(a, axis).toRotationMatrix());
  };
  auto eq17 = [&](const Vector3d& phi_M0) {
    const Vector3d phi = sp.frame().eulerToS0(phi_M0);
    const double phi_sx = sp.latch().phi_sxl + (phi.x() - sp.latch().phi_mxl);
    return Matrix3d(Raxis(phi.z(), Vector3d::UnitZ()) * Raxis(phi.y(), Vector3d::UnitY()) *
                    Raxis(phi_sx, Vector3d::UnitX()) * sp.R_s_zero());
  };
  const Vector3d A = phi0 + Vector3d(0.1, 0.0, 0.0), B = A + Vector3d(0.0, 0.0, 0.05),
                 C = B + Vector3d(0.0, 0.02, 0.0), D = C + Vector3d(0.03, 0.0, 0.0);
  const std::vector<Vector3d> samples = {phi0, A, A, B, B, C, C, D, D, D, A, phi0, phi0, D};
  Matrix3d previous = sp.R_d();
  for (std::size_t i = 0; i < samples.size(); ++i) {
    CAPTURE(i);
    m.phi_m = samples[i];
    sp.update(m, sp.x_d(), sp.R_d());
    REQUIRE(sp.coupled());
    const Matrix3d expected = eq17(samples[i]);
    CHECK(sp.R_d() == expected);
    // Every change of sample moves R_d: the comparison above can tell a stale product.
    if (i > 0 && samples[i] != samples[i - 1]) CHECK(expected != previous);
    previous = expected;
  }
}
