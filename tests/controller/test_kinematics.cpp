#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <array>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "remedi/controller/kinematics.hpp"
#include "support/alloc_counter.hpp"
#include "support/arm_model.hpp"
#include "support/dh_oracle.hpp"
#include "support/mujoco_fixture.hpp"
#include "support/random_q.hpp"

using namespace remedi;

namespace {

using test::armModel;

Isometry3d tipPose(const Vector7d& q) {
  KinematicsData data;
  forwardKinematics(armModel(), q, data);
  return data.X_S0_P;
}

}  // namespace

TEST_CASE("URDF forward kinematics equals the Table 1 DH product to 1e-12") {
  test::RandomConfigurations random(armModel());
  KinematicsData data;
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const Vector7d q = (k % 2 == 0) ? random.withinLimits() : random.anyAngles();
    forwardKinematics(armModel(), q, data);
    const Eigen::Matrix4d T = test::dhFlange(q);
    worst = std::max(worst, (data.X_S0_flange.matrix() - T).cwiseAbs().maxCoeff());
  }
  INFO("worst element error " << worst);
  CHECK(worst < 1e-12);
}

TEST_CASE("The tip frame P sits 195 mm along the flange z axis with x along it") {
  // docs/model-parameters.md: 35 mm F/T sensor + 160 mm probe; x_P = z_7 (out of the face).
  test::RandomConfigurations random(armModel(), 7);
  KinematicsData data;
  for (int k = 0; k < 200; ++k) {
    const Vector7d q = random.withinLimits();
    forwardKinematics(armModel(), q, data);
    const Eigen::Matrix4d T = test::dhFlange(q);
    const Vector3d z7 = T.block<3, 1>(0, 2);
    const Vector3d p_expected = T.block<3, 1>(0, 3) + 0.195 * z7;
    CHECK((data.X_S0_P.translation() - p_expected).norm() < 1e-12);
    CHECK((data.X_S0_P.linear().col(0) - z7).norm() < 1e-12);
    CHECK((data.X_S0_P.linear().col(1) - T.block<3, 1>(0, 1)).norm() < 1e-12);
    CHECK((data.X_S0_ft.translation() - (T.block<3, 1>(0, 3) + 0.035 * z7)).norm() < 1e-12);
  }
}

TEST_CASE("The tip Jacobian equals central finite differences of FK to 1e-6") {
  test::RandomConfigurations random(armModel(), 99);
  KinematicsData data;
  const double h = 1e-6;
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    const Vector7d q = random.withinLimits();
    forwardKinematics(armModel(), q, data);
    const Matrix67d J = tipJacobian(data);
    Matrix67d J_fd;
    for (int i = 0; i < kNumJoints; ++i) {
      Vector7d qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Isometry3d Xp = tipPose(qp), Xm = tipPose(qm);
      J_fd.block<3, 1>(0, i) = (Xp.translation() - Xm.translation()) / (2 * h);
      const Eigen::AngleAxisd dR(Xp.linear() * Xm.linear().transpose());
      J_fd.block<3, 1>(3, i) = dR.angle() * dR.axis() / (2 * h);
    }
    worst = std::max(worst, (J - J_fd).cwiseAbs().maxCoeff());
  }
  INFO("worst element error " << worst);
  CHECK(worst < 1e-6);
}

TEST_CASE("Gravity torque is the gradient of the potential energy") {
  // U(q) = -sum_i m_i g . c_i(q); tau_g = dU/dq, by central differences.
  const RobotModel& model = armModel();
  auto potential = [&](const Vector7d& q) {
    KinematicsData d;
    forwardKinematics(model, q, d);
    double U = 0.0;
    for (int i = 0; i < kNumJoints; ++i) {
      U -= model.links()[i].mass * model.gravity_S0().dot(d.X_S0_L[i] * model.links()[i].com);
    }
    return U;
  };
  test::RandomConfigurations random(model, 5);
  KinematicsData data;
  const double h = 1e-6;
  for (int k = 0; k < 100; ++k) {
    const Vector7d q = random.withinLimits();
    forwardKinematics(model, q, data);
    const Vector7d tau = gravityTorque(model, data);
    for (int i = 0; i < kNumJoints; ++i) {
      Vector7d qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      CHECK(tau[i] == Approx((potential(qp) - potential(qm)) / (2 * h)).margin(1e-6));
    }
  }
}

TEST_CASE("Kinematics and gravity allocate nothing") {
  const RobotModel& model = armModel();
  KinematicsData data;
  Vector7d q = Vector7d::Constant(0.3);
  Matrix67d J;
  Vector7d tau;
  test::AllocationCounter counter;
  for (int k = 0; k < 100; ++k) {
    q[k % kNumJoints] += 0.01;
    forwardKinematics(model, q, data);
    J = tipJacobian(data);
    tau = gravityTorque(model, data);
  }
  CHECK(counter.count() == 0);
  CHECK(J.allFinite());
  CHECK(tau.allFinite());
}

TEST_CASE("The allocation counter sees heap allocations") {
  test::AllocationCounter counter;
  Eigen::MatrixXd dynamic(7, 7);
  dynamic.setIdentity();
  std::vector<double> values(100, dynamic(0, 0));
  CHECK(counter.count() >= 2);
  CHECK(values.size() == 100);
}

TEST_CASE("FK results are the model's and the angles' own: another model, other angles in turn") {
  // forwardKinematics keeps its last results (the tick asks for the same FK twice); whatever
  // it keeps, each answer must be the DH oracle's for that model and those angles. Model B is
  // the arm with its probe 1 cm longer: the tip 205 mm along the flange z axis, not 195.
  std::ifstream in(test::projectPath("models/remedi_arm.urdf"));
  std::stringstream text;
  text << in.rdbuf();
  std::string urdf = text.str();
  const std::string tip = "<origin xyz=\"0 0 0.16\" rpy=\"0 -1.5707963267948966 0\"/>";
  const std::size_t at = urdf.find(tip);
  REQUIRE(at != std::string::npos);
  urdf.replace(at, tip.size(), "<origin xyz=\"0 0 0.17\" rpy=\"0 -1.5707963267948966 0\"/>");
  const RobotModel longer = RobotModel::fromUrdfString(urdf, "longer probe");
  test::RandomConfigurations random(armModel(), 11);
  std::vector<Vector7d> qs;
  for (int k = 0; k < 3; ++k) qs.push_back(random.withinLimits());
  KinematicsData data;
  for (int round = 0; round < 4; ++round) {
    for (const Vector7d& q : qs) {
      const Eigen::Matrix4d T = test::dhFlange(q);
      const Vector3d flange = T.block<3, 1>(0, 3), z7 = T.block<3, 1>(0, 2);
      for (const RobotModel* model : {&armModel(), &longer, &armModel()}) {
        forwardKinematics(*model, q, data);
        const double length = model == &longer ? 0.205 : 0.195;
        CHECK((data.X_S0_P.translation() - (flange + length * z7)).norm() < 1e-12);
        CHECK((data.X_S0_flange.matrix() - T).cwiseAbs().maxCoeff() < 1e-12);
      }
    }
  }
}

namespace {
// The chain written with Eigen's Isometry3d products (X_parent * origin, then the joint's
// AngleAxis rotation, then the tool frames): what forwardKinematics must give bit for bit.
void isometryChain(const RobotModel& model, const Vector7d& q, KinematicsData& out) {
  Isometry3d X_S0_parent = Isometry3d::Identity();
  for (int i = 0; i < kNumJoints; ++i) {
    const Isometry3d X_S0_joint = X_S0_parent * model.jointOrigins()[i];
    const Vector3d& axis = model.jointAxes()[i];
    out.axis_S0[i] = X_S0_joint.linear() * axis;
    out.p_S0_J[i] = X_S0_joint.translation();
    Isometry3d X_joint_L = Isometry3d::Identity();
    X_joint_L.linear() = Eigen::AngleAxisd(q[i], axis).toRotationMatrix();
    out.X_S0_L[i] = X_S0_joint * X_joint_L;
    X_S0_parent = out.X_S0_L[i];
  }
  out.X_S0_flange = X_S0_parent * model.X_L7_flange();
  out.X_S0_ft = X_S0_parent * model.X_L7_ft();
  out.X_S0_P = X_S0_parent * model.X_L7_tip();
}

template <typename A>
bool sameDoubles(const A& a, const A& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

bool sameKinematics(const KinematicsData& fast, const KinematicsData& slow) {
  bool ok = sameDoubles(fast.X_S0_flange.matrix(), slow.X_S0_flange.matrix()) &&
            sameDoubles(fast.X_S0_ft.matrix(), slow.X_S0_ft.matrix()) &&
            sameDoubles(fast.X_S0_P.matrix(), slow.X_S0_P.matrix());
  for (int i = 0; i < kNumJoints; ++i) {
    ok = ok && sameDoubles(fast.X_S0_L[i].matrix(), slow.X_S0_L[i].matrix()) &&
         sameDoubles(fast.axis_S0[i], slow.axis_S0[i]) &&
         sameDoubles(fast.p_S0_J[i], slow.p_S0_J[i]);
  }
  return ok;
}
}  // namespace

TEST_CASE("FK is bit for bit the chain of Isometry3d products, signed zeros included") {
  // The logs must not change by a byte: forwardKinematics computes on 3x3 rotations, and
  // every result must be the very doubles of the chain written with Eigen's Isometry3d
  // products, at random angles, at zero and at angles whose sines and cosines are exact
  // (+-0, +-pi/2).
  const RobotModel& model = armModel();
  test::RandomConfigurations random(model, 29);
  std::vector<Vector7d> qs;
  for (int k = 0; k < 2000; ++k) qs.push_back(k % 2 ? random.anyAngles() : random.withinLimits());
  qs.push_back(Vector7d::Zero());
  qs.push_back(-Vector7d::Zero());
  Vector7d quarter;
  quarter << 1.5707963267948966, -1.5707963267948966, 0.0, -0.0, 3.141592653589793, 0.0, -0.0;
  qs.push_back(quarter);
  // Tiny angles (sines below the zeros' rounding) and huge ones.
  Vector7d odd;
  odd << 1e-300, -4.9e-324, 1e-17, -1e300, 2.5e15, 1e-310, 7.0;
  qs.push_back(odd);
  qs.push_back(-odd);
  int mismatches = 0;
  for (const Vector7d& q : qs) {
    KinematicsData fast, slow;
    forwardKinematics(model, q, fast);
    isometryChain(model, q, slow);
    if (!sameKinematics(fast, slow)) ++mismatches;
  }
  CHECK(mismatches == 0);
}

TEST_CASE("FK reusing the kept sines of unchanged angles is the chain, bit for bit") {
  // forwardKinematics reuses the sine and cosine of an angle whose bits equal the same
  // joint's angle in a kept result. Two streams in turn, as the tick asks (measured angles,
  // then the command), each moving a random subset of its joints per call, some joints
  // taking the other stream's angle or an older one of their own (kept, evicted, or of
  // another joint), a third configuration now and then: every result must be the chain's.
  const RobotModel& model = armModel();
  test::RandomConfigurations random(model, 41);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(0, 9);
  std::array<Vector7d, 2> q = {random.withinLimits(), random.withinLimits()};
  Vector7d old = random.withinLimits();
  int mismatches = 0, repeated = 0, calls = 0;
  for (int k = 0; k < 3000; ++k) {
    Vector7d& qs = q[static_cast<std::size_t>(k % 2)];
    const Vector7d fresh = random.withinLimits();
    for (int i = 0; i < kNumJoints; ++i) {
      const int p = pick(rng);
      if (p < 3)
        qs[i] = fresh[i];  // moved
      else if (p == 3)
        qs[i] = q[static_cast<std::size_t>(1 - k % 2)][i];  // the other's
      else if (p == 4)
        qs[i] = old[i];  // an older angle
      else if (p == 5)
        qs[i] = old[(i + 1) % kNumJoints];  // another joint's
      else if (p == 6)
        qs[i] = -qs[i];  // +-0 and sign
      // else: unchanged, the kept sine is reused
    }
    if (k % 97 == 0) old = qs;
    KinematicsData fast, slow;
    forwardKinematics(model, qs, fast);
    isometryChain(model, qs, slow);
    ++calls;
    if (!sameKinematics(fast, slow)) ++mismatches;
    if (k % 50 == 0) {  // a third configuration in between evicts one of the streams
      forwardKinematics(model, fresh, fast);
      isometryChain(model, fresh, slow);
      if (!sameKinematics(fast, slow)) ++mismatches;
    }
    repeated += qs != fresh;
  }
  CHECK(calls == 3000);
  CHECK(repeated > 2000);
  CHECK(mismatches == 0);
}

TEST_CASE("FK unkept gives the chain's results and leaves the kept ones as they were") {
  // The IK's FK does not go into the thread's memo. Mixed with kept calls, on angles that
  // repeat (answered from the memo) and new ones, every result of both must be the chain's,
  // and kept results asked again after unkept calls must still be their own angles'.
  const RobotModel& model = armModel();
  test::RandomConfigurations random(model, 43);
  std::vector<Vector7d> qs;
  for (int k = 0; k < 5; ++k) qs.push_back(random.withinLimits());
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> pick(0, 4), how(0, 2);
  int mismatches = 0, unkept = 0;
  for (int k = 0; k < 3000; ++k) {
    const Vector7d q =
        how(rng) == 0 ? random.withinLimits() : qs[static_cast<std::size_t>(pick(rng))];
    KinematicsData fast, slow;
    if (k % 3 == 0) {
      forwardKinematicsUnkept(model, q, fast);
      ++unkept;
    } else {
      forwardKinematics(model, q, fast);
    }
    isometryChain(model, q, slow);
    if (!sameKinematics(fast, slow)) ++mismatches;
  }
  CHECK(unkept == 1000);
  CHECK(mismatches == 0);
}
