#include <catch2/catch.hpp>

#include <sys/resource.h>
#include <unistd.h>

#include <urdf_parser/urdf_parser.h>

#include "remedi/controller/kinematics.hpp"
#include "remedi/sim/plant.hpp"
#include "support/arm_model.hpp"
#include "support/mujoco_fixture.hpp"
#include "support/random_q.hpp"
#include "support/run_command.hpp"

using namespace remedi;
using Catch::Matchers::Contains;
using test::MujocoTest;

namespace {

using test::armModel;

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
    worst = std::max(
        worst, (plant.gravityTorque(q) - gravityTorque(armModel(), data)).cwiseAbs().maxCoeff());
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

TEST_CASE_METHOD(MujocoTest,
                 "The plant steps at 1 kHz, holds under gravity torque, falls without") {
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

TEST_CASE_METHOD(MujocoTest, "A new probe's mass properties show in the F/T sensor's weighing") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  const int probe = plant.id(mjOBJ_BODY, "probe");
  const double mass = 0.8;                     // [kg]
  const Vector3d com(0.004, -0.006, 0.09);     // [m], F/T frame (the probe body's frame)
  const Vector3d inertia(2e-3, 2.2e-3, 4e-4);  // [kg m^2]
  double total_before = 0.0;
  for (int b = 0; b < plant.model()->nbody; ++b) total_before += plant.model()->body_mass[b];
  const double old_mass = plant.model()->body_mass[probe];
  plant.setBodyInertia(probe, mass, com, inertia);
  CHECK(plant.model()->body_mass[probe] == mass);
  CHECK(Eigen::Map<const Vector3d>(plant.model()->body_ipos + 3 * probe) == com);
  CHECK(Eigen::Map<const Vector3d>(plant.model()->body_inertia + 3 * probe) == inertia);
  // The subtree masses stay the sums of the masses below each body (the world: all).
  CHECK(plant.model()->body_subtreemass[0] == Approx(total_before - old_mass + mass));
  CHECK(plant.model()->body_subtreemass[probe] == mass);

  // Statics: at rest the sensor holds the new probe up, its weight acting at the new com.
  const Vector7d q0 = (Vector7d() << 0.2, 0.5, -0.3, -1.2, 0.4, 0.6, 0.8).finished();
  plant.reset(q0);
  plant.setJointTorque(plant.gravityTorque(q0));
  mj_forward(plant.model(), plant.data());
  const Vector3d force_expected =
      -(plant.X_S0_ft().linear().transpose() * (mass * armModel().gravity_S0()));
  const sim::FtSample s = plant.ftSample();
  CHECK((s.force_ft - force_expected).norm() < 1e-6);
  CHECK((s.torque_ft - com.cross(force_expected)).norm() < 1e-6);
  requireNoWarnings(plant);
}

TEST_CASE_METHOD(MujocoTest, "Mass properties that no body can have are refused, unchanged") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  const int probe = plant.id(mjOBJ_BODY, "probe");
  const double mass = plant.model()->body_mass[probe];
  const Vector3d I(1e-3, 1e-3, 1e-4), com = Vector3d::Zero();
  CHECK_THROWS_WITH(plant.setBodyInertia(probe, 0.0, com, I), Contains("'probe': mass"));
  CHECK_THROWS_WITH(plant.setBodyInertia(probe, std::nan(""), com, I), Contains("mass"));
  CHECK_THROWS_WITH(plant.setBodyInertia(probe, 0.5, Vector3d(0, std::nan(""), 0), I),
                    Contains("centre of mass"));
  CHECK_THROWS_WITH(plant.setBodyInertia(probe, 0.5, com, Vector3d(1e-3, 1e-4, 2e-3)),
                    Contains("A + B >= C"));  // 1e-3 + 1e-4 < 2e-3
  CHECK_THROWS_WITH(plant.setBodyInertia(probe, 0.5, com, Vector3d(1e-3, 0.0, 1e-3)),
                    Contains("inertia"));
  CHECK_THROWS_WITH(plant.setBodyInertia(0, 0.5, com, I), Contains("not the world"));
  CHECK(plant.model()->body_mass[probe] == mass);
}

TEST_CASE_METHOD(MujocoTest, "An ellipsoid's semi-axes and bounding sphere change together") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  const int abdomen = plant.id(mjOBJ_GEOM, "abdomen");
  const Vector3d size(0.21, 0.15, 0.35);
  plant.setEllipsoidSize(abdomen, size);
  CHECK(Eigen::Map<const Vector3d>(plant.model()->geom_size + 3 * abdomen) == size);
  CHECK(plant.model()->geom_rbound[abdomen] == 0.35);  // the largest semi-axis
  CHECK_THROWS_WITH(plant.setEllipsoidSize(abdomen, Vector3d(0.2, 0.0, 0.1)),
                    Contains("'abdomen'") && Contains("semi-axes"));
  CHECK_THROWS_WITH(plant.setEllipsoidSize(plant.id(mjOBJ_GEOM, "probe_handle"), size),
                    Contains("ellipsoid"));
  CHECK(Eigen::Map<const Vector3d>(plant.model()->geom_size + 3 * abdomen) == size);
}

TEST_CASE_METHOD(MujocoTest,
                 "The motors' torque ranges come from the MJCF, and odd motors are refused") {
  sim::Plant plant(test::projectPath("models/remedi_scene.xml"));
  // models/remedi_scene.xml: ctrlrange of motor1..7, no forcerange.
  const Vector7d range = (Vector7d() << 80, 120, 60, 60, 20, 20, 10).finished();
  CHECK(plant.jointTorqueUpper() == range);
  CHECK(plant.jointTorqueLower() == -range);
  std::string mjcf = test::slurp(test::projectPath("models/remedi_scene.xml"));
  const std::string motor = "name=\"motor3\" joint=\"joint3\" class=\"arm\"";
  const auto at = mjcf.find(motor);
  REQUIRE(at != std::string::npos);
  SECTION("a forcerange narrows the range") {
    mjcf.insert(at + motor.size(), " forcelimited=\"true\" forcerange=\"-25 40\"");
    const sim::Plant narrowed = sim::Plant::fromXmlString(mjcf, "forcerange.xml");
    CHECK(narrowed.jointTorqueLower()[2] == -25.0);
    CHECK(narrowed.jointTorqueUpper()[2] == 40.0);
  }
  SECTION("a geared motor is not a torque source setJointTorque() can drive") {
    mjcf.insert(at + motor.size(), " gear=\"2\"");
    CHECK_THROWS_WITH(sim::Plant::fromXmlString(mjcf, "geared.xml"),
                      Contains("geared.xml") && Contains("'motor3'") && Contains("gear 1"));
  }
}

// Start-up (issue 16): mj_makeData clears its whole buffer (4.6 MB for the scene), so each
// mjData whose memory is new costs a page fault per page. A plant makes one mjData (the
// scratch of gravityTorque() waits for its first call), on the blocks that the XML compile's
// own mjData has just freed: building a plant maps fewer new pages than one mjData buffer.
// The kernel's fault counter is the witness (before: the compile's, the plant's and the
// scratch's buffers, three times that).
TEST_CASE_METHOD(MujocoTest, "Building a plant faults in fewer new pages than one mjData buffer") {
  const std::string scene = test::projectPath("models/remedi_scene.xml");
  { const sim::Plant warm(scene); }  // the process's first plant: code pages, heap arenas
  rusage before{}, after{};
  ::getrusage(RUSAGE_THREAD, &before);
  const sim::Plant plant(scene);
  ::getrusage(RUSAGE_THREAD, &after);
  const long faults = after.ru_minflt - before.ru_minflt;
  const long buffer_pages = static_cast<long>(plant.data()->nbuffer) / ::sysconf(_SC_PAGESIZE);
  INFO("minor faults " << faults << ", pages of one mjData buffer " << buffer_pages);
  CHECK(buffer_pages > 500);  // the scene's njmax makes the buffer large: the test means it
#if !defined(__SANITIZE_ADDRESS__)
  // (Under AddressSanitizer its allocator, quarantine and shadow memory fault pages of their
  // own: the count says nothing there.)
  CHECK(faults < buffer_pages);
#endif
  // The scratch of gravityTorque() is made on demand, beside the plant's own state.
  const Vector7d q0 = plant.q();
  const Vector7d q = (Vector7d() << 0.1, -0.4, 0.3, -1.2, 0.2, 0.5, -0.3).finished();
  CHECK(plant.gravityTorque(q).allFinite());
  CHECK(plant.q() == q0);
}
