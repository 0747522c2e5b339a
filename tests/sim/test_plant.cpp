#include <catch2/catch.hpp>

#include <urdf_parser/urdf_parser.h>

#include "remedi/controller/kinematics.hpp"
#include "remedi/sim/plant.hpp"
#include "support/mujoco_fixture.hpp"
#include "support/random_q.hpp"

using namespace remedi;
using Catch::Matchers::Contains;
using test::MujocoTest;

namespace {

const RobotModel& armModel() {
  static const RobotModel model =
      RobotModel::fromUrdfFile(test::projectPath("models/remedi_arm.urdf"));
  return model;
}

double poseError(const Isometry3d& a, const Isometry3d& b) {
  return std::max((a.translation() - b.translation()).cwiseAbs().maxCoeff(),
                  (a.linear() - b.linear()).cwiseAbs().maxCoeff());
}

Isometry3d bodyPose(const sim::Plant& plant, int body) {
  Isometry3d X = Isometry3d::Identity();
  X.translation() = Eigen::Map<const Vector3d>(plant.data()->xpos + 3 * body);
  X.linear() =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(plant.data()->xmat + 9 * body);
  return X;
}

}  // namespace

TEST_CASE_METHOD(MujocoTest, "MJCF body and site poses equal the URDF model to 1e-9") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  test::RandomConfigurations random(armModel(), 2024);
  KinematicsData data;
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const Vector7d q = random.withinLimits();
    plant.reset(q);
    forwardKinematics(armModel(), q, data);
    for (int i = 0; i < kNumJoints; ++i) {
      const int body = plant.id(mjOBJ_BODY, "link" + std::to_string(i + 1));
      worst = std::max(worst, poseError(bodyPose(plant, body), data.X_S0_L[i]));
    }
    worst = std::max(worst, poseError(plant.X_S0_flange(), data.X_S0_flange));
    worst = std::max(worst, poseError(plant.X_S0_ft(), data.X_S0_ft));
    worst = std::max(worst, poseError(plant.X_S0_P(), data.X_S0_P));
  }
  INFO("worst error " << worst);
  CHECK(worst < 1e-9);
  requireNoWarnings(plant);
}

TEST_CASE_METHOD(MujocoTest, "The tip Jacobian equals MuJoCo's mj_jacSite to 1e-9") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  test::RandomConfigurations random(armModel(), 11);
  KinematicsData data;
  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    const Vector7d q = random.withinLimits();
    plant.reset(q);
    forwardKinematics(armModel(), q, data);
    worst = std::max(worst, (plant.tipJacobian() - tipJacobian(data)).cwiseAbs().maxCoeff());
  }
  INFO("worst element error " << worst);
  CHECK(worst < 1e-9);
}

TEST_CASE_METHOD(MujocoTest, "Gravity torque equals MuJoCo's qfrc_bias at rest to 1e-6 N m") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  test::RandomConfigurations random(armModel(), 3);
  KinematicsData data;
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const Vector7d q = random.withinLimits();
    forwardKinematics(armModel(), q, data);
    worst = std::max(worst, (plant.gravityTorque(q) - gravityTorque(armModel(), data))
                                .cwiseAbs()
                                .maxCoeff());
  }
  INFO("worst error " << worst << " N m");
  CHECK(worst < 1e-6);
}

TEST_CASE_METHOD(MujocoTest, "URDF and MJCF agree on masses, centres of mass and inertias") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  const mjModel* m = plant.model();
  auto urdf = urdf::parseURDFFile(test::projectPath("models/remedi_arm.urdf"));
  REQUIRE(urdf);
  int compared = 0;
  for (const auto& [name, link] : urdf->links_) {
    if (!link->inertial) continue;
    const int body = plant.id(mjOBJ_BODY, name);
    const auto& in = *link->inertial;
    CHECK(m->body_mass[body] == Approx(in.mass).epsilon(1e-12));
    const Vector3d com(in.origin.position.x, in.origin.position.y, in.origin.position.z);
    CHECK((Eigen::Map<const Vector3d>(m->body_ipos + 3 * body) - com).norm() < 1e-12);
    Matrix3d I_urdf;
    I_urdf << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::Quaterniond iquat(m->body_iquat[4 * body], m->body_iquat[4 * body + 1],
                                   m->body_iquat[4 * body + 2], m->body_iquat[4 * body + 3]);
    const Matrix3d R = iquat.toRotationMatrix();
    const Matrix3d I_mj =
        R * Eigen::Map<const Vector3d>(m->body_inertia + 3 * body).asDiagonal() * R.transpose();
    CHECK((I_mj - I_urdf).cwiseAbs().maxCoeff() < 1e-12);
    ++compared;
  }
  CHECK(compared == 9);  // 7 links, F/T sensor, probe
  // The controller merges everything behind joint 7 into link 7.
  CHECK(m->body_subtreemass[plant.id(mjOBJ_BODY, "link7")] ==
        Approx(armModel().links()[6].mass).epsilon(1e-12));
}

TEST_CASE_METHOD(MujocoTest, "MJCF joint ranges and motor limits are the URDF limits") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  const mjModel* m = plant.model();
  for (int i = 0; i < kNumJoints; ++i) {
    const std::string n = std::to_string(i + 1);
    const int joint = plant.id(mjOBJ_JOINT, "joint" + n);
    const int motor = plant.id(mjOBJ_ACTUATOR, "motor" + n);
    const auto& lim = armModel().limits()[i];
    CHECK(m->jnt_limited[joint] == 1);
    CHECK(m->jnt_range[2 * joint] == lim.lower);
    CHECK(m->jnt_range[2 * joint + 1] == lim.upper);
    CHECK(m->actuator_ctrlrange[2 * motor] == -lim.effort);
    CHECK(m->actuator_ctrlrange[2 * motor + 1] == lim.effort);
  }
}

TEST_CASE_METHOD(MujocoTest, "The plant steps at 1 kHz, holds under gravity torque, falls without") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  const Vector7d q0 = (Vector7d() << -0.3, 0.35, 0.2, -0.9, 0.1, -1.0, -1.7).finished();
  CHECK(plant.timestep() == 0.001);
  plant.reset(q0);
  const Vector7d tau_hold = plant.gravityTorque(q0);
  for (int k = 0; k < 500; ++k) {
    plant.setJointTorque(tau_hold);
    plant.step();
  }
  CHECK(plant.time() == Approx(0.5));
  CHECK((plant.q() - q0).cwiseAbs().maxCoeff() < 1e-6);
  plant.reset(q0);
  for (int k = 0; k < 500; ++k) {
    plant.setJointTorque(Vector7d::Zero());
    plant.step();
  }
  // Joint 2 carries ~36 N m of gravity against 4 N m of friction: it must sag.
  CHECK((plant.q() - q0).cwiseAbs().maxCoeff() > 0.05);
  requireNoWarnings(plant);
}

TEST_CASE_METHOD(MujocoTest, "At rest the F/T sensor weighs the probe, in its own frame") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  const Vector7d q0 = (Vector7d() << 0.2, 0.5, -0.3, -1.2, 0.4, 0.6, 0.8).finished();
  plant.reset(q0);
  // Hold exactly against gravity so that nothing accelerates.
  plant.setJointTorque(plant.gravityTorque(q0));
  mj_forward(plant.model(), plant.data());
  const BodyInertia& tool = armModel().toolBelowFt();
  const Isometry3d X_S0_ft = plant.X_S0_ft();
  // MuJoCo reports what the sensor (parent) exerts on the probe (child): at rest the force
  // holding the probe up, minus its weight, and that force's moment about the frame origin.
  const Vector3d weight_S0 = tool.mass * armModel().gravity_S0();
  const Vector3d force_expected = -(X_S0_ft.linear().transpose() * weight_S0);
  const Vector3d torque_expected = tool.com.cross(force_expected);
  const sim::FtSample s = plant.ftSample();
  INFO("force " << s.force_ft.transpose() << " expected " << force_expected.transpose());
  CHECK((s.force_ft - force_expected).norm() < 1e-6);
  INFO("torque " << s.torque_ft.transpose() << " expected " << torque_expected.transpose());
  CHECK((s.torque_ft - torque_expected).norm() < 1e-6);
}

TEST_CASE_METHOD(MujocoTest, "Scene errors name the file and MuJoCo's message") {
  SECTION("missing file") {
    CHECK_THROWS_WITH(sim::Plant("/nonexistent/scene.xml"),
                      Contains("/nonexistent/scene.xml") && Contains("cannot load"));
  }
  SECTION("malformed XML") {
    CHECK_THROWS_WITH(sim::Plant::fromXmlString("<mujoco><worldbody>", "broken.xml"),
                      Contains("broken.xml") && Contains("cannot load"));
  }
  SECTION("a scene without the arm") {
    CHECK_THROWS_WITH(sim::Plant::fromXmlString("<mujoco><worldbody/></mujoco>", "empty.xml"),
                      Contains("empty.xml") && Contains("'joint1'"));
  }
}
